"""HeliPlant.fmu in fmpy, against an independent scipy solution of the manual's equations."""

import bisect
import ctypes
from math import pi

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

import reference as ref

STATES = ['omega_R', 'phi_H', 'omega_H', 'omega_S', 'phi_V', 'omega_V']


def test_validates_with_no_problems(plant_fmu):
    assert validate_fmu(plant_fmu) == []


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController'])
def test_the_linux64_binary_exports_only_the_fmi2_and_fmi3_functions_and_needs_glibc_2_17_at_most(
        plant_unzipped, controller_unzipped, which):
    import re
    import subprocess
    folder = plant_unzipped if which == 'HeliPlant' else controller_unzipped
    so = f'{folder}/binaries/linux64/{which}.so'
    out = subprocess.run(['nm', '-D', '--defined-only', so], capture_output=True, text=True, check=True).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert names and all(n.startswith(('fmi2', 'fmi3')) for n in names), names
    # All of fmi2Functions.h (the common, co-simulation and Model Exchange functions) and of
    # fmi3Functions.h: one library serves the FMI 2.0 and the FMI 3.0 archive.
    fmi2 = [n for n in names if n.startswith('fmi2')]
    assert len(fmi2) == 44 and 'fmi2EnterEventMode' in fmi2 and 'fmi2GetDerivatives' in fmi2
    assert len(names) - len(fmi2) == 75 and 'fmi3DoStep' in names and 'fmi3GetAdjointDerivative' in names
    # Built against glibc 2.17 (heli dist links with zig): it loads on RHEL 7 and later.
    dynamic = subprocess.run(['objdump', '-T', so], capture_output=True, text=True, check=True).stdout
    versions = {tuple(int(x) for x in v.split('.')) for v in re.findall(r'GLIBC_([0-9.]+)', dynamic)}
    assert versions and max(versions) <= (2, 17), sorted(versions)


def test_equilibrium_is_the_manuals(plant):
    p = plant().initialize()
    U_R, U_S, w_R, w_S = p.get('U_R_eq', 'U_S_eq', 'omega_R_eq', 'omega_S_eq')
    assert (round(U_R, 4), round(U_S, 4), round(w_R, 4), round(w_S, 4)) == (7.0331, 4.3432, 202.0147, 301.6782)
    assert np.allclose([U_R, U_S, w_R, w_S], ref.equilibrium(), rtol=1e-12)
    # The manual's rounded figures (2.2).
    assert (round(U_R, 3), round(U_S, 3), round(w_R, 1), round(w_S, 1)) == (7.033, 4.343, 202.0, 301.7)


def test_equilibrium_follows_the_parameters(plant):
    p = plant().initialize(k_FR=2.6e-5, m_G=1.25)
    changed = dict(ref.HELIPAR, k_FR=2.6e-5, m_G=1.25)
    assert np.allclose(p.get('U_R_eq', 'U_S_eq', 'omega_R_eq', 'omega_S_eq'), ref.equilibrium(changed), rtol=1e-10)


def test_holds_the_equilibrium_for_a_second(plant_fmu):
    result = simulate_fmu(plant_fmu, stop_time=1.0, output=['phi_H', 'phi_V', 'omega_R', 'omega_S'])
    assert np.max(np.abs(result['phi_H'])) < 1e-12 and np.max(np.abs(result['phi_V'])) < 1e-12
    assert np.allclose(result['omega_R'], 202.0147, atol=1e-4)


def compare(p, traj, times, h, atol):
    """Runs the driven FMU `p` through `times` with step h and compares all states."""
    worst = 0.0
    for t in times:
        p.run_to(t, h)
        got = np.array(p.get(*STATES))
        want = traj(t)
        scale = np.array([200, 1, 1, 300, 1, 1])
        worst = max(worst, np.max(np.abs(got - want) / scale))
        assert np.allclose(got[[1, 4]], want[[1, 4]], rtol=0, atol=atol), (t, got, want)
    return worst


