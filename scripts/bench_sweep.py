"""Sweep throughput: Task 9.2 runs per second of wall time, as `heli sweep` (the FMUs loaded once
per worker, instances reset between runs, summaries only) against one `heli run` process per
run, interleaved round after round (the machine's speed varies), min and median.

    .venv/bin/python scripts/bench_sweep.py [ROUNDS] [RUNS]   (after `heli dist`)
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HELI = os.path.join(ROOT, 'target', 'release', 'heli')
BASE = os.path.join(ROOT, 'scenarios', 'task9_2_nonlinear.toml')


def sweep_rate(folder, runs):
    path = os.path.join(folder, 'bench.sweep.toml')
    with open(path, 'w') as f:
        f.write(f'scenario = "{BASE}"\nsamples = {runs}\nseed = 1\n'
                '[[vary]]\nparameter = "plant.m_G"\nuniform = { low = 0.9, high = 1.1 }\nrelative = true\n')
    t = time.perf_counter()
    subprocess.run([HELI, 'sweep', '--quiet', '--out', folder, path], check=True, capture_output=True)
    return runs / (time.perf_counter() - t)


def process_rate(folder, runs):
    t = time.perf_counter()
    for _ in range(runs):
        subprocess.run([HELI, 'run', '--quiet', '--out', folder, BASE], check=True, capture_output=True)
    return runs / (time.perf_counter() - t)


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    sweep, process = [], []
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(rounds):
            sweep.append(sweep_rate(folder, 5 * runs))
            process.append(process_rate(folder, runs))
    print(f'{os.cpu_count()} cores, {rounds} rounds interleaved')
    for name, r in [('heli sweep (summaries only)', sweep), ('one heli run per run', process)]:
        print(f'{name:30s} runs/s: max {max(r):7.1f}  median {statistics.median(r):7.1f}')
    ratios = [s / p for s, p in zip(sweep, process)]
    print(f'ratio per round: min {min(ratios):.1f}x  median {statistics.median(ratios):.1f}x')


if __name__ == '__main__':
    main()
