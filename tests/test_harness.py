"""The harness (`heli run`, `heli check`) on the lab's scenarios, against an independent master
written here with fmpy's FMU2Slave, and against the references in references/."""

import pathlib
import subprocess
import time

import numpy as np
import pytest
from fmpy.util import read_csv

from conftest import HELI, ROOT, Driven

SCENARIOS = sorted(p.stem for p in (ROOT / 'scenarios').glob('*.toml'))


def heli(*args):
    return subprocess.run([str(HELI), *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope='module')
def results(tmp_path_factory, plant_fmu, controller_fmu):
    """Every scenario run once by the harness: name -> (csv path, stdout)."""
    out = tmp_path_factory.mktemp('runs')
    done = {}
    for name in SCENARIOS:
        r = heli('run', '--quiet', '--out', out, ROOT / 'scenarios' / f'{name}.toml')
        assert r.returncode == 0, r.stderr
        done[name] = (out / f'{name}.csv', r.stdout, out)
    return done


def test_a_span_that_is_no_multiple_of_the_step_ends_with_one_shorter_step_and_heli_says_so(tmp_path):
    s = (ROOT / 'scenarios' / 'step_phi.toml').read_text().replace('../dist/', f'{ROOT}/dist/')
    f = tmp_path / 'short.toml'
    f.write_text(s.replace('stop = 10.0', 'stop = 1.0').replace('step = 1e-3', 'step = 0.3')
                 .replace('output_interval = 1e-2', 'output_interval = 0.3'))
    r = heli('run', '--quiet', '--out', tmp_path, f)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count('stop - start = 1 s is no multiple of step = 0.3 s: the run ends with one '
                          'shorter step of 0.1 s, to the stop time') == 1, r.stderr
    times = [line.split(',')[0] for line in (tmp_path / 'short.csv').read_text().splitlines()[1:]]
    assert times == ['0.0', '0.3', '0.6', '0.8999999999999999', '1.0']
    f.write_text(s.replace('stop = 10.0', 'stop = 1.0'))
    assert 'note' not in heli('run', '--quiet', '--out', tmp_path, f).stderr


def test_a_reference_or_start_angle_beyond_the_stops_is_refused_once_with_units_and_the_fix(tmp_path):
    step = (ROOT / 'scenarios' / 'step_phi.toml').read_text()
    task = (ROOT / 'scenarios' / 'task9_2_nonlinear.toml').read_text()
    for edit, needle in [
        (step.replace('after = 0.08726646259971647', 'after = 5.0'),
         'bad.toml: input 1 (-> controller.phi_ref): the signal reaches 5.000000 rad (286.48 deg), '
         "beyond phi_ref's range from -1.570796 rad (-90.00 deg) to 1.570796 rad (90.00 deg); "
         'if 5 was meant in degrees, give 0.087266 rad'),
        (task.replace('phistart_H = 0.17453292519943295', 'phistart_H = 10.0'),
         'phistart_H = 10 rad (573.0 deg) is outside the stops [phi_minH, phi_maxH] = '
         '[-1.047198, 1.047198] rad ([-60.0, 60.0] deg): give a start angle in rad between them'),
    ]:
        f = tmp_path / 'bad.toml'
        f.write_text(edit.replace('../dist/', f'{ROOT}/dist/'))
        r = heli('run', '--quiet', '--out', tmp_path, f)
        assert r.returncode == 1 and r.stderr.count(needle) == 1, (needle, r.stderr)
        assert not list(tmp_path.glob('bad.*.csv')) and not (tmp_path / 'bad.csv').exists()
    # 70 deg is within phi_ref's range but beyond the plant's stop: the run says so.
    f = tmp_path / 'far.toml'
    f.write_text(step.replace('after = 0.08726646259971647', 'after = 1.2217304763960306')
                 .replace('../dist/', f'{ROOT}/dist/'))
    r = heli('run', '--out', tmp_path, f)
    note = ('phi: NOTE: the target 1.221730 rad (70.00 deg) lies beyond every value the output took '
            '(0.000000 rad (0.00 deg) to 1.047198 rad (60.00 deg)): beyond a stop, or never reached')
    assert r.returncode == 0 and note in r.stdout and note in (tmp_path / 'far.summary.txt').read_text(), r.stdout


@pytest.mark.parametrize('name', SCENARIOS)
def test_scenario_matches_its_reference(results, name):
    csv, _, _ = results[name]
    r = heli('check', csv, ROOT / 'references' / f'{name}.csv')
    assert r.returncode == 0, r.stdout + r.stderr


def test_every_scenario_has_a_reference():
    assert SCENARIOS and all((ROOT / 'references' / f'{n}.csv').exists() for n in SCENARIOS)


def fmpy_master(plant_dir, controller_dir, stop, h, every, phistart_H, timings=None):
    """The same closed loop as the harness, driven step by step with FMU2Slave: at each point
    the plant's sensor voltages go to the controller, its voltages back to the plant, then
    both step with their inputs held. If `timings` is a list, the wall time from
    fmi2SetupExperiment to fmi2Terminate (the span the harness reports as its run) is appended."""
    p, c = Driven(plant_dir, name='plant'), Driven(controller_dir, name='controller')
    started = time.perf_counter()
    for d in (p, c):
        d.fmu.setupExperiment(startTime=0.0, stopTime=stop)
    p.set(phistart_H=phistart_H)
    vp, vc = p.vr, c.vr

    def exchange():
        y = p.fmu.getReal([vp['y_H'], vp['y_V']])
        c.fmu.setReal([vc['y_H'], vc['y_V']], y)
        u = c.fmu.getReal([vc['U_R'], vc['U_S']])
        p.fmu.setReal([vp['U_R'], vp['U_S']], u)

    for d in (p, c):
        d.fmu.enterInitializationMode()
    exchange()
    for d in (p, c):
        d.fmu.exitInitializationMode()
    n = int(round(stop / h))
    rows = []
    for k in range(n + 1):
        t = k * h
        exchange()
        if k % every == 0:
            rows.append([t] + p.fmu.getReal([vp['phi_H'], vp['phi_V']]) + c.fmu.getReal([vc['U_R'], vc['U_S']]))
        if k == n:
            break
        p.fmu.doStep(t, h)
        c.fmu.doStep(t, h)
    for d in (p, c):
        d.fmu.terminate()
    if timings is not None:
        timings.append(time.perf_counter() - started)
    for d in (p, c):
        d.fmu.freeInstance()
    return np.array(rows)


def test_harness_equals_an_fmpy_driven_master(results, plant_unzipped, controller_unzipped):
    csv, _, _ = results['task9_2_nonlinear']
    h = read_csv(str(csv))
    mine = fmpy_master(plant_unzipped, controller_unzipped, 10.0, 1e-3, 10, np.radians(10))
    assert len(mine) == len(h)
    assert np.allclose(h['time'], mine[:, 0], rtol=0, atol=1e-12)
    for i, col in enumerate(['plant.phi_H', 'plant.phi_V', 'controller.U_R', 'controller.U_S'], start=1):
        assert np.max(np.abs(h[col] - mine[:, i])) <= 1e-9, col


def final(results, name, col):
    return read_csv(str(results[name][0]))[col][-1]


def test_task9_2_converges(results):
    r = read_csv(str(results['task9_2_nonlinear'][0]))
    assert abs(r['plant.phi_H'][-1]) < 1e-5 and abs(r['plant.phi_V'][-1]) < 1e-5
    assert np.max(np.abs(r['plant.phi_H'])) < np.radians(60)  # never at a stop


def test_task9_1_voltage_limits_change_the_response(results):
    lim = read_csv(str(results['task9_1_linear_limited'][0]))
    free = read_csv(str(results['task9_1_linear_unlimited'][0]))
    assert np.max(np.abs(lim['plant.phi_H'] - free['plant.phi_H'])) > 0.05
    assert abs(lim['plant.phi_H'][-1]) < 1e-5 and abs(free['plant.phi_H'][-1]) < 1e-5


def test_lessons_learned_3_2(results):
    # Reference steps: psi tracks exactly (G22 has an integrator), phi keeps a static error.
    assert final(results, 'step_psi', 'plant.phi_V') == pytest.approx(np.radians(20), abs=1e-6)
    ratio = final(results, 'step_phi', 'plant.phi_H') / np.radians(5)
    assert 1.5 < ratio < 1.9, ratio
    # The measured feed-forward voltages are input disturbances: constant errors on both axes.
    assert final(results, 'measured_feedforward', 'plant.phi_H') == pytest.approx(0.0228, abs=5e-4)
    assert final(results, 'measured_feedforward', 'plant.phi_V') == pytest.approx(-0.257, abs=2e-3)


def test_task3_runs_into_both_stops(results):
    r = read_csv(str(results['task3_open_loop'][0]))
    assert r['plant.phi_H'][-1] == np.radians(60) and r['plant.phi_V'][-1] == pytest.approx(np.radians(170), abs=1e-12)


def test_joystick_writes_the_labs_record(results):
    _, _, out = results['joystick']
    lines = (out / 'heli_record.csv').read_text().splitlines()
    assert lines[0] == 'PHI_desired,PHI_actual,PSI_desired,PSI_actual,time'
    assert len(lines) == 1 + 12001  # 12 s at 1 ms
    data = np.loadtxt(out / 'heli_record.csv', delimiter=',', skiprows=1)
    assert data.shape == (12001, 5)
    # The time column: the recording's times, 1 ms apart.
    assert data[0, 4] == 0.0 and data[-1, 4] == 12.0 and np.allclose(np.diff(data[:, 4]), 1e-3, atol=1e-12)
    assert np.max(data[:, 2]) == pytest.approx(0.35) and np.abs(data[-1, 3]) < 0.01


def test_summary_reports_the_figures(results):
    _, text, _ = results['task9_2_nonlinear']
    assert 'phi: 0.174533 rad (10.00 deg) -> 0.000000 rad (0.00 deg): rise' in text and 'settling (2 %)' in text
    assert 'steady-state error' in text and ' rad (' in text and '-0.000 deg' not in text
    assert 'controller.U_R: peak 146.8151 V, beyond 16 V for' in text and 'plant.overcurrent: true for' in text


def test_check_cannot_pass_wrongly_and_refuses_bad_tolerances(results, tmp_path):
    csv, _, _ = results['task9_2_nonlinear']
    lines = csv.read_text().splitlines()
    # A duplicated time row holding 999, in the result or in the reference.
    cells = lines[5].split(',')
    cells[1] = '999'
    duplicated = tmp_path / 'duplicated.csv'
    duplicated.write_text('\n'.join(lines[:6] + [','.join(cells)] + lines[6:]) + '\n')
    for a, b in [(duplicated, csv), (csv, duplicated)]:
        r = heli('check', a, b)
        assert r.returncode != 0 and 'does not come after' in r.stderr, r.stderr
    # A reference cell that is empty or n/a is an error naming its line and column.
    for cell in ['', 'n/a']:
        cells = lines[1].split(',')
        cells[2] = cell
        bad = tmp_path / 'bad_cell.csv'
        bad.write_text('\n'.join([lines[0], ','.join(cells)] + lines[2:]) + '\n')
        r = heli('check', csv, bad)
        assert r.returncode != 0 and 'line 2' in r.stderr and 'plant.phi_V' in r.stderr, r.stderr
    # Negative, NaN or infinite tolerances are refused by name; nothing panics.
    for option, value in [('--abs', '-1'), ('--rel', 'nan'), ('--band', '-1'), ('--band', 'inf')]:
        r = heli('check', f'{option}={value}', csv, csv)
        assert r.returncode == 1 and f'{option} ' in r.stderr, r.stderr
        assert 'panicked' not in r.stderr, r.stderr
    r = heli('check', '--var', 'plant.phi_H=-1,0', csv, csv)
    assert r.returncode != 0 and 'abs = -1' in r.stderr, r.stderr
    assert heli('check', csv, csv).returncode == 0


def test_check_names_the_first_violation(results, tmp_path):
    csv, _, _ = results['task9_2_nonlinear']
    ref = (ROOT / 'references' / 'task9_2_nonlinear.csv').read_text().splitlines()
    cells = ref[101].split(',')
    cells[1] = repr(float(cells[1]) + 1e-3)
    ref[101] = ','.join(cells)
    bad = tmp_path / 'bad.csv'
    bad.write_text('\n'.join(ref) + '\n')
    r = heli('check', csv, bad)
    assert r.returncode == 1
    assert 'plant.phi_H at t = 1' in r.stderr and 'but the reference is' in r.stderr, r.stderr
    # The band method tolerates it when the band is wide enough, and not when it is narrow.
    assert heli('check', '--band', '0.002', '--rel', '0.01', csv, bad).returncode == 0
    assert heli('check', '--band', '0.0', '--rel', '1e-6', csv, bad).returncode == 1


def test_bad_scenarios_exit_with_a_message(tmp_path):
    s = (ROOT / 'scenarios' / 'task9_2_nonlinear.toml').read_text()
    for edit, needle in [
        (s.replace('to = "controller.y_H"', 'to = "controller.y_Q"'), 'has no variable "y_Q"'),
        (s.replace('stop = 10.0', 'stop = -1.0'), 'stop = -1 s must be after start = 0 s'),
        (s.replace('step = 1e-3', 'step = 3e-3'),
         'output_interval = 0.01 s must be a whole multiple of step = 0.003 s: give a multiple'),
        (s.replace('../dist/HeliPlant.fmu', '../dist/Nope.fmu'), 'Nope.fmu: cannot open'),
        (s + '\nnonsense = 1\n', 'nonsense'),
    ]:
        f = tmp_path / 'bad.toml'
        f.write_text(edit.replace('../dist/', f'{ROOT}/dist/'))
        r = heli('run', '--quiet', '--out', tmp_path, f)
        assert r.returncode != 0 and needle in r.stderr, (needle, r.stderr)


@pytest.mark.parametrize('name', SCENARIOS)
def test_each_run_writes_its_plot_and_summary(results, name):
    _, _, out = results[name]
    svg = (out / f'{name}.svg').read_text()
    assert svg.startswith('<svg') and svg.rstrip().endswith('</svg>') and 'time [s]' in svg
    assert (out / f'{name}.summary.txt').read_text() == results[name][1].split('wrote ')[0]


def test_output_into_a_closed_pipe_ends_quietly_without_a_panic():
    """`heli design --json | true`: the reader is gone before heli writes; heli stops as other
    tools do (killed by SIGPIPE) instead of panicking in println!."""
    import subprocess
    p = subprocess.Popen([str(HELI), 'design', '--json', '--plots', '/tmp/heli-pipe-plots'],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # before the design is done and printed
    err = p.stderr.read().decode()
    p.wait(timeout=120)
    assert 'panicked' not in err, err
    assert p.returncode == -13, p.returncode