@pytest.mark.parametrize('U_R, U_S', [(7.2, None), (6.9, None), (None, 4.5), (None, 4.2)])
def test_small_voltage_steps_match_scipy(plant, U_R, U_S):
    eq = ref.equilibrium()
    U_R = eq[0] if U_R is None else U_R
    U_S = eq[1] if U_S is None else U_S
    traj = ref.simulate([(0.0, U_R, U_S)], [eq[2], 0, 0, eq[3], 0, 0], 2.0)
    p = plant().initialize()
    p.set(U_R=U_R, U_S=U_S)
    compare(p, traj, np.linspace(0.1, 2.0, 20), 1e-3, atol=1e-7)
    assert abs(p.get('phi_H')[0]) > 1e-3 or abs(p.get('phi_V')[0]) > 1e-3, 'the step must move the helicopter'


def contact_times(p):
    return [float(m.split(':')[0][4:]) for m in p.messages() if 'hits its' in m]


def test_task3_rear_rotor_10V_then_8V_matches_scipy_with_stops(plant):
    """Task 3: 10 V on the rear rotor, 8 V after 4 s. The horizontal axis runs into its upper
    stop and the vertical into its stop; the independent hybrid reference sees the same."""
    eq = ref.equilibrium()
    schedule = [(0.0, eq[0], 10.0), (4.0, eq[0], 8.0)]
    traj = ref.simulate(schedule, [eq[2], 0, 0, eq[3], 0, 0], 10.0)
    p = plant(logging_on=True).initialize()
    p.set(U_S=10.0)
    compare(p, traj, np.linspace(0.05, 4.0, 80), 1e-3, atol=1e-6)
    p.set(U_S=8.0)
    compare(p, traj, np.linspace(4.05, 10.0, 120), 1e-3, atol=1e-6)
    # Before the first contact the tolerance is the 1e-7.
    first = traj.events[0][0]
    p2 = plant().initialize()
    p2.set(U_S=10.0)
    compare(p2, traj, np.linspace(0.05, first - 0.01, 40), 1e-3, atol=1e-7)
    # The contacts, located inside the steps, agree with scipy's events.
    fmu_contacts = contact_times(p)
    ref_contacts = [t for t, e in traj.events if 'contact' in e]
    assert len(fmu_contacts) == len(ref_contacts) >= 2
    assert np.allclose(fmu_contacts, ref_contacts, atol=1e-7)


def test_at_the_stop_the_axis_rests_as_documented(plant):
    p = plant().initialize()
    p.set(U_S=10.0)
    p.run_to(2.0, 0.05)
    phi_H, omega_H = p.get('phi_H', 'omega_H')
    assert phi_H == pytest.approx(60 * pi / 180, abs=0) and omega_H == 0.0
    p.run_to(3.0, 0.05)
    assert p.get('phi_H', 'omega_H') == [phi_H, 0.0]


def _held(schedule, t):
    """The entry of `schedule` [(t_from, U_R, U_S), ...] in force at t."""
    return schedule[bisect.bisect_right([s[0] for s in schedule], t + 1e-12) - 1]


def _worst_angle_error(plant, tolerance, schedule, traj, h, span, phistart_H=0.0):
    """Drives the plant through `schedule` at communication step h over `span` (the inputs
    set at each communication point) and returns the largest distance of phi_H, phi_V from
    `traj` at the communication points."""
    p = plant().initialize(tolerance=tolerance, phistart_H=phistart_H)
    worst = 0.0
    for k in range(round(span / h)):
        _, U_R, U_S = _held(schedule, k * h)
        p.set(U_R=U_R, U_S=U_S)
        p.step(h)
        got = np.array(p.get('phi_H', 'phi_V'))
        worst = max(worst, np.max(np.abs(got - traj((k + 1) * h)[[1, 4]])))
    return worst


