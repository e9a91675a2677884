"""A heli sweep on a Dask cluster (dask.distributed).

    from distributed import Client
    import heli.dask
    client = Client("scheduler-host:8786")          # or Client(LocalCluster(n_workers=2))
    table = heli.dask.sweep("/shared/scenarios/sweeps/task7_robustness.toml", client)

The runs are cut into parts; each worker process keeps one `heli.Sweep` per sweep file (its
supervised worker processes load the FMUs once, instances reset between runs) and returns the
rows of its parts. A run whose FMU crashes or hangs is a row that says so: the Dask worker
goes on. Rows carry
their run's index and each run's values come from the sweep file's seed, so the table equals
`heli sweep`'s for the same file, byte for byte, whatever the cluster.

On a real cluster every worker needs the `heli` package (the same build) and the sweep file,
its scenario and the FMUs at the same path (a shared file system, or the same checkout).
"""

from __future__ import annotations

import math
import os

import pandas as pd

import heli

# One heli.Sweep per (sweep file, threads, timeout) in each worker process.
_SWEEPS: dict[tuple[str, int, float | None], heli.Sweep] = {}


def _sweep_of(path: str, threads: int, timeout: float | None) -> heli.Sweep:
    key = (path, threads, timeout)
    if key not in _SWEEPS:
        _SWEEPS[key] = heli.Sweep(path, threads, timeout=timeout)
    return _SWEEPS[key]


def _size(path: str, threads: int, timeout: float | None) -> tuple[int, str]:
    s = _sweep_of(path, threads, timeout)
    return s.runs, s.header


def _part(path: str, threads: int, timeout: float | None, which: list[int]) -> tuple[str, pd.DataFrame]:
    return _sweep_of(path, threads, timeout).rows(which)


def _builds() -> dict[str, int]:
    """On a worker: how many times each of its sweeps has loaded the FMUs."""
    return {f"{p} ({t} threads)": s.builds for (p, t, _), s in _SWEEPS.items()}


def builds(client) -> dict[str, dict[str, int]]:
    """Per worker address, how many systems each of its sweeps has built (its FMU loads)."""
    return client.run(_builds)


def _parts(path, client, chunk, threads, timeout):
    from distributed import get_client

    client = client or get_client()
    path = os.path.abspath(os.fspath(path))
    runs, header = client.submit(_size, path, threads, timeout, pure=False).result()
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    chunk = chunk or max(1, math.ceil(runs / (4 * workers)))
    parts = [list(range(a, min(a + chunk, runs))) for a in range(0, runs, chunk)]
    n = len(parts)
    futures = client.map(_part, [path] * n, [threads] * n, [timeout] * n, parts, pure=False)
    return header, client.gather(futures)


def sweep(path, client=None, chunk: int | None = None, threads: int = 1,
          timeout: float | None = None) -> pd.DataFrame:
    """Runs every run of the sweep file `path` on the cluster of `client` (default: the
    current client) in parts of `chunk` runs, on `threads` supervised worker processes per
    Dask worker (a run over `timeout` seconds is a row "timed out"), and returns the table as
    a DataFrame (heli.sweep's)."""
    _, results = _parts(path, client, chunk, threads, timeout)
    return pd.concat([frame for _, frame in results], ignore_index=True)


def table(path, client=None, chunk: int | None = None, threads: int = 1,
          timeout: float | None = None) -> str:
    """As `sweep`, but the table as `heli sweep` writes it (CSV text)."""
    header, results = _parts(path, client, chunk, threads, timeout)
    return header + "".join(text for text, _ in results)
