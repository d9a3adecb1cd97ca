"""Baseline: a plain CasADi Opti Hermite-Simpson script of Betts' shuttle reentry (100 intervals).

Written the straightforward way (MX variables scaled like the project's, the dynamics as one CasADi
Function called at each
point, constraints added in Python loops, as in CasADi's own examples), as the reference the
project's transcription is compared with (bench/bench_ocp.py).  Inlining the dynamics as MX
expressions instead makes it ~7 s here, and expand=True on that ~12 s.  Returns theta(tf)
[deg], tf [s] and the wall time of opti.solve() (which builds and solves the NLP).
"""
import time

import casadi as ca
import numpy as np


def solve(N=100):
    D = np.pi / 180
    opti = ca.Opti()
    scale = ca.DM([1e5, 1, 1, 1e4, 1, 1])
    Xs = opti.variable(6, 2 * N + 1)      # scaled h, phi, theta, v, gamma, psi at nodes and midpoints
    X = ca.repmat(scale, 1, 2 * N + 1) * Xs
    U = opti.variable(2, 2 * N + 1)       # alpha, beta
    tfs = opti.variable()                 # final time / 1000 s
    tf = 1000 * tfs
    Re, mu, m, S = 20902900.0, 0.14076539e17, 203000.0 / 32.174, 2690.0

    def dynamics(x, u):
        h, phi, th, v, gam, psi = (x[i] for i in range(6))
        a, bank = u[0] * 180 / np.pi, u[1]
        rho = 0.002378 * ca.exp(-h / 23800)
        q = 0.5 * rho * v ** 2
        L = q * S * (-0.20704 + 0.029244 * a)
        Dr = q * S * (0.07854 - 0.61592e-2 * a + 0.621408e-3 * a ** 2)
        r = Re + h
        g = mu / r ** 2
        return ca.vertcat(v * ca.sin(gam), v / r * ca.cos(gam) * ca.sin(psi) / ca.cos(th),
                          v / r * ca.cos(gam) * ca.cos(psi), -Dr / m - g * ca.sin(gam),
                          L / (m * v) * ca.cos(bank) + ca.cos(gam) * (v / r - g / v),
                          L * ca.sin(bank) / (m * v * ca.cos(gam))
                          + v / (r * ca.cos(th)) * ca.cos(gam) * ca.sin(psi) * ca.sin(th))

    xs, us = ca.SX.sym("x", 6), ca.SX.sym("u", 2)
    f = ca.Function("f", [xs, us], [dynamics(xs, us)])   # the dynamics as one Function, called per point
    h = tf / N
    for k in range(N):
        xk, xm, xk1 = X[:, 2 * k], X[:, 2 * k + 1], X[:, 2 * k + 2]
        fk, fm, fk1 = f(xk, U[:, 2 * k]), f(xm, U[:, 2 * k + 1]), f(xk1, U[:, 2 * k + 2])
        opti.subject_to((xm - (xk + xk1) / 2 - h / 8 * (fk - fk1)) / scale == 0)
        opti.subject_to((xk1 - xk - h / 6 * (fk + 4 * fm + fk1)) / scale == 0)
    opti.subject_to(X[:, 0] == ca.DM([260000, 0, 0, 25600, -1 * D, 90 * D]))
    opti.subject_to(X[0, -1] == 80000)
    opti.subject_to(X[3, -1] == 2500)
    opti.subject_to(X[4, -1] == -5 * D)
    opti.subject_to(opti.bounded(-90 * D, U[0, :], 90 * D))
    opti.subject_to(opti.bounded(-89 * D, U[1, :], 1 * D))
    opti.subject_to(opti.bounded(0.5, tfs, 4.0))
    opti.subject_to(X[3, :] >= 1)
    opti.minimize(-X[2, -1])
    s = np.linspace(0, 1, 2 * N + 1)
    opti.set_initial(Xs[0, :], (260000 + (80000 - 260000) * s) / 1e5)
    opti.set_initial(Xs[1, :], 75 * D * s)
    opti.set_initial(Xs[2, :], 25 * D * s)
    opti.set_initial(Xs[3, :], (25600 + (2500 - 25600) * s) / 1e4)
    opti.set_initial(Xs[4, :], -1 * D + (-5 * D + 1 * D) * s)
    opti.set_initial(Xs[5, :], 90 * D + (10 * D - 90 * D) * s)
    opti.set_initial(U[0, :], 17.4 * D)
    opti.set_initial(U[1, :], -75 * D + 75 * D * s)
    opti.set_initial(tfs, 2.0)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-8, "mu_strategy": "adaptive"})
    t0 = time.perf_counter()
    sol = opti.solve()
    wall = time.perf_counter() - t0
    return float(sol.value(X[2, -1])) * 180 / np.pi, float(sol.value(tf)), wall


if __name__ == "__main__":
    print(solve())
