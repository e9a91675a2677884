"""Benchmark (not a test): `heli sweep` on supervised worker processes against `--threads`
(the same sweep on threads of one process), interleaved A/B/A/B, on Task 7's 1000 runs.

    .venv/bin/python scripts/bench_sweep.py [ROUNDS]   (after `heli dist`)

Prints each mode's min and median wall time as heli sweep reports it, and the per-round ratio
processes / threads (min and median).
"""

import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HELI = ROOT / 'target' / 'release' / 'heli'
SWEEP = ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml'


def seconds(out, extra):
    r = subprocess.run([str(HELI), 'sweep', str(SWEEP), '--quiet', '--out', out, *extra],
                       capture_output=True, text=True, check=True)
    return float(re.search(r'in ([0-9.]+) s', r.stdout).group(1))


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 8
    times = {'processes': [], 'threads': []}
    with tempfile.TemporaryDirectory() as out:
        for _ in range(rounds):
            times['processes'].append(seconds(out, []))
            times['threads'].append(seconds(out, ['--threads']))
    for mode, t in times.items():
        print(f'{mode:9}: min {min(t):.3f} s, median {statistics.median(t):.3f} s')
    ratios = [p / t for p, t in zip(times['processes'], times['threads'])]
    print(f'processes / threads per round: min {min(ratios):.3f}, median {statistics.median(ratios):.3f}')


if __name__ == '__main__':
    main()