@pytest.mark.parametrize('tolerance, bound', [(None, 1e-9), (1e-12, 2e-10), (1e-6, 5e-6)])
def test_task3_angles_stay_near_scipy_at_every_communication_step(plant, tolerance, bound):
    """The default tolerance 1e-10 (Runge-Kutta 4(3)) keeps the angles within 1e-9 rad of
    scipy over Task 3, both stops included, from h = 1e-5 s to 1 s; 1e-12 (Dormand-Prince 5(4))
    within 2e-10 rad (the floor here is the contacts' location); 1e-6 within five times the tolerance."""
    eq = ref.equilibrium()
    schedule = [(0.0, eq[0], 10.0), (4.0, eq[0], 8.0)]
    traj = ref.simulate(schedule, [eq[2], 0, 0, eq[3], 0, 0], 10.0)
    worst = {h: _worst_angle_error(plant, tolerance, schedule, traj, h, span)
             for h, span in [(1e-5, 0.05), (1e-4, 0.5), (1e-3, 10.0), (1e-2, 10.0), (0.1, 10.0), (1.0, 10.0)]}
    assert max(worst.values()) < bound, worst


@pytest.mark.parametrize('tolerance, bound', [(None, 1e-9), (1e-12, 2e-10), (1e-6, 5e-6)])
def test_task9_2_closed_loop_angles_stay_near_scipy_at_every_communication_step(plant, controller, tolerance,
                                                                                 bound):
    """Task 9.2 from phi_H = 10 deg: the plant FMU in closed loop with HeliController against
    the same loop with scipy's solution of the manual's equations in its place (a second
    controller instance, exact in itself). The angles within 1e-9 rad at the default tolerance,
    2e-10 rad at 1e-12 and five times the tolerance at 1e-6, from h = 1e-5 s to 1e-2 s. (At 0.1 s and more the sampled
    loop of this design is unstable, and any difference grows; Task 3 covers those steps.)"""
    from scipy.integrate import solve_ivp
    p_ = ref.HELIPAR
    eq = ref.equilibrium()
    x0 = [eq[2], 10 * pi / 180, 0, eq[3], 0, 0]
    worst = {}
    for h, span in [(1e-5, 0.02), (1e-4, 0.2), (1e-3, 3.0), (1e-2, 3.0)]:
        fmu_plant = plant().initialize(tolerance=tolerance, phistart_H=x0[1])
        fmu_controller, ref_controller = controller().initialize(), controller().initialize()
        x = np.array(x0)
        worst[h] = 0.0
        for k in range(round(span / h)):
            fmu_controller.set(**dict(zip(['y_H', 'y_V'], fmu_plant.get('y_H', 'y_V'))))
            fmu_plant.set(**dict(zip(['U_R', 'U_S'], fmu_controller.get('U_R', 'U_S'))))
            ref_controller.set(y_H=p_['k_messH'] * x[1], y_V=p_['k_messV'] * x[4])
            U_R, U_S = ref_controller.get('U_R', 'U_S')
            U_R, U_S = ref.sat(U_R, p_['u_max_phi']), ref.sat(U_S, p_['u_max_psi'])
            x = solve_ivp(lambda t, y: ref.rhs(p_, y, U_R, U_S), (k * h, (k + 1) * h), x, method='DOP853',
                          rtol=1e-12, atol=1e-13).y[:, -1]
            for d in (fmu_plant, fmu_controller, ref_controller):
                d.step(h)
            got = np.array(fmu_plant.get('phi_H', 'phi_V'))
            worst[h] = max(worst[h], np.max(np.abs(got - x[[1, 4]])))
            assert p_['phi_minH'] < x[1] < p_['phi_maxH'] and p_['phi_minV'] < x[4] < p_['phi_maxV']
    assert max(worst.values()) < bound, worst


@pytest.mark.parametrize('steps', [[1e-3], [1e-5, 1e-2], [0.1], [1.0], [0.3, 0.007, 0.05]])
def test_communication_step_size_does_not_change_the_trajectory(plant, steps):
    def run(step_list):
        p = plant().initialize()
        p.set(U_S=10.0)
        k = 0
        while p.t < 3.0 - 1e-12:
            p.step(min(step_list[k % len(step_list)], 3.0 - p.t))
            k += 1
        return np.array(p.get(*STATES))
    fine, other = run([1e-3]), run(steps)
    assert np.allclose(fine[[1, 4]], other[[1, 4]], rtol=0, atol=1e-8), (fine, other)


