"""N plant+controller pairs of Task 9.2 in one scenario: the cost per pair and communication step,
for N = 1, 10, 100. Instances of one FMU file share one library, so the cost should stay flat.

    .venv/bin/python scripts/bench_pairs.py [ROUNDS] [HELI ...]   (after `heli dist`)

With several heli binaries (e.g. an older build) they are run interleaved, round after round.
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STOP, STEP = 2.0, 1e-3


def scenario(n, folder):
    dist = os.path.join(ROOT, 'dist')
    text = f'stop = {STOP}\nstep = {STEP}\noutput_interval = 0.1\nrecord = ["p0.phi_H"]\n'
    for i in range(n):
        text += (f'[[fmu]]\nname = "p{i}"\npath = "{dist}/HeliPlant.fmu"\n'
                 f'parameters = {{ phistart_H = 0.17453292519943295 }}\n'
                 f'[[fmu]]\nname = "c{i}"\npath = "{dist}/HeliController.fmu"\n')
        for a, b in [(f'p{i}.y_H', f'c{i}.y_H'), (f'p{i}.y_V', f'c{i}.y_V'),
                     (f'c{i}.U_R', f'p{i}.U_R'), (f'c{i}.U_S', f'p{i}.U_S')]:
            text += f'[[connection]]\nfrom = "{a}"\nto = "{b}"\n'
    path = os.path.join(folder, f'pairs{n}.toml')
    with open(path, 'w') as f:
        f.write(text)
    return path


def run_time(heli, path, out):
    res = subprocess.run([heli, 'run', '--quiet', '--out', out, path], capture_output=True, text=True,
                         check=True)
    return float(re.search(r'the run took ([0-9.]+) s', res.stdout).group(1))


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    helis = sys.argv[2:] or [os.path.join(ROOT, 'target', 'release', 'heli')]
    steps = round(STOP / STEP)
    with tempfile.TemporaryDirectory() as folder:
        for n in (1, 10, 100):
            path = scenario(n, folder)
            best = {h: float('inf') for h in helis}
            for _ in range(rounds):
                for h in helis:
                    best[h] = min(best[h], run_time(h, path, folder))
            for h in helis:
                print(f'N = {n:3d}: {best[h] / (n * steps) * 1e9:8.0f} ns per pair-step  ({h})')


if __name__ == '__main__':
    main()
