"""An independent implementation of the lab manual's plant, for the tests.

Equations (1.1)-(1.10) and the equilibrium (2.1), written again from the manual with
Helipar.m's values, integrated by scipy's solve_ivp at tight tolerance. The mechanical stops
follow the semantics documented in HeliPlant's documentation: an inelastic contact, then rest
while the axis torque pushes into the stop, release when it turns away; each is a terminal
event of solve_ivp.
"""

from math import sin, cos, pi

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

HELIPAR = dict(
    r_V=0.0298, r_H=0.0157, r_G=0.0953, r_R=0.1995, r_S=0.1743, m_G=1.19, g=9.81,
    theta_R=4.8e-4, c_muR=1e-5, k_MR=1e-6, c_MR=0.028, c_GR=0.028, R_R=0.9, i_max=10.0, u_max_phi=16.0,
    theta_S=3.2e-5, c_muS=1e-5, k_MS=1e-7, c_MS=0.0091, c_GS=0.0091, R_S=1.2, u_max_psi=8.0,
    theta_H=0.027, c_muH=5e-3, k_FR=2.4e-5, phi_maxH=60 * pi / 180, phi_minH=-60 * pi / 180,
    theta_V1=0.027, theta_V2=2.0e-4, theta_zyl=1e-5, c_muV=5e-2, k_FS=2.7e-6,
    phi_maxV=170 * pi / 180, phi_minV=-170 * pi / 180, k_messH=3.29, k_messV=3.36,
)

W_R, PHI_H, W_H, W_S, PHI_V, W_V = range(6)


def sat(x, u_max):
    """(1.10)"""
    return max(-u_max, min(u_max, x))


def brackets(p, x, UR, US):
    """The torque sums of (1.3) and (1.6) and Theta_V of (1.7), for saturated voltages."""
    wR, ph, wH, wS, _, wV = x
    lam = p['r_H'] * cos(ph) + p['r_V'] * sin(ph)
    mu = p['r_V'] * cos(ph) - p['r_H'] * sin(ph)
    MH = (-p['k_FR'] * np.sign(wR) * wR ** 2 * p['r_R'] + p['c_MS'] / p['R_S'] * US - p['c_MS'] * p['c_GS'] / p['R_S'] * wS
          + p['m_G'] * p['g'] * lam - p['c_muH'] * wH - p['m_G'] * wV ** 2 * lam * mu + wR * wV * p['theta_R'] * sin(ph))
    MV = (p['k_FS'] * np.sign(wS) * wS ** 2 * (p['r_S'] * cos(ph) - p['r_V'] * sin(ph))
          - p['c_MR'] / p['R_R'] * UR * cos(ph) + p['c_MR'] * p['c_GR'] / p['R_R'] * wR * cos(ph)
          - p['c_muV'] * wV + wH * wR * p['theta_R'] * sin(ph) + 2 * p['m_G'] * wV * wH * lam * mu)
    thV = p['theta_zyl'] + p['theta_V1'] * cos(ph) ** 2 + p['theta_V2'] * sin(ph) ** 2 + p['m_G'] * lam ** 2
    return MH, MV, thV


def rhs(p, x, UR, US, contact=(0, 0)):
    """(1.1)-(1.7); `contact` per axis: 0 free, +1 resting on the upper, -1 on the lower stop."""
    wR, _, wH, wS, _, wV = x
    dwR = (p['c_MR'] / p['R_R'] * UR - p['c_MR'] * p['c_GR'] / p['R_R'] * wR
           - p['k_MR'] * np.sign(wR) * wR ** 2 - p['c_muR'] * wR) / p['theta_R']
    dwS = (p['c_MS'] / p['R_S'] * US - p['c_MS'] * p['c_GS'] / p['R_S'] * wS
           - p['k_MS'] * np.sign(wS) * wS ** 2 - p['c_muS'] * wS) / p['theta_S']
    MH, MV, thV = brackets(p, x, UR, US)
    d = [dwR, wH, MH / p['theta_H'], dwS, wV, MV / thV]
    if contact[0]:
        d[PHI_H] = d[W_H] = 0.0
    if contact[1]:
        d[PHI_V] = d[W_V] = 0.0
    return d


def equilibrium(p=HELIPAR):
    """(2.1) solved by scipy: U_R, U_S, omega_R, omega_S."""
    def f(z):
        UR, US, wR, wS = z
        kR, kS = p['c_MR'] / p['R_R'], p['c_MS'] / p['R_S']
        return [kR * UR - kR * p['c_GR'] * wR - p['k_MR'] * wR ** 2 - p['c_muR'] * wR,
                -p['k_FR'] * wR ** 2 * p['r_R'] + kS * US - kS * p['c_GS'] * wS + p['m_G'] * p['g'] * p['r_H'],
                kS * US - kS * p['c_GS'] * wS - p['k_MS'] * wS ** 2 - p['c_muS'] * wS,
                p['k_FS'] * wS ** 2 * p['r_S'] - kR * UR + kR * p['c_GR'] * wR]
    return fsolve(f, [7.0, 4.0, 200.0, 300.0], xtol=1e-14)