def test_linear_mode_is_the_manuals_linear_model(plant):
    A, B, C = ref.linear_model()
    eq = ref.equilibrium()
    from scipy.integrate import solve_ivp
    du = np.array([0.05, -0.03])
    x0 = np.array([0, 10 * pi / 180, 0, 0, 0, 0])
    sol = solve_ivp(lambda t, x: A @ x + B @ du, (0, 1.0), x0, rtol=1e-12, atol=1e-14, dense_output=True)
    p = plant().initialize(linear=True, phistart_H=10 * pi / 180)
    p.set(U_R=eq[0] + du[0], U_S=eq[1] + du[1])
    for t in np.linspace(0.1, 1.0, 10):
        p.run_to(t, 1e-2)
        x = sol.sol(t)
        got = p.get('omega_R', 'phi_H', 'omega_H', 'omega_S', 'phi_V', 'omega_V', 'y_H', 'y_V')
        assert np.allclose(got[:6], x + [eq[2], 0, 0, eq[3], 0, 0], rtol=1e-8, atol=1e-9)
        assert np.allclose(got[6:], C @ x, rtol=1e-8, atol=1e-9)


def test_outputs_currents_and_overcurrent(plant):
    p = plant().initialize()
    p.set(U_R=20.0)  # saturated to 16 V
    i_R, w_R = p.get('i_R', 'omega_R')
    assert i_R == pytest.approx((16.0 - 0.028 * w_R) / 0.9, rel=1e-14)
    assert p.fmu.getBoolean([p.vr['overcurrent']]) == [True]
    y_H, phi_H = p.get('y_H', 'phi_H')
    assert y_H == 3.29 * phi_H


def test_the_motor_bridge_trips_on_overcurrent_and_clear_error_rearms_it_in_fmpy(plant_fmu):
    """The lab's Task 11.2/13 in fmpy's own simulator: 16 V trips the main motor after t_trip;
    its voltage is then zero (only the back-EMF current flows) until clear_error rises."""
    signals = np.array([(0.0, 16.0, 4.3432, False), (0.5, 16.0, 4.3432, False), (0.5, 7.0331, 4.3432, True),
                        (1.0, 7.0331, 4.3432, True)],
                       dtype=[('time', float), ('U_R', float), ('U_S', float), ('clear_error', np.bool_)])
    r = simulate_fmu(plant_fmu, stop_time=1.0, step_size=1e-3, output_interval=1e-3, input=signals,
                     start_values={'motor_bridge': True, 't_trip': 0.02},
                     output=['i_R', 'omega_R', 'tripped_R', 'tripped_S', 'overcurrent'])
    t = r['time']
    first = t[np.argmax(r['tripped_R'])]
    assert 0.02 <= first <= 0.021 and not r['tripped_S'].any()
    off = (t > first + 1e-3) & (t < 0.5)
    assert r['tripped_R'][off].all()
    assert np.allclose(r['i_R'][off], -0.028 * r['omega_R'][off] / 0.9, rtol=1e-12)
    assert not r['tripped_R'][t > 0.502].any()  # cleared, and 7 V is no overcurrent


def test_a_master_that_sets_every_input_as_real_runs_both_fmus(plant, controller):
    """As cofmupy does: every input of each FMU set with fmi2SetReal before each step. Every input
    is a Real (the lab's Clear Error is a tunable parameter), so nothing is refused."""
    for make, values in [(plant, {'U_R': 7.0331, 'U_S': 4.3432}), (controller, {'y_H': 0.0, 'y_V': 0.0})]:
        p = make()
        inputs = [v for v in p.md.modelVariables if v.causality == 'input']
        assert inputs and all(v.type == 'Real' for v in inputs), [(v.name, v.type) for v in inputs]
        p.initialize()
        for _ in range(100):
            p.fmu.setReal([v.valueReference for v in inputs], [values.get(v.name, 0.0) for v in inputs])
            p.step(1e-3)
        assert not error_messages(p)
    clear = next(v for v in plant().md.modelVariables if v.name == 'clear_error')
    assert (clear.causality, clear.variability, clear.type) == ('parameter', 'tunable', 'Boolean')


