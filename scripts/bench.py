"""Benchmark (not a test): the Task 9.2 closed loop (10 s, h = 1 ms, recording every 10 ms) run
by the harness, by a master written with fmpy's FMU2Slave, by fmpy.ssp and by ecospy, all in
this one run on this machine; prints the times and the ratios.

    .venv/bin/python scripts/bench.py [ROUNDS] [PREVIOUS_DIST]   (after `heli dist`)

With PREVIOUS_DIST (the dist/ folder of an earlier build), the harness also runs the loop with
those FMUs in every round, and the ratio of the two per round is printed (A/B, interleaved).

The harness and the FMU2Slave master are timed over the same span, from fmi2SetupExperiment to
fmi2Terminate (the harness prints it as "the run took"); loading the FMUs is left out of both.
The whole `heli run` process (extracting the FMUs, loading, writing CSV, plot and summary) and
the two SSP tools (which load the FMUs themselves) are timed whole. The tools run interleaved,
round after round, so that a slow moment of a shared machine hits all of them alike; each
tool's figure is its best round.

It also runs the plant alone in the harness, its voltages played back from a table of the
closed loop's (recorded at every step, held): the same integrator steps as in the closed loop,
without the controller. No master of this plant, however lean, can beat that time by much (it
still pays one FMU's calls and the table look-ups), so the FMU2Slave master's time over it bounds
the ratio any master can reach with this plant on this machine.
"""

import re
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'tests'))
from test_harness import fmpy_master  # noqa: E402  the same loop as the tests'

HELI = ROOT / 'target' / 'release' / 'heli'
SCENARIO = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'


def main():
    from fmpy import extract
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    previous = Path(sys.argv[2]).resolve() if len(sys.argv) > 2 else None
    out = Path(tempfile.mkdtemp())
    ssp = out / 'task9_2.ssp'
    subprocess.run([HELI, 'ssp', SCENARIO, ssp], check=True, capture_output=True)
    plant = extract(str(ROOT / 'dist' / 'HeliPlant.fmu'), tempfile.mkdtemp())
    ctrl = extract(str(ROOT / 'dist' / 'HeliController.fmu'), tempfile.mkdtemp())
    system = read_ssd(str(ssp)).system
    params = SimpleNamespace(parameters=[
        SimpleNamespace(name=f'{e.name}.{p.name}', value=p.value)
        for e in system.elements for b in e.parameterBindings for ps in b.parameterValues for p in ps.parameters
    ])

    def run_took(scenario):
        r = subprocess.run([HELI, 'run', '--quiet', '--out', out, scenario], check=True, capture_output=True, text=True)
        return float(re.search(r'the run took ([0-9.]+) s', r.stdout).group(1))

    def harness():
        t0 = time.perf_counter()
        took = run_took(SCENARIO)
        return {'harness run (setup to terminate)': took, 'harness process (heli run)': time.perf_counter() - t0}

    alone = plant_alone_scenario(out)
    if previous:
        earlier = out / 'previous.toml'
        earlier.write_text(SCENARIO.read_text().replace('"../dist/', f'"{previous}/'))

    def harness_previous():
        return {'harness run, previous FMUs (setup to terminate)': run_took(earlier)}

    def plant_alone():
        return {'harness, plant alone (setup to terminate)': run_took(alone)}

    def fmpy_loop():
        span = []
        fmpy_master(plant, ctrl, 10.0, 1e-3, 10, np.radians(10), timings=span)
        return {'fmpy FMU2Slave master (setup to terminate)': span[0]}

    def fmpy_ssp():
        t0 = time.perf_counter()
        simulate_ssp(str(ssp), stop_time=10.0, step_size=1e-3, parameter_set=params)
        return {'fmpy.ssp (whole)': time.perf_counter() - t0}

    def ecospy():
        import ecospy as e
        t0 = time.perf_counter()
        sim = e.EcosSimulation(step_size=1e-3, ssp_path=str(ssp))
        sim.init(parameter_set='initialValues')
        for _ in range(1000):
            sim.step(10)
            sim.get_real('plant::phi_H')
        sim.terminate()
        sim.free()
        return {'ecospy (whole)': time.perf_counter() - t0}

    best, ratios, speedups = {}, [], []
    for k in range(rounds):
        got = {}
        # The slow SSP tools run in every fourth round only; the others in every round.
        for f in ([harness_previous] if previous else []) + [harness, plant_alone, fmpy_loop] + (
                [fmpy_ssp, ecospy] if k % 4 == 0 else []):
            got.update(f())
        for name, t in got.items():
            best[name] = min(best.get(name, t), t)
        ratios.append(got['fmpy FMU2Slave master (setup to terminate)'] / got['harness run (setup to terminate)'])
        if previous:
            speedups.append(got['harness run, previous FMUs (setup to terminate)'] / got['harness run (setup to terminate)'])

    run, proc = best['harness run (setup to terminate)'], best['harness process (heli run)']
    print(f'Task 9.2, 10 s at h = 1 ms, two FMUs; best of {rounds} interleaved rounds '
          f'({(rounds + 3) // 4} for the SSP tools)')
    for name, t in best.items():
        print(f'  {name:44s} {t * 1e3:9.2f} ms {10.0 / t:9.0f} x real time')
    fm, eco = best['fmpy FMU2Slave master (setup to terminate)'], best['ecospy (whole)']
    print(f'harness vs the FMU2Slave master, same span: {fm / run:.1f} x (best against best); '
          f'per round: median {np.median(ratios):.1f} x, range {min(ratios):.1f}-{max(ratios):.1f} x')
    if previous:
        print(f'this build against the previous FMUs ({previous}), same span, per round: median '
              f'{np.median(speedups):.2f} x, range {min(speedups):.2f}-{max(speedups):.2f} x; best against best '
              f'{best["harness run, previous FMUs (setup to terminate)"] / run:.2f} x')
    floor = best['harness, plant alone (setup to terminate)']
    print(f'the plant alone (one FMU, its voltages from a table) takes {floor / run * 100:.0f} % of the closed '
          f'loop\'s time; the FMU2Slave master over it: {fm / floor:.1f} x, the most a master of this plant '
          f'could reach here short of a faster plant step')
    targets = [f'>= 60 x the FMU2Slave master: {fm / run >= 60} ({fm / run:.1f} x)',
               f'heli run >= 10 x ecospy, whole processes: {eco / proc >= 10} ({eco / proc:.1f} x)']
    if previous:
        targets.insert(0, f'>= 1.5 x the previous build: {np.median(speedups) >= 1.5} '
                          f'(median {np.median(speedups):.2f} x)')
    print('targets (issue 15): ' + '; '.join(targets))

