"""The 2-DoF helicopter lab's co-simulation harness from Python.

    import heli
    r = heli.run("scenarios/task9_2_nonlinear.toml", {"plant.m_H": 1.1})
    r.time, r["plant.phi_H"], r.summary, r.frame()
    table = heli.sweep("scenarios/sweeps/task7_robustness.toml")   # a pandas DataFrame
    heli.fmu("HeliPlant"), heli.scenario("task9_2_nonlinear")    # the shipped files' paths

The runs are heli's own (the same code as the `heli` command, bit for bit); errors are
`heli.HeliError` with heli's messages. `heli.dask.sweep` runs a sweep on a Dask cluster.
"""

from __future__ import annotations

import difflib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from . import _native
from ._native import HeliError

__all__ = ["HeliError", "Result", "Sweep", "fmu", "run", "scenario", "sweep"]

_HERE = Path(__file__).resolve().parent


def _shipped(folder: str) -> Path:
    """A folder of shipped files: the wheel's copy (heli/_data/FOLDER), else the repository's
    (a build from source: dist/ as `heli dist` writes it, scenarios/)."""
    bundled = _HERE / "_data" / folder
    return bundled if bundled.is_dir() else _HERE.parent.parent / folder


def _find(kind: str, folder: Path, name: str, suffix: str) -> str:
    stem = name[: -len(suffix)] if name.endswith(suffix) else name
    path = folder / (stem + suffix)
    if path.is_file():
        return str(path)
    known = sorted(p.relative_to(folder).with_suffix("").as_posix() for p in folder.rglob("*" + suffix))
    if not known:
        raise HeliError(f"no {kind} in {folder}: this installation ships none"
                        + (" (run `heli dist` to build the FMUs)" if kind == "FMU" else ""))
    close = difflib.get_close_matches(stem, known, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise HeliError(f"no {kind} named {name!r}{hint} (shipped: {', '.join(known)})")


def fmu(name: str) -> str:
    """The path of a shipped FMU: "HeliPlant", "HeliController" or "HeliSignal" (FMI 2.0), or
    the same with "-fmi3" (FMI 3.0, Co-Simulation), for fmpy, OpenModelica or a scenario of
    your own."""
    return _find("FMU", _shipped("dist"), name, ".fmu")


def scenario(name: str) -> str:
    """The path of a shipped scenario, e.g. "task9_2_nonlinear" or "sweeps/task7_robustness",
    for `run`, `sweep` and the `heli` command; its FMUs are the shipped ones."""
    return _find("scenario", _shipped("scenarios"), name, ".toml")


@dataclass(repr=False)
class Result:
    """A run's recording: `time` and one array per recorded variable ("instance.variable"),
    how it ended ("complete", "terminated", "discarded", "failed") and its summary (the
    dict `heli run --json` prints), None if the scenario summarizes nothing."""

    columns: list[str]
    time: np.ndarray
    values: dict[str, np.ndarray]
    end: str
    message: str
    summary: dict | None = field(default=None)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.values[name]
        except KeyError:
            raise KeyError(f"{name!r} is not recorded; recorded: {', '.join(self.columns)}") from None

    def frame(self) -> pd.DataFrame:
        """The recording as a DataFrame with the CSV's columns: time, then each variable."""
        return pd.DataFrame({"time": self.time, **{c: self.values[c] for c in self.columns}})

    def __repr__(self) -> str:
        span = f"t = {self.time[0]:g} to {self.time[-1]:g}" if len(self.time) else "no rows"
        shown = ", ".join(self.columns[:4]) + (", ..." if len(self.columns) > 4 else "")
        summary = "" if self.summary is None else f", summary of {len(self.summary['axes'])} axes"
        return f"<heli.Result {self.end}: {len(self.time)} rows, {span}, {len(self.columns)} columns ({shown}){summary}>"


def run(scenario: str | os.PathLike, parameters: dict | None = None, supervised: bool = True,
        timeout: float | None = None) -> Result:
    """Runs a scenario file with `parameters` ({"instance.parameter": value}) replacing or
    adding to its own, in a supervised child process: an FMU that crashes raises HeliError
    naming the FMI call, and the interpreter goes on; Ctrl-C stops the run at once; a run over
    `timeout` seconds is stopped with HeliError. `supervised=False` runs in this process. A run
    that an FMU discards or that fails raises HeliError; the rows up to there are its
    `partial` attribute."""
    columns, data, texts, end, message, summary = _native.run(
        os.fspath(scenario), parameters, supervised, timeout)
    rows = np.frombuffer(data, dtype=np.float64).reshape(-1, len(columns) + 1)
    values = {c: rows[:, j + 1].copy() for j, c in enumerate(columns)}
    values.update({c: np.array(t, dtype=object) for c, t in texts.items()})
    result = Result(
        columns=columns,
        time=rows[:, 0].copy(),
        values=values,
        end=end,
        message=message,
        summary=json.loads(summary) if summary is not None else None,
    )
    if end in ("discarded", "failed"):
        e = HeliError(message)
        e.partial = result
        raise e
    return result


class Sweep:
    """A sweep file ready to run on `workers` (default: every core) supervised worker
    processes: each loads the FMUs once and resets their instances between runs, from one call
    of `rows` to the next; a run whose FMU crashes, aborts, exits or overruns `timeout` seconds
    is a row (status "crashed" or "timed out", with how and in which FMI call) and its worker
    is replaced. Ctrl-C stops the workers and raises KeyboardInterrupt. `supervised=False`
    runs on threads of this process instead (a crashing FMU then takes the interpreter down)."""

    def __init__(self, path: str | os.PathLike, workers: int | None = None,
                 supervised: bool = True, timeout: float | None = None):
        self._native = _native.Sweep(os.fspath(path), workers, supervised, timeout)

    @property
    def runs(self) -> int:
        """The number of runs in the sweep's plan."""
        return self._native.runs

    @property
    def names(self) -> list[str]:
        """The varied parameters."""
        return self._native.names

    @property
    def columns(self) -> list[str]:
        """The table's columns, those of `heli sweep`'s CSV."""
        return self._native.columns

    @property
    def header(self) -> str:
        return self._native.header

    @property
    def builds(self) -> int:
        """How many times this sweep has loaded its FMUs so far (worker processes started)."""
        return self._native.builds

    def rows(self, which=None) -> tuple[str, pd.DataFrame]:
        """Runs the runs `which` (indices, default all): their lines of `heli sweep`'s CSV, and
        the same as a DataFrame."""
        which = list(range(self.runs)) if which is None else [int(i) for i in which]
        text, columns = self._native.run(which)
        return text, _frame(self.columns, columns)

    def frame(self, which=None) -> pd.DataFrame:
        """Runs the runs `which` (default all) and returns their rows of the table."""
        return self.rows(which)[1]

    def table(self, which=None) -> str:
        """Runs the runs `which` (default all) and returns the table as `heli sweep` writes it."""
        return self.header + self.rows(which)[0]


def _frame(names: list[str], columns: list[list]) -> pd.DataFrame:
    data = {}
    for name, values in zip(names, columns):
        if name == "run":
            data[name] = np.array(values, dtype=np.int64)
        elif name in ("status", "message"):
            data[name] = pd.array(values, dtype=object)
        elif name == "converged" or name.endswith(".meets_spec"):
            data[name] = np.array(values, dtype=bool)
        else:
            data[name] = np.array([np.nan if v is None else v for v in values], dtype=np.float64)
    return pd.DataFrame(data, columns=names)


def sweep(path: str | os.PathLike, workers: int | None = None, timeout: float | None = None) -> pd.DataFrame:
    """Runs every run of a sweep file on `workers` supervised worker processes (default: every
    core; see `Sweep`) and returns its table as a DataFrame with the columns of `heli sweep`'s
    CSV."""
    return Sweep(path, workers, timeout=timeout).frame()
