"""HeliPlant and HeliController as Model Exchange FMUs: fmpy's CVODE and scipy's solve_ivp
integrate them through their ME interfaces, against tests/reference.py and the CS FMUs; the ME
state machine; the directional derivatives against central differences."""

import ctypes

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.validation import validate_fmu
from scipy import signal
from scipy.integrate import solve_ivp

import reference as ref

STATES = ['omega_R', 'phi_H', 'omega_H', 'omega_S', 'phi_V', 'omega_V']
CONTROLLER_STATES = ['phi_ref_filtered', 'psi_ref_filtered', 'x_phi1', 'x_phi2', 'x_psi']
U_R_EQ = 7.033092849141929


class ME:
    """An FMU instance through its Model Exchange interface."""

    def __init__(self, unzipped, name):
        self.md = read_model_description(unzipped)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=unzipped,
                             modelIdentifier=self.md.modelExchange.modelIdentifier, instanceName=name)
        # A logger of our own that reads no varargs (the FMUs pass the message as the format);
        # fmpy's default one goes through a native proxy that keeps one global Python logger,
        # which another test's freed instance may have left dangling.
        self.log = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, inst, status, category, message: self.log.append(message.decode()))
        self.fmu.instantiate(callbacks=self.callbacks)
        self.n = self.md.numberOfContinuousStates

    def initialize(self, **start):
        self.fmu.setupExperiment(startTime=0.0)
        self.set(**start)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        info = self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        return info

    def set(self, **values):
        for name, value in values.items():
            self.fmu.setReal([self.vr[name]], [float(value)])

    def get(self, *names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def _get(self, call, n):
        buf = (ctypes.c_double * n)()
        call(buf, n)
        return np.array(buf[:])

    def x(self, n=None):
        return self._get(self.fmu.getContinuousStates, self.n if n is None else n)

    def dx(self):
        return self._get(self.fmu.getDerivatives, self.n)

    def z(self):
        return self._get(self.fmu.getEventIndicators, self.md.numberOfEventIndicators)

    def nominals(self):
        return self._get(self.fmu.getNominalsOfContinuousStates, self.n)

    def set_x(self, x, n=None):
        n = len(x) if n is None else n
        self.fmu.setContinuousStates((ctypes.c_double * len(x))(*x), n)

    def jvp(self, unknowns, knowns, seed):
        return np.array(self.fmu.getDirectionalDerivative([self.vr[u] for u in unknowns],
                                                          [self.vr[k] for k in knowns], list(seed)))


@pytest.fixture
def plant_me(plant_unzipped):
    made = []

    def make(name='plant'):
        made.append(ME(plant_unzipped, name))
        return made[-1]
    yield make
    for m in made:
        m.fmu.freeInstance()


@pytest.fixture(scope='module')
def controller_unzipped_me(controller_fmu, tmp_path_factory):
    from fmpy import extract
    return extract(controller_fmu, str(tmp_path_factory.mktemp('controller')))


@pytest.mark.parametrize('fmu, states, indicators', [('plant_fmu', 6, 6), ('controller_fmu', 5, 0)])
def test_both_interfaces_in_one_archive_and_one_description(fmu, states, indicators, request):
    path = request.getfixturevalue(fmu)
    md = read_model_description(path)
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    assert md.modelExchange.providesDirectionalDerivative and md.coSimulation.providesDirectionalDerivative
    assert md.numberOfContinuousStates == states and md.numberOfEventIndicators == indicators
    assert [v.variable.name for v in md.derivatives][:2] != [] and all(
        v.variable.derivative is not None for v in md.derivatives)
    assert validate_fmu(path) == []


def test_the_plant_s_derivatives_are_in_the_manual_s_order_with_nominals(plant_fmu):
    md = read_model_description(plant_fmu)
    assert [d.variable.derivative.name for d in md.derivatives] == STATES
    nominal = {v.name: v.nominal for v in md.modelVariables}
    assert float(nominal['omega_R']) == 200.0 and float(nominal['omega_S']) == 300.0


def task3_input():
    return np.array([(0.0, U_R_EQ, 10.0), (4.0, U_R_EQ, 10.0), (4.0, U_R_EQ, 8.0), (10.0, U_R_EQ, 8.0)],
                    dtype=[('time', float), ('U_R', float), ('U_S', float)])


def test_fmpy_cvode_runs_task3_as_the_reference_and_the_cs_fmu_stop_contacts_included(plant_fmu):
    me = simulate_fmu(plant_fmu, fmi_type='ModelExchange', stop_time=10.0, output_interval=1e-2,
                      relative_tolerance=1e-10, input=task3_input(), output=['phi_H', 'phi_V'])
    cs = simulate_fmu(plant_fmu, fmi_type='CoSimulation', stop_time=10.0, step_size=1e-3, output_interval=1e-2,
                      input=task3_input(), output=['phi_H', 'phi_V'])
    eq = ref.equilibrium()
    traj = ref.simulate([(0.0, eq[0], 10.0), (4.0, eq[0], 8.0)], [eq[2], 0, 0, eq[3], 0, 0], 10.0)
    assert [e for _, e in traj.events] == ['axis 0 contact', 'axis 1 contact']  # both stops are hit
    expected = np.array([traj(t) for t in me['time']])
    assert np.max(np.abs(me['phi_H'] - expected[:, ref.PHI_H])) < 1e-6
    assert np.max(np.abs(me['phi_V'] - expected[:, ref.PHI_V])) < 1e-6
    # The CS rows at the same times (fmpy adds rows at events in ME: compare by interpolation).
    for name in ['phi_H', 'phi_V']:
        assert np.max(np.abs(np.interp(cs['time'], me['time'], me[name]) - cs[name])) < 1e-6
    # At rest on the upper stop after the contact.
    late = me['time'] > 2.0
    assert np.all(me['phi_H'][late] == me['phi_H'][late][0]) and me['phi_H'][late][0] == pytest.approx(np.radians(60))


def test_an_event_rests_the_axis_on_its_stop_and_reports_the_changed_states(plant_me):
    p = plant_me()
    p.initialize(phistart_H=np.radians(59.9))
    p.set(U_R=12.0)  # more lift: the axis rises into its upper stop
    t, x = 0.0, p.x()
    z = p.z()
    assert z[0] < 0  # phi_H - phi_maxH
    while z[0] < 0:  # explicit Euler in small steps until the indicator crosses
        t += 1e-4
        p.fmu.setTime(t)
        x = x + 1e-4 * p.dx()
        p.set_x(x)
        z = p.z()
    p.fmu.enterEventMode()
    needed, terminate, _, values_changed, _, _ = p.fmu.newDiscreteStates()
    assert values_changed and not needed and not terminate
    p.fmu.enterContinuousTimeMode()
    x = p.x()
    assert x[ref.PHI_H] == pytest.approx(np.radians(60), abs=0) and x[ref.W_H] == 0.0
    d = p.dx()
    assert d[ref.PHI_H] == 0.0 and d[ref.W_H] == 0.0  # resting
    z = p.z()
    assert z[0] < 0  # now minus the torque that holds it there


def status_of(call):
    try:
        call()
        return 'ok'
    except FMICallException as e:
        return {1: 'warning', 2: 'discard', 3: 'error', 4: 'fatal'}.get(e.status, str(e.status))


def drive(p, state):
    """Takes a new instance to `state` along the standard's state machine."""
    f = p.fmu
    if state == 'instantiated':
        return
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    if state == 'initialization':
        return
    f.exitInitializationMode()
    if state == 'event':
        return
    f.newDiscreteStates()
    f.enterContinuousTimeMode()
    if state == 'continuous':
        return
    f.terminate()


CALLS = {
    'fmi2SetTime': lambda p: p.fmu.setTime(0.0),
    'fmi2GetDerivatives': lambda p: p.dx(),
    'fmi2GetNominalsOfContinuousStates': lambda p: p.nominals(),
    'fmi2GetContinuousStates': lambda p: p.x(),
    'fmi2GetContinuousStates with nx = 5': lambda p: p.x(5),
    'fmi2SetContinuousStates': lambda p: p.set_x(p.x()),
    'fmi2SetContinuousStates with a NaN': lambda p: p.set_x([np.nan] + list(p.x())[1:]),
    'fmi2EnterContinuousTimeMode': lambda p: p.fmu.enterContinuousTimeMode(),
    'fmi2EnterEventMode': lambda p: p.fmu.enterEventMode(),
    'fmi2NewDiscreteStates': lambda p: p.fmu.newDiscreteStates(),
    'fmi2CompletedIntegratorStep': lambda p: p.fmu.completedIntegratorStep(),
    'fmi2DoStep': lambda p: p.fmu.fmi2DoStep(p.fmu.component, 0.0, 1e-3, 1),
    'fmi2Terminate': lambda p: p.fmu.terminate(),
    'fmi2SetReal of a fixed parameter': lambda p: p.set(phistart_H=0.1),
    'fmi2SetReal of a continuous input': lambda p: p.set(U_R=8.0),
    'fmi2SetReal of a continuous input out of range': lambda p: p.set(U_R=np.inf),
    'fmi2SetBoolean of a discrete input': lambda p: p.fmu.setBoolean([p.vr['clear_error']], [True]),
}

# (state, call, status) of FMI 2.0's model exchange state machine (section 3.2.3).
TABLE = [
    ('instantiated', 'fmi2SetTime', 'error'),
    ('instantiated', 'fmi2GetDerivatives', 'error'),
    ('instantiated', 'fmi2GetNominalsOfContinuousStates', 'ok'),
    ('instantiated', 'fmi2EnterEventMode', 'error'),
    ('initialization', 'fmi2SetContinuousStates', 'error'),
    ('initialization', 'fmi2EnterContinuousTimeMode', 'error'),
    ('initialization', 'fmi2GetContinuousStates', 'ok'),
    ('initialization', 'fmi2GetDerivatives', 'ok'),
    ('initialization', 'fmi2SetTime', 'error'),
    ('event', 'fmi2SetContinuousStates', 'error'),
    ('event', 'fmi2CompletedIntegratorStep', 'error'),
    ('event', 'fmi2DoStep', 'error'),
    ('event', 'fmi2SetTime', 'ok'),
    ('event', 'fmi2NewDiscreteStates', 'ok'),
    ('event', 'fmi2EnterContinuousTimeMode', 'ok'),
    ('event', 'fmi2Terminate', 'ok'),
    ('event', 'fmi2SetReal of a fixed parameter', 'error'),
    ('continuous', 'fmi2NewDiscreteStates', 'error'),
    ('continuous', 'fmi2EnterContinuousTimeMode', 'error'),
    ('continuous', 'fmi2GetContinuousStates with nx = 5', 'error'),
    ('continuous', 'fmi2SetContinuousStates with a NaN', 'error'),
    ('continuous', 'fmi2SetContinuousStates', 'ok'),
    ('continuous', 'fmi2CompletedIntegratorStep', 'ok'),
    ('continuous', 'fmi2SetReal of a fixed parameter', 'error'),
    ('continuous', 'fmi2SetReal of a continuous input', 'ok'),
    ('continuous', 'fmi2SetReal of a continuous input out of range', 'error'),
    ('continuous', 'fmi2SetBoolean of a discrete input', 'error'),
    ('event', 'fmi2SetBoolean of a discrete input', 'ok'),
    ('continuous', 'fmi2EnterEventMode', 'ok'),
    ('continuous', 'fmi2Terminate', 'ok'),
    ('continuous', 'fmi2DoStep', 'error'),
    ('terminated', 'fmi2GetContinuousStates', 'ok'),
    ('terminated', 'fmi2SetTime', 'error'),
    ('terminated', 'fmi2EnterEventMode', 'error'),
    ('terminated', 'fmi2SetContinuousStates', 'error'),
]


@pytest.mark.parametrize('state, call, expected', TABLE)
def test_the_model_exchange_state_machine_allows_what_the_standard_allows(plant_me, state, call, expected):
    p = plant_me(f'{state}-{call}')
    drive(p, state)
    if call == 'fmi2DoStep':  # fmpy's FMU2Model has no doStep: call the export itself
        do_step = p.fmu.dll.fmi2DoStep
        do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        do_step.restype = ctypes.c_int
        got = 'ok' if do_step(p.fmu.component, 0.0, 1e-3, 1) == 0 else 'error'
    else:
        got = status_of(lambda: CALLS[call](p))
    assert got == expected


def test_a_co_simulation_instance_refuses_the_model_exchange_functions(plant_unzipped):
    md = read_model_description(plant_unzipped)
    cs = FMU2Slave(guid=md.guid, unzipDirectory=plant_unzipped, modelIdentifier='HeliPlant', instanceName='cs')
    log = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: log.append(msg.decode()))
    cs.instantiate(callbacks=callbacks)
    cs.setupExperiment(startTime=0.0)
    cs.enterInitializationMode()
    cs.exitInitializationMode()
    import ctypes
    derivatives = cs.dll.fmi2GetDerivatives
    derivatives.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t]
    derivatives.restype = ctypes.c_int
    assert derivatives(cs.component, (ctypes.c_double * 6)(), 6) == 3  # fmi2Error
    event_mode = cs.dll.fmi2EnterEventMode
    event_mode.argtypes, event_mode.restype = [ctypes.c_void_p], ctypes.c_int
    assert event_mode(cs.component) == 3
    assert log[-2:] == [
        'fmi2GetDerivatives: fmi2GetDerivatives is a Model Exchange function, and this instance was '
        'instantiated for Co-Simulation (fmuType = fmi2CoSimulation)',
        'fmi2EnterEventMode: fmi2EnterEventMode is a Model Exchange function, and this instance was '
        'instantiated for Co-Simulation (fmuType = fmi2CoSimulation)']
    cs.freeInstance()


