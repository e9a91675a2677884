"""The system as an SSP package: read back by the harness, run by fmpy.ssp and by ecospy, each
compared with the harness and with an emulation of its own master convention."""

import subprocess
from types import SimpleNamespace

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
from fmpy.util import read_csv

from conftest import HELI, ROOT, Driven

SCENARIO = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'


@pytest.fixture(scope='module')
def ssp(tmp_path_factory, plant_fmu, controller_fmu):
    out = tmp_path_factory.mktemp('ssp')
    path = out / 'task9_2.ssp'
    subprocess.run([str(HELI), 'ssp', str(SCENARIO), str(path)], check=True, capture_output=True)
    subprocess.run([str(HELI), 'run', '--quiet', '--out', str(out), str(SCENARIO)], check=True, capture_output=True)
    return path, read_csv(str(out / 'task9_2_nonlinear.csv')), out


def test_the_harness_runs_its_ssp_as_its_scenario(ssp):
    path, harness, out = ssp
    r = subprocess.run([str(HELI), 'run', '--quiet', '--out', str(out / 'from_ssp'), str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / 'from_ssp' / 'task9_2.csv').read_text() == (out / 'task9_2_nonlinear.csv').read_text()


def jacobi(plant_dir, controller_dir, n, h, zero_start, refs=None, plant_start=None, controller_params=None):
    """A Jacobi master: every FMU steps with the inputs of the last exchange, then outputs are
    read and passed on. Connectors start at 0 (fmpy.ssp), or (ecospy) at the initial outputs,
    passed on once in dependency order: the plant's to the controller, then the controller's
    (computed from them) to the plant. `refs(t)` gives (phi_ref, psi_ref) as a signal source's
    output at t reaches the controller: its value at each communication point (0 before the
    first exchange when connectors start at 0)."""
    p, c = Driven(plant_dir, name='plant'), Driven(controller_dir, name='controller')
    for d in (p, c):
        d.fmu.setupExperiment(startTime=0.0)
    p.set(**({'phistart_H': np.radians(10)} if plant_start is None else plant_start))
    c.set(**(controller_params or {}))
    for d in (p, c):
        d.fmu.enterInitializationMode()
        d.fmu.exitInitializationMode()
    conn = [(p, 'y_H', c, 'y_H'), (p, 'y_V', c, 'y_V'), (c, 'U_R', p, 'U_R'), (c, 'U_S', p, 'U_S')]
    val = [0.0] * 4
    if not zero_start:
        for i, (a, an, b, bn) in enumerate(conn):
            val[i] = a.fmu.getReal([a.vr[an]])[0]
            b.fmu.setReal([b.vr[bn]], [val[i]])
    ref = [0.0, 0.0] if zero_start or refs is None else list(refs(0.0))
    out = []
    for k in range(n):
        for i, (_, _, b, bn) in enumerate(conn):
            b.fmu.setReal([b.vr[bn]], [val[i]])
        if refs is not None:
            c.fmu.setReal([c.vr['phi_ref'], c.vr['psi_ref']], ref)
        for d in (p, c):
            d.fmu.doStep(k * h, h)
        val = [a.fmu.getReal([a.vr[an]])[0] for a, an, _, _ in conn]
        if refs is not None:
            ref = list(refs((k + 1) * h))
        out.append(p.get('phi_H', 'phi_V'))
    for d in (p, c):
        d.fmu.terminate()
        d.fmu.freeInstance()
    return np.array(out)


def test_fmpy_ssp_runs_it_and_differs_only_by_its_convention(ssp, plant_unzipped, controller_unzipped):
    path, harness, _ = ssp
    # No parameter set: fmpy.ssp sets none, and the plant's copy in the package starts at
    # phistart_H = 10 deg by itself (resources/start_values.txt, and its description says so).
    r = simulate_ssp(str(path), stop_time=10.0, step_size=1e-3)
    # fmpy.ssp is exactly a Jacobi master whose connectors start at 0 ...
    emulated = jacobi(plant_unzipped, controller_unzipped, len(r), 1e-3, zero_start=True)
    # (to rounding: fmpy accumulates its time, the emulation takes k*h)
    assert np.max(np.abs(emulated[:, 0] - r['plant.phi_H'])) <= 1e-12
    assert np.max(np.abs(emulated[:, 1] - r['plant.phi_V'])) <= 1e-12
    # ... whose rows hold the outputs after the step from their time: compare at t + h.
    t = r['time'] + 1e-3
    dphi = np.abs(np.interp(t, harness['time'], harness['plant.phi_H']) - r['plant.phi_H'])
    assert np.max(dphi) < 0.05  # the one-step delay on the controller's direct feedthrough
    assert abs(r['plant.phi_H'][-1]) < 1e-6 and abs(r['plant.phi_V'][-1]) < 1e-5


def test_ecospy_runs_it_and_agrees_within_its_convention(ssp, plant_unzipped, controller_unzipped):
    ecospy = pytest.importorskip('ecospy')
    path, harness, _ = ssp
    sim = ecospy.EcosSimulation(step_size=1e-3, ssp_path=str(path))
    sim.init()  # no parameter set: the components carry their start values
    assert sim.get_real('plant::phi_H') == np.radians(10)
    rows = []
    for _ in range(10000):
        sim.step()
        rows.append((sim.get_time(), sim.get_real('plant::phi_H'), sim.get_real('plant::phi_V')))
    sim.terminate()
    eco = np.array(rows)
    # ecospy is exactly a Jacobi master whose connections start from the initial outputs ...
    emulated = jacobi(plant_unzipped, controller_unzipped, 10000, 1e-3, zero_start=False)
    assert np.max(np.abs(eco[:, 1] - emulated[:, 0])) <= 1e-12
    assert np.max(np.abs(eco[:, 2] - emulated[:, 1])) <= 1e-12
    # ... so it differs from the harness by the one-step delay on the controller's feedthrough.
    on_harness = np.interp(eco[:, 0], harness['time'], harness['plant.phi_H'])
    assert np.max(np.abs(eco[:, 1] - on_harness)) < 0.05
    assert abs(eco[-1, 1] - harness['plant.phi_H'][-1]) < 1e-6 and abs(eco[-1, 2] - harness['plant.phi_V'][-1]) < 1e-5


# The scenarios with external signals: a step, and the joystick's table (linear between rows).
JOYSTICK = np.genfromtxt(ROOT / 'scenarios' / 'joystick.csv', delimiter=',', names=True)
SIGNALS = {
    'step_phi': (10.0, {}, lambda t: (np.radians(5) if t >= 1.0 - 1e-12 else 0.0, 0.0)),
    'joystick': (12.0, {'T_ref': 0.3}, lambda t: (np.interp(t, JOYSTICK['time'], JOYSTICK['phi_ref']),
                                                 np.interp(t, JOYSTICK['time'], JOYSTICK['psi_ref']))),
}


@pytest.fixture(scope='module')
def signal_packages(tmp_path_factory, plant_fmu, controller_fmu):
    """step_phi.ssp and joystick.ssp, with the harness's runs of the scenarios themselves."""
    out = tmp_path_factory.mktemp('signals')
    made = {}
    for name in SIGNALS:
        scenario = ROOT / 'scenarios' / f'{name}.toml'
        subprocess.run([str(HELI), 'ssp', str(scenario), str(out / f'{name}.ssp')], check=True, capture_output=True)
        subprocess.run([str(HELI), 'run', '--quiet', '--out', str(out), str(scenario)], check=True, capture_output=True)
        made[name] = (out / f'{name}.ssp', read_csv(str(out / f'{name}.csv')))
    return made


def test_the_package_carries_its_signals_as_heli_signal_components_that_carry_their_start_values(signal_packages):
    import zipfile
    step = read_ssd(str(signal_packages['step_phi'][0])).system
    source = {e.name: e.source for e in step.elements}
    assert source['signal_controller_phi_ref'] == 'resources/signal_controller_phi_ref/HeliSignal.fmu'
    assert [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in step.connections][0] == \
        ('signal_controller_phi_ref', 'y', 'controller', 'phi_ref')
    with zipfile.ZipFile(signal_packages['step_phi'][0]) as z:
        with zipfile.ZipFile(z.open(source['signal_controller_phi_ref'])) as fmu:
            starts = fmu.read('resources/start_values.txt').decode()
            assert 'after = 0.08726646259971647\n' in starts and 'time = 1.0\n' in starts, starts
            import xml.etree.ElementTree as ET
            md = ET.fromstring(fmu.read('modelDescription.xml'))
            after = next(v for v in md.iter('ScalarVariable') if v.get('name') == 'after')
            assert after.find('Real').get('start') == '0.08726646259971647'
        # The plant has no parameters in step_phi: the FMU as shipped, shared.
        assert source['plant'] == 'resources/HeliPlant.fmu'
        assert z.read('resources/HeliPlant.fmu') == (ROOT / 'dist' / 'HeliPlant.fmu').read_bytes()
    with zipfile.ZipFile(signal_packages['joystick'][0]) as z:
        with zipfile.ZipFile(z.open('resources/signal_controller_phi_ref/HeliSignal.fmu')) as fmu:
            assert fmu.read('resources/table.csv') == (ROOT / 'scenarios' / 'joystick.csv').read_bytes()
        with zipfile.ZipFile(z.open('resources/controller/HeliController.fmu')) as fmu:
            assert fmu.read('resources/start_values.txt').decode().endswith('T_ref = 0.3\n')
        assert 'joystick.csv' not in z.namelist()  # the table travels inside the FMU only


def test_a_bad_start_value_file_is_refused_at_instantiation_naming_file_line_and_variable(tmp_path, plant_unzipped):
    import shutil
    from conftest import Driven
    copy = tmp_path / 'plant'
    shutil.copytree(plant_unzipped, copy)
    (copy / 'resources').mkdir(exist_ok=True)
    for text, needle in [('', None),
                         ('m_G = -1\n', 'start_values.txt line 1: m_G = -1 kg is not allowed; allowed values are finite numbers in (0, inf) kg'),
                         ('# a comment\nnope = 1\n', 'start_values.txt line 2: there is no variable "nope"'),
                         ('motor_bridge = maybe\n', 'motor_bridge = maybe is not true or false')]:
        (copy / 'resources' / 'start_values.txt').write_text(text)
        if needle is None:
            (copy / 'resources' / 'start_values.txt').write_text('phistart_H = 0.5\n')
            d = Driven(copy, name='starts').initialize()
            assert d.get('phi_H') == [0.5]
            d.fmu.reset()  # fmi2Reset sets them again
            assert d.initialize().get('phi_H') == [0.5]
            d.fmu.freeInstance()
            continue
        d = Driven.__new__(Driven)
        with pytest.raises(Exception, match='Failed to instantiate'):
            d.__init__(copy, name='bad-starts')
        messages = [m for _, _, m in d.log]
        assert any(needle in m and m.startswith('fmi2Instantiate: ') for m in messages), messages


@pytest.mark.parametrize('scenario', sorted(p.stem for p in (ROOT / 'scenarios').glob('*.toml')))
def test_the_harness_runs_every_shipped_scenario_s_package_to_the_bit(scenario, tmp_path, plant_fmu, controller_fmu):
    path = tmp_path / f'{scenario}.ssp'
    subprocess.run([str(HELI), 'ssp', str(ROOT / 'scenarios' / f'{scenario}.toml'), str(path)], check=True,
                   capture_output=True)
    for what, out in [(ROOT / 'scenarios' / f'{scenario}.toml', tmp_path / 'scenario'), (path, tmp_path / 'package')]:
        r = subprocess.run([str(HELI), 'run', '--quiet', '--out', str(out), str(what)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    assert (tmp_path / 'package' / f'{scenario}.csv').read_bytes() == (tmp_path / 'scenario' / f'{scenario}.csv').read_bytes()


@pytest.mark.parametrize('name', sorted(SIGNALS))
def test_fmpy_ssp_and_ecospy_run_the_signals_exactly_as_their_master_convention_says(
        name, signal_packages, plant_unzipped, controller_unzipped):
    ecospy = pytest.importorskip('ecospy')
    path, harness = signal_packages[name]
    stop, params, refs = SIGNALS[name]
    n = int(round(stop / 1e-3))
    # No parameter set in either: the signals' and the controller's copies carry their own.
    r = simulate_ssp(str(path), stop_time=stop, step_size=1e-3)
    sim = ecospy.EcosSimulation(step_size=1e-3, ssp_path=str(path))
    sim.init()
    rows = []
    for _ in range(n):
        sim.step()
        rows.append((sim.get_time(), sim.get_real('plant::phi_H'), sim.get_real('plant::phi_V'),
                     sim.get_real('controller::phi_ref'), sim.get_real('controller::psi_ref')))
    sim.terminate()
    eco = np.array(rows)
    start = {'phistart_H': 0.0}
    for zero_start, got in [(True, np.column_stack([r['plant.phi_H'], r['plant.phi_V']])[:n]), (False, eco[:, 1:3])]:
        emulated = jacobi(plant_unzipped, controller_unzipped, n, 1e-3, zero_start, refs, start, params)
        assert np.max(np.abs(emulated - got)) <= 1e-12, zero_start
    # The references reach the controller as the scenario's signals at the communication points.
    expected = np.array([refs(t) for t in eco[:, 0]])
    assert np.max(np.abs(eco[:, 3:5] - expected)) <= 1e-12
    # And the angles differ from the harness's by the one-step delay on the feedthrough only.
    on_harness = np.interp(eco[:, 0], harness['time'], harness['plant.phi_H'])
    assert np.max(np.abs(eco[:, 1] - on_harness)) < 0.05


@pytest.mark.parametrize('name', sorted(SIGNALS))
def test_libcosim_runs_the_signals_and_ends_where_the_harness_ends(name, signal_packages, tmp_path):
    pytest.importorskip('libcosimpy')
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    path, harness = signal_packages[name]
    stop = SIGNALS[name][0]
    execution = CosimExecution.from_ssp_file(ssp_path=str(path), step_size=int(1e6))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index['plant'])}
    crefs = {v.name.decode(): v.reference for v in execution.slave_variables(index['controller'])}
    got = []
    for t in np.arange(1, int(stop) + 1):
        assert execution.simulate_until(int(t * 1e9))
        got.append([t, *observer.last_real_values(index['plant'], [refs['phi_H'], refs['phi_V']]),
                    *observer.last_real_values(index['controller'], [crefs['phi_ref'], crefs['psi_ref']])])
    got = np.array(got)
    at = lambda column: np.interp(got[:, 0], harness['time'], harness[column])
    # (libcosim ran step_phi.ssp without its step when the signal lived in an annotation only.)
    # At t the controller's inputs are those it stepped to t with: the signals at t - h.
    expected = np.array([SIGNALS[name][2](t - 1e-3) for t in got[:, 0]])
    assert np.max(np.abs(got[:, 3:5] - expected)) <= 1e-12
    assert np.max(np.abs(got[:, 1] - at('plant.phi_H'))) < 0.05
    assert abs(got[-1, 1] - harness['plant.phi_H'][-1]) < 1e-3 and abs(got[-1, 2] - harness['plant.phi_V'][-1]) < 3e-3
