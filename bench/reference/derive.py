"""Lagrange's equations from energy expressions, solved for the accelerations with SymPy.

This is the independent half of the check on Ergon: the energies are written here in SymPy,
the equations d/dt(dL/dq') - dL/dq + dD/dq' = Q are formed by SymPy's own differentiation,
and the accelerations come from an LU solve of the symbolic mass matrix. Nothing here reads
Ergon's files or shares its algebra.
"""

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import sympy as sp

t = sp.Symbol("t", real=True)


def coordinates(names: Sequence[str]) -> list:
    """The generalized coordinates as functions of time, so that d/dt is SymPy's own."""
    return [sp.Function(n, real=True)(t) for n in names]


@dataclass
class Equations:
    """Numeric callables for one mechanical system.

    `args` order for every callable: t, q_1..q_n, q'_1..q'_n, then `extra` values (branch
    signs, sawtooth index) that are constant within one integration segment.
    """

    n: int
    accel: Callable  # -> list of q''
    mass: Callable  # -> n x n mass matrix, for the cross-check of the symbolic solve
    bias: Callable  # -> h with M q'' + h = 0
    energy: Callable  # -> T + V
    forces: Callable  # -> generalized forces Q
    mass_symbolic: sp.Matrix


def derive(q, T, V, D, Q, params: dict, extra: Sequence[sp.Symbol] = ()) -> Equations:
    """Form Lagrange's equations for coordinates `q` (functions of t) and lambdify them.

    `params` maps SymPy symbols to float values; they are substituted as exact doubles
    before lambdifying so that no decimal rounding of a printed constant sneaks in.
    """
    n = len(q)
    qd = [qi.diff(t) for qi in q]
    L = T - V
    eoms = [
        sp.diff(L.diff(qd[i]), t) - L.diff(q[i]) + D.diff(qd[i]) - Q[i] for i in range(n)
    ]

    qs = sp.symbols(f"q0:{n}", real=True)
    vs = sp.symbols(f"v0:{n}", real=True)
    acc = sp.symbols(f"a0:{n}", real=True)
    # xreplace matches whole nodes before their arguments, so q''(t) and q'(t) are
    # replaced before the bare q(t) inside them.
    plain = {}
    for i in range(n):
        plain[q[i].diff(t, 2)] = acc[i]
        plain[qd[i]] = vs[i]
        plain[q[i]] = qs[i]

    def to_plain(e):
        e = sp.sympify(e).xreplace(plain)
        return e.xreplace({s: sp.Float(v, precision=53) for s, v in params.items()})

    eom = sp.Matrix([to_plain(e) for e in eoms])
    M = eom.jacobian(acc)
    if any(a in M.free_symbols for a in acc):
        raise ValueError("equations are not linear in the accelerations")
    h = eom.xreplace({a: 0 for a in acc})
    sol = M.LUsolve(-h)

    args = [t, *qs, *vs, *extra]
    accel = sp.lambdify(args, list(sol), modules="math", cse=True)
    mass = sp.lambdify(args, M, modules="numpy", cse=True)
    bias = sp.lambdify(args, list(h), modules="numpy", cse=True)
    energy = sp.lambdify(args, to_plain(T + V), modules="math", cse=True)
    forces = sp.lambdify(args, [to_plain(Qi) for Qi in Q], modules="math", cse=True)
    return Equations(n, accel, mass, bias, energy, forces, M)


def cross_check(eq: Equations, t0: float, y0, extra) -> float:
    """Largest gap between the symbolic solve and a numeric LAPACK solve at one state."""
    args = (t0, *y0, *extra)
    a_sym = np.array(eq.accel(*args), dtype=float)
    M = np.array(eq.mass(*args), dtype=float).reshape(eq.n, eq.n)
    h = np.array(eq.bias(*args), dtype=float)
    a_num = np.linalg.solve(M, -h)
    return float(np.max(np.abs(a_sym - a_num)))