def central_jacobian(m, unknowns, knowns):
    """d(unknowns)/d(knowns) by central differences of the ME interface."""
    states = STATES
    x0 = m.x()
    inputs0 = {k: m.get(k)[0] for k in knowns if k not in states}
    der_names = ['der(' + s + ')' for s in states]

    def evaluate():
        d = dict(zip(der_names, m.dx()))
        return np.array([d[u] if u in d else m.get(u)[0] for u in unknowns])
    J = np.zeros((len(unknowns), len(knowns)))
    for j, k in enumerate(knowns):
        base = x0[states.index(k)] if k in states else inputs0[k]
        h = 1e-6 * max(1.0, abs(base))
        cols = []
        for sign in (1, -1):
            if k in states:
                x = x0.copy()
                x[states.index(k)] += sign * h
                m.set_x(x)
            else:
                m.set(**{k: base + sign * h})
            cols.append(evaluate())
        m.set_x(x0)
        if k not in states:
            m.set(**{k: base})
        J[:, j] = (cols[0] - cols[1]) / (2 * h)
    return J


UNKNOWNS = ['der(' + s + ')' for s in STATES] + ['phi_H', 'y_H', 'y_V', 'i_R', 'i_S']
KNOWNS = STATES + ['U_R', 'U_S']


@pytest.mark.parametrize('seed', range(6))
def test_directional_derivatives_equal_central_differences_on_and_off_the_stops(plant_me, seed):
    rng = np.random.default_rng(seed)
    p = plant_me(f'jac{seed}')
    on_stop = seed >= 4
    start = {'phistart_H': np.radians(60) if on_stop else rng.uniform(-0.9, 0.9),
             'phistart_V': rng.uniform(-2.5, 2.5)}
    # Inputs inside and beyond the saturation (then the derivative along them is 0).
    U = {'U_R': 12.0 if on_stop else rng.uniform(2, 20), 'U_S': rng.uniform(-10, 10)}
    p.fmu.setupExperiment(startTime=0.0)
    p.set(**start, **U)
    p.fmu.enterInitializationMode()
    p.fmu.exitInitializationMode()
    p.fmu.newDiscreteStates()
    p.fmu.enterContinuousTimeMode()
    x = p.x()
    if not on_stop:
        x = x + rng.normal(size=6) * [20, 0, 1, 20, 0, 1]
        p.set_x(x)
    J = np.array([[p.jvp([u], [k], [1.0])[0] for k in KNOWNS] for u in UNKNOWNS])
    fd = central_jacobian(p, UNKNOWNS, KNOWNS)
    scale = np.maximum(np.abs(J), np.abs(J).max(axis=1, keepdims=True) * 1e-3) + 1e-12
    assert np.max(np.abs(J - fd) / scale) < 1e-6, (J, fd)
    if on_stop:
        assert np.all(J[1:3] == 0.0)  # der(phi_H), der(omega_H) rest with the axis
    if abs(U['U_R']) > 16:
        assert np.all(J[:, KNOWNS.index('U_R')] == 0.0)
    # A whole direction at once is the sum of the columns.
    seed_vector = rng.normal(size=len(KNOWNS))
    assert np.allclose(p.jvp(UNKNOWNS, KNOWNS, seed_vector), J @ seed_vector, rtol=1e-12, atol=1e-12)


