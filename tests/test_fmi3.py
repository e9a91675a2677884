"""The FMI 3.0 FMUs (dist/*-fmi3.fmu) in fmpy and in the harness, against their FMI 2.0 twins;
and the harness on third-party FMI 3.0 FMUs (the Reference FMUs 3.0), against fmpy."""

import ctypes
import pathlib
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import HELI, ROOT

MODELS = ['HeliPlant', 'HeliController', 'HeliSignal']
SCENARIOS = sorted(p.stem for p in (ROOT / 'scenarios').glob('*.toml'))
TUPLES = ['x86_64-linux', 'aarch64-linux', 'x86_64-windows', 'x86_64-darwin', 'aarch64-darwin']


def fmu(model, fmi3=True):
    path = ROOT / 'dist' / (f'{model}-fmi3.fmu' if fmi3 else f'{model}.fmu')
    if not path.exists():
        pytest.fail(f'{path} is missing: run `cargo run --release -p heli -- dist` first')
    return str(path)


def heli(*args, cwd=None):
    return subprocess.run([str(HELI), *map(str, args)], capture_output=True, text=True, cwd=cwd)


def reference_fmus():
    """The Reference FMUs 3.0 built for this machine (../shared/fmus/fmi3)."""
    for folder in [ROOT.parent / 'shared' / 'fmus' / 'fmi3', pathlib.Path('/work/shared/fmus/fmi3')]:
        if (folder / 'BouncingBall.fmu').exists():
            return folder
    pytest.skip('the Reference FMUs 3.0 (../shared/fmus/fmi3) are not on this machine')


@pytest.mark.parametrize('model', MODELS)
def test_each_fmi3_fmu_passes_fmpys_validation_and_carries_the_five_platform_tuples(model):
    assert validate_fmu(fmu(model)) == []
    md = read_model_description(fmu(model))
    twin = read_model_description(fmu(model, fmi3=False))
    assert md.fmiVersion == '3.0'
    assert md.coSimulation is not None
    assert (md.modelExchange is None) == (twin.modelExchange is None)
    assert md.instantiationToken == twin.guid
    names = zipfile.ZipFile(fmu(model)).namelist()
    assert sorted({n.split('/')[1] for n in names if n.startswith('binaries/') and n.count('/') == 2}) \
        == sorted(TUPLES)
    # The same variables, with FMI 3.0's independent variable time after them, and the event
    # indicators (Model Exchange) after it.
    n = len(twin.modelVariables)
    assert [v.name for v in md.modelVariables[:n + 1]] == [v.name for v in twin.modelVariables] + ['time']
    assert [u.variable.valueReference for u in md.eventIndicators] == \
        [v.valueReference for v in md.modelVariables[n + 1:]]
    assert len(md.eventIndicators) == (twin.numberOfEventIndicators or 0)
    time = md.modelVariables[n]
    assert time.causality == 'independent' and time.valueReference == \
        max(v.valueReference for v in twin.modelVariables) + 1
    page = zipfile.ZipFile(fmu(model)).read('documentation/index.html').decode()
    assert 'This is the FMI 3.0 build' in page
    for t in TUPLES:
        assert f'binaries/{t}' in page


def test_the_fmi3_fmus_simulate_in_fmpy_as_their_fmi2_twins_bit_for_bit():
    inputs = {
        'HeliPlant': (np.array([(0.0, 8.0, 3.0), (2.0, 12.0, -4.0)],
                               dtype=[('time', float), ('U_R', float), ('U_S', float)]),
                      {'phistart_H': 0.3}),
        'HeliController': (np.array([(0.0, 0.1, -0.05, 0.2, 0.0), (1.0, 0.0, 0.05, 0.1, 0.3)],
                                    dtype=[('time', float), ('y_H', float), ('y_V', float),
                                           ('phi_ref', float), ('psi_ref', float)]),
                           {}),
        'HeliSignal': (None, {}),
    }
    for model, (u, start) in inputs.items():
        kw = dict(stop_time=4.0, output_interval=1e-2, input=u, start_values=start)
        three = simulate_fmu(fmu(model), **kw)
        two = simulate_fmu(fmu(model, fmi3=False), **kw)
        assert three.dtype.names == two.dtype.names, model
        for name in two.dtype.names:
            assert np.array_equal(three[name], two[name]), (model, name)


