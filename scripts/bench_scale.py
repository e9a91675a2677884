"""Scale, in one run (issue 14's benchmark): the cost per pair-step of N = 1, 10, 100
plant+controller pairs in one scenario; sweep throughput against one process per run; the same
sweep on a Dask LocalCluster (2 worker processes) against heli.Sweep in this process and
`heli sweep`; and rows/s of a recording of every step. Each comparison is interleaved round
after round (the machine's speed varies), with min/max and median.

    .venv/bin/python scripts/bench_scale.py [ROUNDS]   (after scripts/test.sh or heli dist +
                                                        the Python package)
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_pairs  # noqa: E402
import bench_rows  # noqa: E402
import bench_sweep  # noqa: E402

ROOT = bench_pairs.ROOT
HELI = os.path.join(ROOT, 'target', 'release', 'heli')
TASK7 = os.path.join(ROOT, 'scenarios', 'sweeps', 'task7_robustness.toml')


def pairs(rounds, folder):
    steps = round(bench_pairs.STOP / bench_pairs.STEP)
    paths = {n: bench_pairs.scenario(n, folder) for n in (1, 10, 100)}
    times = {n: [] for n in paths}
    for _ in range(rounds):
        for n, path in paths.items():
            times[n].append(bench_pairs.run_time(HELI, path, folder) / (n * steps) * 1e9)
    print('## N pairs of Task 9.2 in one scenario (ns per pair and communication step)')
    for n, t in times.items():
        print(f'N = {n:3d}: min {min(t):6.0f}  median {statistics.median(t):6.0f}')
    print(f'N = 100 / N = 1 (median): {statistics.median(times[100]) / statistics.median(times[1]):.2f}x')


def sweeps(rounds, folder, runs=200):
    sweep, process = [], []
    for _ in range(rounds):
        sweep.append(bench_sweep.sweep_rate(folder, 5 * runs))
        process.append(bench_sweep.process_rate(folder, runs))
    print(f'\n## Task 9.2 runs per second of wall time ({os.cpu_count()} cores)')
    for name, r in [('heli sweep (summaries only)', sweep), ('one heli run process per run', process)]:
        print(f'{name:32s} max {max(r):7.1f}  median {statistics.median(r):7.1f}')
    ratios = [s / p for s, p in zip(sweep, process)]
    print(f'ratio per round: min {min(ratios):.1f}x  median {statistics.median(ratios):.1f}x')


def dask(rounds, folder):
    import heli
    import heli.dask
    from distributed import Client, LocalCluster

    rates = {'heli.dask, 2 worker processes': [], 'heli.Sweep in-process, 2 threads': [],
             'heli sweep command, 2 workers': []}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        heli.dask.table(TASK7, client, chunk=50)  # each worker loads the FMUs once, before timing
        local = heli.Sweep(TASK7, workers=2)
        local.table(range(2))
        runs = local.runs
        for _ in range(rounds):
            t = time.perf_counter()
            heli.dask.table(TASK7, client, chunk=50)
            rates['heli.dask, 2 worker processes'].append(runs / (time.perf_counter() - t))
            t = time.perf_counter()
            local.table()
            rates['heli.Sweep in-process, 2 threads'].append(runs / (time.perf_counter() - t))
            t = time.perf_counter()
            subprocess.run([HELI, 'sweep', '--quiet', '--workers', '2', '--out', folder, TASK7], check=True,
                           capture_output=True)
            rates['heli sweep command, 2 workers'].append(runs / (time.perf_counter() - t))
    print(f'\n## The Task 7 sweep ({runs} runs), runs/s')
    for name, r in rates.items():
        print(f'{name:34s} max {max(r):7.1f}  median {statistics.median(r):7.1f}')
    d, s = rates['heli.dask, 2 worker processes'], rates['heli.Sweep in-process, 2 threads']
    print(f'Dask / in-process per round: median {statistics.median([a / b for a, b in zip(d, s)]):.2f}x')


def rows(rounds, folder):
    n = int(bench_rows.STOP / 1e-3) + 1
    every, few = bench_rows.scenario(folder, '1e-3'), bench_rows.scenario(folder, '100.0')
    per_row = []
    for _ in range(rounds):
        per_row.append((bench_rows.seconds(HELI, every, folder) - bench_rows.seconds(HELI, few, folder)) / n)
    print(f'\n## Recording every step ({n} rows of 8 columns: CSV, plot, summary)')
    print(f'per row min {min(per_row) * 1e9:6.0f} ns, median {statistics.median(per_row) * 1e9:6.0f} ns '
          f'({1 / min(per_row):,.0f} rows/s best, {1 / statistics.median(per_row):,.0f} median)')


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    with tempfile.TemporaryDirectory() as folder:
        pairs(rounds, folder)
        sweeps(rounds, folder)
        dask(rounds, folder)
        rows(rounds, folder)


if __name__ == '__main__':
    main()
