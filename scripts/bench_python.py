"""Benchmark (not a test): the Python package's supervision against running in the interpreter,
interleaved A/B/A/B: `heli.run` of Task 9.2 in a supervised child against `supervised=False`,
and `heli.Sweep` of Task 7 (1000 runs, two workers) on worker processes against threads.

    .venv/bin/python scripts/bench_python.py [ROUNDS]   (after `heli dist` and the package build)
"""

import statistics
import sys
import time
from pathlib import Path

import heli

ROOT = Path(__file__).resolve().parent.parent
RUN = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'
SWEEP = ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml'


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def compare(name, a, b, rounds):
    times = {'supervised': [], 'in the interpreter': []}
    for _ in range(rounds):
        times['supervised'].append(timed(a))
        times['in the interpreter'].append(timed(b))
    print(name)
    for mode, t in times.items():
        print(f'  {mode:18}: min {min(t) * 1e3:.1f} ms, median {statistics.median(t) * 1e3:.1f} ms')
    ratios = [x / y for x, y in zip(*times.values())]
    print(f'  ratio per round: min {min(ratios):.3f}, median {statistics.median(ratios):.3f}')


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    heli.run(RUN)
    compare('heli.run, Task 9.2', lambda: heli.run(RUN), lambda: heli.run(RUN, supervised=False), rounds)
    compare('heli.Sweep, Task 7 on 2 workers', lambda: heli.Sweep(SWEEP, 2).frame(),
            lambda: heli.Sweep(SWEEP, 2, supervised=False).frame(), max(2, rounds // 3))


if __name__ == '__main__':
    main()