def test_model_exchange_of_the_fmi3_fmus_gives_their_fmi2_twins_results_in_fmpy_bit_for_bit():
    plant_u = np.array([(0.0, 8.0, 3.0), (2.0, 12.0, -4.0), (3.0, 2.0, 9.0)],
                       dtype=[('time', float), ('U_R', float), ('U_S', float)])
    controller_u = np.array([(0.0, 0.1, -0.05, 0.2, 0.0), (1.0, 0.0, 0.05, 0.1, 0.3)],
                            dtype=[('time', float), ('y_H', float), ('y_V', float),
                                   ('phi_ref', float), ('psi_ref', float)])
    runs = {}
    for model, u, start in [('HeliPlant', plant_u, {'phistart_H': 0.3}), ('HeliController', controller_u, {})]:
        kw = dict(fmi_type='ModelExchange', stop_time=4.0, output_interval=1e-2, input=u,
                  start_values=start)
        three = runs[model] = simulate_fmu(fmu(model), **kw)
        two = simulate_fmu(fmu(model, fmi3=False), **kw)
        assert three.dtype.names == two.dtype.names, model
        for name in two.dtype.names:
            assert np.array_equal(three[name], two[name]), (model, name)
    # The plant reaches its stops on the way (60 deg): the events located through the
    # indicators, it rests there.
    assert np.abs(runs['HeliPlant']['phi_H']).max() == pytest.approx(np.pi / 3, abs=1e-9)
    # HeliSignal has no states: Co-Simulation only, in both versions.
    with pytest.raises(Exception, match='ModelExchange'):
        simulate_fmu(fmu('HeliSignal'), fmi_type='ModelExchange', stop_time=1.0)


def test_the_fmi3_plants_adjoint_derivative_is_the_transpose_of_its_directional_one(tmp_path):
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave
    d = extract(fmu('HeliPlant'), str(tmp_path / 'plant'))
    md = read_model_description(d)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=d, modelIdentifier='HeliPlant',
                  instanceName='plant')
    s.instantiate()
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.setFloat64([vr['U_R'], vr['U_S']], [9.0, -3.0])
    s.doStep(0.0, 0.5)
    unknowns = [vr['y_H'], vr['y_V'], vr['i_R']]
    knowns = [vr['U_R'], vr['U_S']]
    J = np.array([s.getDirectionalDerivative(unknowns, knowns, list(e)) for e in np.eye(2)]).T
    # nSensitivity = nKnowns (FMI 3.0, 2.2.11); fmpy's default would be nUnknowns, refused.
    JT = np.array([s.getAdjointDerivative(unknowns, knowns, list(e), nSensitivity=len(knowns))
                   for e in np.eye(3)])
    assert J.shape == (3, 2) and JT.shape == (3, 2)
    assert np.array_equal(J, JT)
    assert np.any(J != 0)
    s.terminate()
    s.freeInstance()


def test_a_bad_value_is_refused_with_fmi3error_and_a_message_naming_the_variable(tmp_path):
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave
    d = extract(fmu('HeliPlant'), str(tmp_path / 'plant'))
    md = read_model_description(d)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lines = []
    s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=d, modelIdentifier='HeliPlant',
                  instanceName='plant')
    s.instantiate(loggingOn=True, logMessage=lambda env, status, category, message:
                  lines.append(message.decode()))
    with pytest.raises(Exception, match='fmi3SetFloat64 failed with status 3'):
        s.setFloat64([vr['r_G']], [-1.0])
    assert any('fmi3SetFloat64' in line and 'r_G = -1' in line for line in lines), lines
    s.freeInstance()


@pytest.mark.parametrize('mixed', [False, True], ids=['all-fmi3', 'fmi3-plant-fmi2-controller'])
def test_every_shipped_scenario_on_the_fmi3_fmus_gives_its_reference_bit_for_bit(tmp_path, mixed):
    for name in SCENARIOS:
        reference = ROOT / 'references' / f'{name}.csv'
        if not reference.exists():
            continue
        text = (ROOT / 'scenarios' / f'{name}.toml').read_text()
        text = text.replace('../dist/HeliPlant.fmu', fmu('HeliPlant'))
        text = text.replace('../dist/HeliController.fmu', fmu('HeliController', fmi3=not mixed))
        assert '-fmi3.fmu' in text, name
        scenario = tmp_path / f'{name}.toml'
        scenario.write_text(text)
        for extra in (ROOT / 'scenarios').glob('*.csv'):
            shutil.copy(extra, tmp_path)
        r = heli('run', '--quiet', '--out', tmp_path / 'out', scenario)
        assert r.returncode == 0, r.stderr
        lines = (tmp_path / 'out' / f'{name}.csv').read_text().splitlines(keepends=True)
        if len(lines) > 2002:  # the references keep every tenth row of long runs
            lines = lines[:1] + lines[1::10]
        assert ''.join(lines) == reference.read_text(), name


