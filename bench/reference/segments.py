"""Piecewise integration with SciPy: restart exactly at every discontinuity.

A high-order integrator ground through a jump in the right-hand side loses its order and
its error estimate, so the reference stops at each jump and restarts from the exact state
with the new branch: terminal velocity events for sign(1, v) friction, and the multiples
of P for aint(t/P).
"""

import math
import sys

import numpy as np
from scipy.integrate import solve_ivp


def print_times(start: float, stop: float, dt: float) -> list:
    """start + k*dt for k = 0..N, N the rounded number of intervals (stop inclusive)."""
    n = int(round((stop - start) / dt))
    return [start + k * dt for k in range(n + 1)]


def _rhs(eq, extra):
    n = eq.n

    def f(tt, y):
        return [*y[n:], *eq.accel(tt, *y, *extra)]

    return f


def _branch_after(eq, tt, y, extra, j, c):
    """The sign of v_c (branch j) just after it passes through zero, or None if the mass sticks.

    A branch s is consistent when the acceleration it produces has the same sign s; friction
    makes at most one of the two consistent. Neither consistent means static friction holds.
    """
    choices = []
    for s in (1.0, -1.0):
        trial = list(extra)
        trial[j] = s
        a = eq.accel(tt, *y, *trial)[c]
        if a * s > 0:
            choices.append(s)
    return choices[0] if len(choices) == 1 else None


def integrate(eq, problem, times, method="DOP853", rtol=1e-12, atol=1e-12):
    """States at `times` (rows t, q..., v...), and the restarts as (t, what) pairs."""
    n = eq.n
    y = np.array([*problem.q0, *problem.v0], dtype=float)
    t0 = times[0]
    t_end = max(problem.stop, times[-1])
    kind = problem.discontinuity[0] if problem.discontinuity else None

    if kind == "sign":
        coord_of = problem.discontinuity[1]
        # Fortran SIGN(1, v): +1 when v >= 0.
        extra = [1.0 if y[n + c] >= 0 else -1.0 for c in coord_of]
    elif kind == "aint":
        period = problem.discontinuity[1]
        extra = [float(math.trunc(t0 / period))]
    else:
        extra = []

    rows = []
    idx = 0
    restarts = []
    while True:
        if kind == "aint":
            seg_end = min((extra[0] + 1.0) * period, t_end)
        else:
            seg_end = t_end
        last = seg_end >= t_end
        # print times that belong to this segment; the end state is needed to restart
        teval = [tt for tt in times[idx:] if tt < seg_end or (last and tt <= seg_end)]
        want = len(teval)
        if not teval or teval[-1] < seg_end:
            teval.append(seg_end)

        events = None
        if kind == "sign":
            events = []
            for j, c in enumerate(coord_of):
                # s_j * v_c falls through zero when the velocity leaves its branch; at a
                # restart it is exactly 0 and rising, which a falling event does not see.
                def g(tt, yy, j=j, c=c):
                    return extra[j] * yy[n + c]

                g.terminal = True
                g.direction = -1
                events.append(g)

        sol = solve_ivp(
            _rhs(eq, list(extra)), (t0, seg_end), y, method=method, t_eval=teval,
            events=events, rtol=rtol, atol=atol, dense_output=False,
        )
        if sol.status < 0:
            raise RuntimeError(f"{problem.name}: solve_ivp failed: {sol.message}")
        got = min(len(sol.t), want)
        for k in range(got):
            rows.append([float(sol.t[k]), *map(float, sol.y[:, k])])
        idx += got

        if sol.status == 1:
            hit = [j for j, te in enumerate(sol.t_events) if len(te)]
            j = hit[0]
            t0 = float(sol.t_events[j][0])
            y = np.array(sol.y_events[j][0], dtype=float)
            c = coord_of[j]
            y[n + c] = 0.0
            s = _branch_after(eq, t0, y, extra, j, c)
            if s is None:
                print(f"WARNING {problem.name}: coordinate {c + 1} sticks at t={t0!r}",
                      file=sys.stderr)
                s = -extra[j]
            extra[j] = s
            restarts.append((t0, f"v{c + 1} = 0, sign now {s:+.0f}"))
            continue
        if last:
            break
        t0 = seg_end
        y = np.array(sol.y[:, -1], dtype=float)
        extra[0] += 1.0
        restarts.append((t0, f"aint(t/P) now {extra[0]:.0f}"))

    if len(rows) != len(times):
        raise RuntimeError(f"{problem.name}: got {len(rows)} rows for {len(times)} times")
    return np.array(rows), restarts
