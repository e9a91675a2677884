"""heli sweep on the helicopter: its table equals separate `heli run`s of the same variations,
figure for figure, and the shipped Task 7 robustness sweep runs."""

import csv
import json
import math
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
    for name in ['small.envelope.svg', 'small.phi.settling.svg', 'small.psi.settling.svg',
                 'small.phi.error.svg', 'small.psi.error.svg']:
        assert (tmp_path / name).stat().st_size > 1000


def _meets(row, axis, settling=5.0, overshoot=30.0, error=math.radians(1.0)):
    """The specification applied to a row's figures, independently of heli."""
    t, o, e = (row[f'{axis}.{f}'] for f in ['settling_time', 'overshoot_percent', 'steady_state_error'])
    return (row['status'] == 'complete' and t != '' and float(t) <= settling
            and (o == '' or float(o) <= overshoot) and abs(float(e)) <= error)


def test_the_task7_sweep_says_how_many_runs_meet_the_specification_and_apart_how_many_came_to_rest(
        tmp_path, plant_fmu, controller_fmu):
    r = subprocess.run([str(HELI), 'sweep', '--quiet', '--out', str(tmp_path),
                        str(ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml')], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / 'task7_robustness.csv')))
    assert len(rows) == 1000
    meet = {axis: sum(_meets(row, axis) for row in rows) for axis in ['phi', 'psi']}
    for axis in meet:
        assert [row[f'{axis}.meets_spec'] == 'true' for row in rows] == [_meets(row, axis) for row in rows]
    both = sum(_meets(row, 'phi') and _meets(row, 'psi') for row in rows)
    rest = sum(row['converged'] == 'true' for row in rows)
    # On the development machine: phi 33, psi 22, both 1; 990 came to rest. Most runs come to
    # rest with a steady-state error (the shipped design has no integrator): resting is not meeting.
    assert rest >= 950 and max(meet.values()) < 100, (meet, rest)
    out = r.stdout
    assert f'{both} of 1000 runs ({both / 10:.1f} %) meet the specification on every axis' in out, out
    for axis, m in meet.items():
        assert (f'  {axis}: {m} of 1000 ({m / 10:.1f} %) meet settling (2 %) <= 5 s, overshoot <= 30 %, '
                '|steady-state error| <= 1.00 deg') in out, out
    assert f'{rest} of 1000 ({rest / 10:.1f} %) came to rest' in out, out
    for axis in ['phi', 'psi']:
        settled = sum(row[f'{axis}.settling_time'] != '' for row in rows)
        svg = (tmp_path / f'task7_robustness.{axis}.settling.svg').read_text()
        assert f'{axis}, {settled} of 1000 runs settled' in svg
        errors = sorted(abs(math.degrees(float(row[f'{axis}.steady_state_error']))) for row in rows)
        median = 0.5 * (errors[499] + errors[500])
        svg = (tmp_path / f'task7_robustness.{axis}.error.svg').read_text()
        assert f'{axis}, 1000 of 1000 runs, median |error| {median:.3f} deg' in svg, svg[:2000]
        assert '[deg]' in svg
    assert '[deg]' in (tmp_path / 'task7_robustness.envelope.svg').read_text()


def test_a_sweep_file_states_its_own_bounds_and_a_misspelled_axis_is_named(tmp_path, plant_fmu, controller_fmu):
    sweep = (ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml').read_text()
    sweep = sweep.replace('scenario = "../task9_2_nonlinear.toml"', f'scenario = "{BASE}"')
    sweep = sweep.replace('samples = 1000', 'samples = 40')
    path = tmp_path / 'loose.toml'
    path.write_text(sweep + '\n[[specification]]\naxis = "psi"\nsteady_state_error = 0.2\nsettling_time = 10.0\n')
    r = subprocess.run([str(HELI), 'sweep', '--quiet', '--out', str(tmp_path), str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / 'loose.csv')))
    assert [row['psi.meets_spec'] == 'true' for row in rows] == [_meets(row, 'psi', settling=10.0, error=0.2) for row in rows]
    assert [row['phi.meets_spec'] == 'true' for row in rows] == [_meets(row, 'phi') for row in rows]
    assert '|steady-state error| <= 11.46 deg' in r.stdout, r.stdout
    path.write_text(sweep + '\n[[specification]]\naxis = "psy"\nsettling_time = 10.0\n')
    r = subprocess.run([str(HELI), 'sweep', '--quiet', '--out', str(tmp_path), str(path)], capture_output=True, text=True)
    assert r.returncode == 1 and 'no axis "psy" (did you mean "psi"?)' in r.stderr, r.stderr
    path.write_text(sweep + '\n[[specification]]\naxis = "psi"\nsettling_time = -1.0\n')
    r = subprocess.run([str(HELI), 'sweep', '--quiet', '--out', str(tmp_path), str(path)], capture_output=True, text=True)
    assert r.returncode == 1 and 'settling_time = -1 must be a number of at least 0' in r.stderr, r.stderr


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