def test_at_the_equilibrium_the_directional_derivatives_are_the_manual_s_linear_model(plant_me):
    p = plant_me()
    p.initialize()
    ders = ['der(' + s + ')' for s in STATES]
    J = np.array([[p.jvp([d], [k], [1.0])[0] for k in KNOWNS] for d in ders])
    A, B, C = ref.linear_model()
    assert np.allclose(J[:, :6], A, rtol=1e-12, atol=1e-14) and np.allclose(J[:, 6:], B, rtol=1e-12, atol=1e-14)
    Cy = np.array([[p.jvp([y], [k], [1.0])[0] for k in STATES] for y in ['y_H', 'y_V']])
    assert np.allclose(Cy, C, rtol=1e-14, atol=0)


def test_the_controller_s_directional_derivatives_are_its_matrices(controller_unzipped_me):
    c = ME(controller_unzipped_me, 'c')
    c.initialize()
    p = {v.name: float(v.start) for v in c.md.modelVariables if v.start is not None and v.type == 'Real'}
    # U_R/e_phi: the DC gain of -K_phi (sign_phi = -1) towards y_H... e_phi = k_messH phi_ref - y_H.
    assert c.jvp(['e_phi'], ['y_H'], [1.0])[0] == -1.0
    assert c.jvp(['e_phi'], ['phi_ref'], [1.0])[0] == pytest.approx(p['k_messH'])
    # The instantaneous gain of the double lead is K/alpha^2, times the sign.
    assert c.jvp(['U_R'], ['y_H'], [1.0])[0] == pytest.approx(-p['sign_phi'] * p['K_phi'] / p['alpha_phi'] ** 2)
    # Against central differences of the derivatives.
    names = ['der(' + s + ')' for s in CONTROLLER_STATES]
    for k in CONTROLLER_STATES:
        x0 = c.x()
        i = CONTROLLER_STATES.index(k)
        cols = []
        for sign in (1, -1):
            x = x0.copy()
            x[i] += sign * 1e-3
            c.set_x(x)
            cols.append(c.dx())
        c.set_x(x0)
        fd = (cols[0] - cols[1]) / 2e-3
        assert np.allclose([c.jvp([n], [k], [1.0])[0] for n in names], fd, rtol=1e-9, atol=1e-12)
    c.fmu.freeInstance()


