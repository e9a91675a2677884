"""Benchmark (not a test): the Task 9.2 closed loop (10 s, h = 1 ms, recording every 10 ms) run
by the harness, by a master written with fmpy's FMU2Slave, by fmpy.ssp and by ecospy, all in
this one run on this machine; prints the times and the ratios.

    .venv/bin/python scripts/bench.py      (after `cargo run --release -p harness -- dist`)
"""

import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'tests'))
from test_harness import fmpy_master  # noqa: E402  the same loop as the tests'

HELI = ROOT / 'target' / 'release' / 'heli'
SCENARIO = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'
REPEATS = 5
# The harness takes milliseconds and its timing is noisy on a shared VM: take its best of more.
HARNESS_REPEATS = 20


def best(f, repeats=REPEATS):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        extra = f()
        times.append((time.perf_counter() - t0, extra))
    return min(times, key=lambda x: x[0])


def main():
    from fmpy import extract
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd
    out = Path(tempfile.mkdtemp())
    ssp = out / 'task9_2.ssp'
    subprocess.run([HELI, 'ssp', SCENARIO, ssp], check=True, capture_output=True)
    plant = extract(str(ROOT / 'dist' / 'HeliPlant.fmu'), tempfile.mkdtemp())
    ctrl = extract(str(ROOT / 'dist' / 'HeliController.fmu'), tempfile.mkdtemp())

    def harness():
        r = subprocess.run([HELI, 'run', '--quiet', '--out', out, SCENARIO], check=True, capture_output=True, text=True)
        return float(re.search(r'the run took ([0-9.]+) s', r.stdout).group(1))

    def fmpy_loop():
        fmpy_master(plant, ctrl, 10.0, 1e-3, 10, np.radians(10))

    system = read_ssd(str(ssp)).system
    params = SimpleNamespace(parameters=[
        SimpleNamespace(name=f'{e.name}.{p.name}', value=p.value)
        for e in system.elements for b in e.parameterBindings for ps in b.parameterValues for p in ps.parameters
    ])

    def fmpy_ssp():
        simulate_ssp(str(ssp), stop_time=10.0, step_size=1e-3, parameter_set=params)

    def ecospy():
        import ecospy as e
        sim = e.EcosSimulation(step_size=1e-3, ssp_path=str(ssp))
        sim.init(parameter_set='initialValues')
        for k in range(1000):
            sim.step(10)
            sim.get_real('plant::phi_H')
        sim.terminate()
        sim.free()

    total, loop = best(harness, HARNESS_REPEATS)
    rows = [('harness (heli run, whole process)', total), ('harness (its run loop only)', loop)]
    for name, f in [('fmpy FMU2Slave master', fmpy_loop), ('fmpy.ssp', fmpy_ssp), ('ecospy', ecospy)]:
        rows.append((name, best(f)[0]))
    print(f'Task 9.2, 10 s at h = 1 ms, two FMUs; best of {HARNESS_REPEATS} runs (harness), {REPEATS} (others)')
    for name, t in rows:
        print(f'  {name:36s} {t * 1e3:10.2f} ms   {10.0 / t:10.0f} x real time   harness process is {t / total:8.1f} x faster')
    fm, ssp_t, eco = rows[2][1], rows[3][1], rows[4][1]
    print(f'targets: faster than ecospy: {total < eco} ({eco / total:.1f} x); '
          f'>= 50 x the fmpy master: {fm / total >= 50} ({fm / total:.0f} x); '
          f'>= 2000 x real time: {10.0 / loop >= 2000} (loop {10.0 / loop:.0f} x, process {10.0 / total:.0f} x)')


if __name__ == '__main__':
    main()
