"""HeliController.fmu in fmpy, against scipy.signal's responses of (2.8) and (2.9)."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy import signal


def test_validates_with_no_problems(controller_fmu):
    assert validate_fmu(controller_fmu) == []


def start_values(fmu):
    return {v.name: float(v.start) for v in read_model_description(fmu).modelVariables
            if v.start is not None and v.type == 'Real'}


def lead(K, w, a, n):
    num, den = np.array([K]), np.array([1.0])
    for _ in range(n):
        num, den = np.polymul(num, [1 / w, 1]), np.polymul(den, [a / w, 1])
    return signal.lti(num, den)


@pytest.mark.parametrize('step', [1e-3, 0.05])
def test_error_steps_give_the_compensators_step_responses(controller_fmu, step):
    p = start_values(controller_fmu)
    # y_H = -0.1 V and y_V = +0.2 V from t = 0: e_phi = 0.1, e_psi = -0.2.
    signals = np.array([(0.0, -0.1, 0.2), (5.0, -0.1, 0.2)], dtype=[('time', float), ('y_H', float), ('y_V', float)])
    r = simulate_fmu(controller_fmu, stop_time=5.0, step_size=step, output_interval=step, input=signals,
                     output=['U_R', 'U_S', 'e_phi', 'e_psi'])
    t = r['time']
    _, phi = signal.step(lead(p['K_phi'], p['omega_E_phi'], p['alpha_phi'], 2), T=t)
    _, psi = signal.step(lead(p['K_psi'], p['omega_E_psi'], p['alpha_psi'], 1), T=t)
    assert np.allclose(r['e_phi'], 0.1) and np.allclose(r['e_psi'], -0.2)
    assert np.allclose(r['U_R'], p['U_FF_phi'] - 0.1 * phi, rtol=0, atol=1e-9)
    assert np.allclose(r['U_S'], p['U_FF_psi'] - 0.2 * psi, rtol=0, atol=1e-9)


@pytest.mark.parametrize('w', [0.5, 2.0, 10.0])
def test_frequency_response_of_the_sampled_lead(controller_fmu, controller, w):
    """A sine on y_V sampled at 1 ms, input set before the output is read at each point (as
    the standard has it): the steady-state amplitude and phase are those of Gr_psi(jw)."""
    p = start_values(controller_fmu)
    c = controller().initialize()
    h, ts, us = 1e-3, [], []
    while c.t < 20.0 - 1e-9:
        c.set(y_V=-np.sin(w * c.t))  # e_psi = sin(w t)
        ts.append(c.t)
        us.append(c.get('U_S')[0] - p['U_FF_psi'])
        c.step(h)
    t, u = np.array(ts), np.array(us)
    late = t > 15
    # Least-squares fit of a sin + b cos on the steady state.
    M = np.column_stack([np.sin(w * t[late]), np.cos(w * t[late])])
    a, b = np.linalg.lstsq(M, u[late], rcond=None)[0]
    # The exact sampled-data response: scipy's zero-order-hold discretization at z = e^(jwh).
    g = lead(p['K_psi'], p['omega_E_psi'], p['alpha_psi'], 1)
    numd, dend, _ = signal.cont2discrete((g.num, g.den), h, method='zoh')
    z = np.exp(1j * w * h)
    H = np.polyval(np.ravel(numd), z) / np.polyval(dend, z)
    assert abs(complex(a, b) - H) <= 1e-9 * abs(H), (complex(a, b), H)
    # And it is the continuous response up to the hold's half-step delay of the dynamic part
    # G - D (D = K/alpha, the direct feedthrough).
    G = complex(g.freqresp([w])[1][0])
    D = g.num[0] / g.den[0]
    assert abs(H - G) <= abs(G - D) * w * h


def test_defaults_are_the_chosen_design_and_the_plants_equilibrium(controller_fmu, plant_fmu, design_report):
    p = start_values(controller_fmu)
    chosen = design_report['chosen']
    for axis, lead_ in (('phi', chosen['phi']['lead']), ('psi', chosen['psi']['lead'])):
        assert p[f'K_{axis}'] == lead_['K']
        assert p[f'omega_E_{axis}'] == lead_['omega_E']
        assert p[f'alpha_{axis}'] == lead_['alpha']
    r = simulate_fmu(plant_fmu, stop_time=1e-3, output=['U_R_eq', 'U_S_eq'])
    assert p['U_FF_phi'] == r['U_R_eq'][0] and p['U_FF_psi'] == r['U_S_eq'][0]
    assert (p['sign_phi'], p['sign_psi']) == (-1.0, 1.0)
    plant = start_values(plant_fmu)
    assert (p['k_messH'], p['k_messV']) == (plant['k_messH'], plant['k_messV'])


def test_the_prefilters_scale_the_references_and_one_of_1_over_t0_puts_a_step_on_its_reference(
        controller_fmu, plant_fmu, design_report, tmp_path):
    import subprocess
    from conftest import HELI, ROOT
    # In the controller: e = k_mess V r - y.
    signals = np.array([(0.0, 0.1, -0.2), (1.0, 0.1, -0.2)], dtype=[('time', float), ('phi_ref', float),
                                                                     ('psi_ref', float)])
    r = simulate_fmu(controller_fmu, stop_time=1.0, step_size=1e-3, input=signals,
                     start_values={'V_phi': 0.5, 'V_psi': 2.0}, output=['e_phi', 'e_psi'])
    assert np.allclose(r['e_phi'], 3.29 * 0.5 * 0.1, rtol=1e-15) and np.allclose(r['e_psi'], 3.36 * 2.0 * -0.2, rtol=1e-15)
    # On the nonlinear loop: a 5 deg step on phi ends far beyond 5 deg without the prefilter,
    # and near it with 1/T(0) of the linear phi loop.
    prefilter = design_report['chosen']['phi']['reference_step']['prefilter']
    scenario = (ROOT / 'scenarios' / 'step_phi.toml').read_text().replace('../dist/', f'{ROOT}/dist/')
    ends = {}
    for v in [1.0, prefilter]:
        f = tmp_path / 'pre.toml'
        f.write_text(scenario.replace(f'path = "{ROOT}/dist/HeliController.fmu"',
                                      f'path = "{ROOT}/dist/HeliController.fmu"\nparameters = {{ V_phi = {v!r} }}'))
        subprocess.run([str(HELI), 'run', '--quiet', '--out', str(tmp_path), str(f)], check=True, capture_output=True)
        rows = np.genfromtxt(tmp_path / 'pre.csv', delimiter=',', names=True)
        ends[v] = np.degrees(rows['plantphi_H'][-1])
    assert ends[1.0] > 7.5 and abs(ends[prefilter] - 5.0) < 0.5, ends
