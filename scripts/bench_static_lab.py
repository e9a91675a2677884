"""Benchmark (not a test): the static lab's simulation unpaced in headless chromium. The Task 9.2
closed loop, 100 s at h = 1 ms (stop raised from 10 s), run by the harness's master inside
heli_lab.wasm in the page's Web Worker, against `heli run` loading the FMUs natively, interleaved
(browser, native, browser, native, ...) in this one run on this machine.

    .venv/bin/python scripts/bench_static_lab.py [ROUNDS]   (after `heli dist`)

The browser's time is the worker's call of the module's run, from the scenario's text to the
CSV's (parsing and CSV writing included); the native one is what `heli run` prints as "the run
took" (fmi2SetupExperiment to fmi2Terminate, the FMUs already loaded), which favours native.
Prints, per side, min and median, the real-time factor of each, and the ratio per round.
"""

import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parent.parent
HELI = ROOT / 'target' / 'release' / 'heli'
SIMULATED = 100.0


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    work = Path(tempfile.mkdtemp())
    scenario = work / 'task9_2_100s.toml'
    text = (ROOT / 'scenarios' / 'task9_2_nonlinear.toml').read_text()
    text = text.replace('stop = 10.0', f'stop = {SIMULATED}').replace('"../dist/', f'"{ROOT}/dist/')
    scenario.write_text(text)
    site = work / 'static'
    subprocess.run([HELI, 'lab', '--static', site, '--dist', ROOT / 'dist'], check=True, capture_output=True)
    server = subprocess.Popen([sys.executable, '-u', '-m', 'http.server', '--bind', '127.0.0.1', '0',
                               '--directory', site], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    port = re.search(r'port (\d+)', server.stdout.readline()).group(1)
    chromium = shutil.which('chromium') or shutil.which('chromium-browser')
    times = {'static lab in chromium (wasm)': [], 'heli run, native FMUs': []}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=['--no-sandbox'])
            page = browser.new_page()
            page.goto(f'http://127.0.0.1:{port}/')
            page.wait_for_function('status !== null')
            for _ in range(rounds):
                answer = page.evaluate('(text) => lab.request({ run: text })', text)
                assert 'error' not in answer, answer['error']
                times['static lab in chromium (wasm)'].append(answer['seconds'])
                r = subprocess.run([HELI, 'run', '--quiet', '--out', work / 'out', scenario],
                                   check=True, capture_output=True, text=True)
                times['heli run, native FMUs'].append(float(re.search(r'the run took ([0-9.]+) s', r.stdout).group(1)))
            browser.close()
    finally:
        server.terminate()
        server.wait()
        shutil.rmtree(work, ignore_errors=True)
    print(f'Task 9.2 closed loop, {SIMULATED:g} s simulated at h = 1 ms, {rounds} rounds interleaved')
    for name, ts in times.items():
        print(f'  {name:32s} min {min(ts):.4f} s  median {statistics.median(ts):.4f} s  '
              f'real time x{SIMULATED / statistics.median(ts):.0f} (best x{SIMULATED / min(ts):.0f})')
    ratios = [a / b for a, b in zip(*times.values())]
    print(f'  wasm / native per round: min {min(ratios):.2f}  median {statistics.median(ratios):.2f}')


if __name__ == '__main__':
    main()