def linear_model(p=HELIPAR):
    """A, B, C of section 2.1, as Helipar.m builds them."""
    _, _, wR, wS = equilibrium(p)
    a11 = -p['c_MR'] * p['c_GR'] / p['R_R'] - 2 * p['k_MR'] * wR - p['c_muR']
    a31 = -2 * p['k_FR'] * p['r_R'] * wR
    a32 = p['m_G'] * p['g'] * p['r_V']
    a34 = -p['c_MS'] * p['c_GS'] / p['R_S']
    a44 = -p['c_MS'] * p['c_GS'] / p['R_S'] - 2 * p['k_MS'] * wS - p['c_muS']
    a61 = p['c_MR'] * p['c_GR'] / p['R_R']
    a62 = -p['k_FS'] * wS ** 2 * p['r_V']
    a64 = 2 * p['k_FS'] * p['r_S'] * wS
    A0 = np.array([[a11, 0, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [a31, a32, -p['c_muH'], a34, 0, 0],
                   [0, 0, 0, a44, 0, 0], [0, 0, 0, 0, 0, 1], [a61, a62, 0, a64, 0, -p['c_muV']]])
    B0 = np.array([[p['c_MR'] / p['R_R'], 0], [0, 0], [0, p['c_MS'] / p['R_S']], [0, p['c_MS'] / p['R_S']], [0, 0],
                   [-p['c_MR'] / p['R_R'], 0]])
    theta = np.diag([p['theta_R'], 1, p['theta_H'], p['theta_S'], 1, p['theta_zyl'] + p['theta_V1'] + p['m_G'] * p['r_H'] ** 2])
    C = np.zeros((2, 6))
    C[0, PHI_H], C[1, PHI_V] = p['k_messH'], p['k_messV']
    return np.linalg.solve(theta, A0), np.linalg.solve(theta, B0), C


class Trajectory:
    """Piecewise dense solution of a hybrid simulation, with its contact and release times."""

    def __init__(self):
        self.pieces = []  # (t0, t1, dense solution)
        self.events = []  # (time, text)

    def __call__(self, t):
        for t0, t1, sol in self.pieces:
            if t0 <= t <= t1:
                return sol(t)
        raise ValueError(f"t = {t} outside the simulation")


def simulate(schedule, x0, t_end, p=HELIPAR, stops=True, rtol=1e-10, atol=1e-12):
    """Integrates the plant for a piecewise-constant input `schedule` [(t_from, U_R, U_S), ...]."""
    traj = Trajectory()
    x = np.array(x0, dtype=float)
    contact = [0, 0]
    limits = [(p['phi_minH'], p['phi_maxH'], PHI_H, W_H), (p['phi_minV'], p['phi_maxV'], PHI_V, W_V)]
    bounds = [s[0] for s in schedule[1:]] + [t_end]
    for (t_from, UR, US), t_to in zip(schedule, bounds):
        UR, US = sat(UR, p['u_max_phi']), sat(US, p['u_max_psi'])
        t = t_from
        while t < t_to:
            events = []
            if stops:
                for a, (lo, hi, iphi, _) in enumerate(limits):
                    if contact[a] == 0:
                        e_hi = lambda t, y, hi=hi, iphi=iphi: y[iphi] - hi
                        e_lo = lambda t, y, lo=lo, iphi=iphi: lo - y[iphi]
                        for e in (e_hi, e_lo):
                            e.terminal, e.direction = True, 1
                            events.append((a, e))
                    else:
                        side = contact[a]
                        e = lambda t, y, a=a, side=side: side * brackets(p, y, UR, US)[a]
                        e.terminal, e.direction = True, -1
                        events.append((a, e))
            c = tuple(contact)
            sol = solve_ivp(lambda t, y: rhs(p, y, UR, US, c), (t, t_to), x, method='DOP853', rtol=rtol, atol=atol,
                            dense_output=True, events=[e for _, e in events] or None)
            traj.pieces.append((t, sol.t[-1], sol.sol))
            x, t = sol.y[:, -1].copy(), sol.t[-1]
            if sol.status == 1:  # an event ended the piece
                k = next(i for i, te in enumerate(sol.t_events) if len(te))
                a, _ = events[k]
                lo, hi, iphi, iw = limits[a]
                if contact[a] == 0:
                    side = 1 if x[iphi] > 0.5 * (lo + hi) else -1
                    x[iphi], x[iw] = (hi if side > 0 else lo), 0.0
                    if side * brackets(p, x, UR, US)[a] > 0:
                        contact[a] = side
                    traj.events.append((t, f"axis {a} contact"))
                else:
                    contact[a] = 0
                    traj.events.append((t, f"axis {a} release"))
    return traj
