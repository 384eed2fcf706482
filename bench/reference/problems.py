"""The reference problems, written out in SymPy from their physical description.

Each problem gives its energies and forces as functions of the coordinates q_i(t); the
discontinuous parts (Fortran sign(1, v) friction, the aint(t/P) sawtooth) are written with
a per-segment constant symbol so the integrator can restart on each smooth piece.
"""

from dataclasses import dataclass, field
from typing import Callable, Optional

import sympy as sp

from derive import coordinates, t

R = sp.Rational


@dataclass
class Problem:
    """One reference problem: energies, initial state, print grid and CSV layout."""

    name: str
    coords: list
    params: dict  # name -> float
    build: Callable  # (q, p) -> (T, V, D, Q, extra symbols)
    q0: list
    v0: list
    start: float
    stop: float
    dt: float
    columns: list  # CSV columns after t: coordinate names, NAME' velocities, E, F
    conservative: bool = False
    # ("sign", [coordinate index for each branch symbol]) or ("aint", period) or None
    discontinuity: Optional[tuple] = None
    extra: list = field(default_factory=list)


def _sample1(q, p):
    q1, q2 = q
    d1, d2 = q1.diff(t), q2.diff(t)
    T = R(1, 2) * p["m1"] * d1**2 + R(1, 2) * p["m2"] * d2**2
    V = R(1, 2) * p["k1"] * q1**2 + R(1, 2) * p["k2"] * (q2 - q1) ** 2
    D = R(1, 2) * p["c1"] * d1**2 + R(1, 2) * p["c2"] * (d2 - d1) ** 2
    s1, s2 = sp.symbols("s1 s2", real=True)  # sign(1, q1'), sign(1, q2') on this segment
    Q = [-p["f"] * s1, -p["f"] * s2]
    return T, V, D, Q, [s1, s2]


def _sample2(q, p):
    (q1,) = q
    d1 = q1.diff(t)
    l = p["l"]
    T = R(1, 2) * p["m1"] * (l * d1) ** 2
    V = R(1, 2) * p["k1"] * (R(1, 2) * l * sp.sin(q1)) ** 2 - p["m1"] * p["g"] * l * sp.cos(q1)
    D = R(1, 2) * p["c1"] * (R(1, 2) * l * d1) ** 2
    return T, V, D, [sp.Integer(0)], []


def _chain(q, masses, lengths, g):
    """Planar chain of point masses on massless rods hanging from the origin."""
    x = y = sp.Integer(0)
    T = V = sp.Integer(0)
    for qk, m, l in zip(q, masses, lengths):
        x = x + l * sp.sin(qk)
        y = y - l * sp.cos(qk)
        T = T + R(1, 2) * m * (x.diff(t) ** 2 + y.diff(t) ** 2)
        V = V + m * g * y
    return T, V


def _double_pendulum(q, p):
    T, V = _chain(q, [p["m1"], p["m2"]], [p["l1"], p["l2"]], p["g"])
    return T, V, sp.Integer(0), [sp.Integer(0)] * 2, []


def _pendulum(q, p):
    T, V = _chain(q, [p["m"]], [p["l"]], p["g"])
    return T, V, sp.Integer(0), [sp.Integer(0)], []


def _nlink5(q, p):
    T, V = _chain(q, [p["m"]] * 5, [p["l"]] * 5, p["g"])
    return T, V, sp.Integer(0), [sp.Integer(0)] * 5, []


def _spring_pendulum(q, p):
    r, th = q
    T = R(1, 2) * p["m"] * (r.diff(t) ** 2 + r**2 * th.diff(t) ** 2)
    V = R(1, 2) * p["k"] * (r - p["l0"]) ** 2 - p["m"] * p["g"] * r * sp.cos(th)
    return T, V, sp.Integer(0), [sp.Integer(0)] * 2, []


def _sawtooth(q, p):
    (x,) = q
    d = x.diff(t)
    T = R(1, 2) * p["m"] * d**2
    V = R(1, 2) * p["k"] * x**2
    D = R(1, 2) * p["c"] * d**2
    k = sp.Symbol("kseg", real=True)  # aint(t/P) on this segment
    Q = [p["A"] * (t / p["P"] - k)]
    return T, V, D, Q, [k]


PROBLEMS = [
    Problem(
        "sample1", ["q1", "q2"],
        dict(m1=1.0, m2=1.0, k1=1.0, k2=1.0, c1=0.1, c2=0.1, f=0.01),
        _sample1, [-1.0, 1.0], [1e-5, 1e-5], 0.0, 5.0, 0.1,
        ["q1", "q1'", "q2", "q2'"], discontinuity=("sign", [0, 1]),
    ),
    Problem(
        "sample2", ["q1"],
        dict(m1=1.0, k1=1.0, c1=0.23, l=1.0, g=32.4),
        _sample2, [1.57], [-0.0001], 0.0, 4.0, 0.01, ["q1", "q1'"],
    ),
    Problem(
        "double_pendulum", ["th1", "th2"],
        dict(m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81),
        _double_pendulum, [0.5, 0.3], [0.0, 0.0], 0.0, 10.0, 0.1,
        ["th1", "th1'", "th2", "th2'", "E"], conservative=True,
    ),
    Problem(
        # The minimal-coordinate form of models/cartesian_pendulum.erg.
        "pendulum", ["th"],
        dict(m=1.0, l=1.0, g=9.81),
        _pendulum, [0.5], [0.0], 0.0, 10.0, 0.1,
        ["th", "th'", "E"], conservative=True,
    ),
    Problem(
        "nlink5", ["q1", "q2", "q3", "q4", "q5"],
        dict(m=1.0, l=1.0, g=9.81),
        _nlink5, [0.2] * 5, [0.0] * 5, 0.0, 10.0, 0.1,
        ["q1", "q2", "q3", "q4", "q5"], conservative=True,
    ),
    Problem(
        "spring_pendulum", ["r", "th"],
        dict(m=1.0, k=40.0, l0=1.0, g=9.81),
        _spring_pendulum, [1.1, 0.5], [0.0, 0.0], 0.0, 10.0, 0.05,
        ["r", "th", "E"], conservative=True,
    ),
    Problem(
        "sawtooth", ["x"],
        dict(m=1.0, c=0.2, k=4.0, A=1.0, P=1.5),
        _sawtooth, [0.0], [0.0], 0.0, 15.0, 0.05,
        ["x", "x'", "F"], discontinuity=("aint", 1.5),
    ),
]


def symbols_for(problem: Problem):
    """Coordinates, parameter symbols and the problem's SymPy energies and forces."""
    q = coordinates(problem.coords)
    psyms = {n: sp.Symbol(n, positive=True) for n in problem.params}
    T, V, D, Q, extra = problem.build(q, psyms)
    values = {psyms[n]: v for n, v in problem.params.items()}
    return q, T, V, D, Q, extra, values
