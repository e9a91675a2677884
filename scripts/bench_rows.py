"""Large recordings: what recording every step costs, per row, for the harness's CSV, plot and
summary. Task 3's open loop over 200 s at h = 1 ms, recorded at every step (200,001 rows of 8
columns) and, for the baseline, every 100 s; the difference of the whole `heli run` process
times, per row. With several heli binaries (an older build) they run interleaved, round after
round; min and median.

    .venv/bin/python scripts/bench_rows.py [ROUNDS] [HELI ...]   (after `heli dist`)
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STOP = 200.0


def scenario(folder, interval):
    text = open(os.path.join(ROOT, 'scenarios', 'task3_open_loop.toml')).read()
    text = text.replace('stop = 10.0', f'stop = {STOP}').replace('output_interval = 1e-2', f'output_interval = {interval}')
    text = text.replace('../dist/', os.path.join(ROOT, 'dist') + '/')
    path = os.path.join(folder, f'rows_{interval}.toml')
    with open(path, 'w') as f:
        f.write(text)
    return path


def seconds(heli, path, folder):
    t = time.perf_counter()
    subprocess.run([heli, 'run', '--quiet', '--out', folder, path], check=True, capture_output=True)
    return time.perf_counter() - t


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    helis = sys.argv[2:] or [os.path.join(ROOT, 'target', 'release', 'heli')]
    rows = int(STOP / 1e-3) + 1
    per_row = {h: [] for h in helis}
    with tempfile.TemporaryDirectory() as folder:
        every, few = scenario(folder, '1e-3'), scenario(folder, '100.0')
        for _ in range(rounds):
            for h in helis:
                per_row[h].append((seconds(h, every, folder) - seconds(h, few, folder)) / rows)
    print(f'{rows} rows of 8 columns, {rounds} rounds interleaved')
    for h, r in per_row.items():
        print(f'{h}: per row min {min(r) * 1e9:7.0f} ns, median {statistics.median(r) * 1e9:7.0f} ns '
              f'({1 / statistics.median(r):,.0f} rows/s)')
    if len(helis) > 1:
        for h in helis[:-1]:
            ratios = [b / a for a, b in zip(per_row[h], per_row[helis[-1]])]
            print(f'{h}: faster per row than {helis[-1]} by {min(ratios):.1f}x (min of the rounds), '
                  f'{statistics.median(ratios):.1f}x (median), {min(per_row[helis[-1]]) / min(per_row[h]):.1f}x best '
                  'against best')


if __name__ == '__main__':
    main()