def continuous_closed_loop(p, x0, t_end, t_eval):
    """Task 9.2 in continuous time from the manual: reference.py's plant, (2.8) and (2.9) by
    scipy.signal, the lab's signs and feed-forward, saturated voltages."""
    def lead_ss(K, w, a, n):
        num, den = np.array([K]), np.array([1.0])
        for _ in range(n):
            num, den = np.polymul(num, [1 / w, 1]), np.polymul(den, [a / w, 1])
        return signal.tf2ss(num, den)
    Ap, Bp, Cp, Dp = lead_ss(p['K_phi'], p['omega_E_phi'], p['alpha_phi'], 2)
    As, Bs, Cs, Ds = lead_ss(p['K_psi'], p['omega_E_psi'], p['alpha_psi'], 1)
    h = ref.HELIPAR

    def rhs(t, y):
        x, zp, zs = y[:6], y[6:8], y[8:9]
        e_phi = -h['k_messH'] * x[ref.PHI_H]  # references 0
        e_psi = -h['k_messV'] * x[ref.PHI_V]
        u_phi = (Cp @ zp + Dp[:, 0] * e_phi)[0]
        u_psi = (Cs @ zs + Ds[:, 0] * e_psi)[0]
        UR = ref.sat(p['U_FF_phi'] + p['sign_phi'] * u_phi, h['u_max_phi'])
        US = ref.sat(p['U_FF_psi'] + p['sign_psi'] * u_psi, h['u_max_psi'])
        return np.concatenate([ref.rhs(h, x, UR, US), Ap @ zp + Bp[:, 0] * e_phi, As @ zs + Bs[:, 0] * e_psi])
    y0 = np.concatenate([x0, np.zeros(3)])
    return solve_ivp(rhs, (0, t_end), y0, method='DOP853', rtol=1e-11, atol=1e-12, t_eval=t_eval)


