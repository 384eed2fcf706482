"""Piecewise integration of a deck's equations with every switching term frozen per segment.

This generalises segments.py (which knows sample1's friction and the sawtooth's AINT by
hand) to any deck: each `Switch` read from the cards has a mode that is held constant during
a segment, and margins that are >= 0 while that mode is valid. Every margin is a terminal,
falling solve_ivp event. At an event the integration stops, the modes of every term at (or
within 1e-10 of) its switching surface are re-derived, and it restarts from the exact event
state. A mode is re-derived by consistency: a candidate is accepted when the guards, moved
to first order along the motion that candidate itself produces (dG/dt uses the accelerations
computed with the candidate mode), select that same candidate. For a guard that does not
involve a velocity every candidate sees the same motion, so exactly one is consistent. For
Coulomb friction SIGN(1, v) there may be none: the mass sticks, which is reported as `Stuck`
rather than chattered through.
"""

import math

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from deck_reader import t

AT_SURFACE = 1e-10  # a guard this close to its switching surface is decided by its motion
MAX_RESTARTS = 10000


class Stuck(Exception):
    """No mode of a switching term is consistent: static friction holds (sticking)."""


class SwitchError(Exception):
    """The switching logic cannot decide (ambiguous mode, or no progress at an event)."""


def plain_symbols(n):
    """The symbols derive.py lambdifies with: q0.., v0.. (same names, same assumptions)."""
    return sp.symbols(f"q0:{n}", real=True), sp.symbols(f"v0:{n}", real=True)


def to_plain(e, q):
    qs, vs = plain_symbols(len(q))
    rep = {}
    for i, qi in enumerate(q):
        rep[qi.diff(t)] = vs[i]
        rep[qi] = qs[i]
    return sp.sympify(e).xreplace(rep)


class Guards:
    """Compiled guards of one switching term: value and time derivative along the motion."""

    def __init__(self, switch, q, extra):
        n = len(q)
        qs, vs = plain_symbols(n)
        args = [t, *qs, *vs, *extra]
        rows = []
        self.velocity_index = []  # for each guard: index c if it is exactly v_c, else None
        for g in switch.guards:
            gp = to_plain(g, q)
            rows.append([gp, gp.diff(t), *[gp.diff(s) for s in qs], *[gp.diff(s) for s in vs]])
            self.velocity_index.append(vs.index(gp) if gp in vs else None)
        self.n = n
        self.fn = sp.lambdify(args, rows, modules="math", cse=True)
        self.uses_velocity = any(
            to_plain(g, q).free_symbols & set(vs) for g in switch.guards
        )

    def values(self, tt, y, extra):
        return [r[0] for r in self.fn(tt, *y, *extra)]

    def with_rates(self, tt, y, extra, accel):
        """(G, dG/dt) with dG/dt = dG/dt|explicit + dG/dq . v + dG/dv . a."""
        n = self.n
        out = []
        for r in self.fn(tt, *y, *extra):
            rate = r[1] + sum(r[2 + i] * y[n + i] for i in range(n))
            rate += sum(r[2 + n + i] * accel[i] for i in range(n))
            out.append((r[0], rate))
        return out


def _aint_bounds(n):
    """Interval of x where trunc(x) == n: [n, n+1) for n > 0, (-1, 1) for 0, (n-1, n] below."""
    upper = n + 1 if n >= 0 else n
    lower = n if n > 0 else n - 1
    return lower, upper


def margins(kind, mode, g):
    """Values >= 0 while `mode` is valid for guard values g."""
    if kind == "sign":
        return [mode * g[0]]
    if kind == "aint":
        lower, upper = _aint_bounds(mode)
        return [upper - g[0], g[0] - lower]
    sel = g[mode]
    others = [x for j, x in enumerate(g) if j != mode]
    return [sel - x for x in others] if kind == "max" else [x - sel for x in others]


def natural(kind, gr):
    """The mode that guard values and rates [(G, dG/dt)] select just after this instant."""
    if kind == "sign":
        b, db = gr[0]
        if abs(b) > AT_SURFACE:
            return 1 if b > 0 else -1
        return -1 if db < 0 else 1  # Fortran SIGN(1, 0) = +1 when b stays at 0
    if kind == "aint":
        x, dx = gr[0]
        m = round(x)
        if abs(x - m) > AT_SURFACE:
            return math.trunc(x)
        return math.trunc(m + 0.5 * (0 if dx == 0 else math.copysign(1, dx)))
    vals = [v for v, _ in gr]
    best = max(vals) if kind == "max" else min(vals)
    tied = [i for i, v in enumerate(vals) if abs(v - best) <= AT_SURFACE]
    rate = (lambda i: gr[i][1]) if kind == "max" else (lambda i: -gr[i][1])
    return max(tied, key=lambda i: (rate(i), -i))


def natural_by_value(kind, g):
    if kind == "sign":
        return 1 if g[0] >= 0 else -1
    if kind == "aint":
        return math.trunc(g[0])
    pick = max(g) if kind == "max" else min(g)
    return g.index(pick)


