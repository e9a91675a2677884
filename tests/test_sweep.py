"""heli sweep on the helicopter: its table equals separate `heli run`s of the same variations,
figure for figure, and the shipped Task 7 robustness sweep runs."""

import csv
import json
import re
import subprocess


from conftest import HELI, ROOT

BASE = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'


def test_a_sweep_s_rows_are_the_runs_of_its_variations(tmp_path, plant_fmu, controller_fmu):
    sweep = tmp_path / 'small.sweep.toml'
    sweep.write_text(
        f'scenario = "{BASE}"\nsamples = 2\nseed = 3\n'
        '[[vary]]\nparameter = "controller.K_phi"\nvalues = [1.0, 1.2]\nrelative = true\n'
        '[[vary]]\nparameter = "plant.m_G"\nuniform = { low = 0.9, high = 1.1 }\nrelative = true\n')
    r = subprocess.run([str(HELI), 'sweep', '--quiet', '--workers', '2', '--out', str(tmp_path), str(sweep)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert re.match(r'4 runs on 2 workers', r.stdout), r.stdout
    rows = list(csv.DictReader(open(tmp_path / 'small.csv')))
    assert len(rows) == 4 and [row['status'] for row in rows] == ['complete'] * 4
    text = BASE.read_text().replace('../dist/', str(ROOT / 'dist') + '/')
    for row in rows:
        k, m = float(row['controller.K_phi']), float(row['plant.m_G'])
        scenario = text.replace('parameters = { phistart_H = 0.17453292519943295 }',
                                f'parameters = {{ phistart_H = 0.17453292519943295, m_G = {m!r} }}')
        scenario = scenario.replace('path = "' + str(ROOT / 'dist') + '/HeliController.fmu"',
                                    'path = "' + str(ROOT / 'dist') + f'/HeliController.fmu"\nparameters = {{ K_phi = {k!r} }}')
        assert scenario.count('m_G') == 1 and scenario.count('K_phi') == 1
        path = tmp_path / f'run{row["run"]}.toml'
        path.write_text(scenario)
        alone = json.loads(subprocess.run([str(HELI), 'run', '--quiet', '--json', '--out', str(tmp_path / 'runs'),
                                           str(path)], capture_output=True, text=True, check=True).stdout)
        for axis in alone['axes']:
            for figure in ['rise_time', 'overshoot_percent', 'settling_time', 'steady_state_error']:
                value = axis[figure]
                cell = row[f'{axis["name"]}.{figure}']
                assert (cell == '' and value is None) or float(cell) == value, (row['run'], axis['name'], figure)
    for name in ['small.envelope.svg', 'small.phi.settling.svg', 'small.psi.settling.svg']:
        assert (tmp_path / name).stat().st_size > 1000


def test_the_task7_robustness_sweep_runs_and_most_of_its_runs_settle(tmp_path, plant_fmu, controller_fmu):
    r = subprocess.run([str(HELI), 'sweep', '--quiet', '--out', str(tmp_path),
                        str(ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml')], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / 'task7_robustness.csv')))
    assert len(rows) == 1000
    settled = sum(row['converged'] == 'true' for row in rows)
    assert settled >= 950, settled  # 990 of 1000 on the development machine


def test_a_supervised_sweep_s_memory_does_not_grow_with_its_runs(tmp_path, plant_fmu, controller_fmu):
    """The rows go to the table and the envelope is folded in as the runs end: ten times the
    runs take no more memory in the sweep's process (on threads, every run's traces stay: 26 kB
    each)."""
    sweep = (ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml').read_text()
    sweep = sweep.replace('scenario = "../task9_2_nonlinear.toml"', f'scenario = "{BASE}"')
    largest = {}
    for samples in (200, 2000):
        path = tmp_path / f's{samples}.toml'
        path.write_text(sweep.replace('samples = 1000', f'samples = {samples}'))
        sweep_run = subprocess.Popen([str(HELI), 'sweep', '--quiet', '--workers', '2', '--out', str(tmp_path),
                                      str(path)], stdout=subprocess.DEVNULL)
        largest[samples] = _peak_until_exit(sweep_run)
    assert largest[2000] - largest[200] < 8e6, largest


def _peak_until_exit(process):
    """The peak resident memory (VmHWM) of `process`, read until it exits [bytes]."""
    import time
    peak = 0
    while process.poll() is None:
        try:
            with open(f'/proc/{process.pid}/status') as f:
                peak = max(peak, next(int(l.split()[1]) for l in f if l.startswith('VmHWM:')) * 1024)
        except (FileNotFoundError, StopIteration, ProcessLookupError):
            pass
        time.sleep(0.005)
    assert process.returncode == 0
    return peak