def test_both_fmus_as_model_exchange_close_task9_2_s_loop_as_the_continuous_reference(plant_unzipped,
                                                                                  controller_unzipped_me):
    plant, ctrl = ME(plant_unzipped, 'plant'), ME(controller_unzipped_me, 'controller')
    plant.initialize(phistart_H=np.radians(10))
    ctrl.initialize()
    x0 = np.concatenate([plant.x(), ctrl.x()])
    z0 = plant.z()

    def rhs(t, y):
        for m in (plant, ctrl):
            m.fmu.setTime(t)
        plant.set_x(y[:6])
        ctrl.set_x(y[6:])
        ctrl.set(**dict(zip(['y_H', 'y_V'], plant.get('y_H', 'y_V'))))  # outputs of the states only
        plant.set(**dict(zip(['U_R', 'U_S'], ctrl.get('U_R', 'U_S'))))  # U has direct feedthrough
        return np.concatenate([plant.dx(), ctrl.dx()])
    t = np.linspace(0, 10, 1001)
    me = solve_ivp(rhs, (0, 10), x0, method='DOP853', rtol=1e-11, atol=1e-12, t_eval=t)
    assert me.success
    # No event indicator changed sign (no stop, no rotor reversal): no event to handle.
    plant.set_x(me.y[:6, -1])
    assert np.all(np.sign(plant.z()) == np.sign(z0))
    p = {v.name: float(v.start) for v in ctrl.md.modelVariables if v.start is not None and v.type == 'Real'}
    cont = continuous_closed_loop(p, x0[:6], 10.0, t)
    for i in (ref.PHI_H, ref.PHI_V):
        assert np.max(np.abs(me.y[i] - cont.y[i])) < 1e-6
    assert abs(me.y[ref.PHI_H][0] - np.radians(10)) < 1e-15 and abs(me.y[ref.PHI_H][-1]) < 1e-3
    for m in (plant, ctrl):
        m.fmu.freeInstance()


