#!/usr/bin/env python3
"""Andrews' squeezing mechanism solved independently of Ergon, as a check of
models/andrews.erg and of the IVP test set's reference values at t = 0.03.

The equations are the test set's (andrews.f: the mass matrix M, the forces ff, the constraint
Jacobian gp and the constraints g, transcribed here); SymPy gives gamma = -(d/dt G) q' from g;
the index-1 form [M G^T; G 0][q''; lambda] = [ff; gamma] is solved with numpy at every
right-hand side and integrated by SciPy's DOP853 at rtol = atol = 1e-13.

    "$PY" bench/reference/andrews.py

prints q and lambda at t = 0.03 and their differences from the test set's values.
"""

import sys

sys.dont_write_bytecode = True

import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

P = dict(m1=.04325, m2=.00365, m3=.02373, m4=.00706, m5=.07050, m6=.00706, m7=.05498,
         xa=-.06934, ya=-.00227, xb=-0.03635, yb=.03273, xc=.014, yc=.072, c0=4530.0,
         i1=2.194e-6, i2=4.410e-7, i3=5.255e-6, i4=5.667e-7, i5=1.169e-5, i6=5.667e-7,
         i7=1.912e-5, d=28e-3, da=115e-4, e=2e-2, ea=1421e-5, rr=7e-3, ra=92e-5, l0=7785e-5,
         ss=35e-3, sa=1874e-5, sb=1043e-5, sc=18e-3, sd=2e-2, ta=2308e-5, tb=916e-5, u=4e-2,
         ua=1228e-5, ub=449e-5, zf=2e-2, zt=4e-2, fa=1421e-5, mom=33e-3)
Q0 = [-0.0617138900142764496358948458001, 0.0, 0.455279819163070380255912382449,
      0.222668390165885884674473185609, 0.487364979543842550225598953530,
      -0.222668390165885884674473185609, 1.23054744454982119249735015568]
REF_Q = [0.1581077119629904e+2, -0.1575637105984298e+2, 0.4082224013073101e-1,
         -0.5347301163226948e+0, 0.5244099658805304e+0, 0.5347301163226948e+0,
         0.1048080741042263e+1]
REF_L = [0.1991753333731910e+3, -0.2975531228015052e+2, 0.2306654119098399e+2,
         0.3145271365475927e+2, 0.2264249232082739e+2, 0.1161740700019673e+2]