def plant_alone_scenario(out):
    """Writes the plant-alone scenario (see the module's doc) and checks that the plant takes
    the closed loop's path in it; returns its path."""
    loop = out / 'loop_every_step.toml'
    text = SCENARIO.read_text().replace('"../dist/', f'"{ROOT}/dist/')
    text = re.sub(r'(?m)^output_interval = .*$', 'output_interval = 1e-3', text)
    loop.write_text(text)
    subprocess.run([HELI, 'run', '--quiet', '--out', out, loop], check=True, capture_output=True)
    voltages = out / 'loop_every_step.csv'
    # The closed loop's times, and its plant as it stands there.
    closed = tomllib.loads(SCENARIO.read_text())
    plant = next(f for f in closed['fmu'] if f['name'] == 'plant')
    parameters = ', '.join(f'{name} = {value!r}' for name, value in plant.get('parameters', {}).items())
    alone = out / 'plant_alone.toml'
    alone.write_text(f"""description = "the plant of {SCENARIO.name} alone, its voltages from the closed loop"
start = {closed.get('start', 0.0)!r}
stop = {closed['stop']!r}
step = {closed['step']!r}
output_interval = {closed['output_interval']!r}
record = ["plant.phi_H", "plant.phi_V", "plant.i_R", "plant.i_S", "plant.overcurrent"]

[[fmu]]
name = "plant"
path = "{(SCENARIO.parent / plant['path']).resolve()}"
parameters = {{ {parameters} }}

[[input]]
to = "plant.U_R"
signal = {{ kind = "table", path = "{voltages}", column = "controller.U_R", interpolation = "hold" }}

[[input]]
to = "plant.U_S"
signal = {{ kind = "table", path = "{voltages}", column = "controller.U_S", interpolation = "hold" }}
""")
    subprocess.run([HELI, 'run', '--quiet', '--out', out, alone], check=True, capture_output=True)
    # Every column of the plant-alone result, every 10 ms, against the closed loop's.
    r = subprocess.run([HELI, 'check', '--abs', '1e-12', '--rel', '0', voltages, out / 'plant_alone.csv'],
                       capture_output=True, text=True)
    assert r.returncode == 0, f'the plant alone does not take the closed loop\'s path: {r.stdout}{r.stderr}'
    return alone


if __name__ == '__main__':
    main()
