"""The design report of `heli design` against python-control and numpy."""

import numpy as np
import control as ct
import pytest

import reference as ref

A, B, C = ref.linear_model()


def cplx(pairs):
    return np.sort_complex(np.array([complex(a, b) for a, b in pairs]))


def zpk(d):
    return ct.zpk(cplx(d['zeros']), cplx(d['poles']), d['k'])


def lead(l):
    g = ct.tf([l['K']], [1])
    for _ in range(l['order']):
        g = g * ct.tf([1 / l['omega_E'], 1], [l['alpha'] / l['omega_E'], 1])
    return g


def test_linear_model_eigenvalues_and_ranks(design_report):
    lin = design_report['linear']
    assert np.allclose(lin['A'], A, rtol=1e-12, atol=1e-12)
    assert np.allclose(lin['B'], B, rtol=1e-12, atol=1e-12)
    assert np.allclose(lin['C'], C)
    assert np.allclose(cplx(lin['eigenvalues']), np.sort_complex(np.linalg.eigvals(A)), atol=1e-9)
    assert lin['jacobian_deviation'] < 1e-6
    # The FMU's exact directional derivatives reproduce A, B, C at the equilibrium.
    assert lin['directional_derivative_deviation'] < 1e-12
    assert lin['controllability_rank'] == np.linalg.matrix_rank(ct.ctrb(A, B)) == 6
    assert lin['observability_rank'] == np.linalg.matrix_rank(ct.obsv(A, C)) == 6


@pytest.mark.parametrize('i, j', [(0, 0), (0, 1), (1, 0), (1, 1)])
def test_transfer_matrix_and_its_reduction(design_report, i, j):
    g = design_report['linear']['G'][i][j]
    tf = ct.ss2tf(ct.ss(A, B[:, [j]], C[[i], :], 0))
    assert np.allclose(g['denominator'], tf.den[0][0], rtol=1e-9)
    red = zpk(g['reduced'])
    assert len(red.poles()) == 3
    # The reduced system matches G wherever G is not at a cancelled pole: check the response.
    for w in [0.5, 2.0, 10.0]:
        full = complex(tf(1j * w))
        got = complex(red(1j * w))
        assert abs(got - full) <= 0.05 * abs(full), (w, got, full)


def test_g22_loses_its_unstable_pole(design_report):
    lin = design_report['linear']
    assert lin['g22_cancelled_unstable_pole'][0] == pytest.approx(max(np.linalg.eigvals(A).real), rel=1e-6)
    assert all(p[0] <= 1e-9 for p in lin['G'][1][1]['reduced']['poles'])


def loops(report, design):
    g11, g22 = zpk(report['linear']['G'][0][0]['reduced']), zpk(report['linear']['G'][1][1]['reduced'])
    return -lead(design['phi']['lead']) * g11, lead(design['psi']['lead']) * g22


@pytest.mark.parametrize('which', ['chosen', 'best_siso_margin'])
def test_margins_and_closed_loop_poles_match_python_control(design_report, which):
    d = design_report[which]
    for L, r in zip(loops(design_report, d), (d['phi'], d['psi'])):
        gm, pm, wg, wc = ct.margin(L)
        m = r['margins']
        assert m['crossover'] == pytest.approx(wc, rel=1e-4)
        assert m['phase_margin'] == pytest.approx(pm, abs=1e-3)
        assert m['delay_margin'] == pytest.approx(np.radians(pm) / wc, rel=1e-4)
        poles = ct.feedback(L, 1).poles()
        assert np.allclose(cplx(r['closed_loop_poles']), np.sort_complex(poles), atol=1e-6)
        # Nyquist's verdict is the closed-loop poles' verdict.
        assert r['nyquist']['stable'] == bool(np.all(poles.real < 0))
        assert r['nyquist']['closed_loop_unstable_poles'] == int(np.sum(poles.real > 0))


def test_step_figures_match_python_control(design_report):
    d = design_report['chosen']
    for L, r in zip(loops(design_report, d), (d['phi'], d['psi'])):
        info = ct.step_info(ct.feedback(L, 1), T=np.arange(0, 20, 2e-3), SettlingTimeThreshold=0.02)
        assert r['step']['overshoot_percent'] == pytest.approx(info['Overshoot'], abs=0.1)
        assert r['step']['rise_time'] == pytest.approx(info['RiseTime'], abs=5e-3)
        assert r['step']['settling_time'] == pytest.approx(info['SettlingTime'], abs=5e-3)


def test_specifications_and_verdicts_of_the_chosen_design(design_report):
    d = design_report['chosen']
    phi, psi = d['phi'], d['psi']
    assert psi['margins']['crossover'] <= 5 and psi['margins']['phase_margin'] >= 40 and psi['lead']['alpha'] >= 0.1
    assert 2 <= phi['margins']['crossover'] <= 15 and 20 <= phi['margins']['phase_margin'] <= 40
    assert phi['lead']['alpha'] > 0.1 and phi['lead']['K'] <= 30
    assert d['siso_specs_met'] and d['coupled_stable'] and d['nonlinear']['converged']
    assert d['coupled_abscissa'] < -0.5