def _run_and_simulate(tmp_path, model, record, stop, step):
    """`heli run` of one third-party FMU, and fmpy's simulate_fmu with the same fixed step."""
    src = reference_fmus() / f'{model}.fmu'
    local = tmp_path / f'{model}.fmu'
    shutil.copy(src, local)
    (tmp_path / f'{model}.toml').write_text(
        f'stop = {stop}\nstep = {step}\nrecord = {[f"m.{v}" for v in record]!r}\n'
        f'[[fmu]]\nname = "m"\npath = "{model}.fmu"\n'.replace("'", '"'))
    r = heli('run', '--quiet', '--out', 'out', f'{model}.toml', cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    ours = np.genfromtxt(tmp_path / 'out' / f'{model}.csv', delimiter=',', names=True)
    theirs = simulate_fmu(str(local), stop_time=stop, output_interval=step, output=record)
    return ours, theirs


@pytest.mark.parametrize('model, record, stop, step', [
    ('BouncingBall', ['h', 'v'], 3.0, 0.01),
    ('Dahlquist', ['x'], 10.0, 0.1),
    ('VanDerPol', ['x0', 'x1'], 20.0, 0.01),
    ('Stair', ['counter'], 10.0, 0.2),
])
def test_the_harness_runs_the_reference_fmus_3_as_fmpy_does_bit_for_bit(tmp_path, model, record, stop, step):
    ours, theirs = _run_and_simulate(tmp_path, model, record, stop, step)
    assert len(ours) == len(theirs)
    assert np.array_equal(ours['time'], theirs['time'])
    for v in record:
        assert np.array_equal(ours[f'm{v}'] if f'm{v}' in ours.dtype.names else ours[f'm_{v}'],
                              theirs[v].astype(float)), v


def test_an_fmi3_fmu_with_arrays_is_refused_naming_the_array(tmp_path):
    shutil.copy(reference_fmus() / 'StateSpace.fmu', tmp_path)
    (tmp_path / 's.toml').write_text('stop = 1.0\nstep = 0.1\n[[fmu]]\nname = "s"\npath = "StateSpace.fmu"\n')
    r = heli('run', '--quiet', '--out', 'out', 's.toml', cwd=tmp_path)
    assert r.returncode != 0
    assert 'StateSpace.fmu' in r.stderr and 'this importer exchanges' in r.stderr, r.stderr
    assert not (tmp_path / 'out' / 's.csv').exists()


def test_an_fmi3_fmu_without_co_simulation_is_refused_with_what_it_offers(tmp_path):
    src = zipfile.ZipFile(reference_fmus() / 'Dahlquist.fmu')
    xml = src.read('modelDescription.xml').decode()
    start = xml.index('<CoSimulation')
    xml = xml[:start] + xml[xml.index('/>', start) + 2:]
    with zipfile.ZipFile(tmp_path / 'MeOnly.fmu', 'w') as z:
        for n in src.namelist():
            z.writestr(n, xml if n == 'modelDescription.xml' else src.read(n))
    (tmp_path / 'me.toml').write_text('stop = 1.0\nstep = 0.1\n[[fmu]]\nname = "d"\npath = "MeOnly.fmu"\n')
    r = heli('run', '--quiet', '--out', 'out', 'me.toml', cwd=tmp_path)
    assert r.returncode != 0
    assert 'an FMI 3.0 FMU with Model Exchange only' in r.stderr, r.stderr


def test_heli_ssp_refuses_an_fmi3_member_and_names_its_fmi2_twin(tmp_path):
    text = (ROOT / 'scenarios' / 'step_phi.toml').read_text()
    text = text.replace('../dist/HeliPlant.fmu', fmu('HeliPlant'))
    text = text.replace('../dist/HeliController.fmu', fmu('HeliController', fmi3=False))
    (tmp_path / 's.toml').write_text(text)
    r = heli('ssp', tmp_path / 's.toml', tmp_path / 's.ssp')
    assert r.returncode != 0
    assert 'SSP 1.0' in r.stderr and f'FMI 2.0 twin {fmu("HeliPlant", fmi3=False)}' in r.stderr, r.stderr
    assert not (tmp_path / 's.ssp').exists()