# --- bad input: the prescribed status and a message naming the function and the variable ---

def error_messages(p):
    return [m for s, _, m in p.log if s >= 3]


def test_wrong_guid_is_refused(plant_unzipped):
    from conftest import Driven
    with pytest.raises(Exception, match='Failed to instantiate'):
        Driven(plant_unzipped, name='wrong-guid', guid='{00000000-0000-0000-0000-000000000000}')


def test_illegal_call_order(plant):
    p = plant()
    with pytest.raises(FMICallException) as e:
        p.fmu.doStep(0.0, 1e-3)
    assert e.value.status == 3
    assert any('fmi2DoStep: illegal call sequence: called in state Instantiated' in m for m in error_messages(p))


def test_unknown_value_reference(plant):
    p = plant().initialize()
    with pytest.raises(FMICallException):
        p.fmu.getReal([12345])
    assert any('fmi2GetReal: unknown value reference 12345' in m for m in error_messages(p))


def test_nan_input(plant):
    p = plant().initialize()
    with pytest.raises(FMICallException):
        p.set(U_R=float('nan'))
    assert any('fmi2SetReal: U_R = NaN is not allowed' in m for m in error_messages(p))


def test_negative_inertia(plant):
    p = plant()
    with pytest.raises(FMICallException):
        p.set(theta_H=-0.027)
    assert any('theta_H = -0.027 kg.m2 is not allowed; allowed values are finite numbers in (0, inf) kg.m2' in m for m in error_messages(p))


@pytest.mark.parametrize('h', [0.0, -1e-3])
def test_non_positive_step(plant, h):
    p = plant().initialize()
    with pytest.raises(FMICallException):
        p.fmu.doStep(0.0, h)
    assert any(f'communicationStepSize = {h:g}' in m.replace('-0.001', '-1e-03') or 'communicationStepSize' in m for m in error_messages(p))


def test_corrupt_state_bytes_are_refused_and_the_instance_keeps_its_state(plant):
    p = plant().initialize()
    p.set(U_S=5.0)
    p.run_to(0.5, 1e-2)
    state = p.fmu.getFMUstate()
    good = p.fmu.serializeFMUstate(state)
    before = p.get(*STATES)
    bad = bytearray(good)
    bad[len(bad) // 2] ^= 0xFF
    for garbage, needle in [(bytes(bad), 'checksum'), (good[:-9], 'checksum'), (b'\x00' * 40, 'wrong magic')]:
        q = plant().initialize()
        with pytest.raises(FMICallException):
            q.fmu.deSerializeFMUstate(garbage)
        assert any(needle in m for m in error_messages(q)), q.log
    # A good state restores exactly, into another instance too.
    q = plant().initialize()
    restored = q.fmu.deSerializeFMUstate(good)
    q.fmu.setFMUstate(restored)
    assert q.get(*STATES) == before
    assert p.get(*STATES) == before


def test_parameters_cannot_change_after_initialization(plant):
    p = plant().initialize()
    with pytest.raises(FMICallException):
        p.set(k_FR=2.5e-5)
    assert any('"k_FR" (fixed parameter) can be set only in Instantiated and InitializationMode' in m for m in error_messages(p))


def test_direct_ctypes_null_arguments(plant):
    """NULL arrays with n > 0 through ctypes, below fmpy's wrappers."""
    p = plant().initialize()
    lib = p.fmu.dll
    lib.fmi2GetReal.restype = ctypes.c_int
    status = lib.fmi2GetReal(ctypes.c_void_p(p.fmu.component), None, ctypes.c_size_t(1), None)
    assert status == 3
    assert any('vr[] must not be NULL' in m for m in error_messages(p))