class Switched:
    """The deck's equations with its switching terms, and the integration over segments."""

    def __init__(self, deck, eq):
        self.deck = deck
        self.eq = eq
        self.n = eq.n
        self.switches = deck.switches
        self.extra_syms = [s for sw in self.switches for s in sw.symbols]
        self.guards = [Guards(sw, deck.q, self.extra_syms) for sw in self.switches]

    def extra(self, modes):
        return [v for sw, m in zip(self.switches, modes) for v in sw.values(m)]

    def initial_modes(self, tt, y):
        """Modes from the guard values at the start, then settled like at a restart.

        A term's guards hold only the modes of terms inside its arguments, which were read
        (and numbered) before it, so the modes can be found in order.
        """
        default = {"sign": 1, "aint": 0, "max": 0, "min": 0}
        modes = [default[sw.kind] for sw in self.switches]
        for k, (sw, gd) in enumerate(zip(self.switches, self.guards)):
            modes[k] = natural_by_value(sw.kind, gd.values(tt, y, self.extra(modes)))
        modes, _ = self.rederive(tt, y, modes, force=True)
        return modes

    def candidates(self, k, current, g):
        kind = self.switches[k].kind
        if kind == "sign":
            return [1, -1]
        if kind == "aint":
            m = current if current is not None else math.trunc(g[0])
            return sorted({m - 1, m, m + 1, math.trunc(g[0])})
        return list(range(len(g)))

    def consistent(self, k, tt, y, modes):
        """Modes of term k that are consistent with the motion they produce."""
        sw, gd = self.switches[k], self.guards[k]
        g = gd.values(tt, y, self.extra(modes))
        ok = []
        for c in self.candidates(k, modes[k], g):
            trial = list(modes)
            trial[k] = c
            ex = self.extra(trial)
            accel = self.eq.accel(tt, *y, *ex)
            if natural(sw.kind, gd.with_rates(tt, y, ex, accel)) == c:
                ok.append(c)
        return ok

    def rederive(self, tt, y, modes, force=False):
        """New modes for every term at or across its surface; the list of changes."""
        modes = list(modes)
        changes = []
        for k, (sw, gd) in enumerate(zip(self.switches, self.guards)):
            g = gd.values(tt, y, self.extra(modes))
            if not force and min(margins(sw.kind, modes[k], g)) > AT_SURFACE:
                continue
            ok = self.consistent(k, tt, y, modes)
            if not ok:
                if gd.uses_velocity:
                    raise Stuck(f"{sw.text}: no direction of its guard "
                                f"{self.switches[k].guards[0]} is consistent at t={tt!r} "
                                f"(the velocity sticks: static friction holds)")
                raise SwitchError(f"{sw.text}: no consistent mode at t={tt!r}")
            if len(ok) > 1:
                if modes[k] in ok and force:
                    continue
                raise SwitchError(f"{sw.text}: modes {ok} are all consistent at t={tt!r}")
            if ok[0] != modes[k]:
                changes.append((k, modes[k], ok[0]))
                modes[k] = ok[0]
        return modes, changes

    def _events(self, modes):
        ex = self.extra(modes)
        events, owner = [], []
        for k, (sw, gd) in enumerate(zip(self.switches, self.guards)):
            count = len(margins(sw.kind, modes[k], [0.0] * len(sw.guards)))
            for j in range(count):
                def ev(tt, yy, k=k, j=j, gd=gd, kind=sw.kind, m=modes[k]):
                    return margins(kind, m, gd.values(tt, yy, ex))[j]

                ev.terminal = True
                ev.direction = -1
                events.append(ev)
                owner.append(k)
        return events, owner

    def integrate(self, times, t_end, method="DOP853", rtol=1e-12, atol=1e-12):
        """States at `times` (rows t, q..., v...) and the restarts as (t, text) pairs."""
        n = self.n
        deck = self.deck
        y = np.array([*deck.q0, *deck.v0], dtype=float)
        t0 = times[0]
        modes = self.initial_modes(t0, y)
        restarts = []
        rows = []
        idx = 0
        while True:
            ex = self.extra(modes)
            events, owner = self._events(modes)
            teval = times[idx:]

            def rhs(tt, yy, ex=ex):
                return [*yy[n:], *self.eq.accel(tt, *yy, *ex)]

            sol = solve_ivp(rhs, (t0, t_end), y, method=method, t_eval=teval,
                            events=events or None, rtol=rtol, atol=atol)
            if sol.status < 0:
                raise RuntimeError(f"{deck.name}: solve_ivp failed: {sol.message}")
            for k in range(len(sol.t)):
                rows.append([float(sol.t[k]), *map(float, sol.y[:, k])])
            idx += len(sol.t)
            if sol.status != 1 or idx == len(times):
                break  # done, or a switch exactly at the last print time
            fired = [e for e, te in enumerate(sol.t_events) if len(te)]
            e = fired[0]
            t_ev = float(sol.t_events[e][0])
            y = np.array(sol.y_events[e][0], dtype=float)
            k = owner[e]
            vi = self.guards[k].velocity_index
            if self.switches[k].kind == "sign" and vi[0] is not None:
                y[n + vi[0]] = 0.0  # the surface is exactly v = 0
            modes, changes = self.rederive(t_ev, y, modes)
            if not changes:
                raise SwitchError(f"{deck.name}: event of {self.switches[k].text} at "
                                  f"t={t_ev!r} changes no mode")
            for kk, old, new in changes:
                restarts.append((t_ev, f"{self.switches[kk].text}: mode {old} -> {new}"))
            if len(restarts) > MAX_RESTARTS:
                raise SwitchError(f"{deck.name}: more than {MAX_RESTARTS} restarts")
            t0 = t_ev
        if len(rows) != len(times):
            raise RuntimeError(f"{deck.name}: got {len(rows)} rows for {len(times)} times")
        return np.array(rows), restarts