def test_fmpy_cvode_runs_the_controller_as_the_continuous_compensators(controller_fmu):
    """y_H = -0.1 V, y_V = +0.2 V from t = 0: e_phi = 0.1, e_psi = -0.2; as model exchange the
    voltages are the continuous step responses of (2.9) and (2.8) (no zero-order hold)."""
    p = {v.name: float(v.start) for v in read_model_description(controller_fmu).modelVariables
         if v.start is not None and v.type == 'Real'}
    signals = np.array([(0.0, -0.1, 0.2), (5.0, -0.1, 0.2)], dtype=[('time', float), ('y_H', float), ('y_V', float)])
    r = simulate_fmu(controller_fmu, fmi_type='ModelExchange', stop_time=5.0, output_interval=1e-2,
                     relative_tolerance=1e-10, input=signals, output=['U_R', 'U_S'])

    def lead(K, w, a, n):
        num, den = np.array([K]), np.array([1.0])
        for _ in range(n):
            num, den = np.polymul(num, [1 / w, 1]), np.polymul(den, [a / w, 1])
        return signal.lti(num, den)
    t = r['time']
    _, phi = signal.step(lead(p['K_phi'], p['omega_E_phi'], p['alpha_phi'], 2), T=t)
    _, psi = signal.step(lead(p['K_psi'], p['omega_E_psi'], p['alpha_psi'], 1), T=t)
    # To CVODE's tolerance (the responses start at -17 V and 6 V and settle within 0.1 s).
    for got, expected in [(r['U_R'], p['U_FF_phi'] - 0.1 * phi), (r['U_S'], p['U_FF_psi'] - 0.2 * psi)]:
        assert np.max(np.abs(got - expected)) < 1e-6 * np.max(np.abs(expected))