def build():
    q = sp.symbols("q1:8")
    qd = sp.symbols("v1:8")
    p = {k: sp.Float(v, 30) for k, v in P.items()}
    be, th, ga, ph, de, om, ep = q
    bep, thp, gap, php, dep, omp, epp = qd
    c, s = sp.cos, sp.sin
    M = sp.zeros(7, 7)
    M[0, 0] = p["m1"]*p["ra"]**2 + p["m2"]*(p["rr"]**2 - 2*p["da"]*p["rr"]*c(th) + p["da"]**2) + p["i1"] + p["i2"]
    M[1, 0] = p["m2"]*(p["da"]**2 - p["da"]*p["rr"]*c(th)) + p["i2"]
    M[1, 1] = p["m2"]*p["da"]**2 + p["i2"]
    M[2, 2] = p["m3"]*(p["sa"]**2 + p["sb"]**2) + p["i3"]
    M[3, 3] = p["m4"]*(p["e"] - p["ea"])**2 + p["i4"]
    M[4, 3] = p["m4"]*((p["e"] - p["ea"])**2 + p["zt"]*(p["e"] - p["ea"])*s(ph)) + p["i4"]
    M[4, 4] = (p["m4"]*(p["zt"]**2 + 2*p["zt"]*(p["e"] - p["ea"])*s(ph) + (p["e"] - p["ea"])**2)
               + p["m5"]*(p["ta"]**2 + p["tb"]**2) + p["i4"] + p["i5"])
    M[5, 5] = p["m6"]*(p["zf"] - p["fa"])**2 + p["i6"]
    M[6, 5] = p["m6"]*((p["zf"] - p["fa"])**2 - p["u"]*(p["zf"] - p["fa"])*s(om)) + p["i6"]
    M[6, 6] = (p["m6"]*((p["zf"] - p["fa"])**2 - 2*p["u"]*(p["zf"] - p["fa"])*s(om) + p["u"]**2)
               + p["m7"]*(p["ua"]**2 + p["ub"]**2) + p["i6"] + p["i7"])
    for i in range(7):
        for j in range(i):
            M[j, i] = M[i, j]
    xd = p["sd"]*c(ga) + p["sc"]*s(ga) + p["xb"]
    yd = p["sd"]*s(ga) - p["sc"]*c(ga) + p["yb"]
    lang = sp.sqrt((xd - p["xc"])**2 + (yd - p["yc"])**2)
    force = -p["c0"]*(lang - p["l0"])/lang
    fx, fy = force*(xd - p["xc"]), force*(yd - p["yc"])
    ff = sp.Matrix([
        p["mom"] - p["m2"]*p["da"]*p["rr"]*thp*(thp + 2*bep)*s(th),
        p["m2"]*p["da"]*p["rr"]*bep**2*s(th),
        fx*(p["sc"]*c(ga) - p["sd"]*s(ga)) + fy*(p["sd"]*c(ga) + p["sc"]*s(ga)),
        p["m4"]*p["zt"]*(p["e"] - p["ea"])*dep**2*c(ph),
        -p["m4"]*p["zt"]*(p["e"] - p["ea"])*php*(php + 2*dep)*c(ph),
        -p["m6"]*p["u"]*(p["zf"] - p["fa"])*epp**2*c(om),
        p["m6"]*p["u"]*(p["zf"] - p["fa"])*omp*(omp + 2*epp)*c(om),
    ])
    xe = p["rr"]*c(be) - p["d"]*c(be + th)
    ye = p["rr"]*s(be) - p["d"]*s(be + th)
    g = sp.Matrix([
        xe - p["ss"]*s(ga) - p["xb"],
        ye + p["ss"]*c(ga) - p["yb"],
        xe - p["e"]*s(ph + de) - p["zt"]*c(de) - p["xa"],
        ye + p["e"]*c(ph + de) - p["zt"]*s(de) - p["ya"],
        xe - p["zf"]*c(om + ep) - p["u"]*s(ep) - p["xa"],
        ye - p["zf"]*s(om + ep) + p["u"]*c(ep) - p["ya"],
    ])
    G = g.jacobian(q)
    v = sp.Matrix(qd)
    gamma = -(G*v).jacobian(q)*v
    args = list(q) + list(qd)
    return (sp.lambdify(args, M, "numpy"), sp.lambdify(args, ff, "numpy"),
            sp.lambdify(args, G, "numpy"), sp.lambdify(args, gamma, "numpy"))


def main():
    fM, ff, fG, fgam = build()

    def accel(y):
        M, f = np.array(fM(*y), float), np.array(ff(*y), float).ravel()
        G, gam = np.array(fG(*y), float), np.array(fgam(*y), float).ravel()
        kkt = np.block([[M, G.T], [G, np.zeros((6, 6))]])
        sol = np.linalg.solve(kkt, np.concatenate([f, gam]))
        return sol[:7], sol[7:]

    def rhs(_t, y):
        return np.concatenate([y[7:], accel(y)[0]])

    y0 = np.array(Q0 + [0.0]*7)
    r = solve_ivp(rhs, (0.0, 0.03), y0, method="DOP853", rtol=1e-13, atol=1e-13)
    y = r.y[:, -1]
    lam = accel(y)[1]
    print(f"DOP853 rtol = atol = 1e-13: {r.nfev} evaluations")
    y, lam = [float(v) for v in y], [float(v) for v in lam]
    for i, (a, b) in enumerate(zip(y[:7], REF_Q)):
        print(f"  q{i+1} = {a!r:24}  test set {b!r:24}  relative difference {(a - b)/abs(b):+.2e}")
    for i, (a, b) in enumerate(zip(lam, REF_L)):
        print(f"  lambda{i+1} = {a!r:24}  test set {b!r:24}  difference / max|lambda| {(a - b)/REF_L[0]:+.2e}")


if __name__ == "__main__":
    main()