def test_coupled_poles_match_python_control(design_report):
    """The coupled 2x2 loop on the 6-state plant, built with python-control's MIMO feedback."""
    for which in ('chosen', 'best_siso_margin'):
        d = design_report[which]
        ctrl = ct.append(ct.tf2ss(-lead(d['phi']['lead'])), ct.tf2ss(lead(d['psi']['lead'])))
        cl = ct.feedback(ct.ss(A, B, C, 0) * ctrl, np.eye(2))
        assert np.allclose(cplx(d['coupled_poles']), np.sort_complex(cl.poles()), atol=1e-6)
        assert d['coupled_abscissa'] == pytest.approx(max(cl.poles().real), abs=1e-6)


def test_some_siso_feasible_pairs_are_unstable_when_coupled(design_report):
    assert design_report['pairs_coupled_unstable'] > 0
    assert design_report['g11_nyquist']['stable'] is False
    assert design_report['g11_nyquist']['open_loop_unstable_poles'] == 1


def test_each_loop_says_where_a_reference_step_settles_and_the_prefilter_that_removes_its_error(design_report):
    """T(0), the error and the overshoot over the reference against python-control's dcgain and step."""
    d = design_report['chosen']
    for L, r in zip(loops(design_report, d), (d['phi'], d['psi'])):
        T = ct.feedback(L, 1)
        t0 = ct.dcgain(T)
        s = r['reference_step']
        assert s['dc_gain'] == pytest.approx(t0, rel=1e-9)
        assert s['steady_state_error'] == pytest.approx(1 - t0, rel=1e-9, abs=1e-12)
        assert s['prefilter'] == pytest.approx(1 / t0, rel=1e-9)
        _, y = ct.step_response(T, T=np.arange(0, 20, 2e-3))
        assert s['overshoot_over_reference_percent'] == pytest.approx(max(0.0, (y.max() - 1) * 100), abs=0.1)
        # The prefilter puts the step's end on the reference.
        _, y = ct.step_response(s['prefilter'] * T, T=np.arange(0, 20, 2e-3))
        assert y[-1] == pytest.approx(1.0, abs=1e-6)
    # The shipped phi loop settles 70 % beyond the reference: the report says so, and what removes it.
    assert d['phi']['reference_step']['dc_gain'] == pytest.approx(1.70, abs=0.01)


def test_the_text_report_says_what_met_covers_and_each_loop_s_error_and_the_plots_mark_their_figures(tmp_path):
    import subprocess
    from conftest import HELI
    r = subprocess.run([str(HELI), 'design', '--plots', str(tmp_path)], capture_output=True, text=True, check=True)
    out = r.stdout
    assert ('the SISO specifications of Tasks 6 and 8 (crossover, phase margin, alpha, K; '
            'not the steady-state error) met') in out
    assert ('reference step: T(0) = 1.7014, so a unit reference settles at 1.7014 (steady-state error -70.1 %') in out
    assert 'a prefilter of 1/T(0) = 0.5878 on the reference removes the error' in out
    assert r.stderr == ''  # no progress line off a terminal
    for axis in ['phi', 'psi']:
        magnitude = (tmp_path / f'bode_{axis}_magnitude.svg').read_text()
        phase = (tmp_path / f'bode_{axis}_phase.svg').read_text()
        assert 'crossover ' in magnitude and 'gain margin ' in magnitude, axis
        assert 'phase margin ' in phase and '-180 deg' in phase, axis
    nyquist = (tmp_path / 'nyquist_phi.svg').read_text()
    assert 'the critical point -1' in nyquist and 'arrows: omega rising' in nyquist
    assert nyquist.count('<polygon') >= 5
    steps = (tmp_path / 'steps.svg').read_text()
    assert 'the reference' in steps and '2 % band around the reference' in steps and 'prefilter 1/T(0)' in steps


def test_on_a_terminal_heli_design_shows_what_it_is_doing(tmp_path):
    import os
    import pty
    import subprocess
    from conftest import HELI
    main, child = pty.openpty()
    p = subprocess.Popen([str(HELI), 'design', '--plots', str(tmp_path)],
                         stdout=subprocess.DEVNULL, stderr=child)
    os.close(child)
    seen = b''
    while True:
        try:
            chunk = os.read(main, 4096)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    assert p.wait() == 0
    text = seen.decode()
    assert 'heli design: Task 6: searching the lead on psi ...' in text, text
    assert 'heli design: the most stable pairs on the nonlinear loop ...' in text, text
    assert text.endswith('\r\x1b[K'), repr(text[-40:])
