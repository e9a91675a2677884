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


def jacobi(plant_dir, controller_dir, n, h, zero_start):
    """A Jacobi master: every FMU steps with the inputs of the last exchange, then outputs are
    read and passed on. Connectors start at 0 (fmpy.ssp), or (ecospy) at the initial outputs,
    passed on once in dependency order: the plant's to the controller, then the controller's
    (computed from them) to the plant."""
    p, c = Driven(plant_dir, name='plant'), Driven(controller_dir, name='controller')
    for d in (p, c):
        d.fmu.setupExperiment(startTime=0.0)
    p.set(phistart_H=np.radians(10))
    for d in (p, c):
        d.fmu.enterInitializationMode()
        d.fmu.exitInitializationMode()
    conn = [(p, 'y_H', c, 'y_H'), (p, 'y_V', c, 'y_V'), (c, 'U_R', p, 'U_R'), (c, 'U_S', p, 'U_S')]
    val = [0.0] * 4
    if not zero_start:
        for i, (a, an, b, bn) in enumerate(conn):
            val[i] = a.fmu.getReal([a.vr[an]])[0]
            b.fmu.setReal([b.vr[bn]], [val[i]])
    out = []
    for k in range(n):
        for i, (_, _, b, bn) in enumerate(conn):
            b.fmu.setReal([b.vr[bn]], [val[i]])
        for d in (p, c):
            d.fmu.doStep(k * h, h)
        val = [a.fmu.getReal([a.vr[an]])[0] for a, an, _, _ in conn]
        out.append(p.get('phi_H', 'phi_V'))
    for d in (p, c):
        d.fmu.terminate()
        d.fmu.freeInstance()
    return np.array(out)


def test_fmpy_ssp_runs_it_and_differs_only_by_its_convention(ssp, plant_unzipped, controller_unzipped):
    path, harness, _ = ssp
    # fmpy.ssp applies only the parameter set it is given, with instance.variable names: build
    # it from the components' own parameter sets in the SSD.
    system = read_ssd(str(path)).system
    params = SimpleNamespace(parameters=[
        SimpleNamespace(name=f'{e.name}.{p.name}', value=p.value)
        for e in system.elements for b in e.parameterBindings for ps in b.parameterValues for p in ps.parameters
    ])
    assert [p.name for p in params.parameters] == ['plant.phistart_H']
    r = simulate_ssp(str(path), stop_time=10.0, step_size=1e-3, parameter_set=params)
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
    sim.init(parameter_set='initialValues')  # the components' parameter sets in the SSD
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
