#!/usr/bin/env python3
"""Write the independent reference solutions (tests/reference/NAME.csv) Ergon is tested against.

SymPy derives Lagrange's equations from energies written out here (problems.py), SciPy's
DOP853 integrates them at rtol = atol = 1e-12, restarting exactly at every discontinuity
(segments.py). Values are written with repr(), which round-trips every double exactly.

    bench/.venv/bin/python bench/reference/make_reference.py [--out DIR] [--check]

--check also reruns every problem at tighter tolerances (and with Radau) and prints how far
the 1e-12 solution is from each; it writes nothing extra.
"""

import sys

# No __pycache__ beside the scripts: the repository's .gitignore does not cover it.
sys.dont_write_bytecode = True

import argparse  # noqa: E402
import csv  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402

import numpy as np  # noqa: E402

from derive import cross_check, derive  # noqa: E402
from problems import PROBLEMS, symbols_for  # noqa: E402
from segments import integrate, print_times  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RTOL = ATOL = 1e-12
CHECKS = [("DOP853", 1e-13), ("DOP853", 2.5e-14), ("Radau", 1e-13)]


def _extra_at(problem, tt, state, n):
    """The per-segment constants as they hold at a print time (for derived columns)."""
    if not problem.discontinuity:
        return []
    kind, spec = problem.discontinuity
    if kind == "aint":
        return [float(math.trunc(tt / spec))]
    return [1.0 if state[n + c] >= 0 else -1.0 for c in spec]


def columns(problem, eq, rows):
    """CSV table (list of lists of floats) in the problem's column order."""
    n = eq.n
    index = {name: i for i, name in enumerate(problem.coords)}
    table = []
    for row in rows:
        tt, state = row[0], row[1:]
        extra = _extra_at(problem, tt, state, n)
        out = [tt]
        for col in problem.columns:
            if col in index:
                out.append(state[index[col]])
            elif col.endswith("'") and col[:-1] in index:
                out.append(state[n + index[col[:-1]]])
            elif col == "E":
                out.append(float(eq.energy(tt, *state, *extra)))
            elif col == "F":
                out.append(float(eq.forces(tt, *state, *extra)[0]))
            else:
                raise KeyError(f"{problem.name}: unknown column {col}")
        table.append(out)
    return table


def write_csv(path, problem, table):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["t", *problem.columns])
        for row in table:
            w.writerow([repr(float(v)) for v in row])


def report(problem, eq, rows, restarts):
    print(f"  rows {len(rows)}, restarts {len(restarts)}")
    for tt, what in restarts:
        print(f"    t = {tt!r}: {what}")
    if problem.conservative:
        energies = [float(eq.energy(r[0], *r[1:])) for r in rows]
        drift = max(abs(e - energies[0]) for e in energies)
        print(f"  energy E(0) = {energies[0]!r}, max |E(t)-E(0)| = {drift:.3e}")
    for i, name in enumerate(problem.coords):
        q = rows[:, 1 + i]
        first, last = q[: len(q) // 5], q[-(len(q) // 5):]
        print(f"  {name}: range [{q.min():+.4f}, {q.max():+.4f}], "
              f"amplitude first fifth {np.ptp(first):.4f}, last fifth {np.ptp(last):.4f}")



def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "tests", "reference"))
    ap.add_argument("--check", action="store_true", help="compare with tighter tolerances")
    ap.add_argument("--only", nargs="*", help="problem names (default: all)")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    for problem in PROBLEMS:
        if args.only and problem.name not in args.only:
            continue
        print(f"{problem.name}:")
        q, T, V, D, Q, extra, values = symbols_for(problem)
        eq = derive(q, T, V, D, Q, values, extra)
        times = print_times(problem.start, problem.stop, problem.dt)
        y0 = [*problem.q0, *problem.v0]
        gap = cross_check(eq, times[0], y0, _extra_at(problem, times[0], y0, eq.n))
        print(f"  symbolic vs numeric solve of M q'' = -h at t0: {gap:.2e}")
        rows, restarts = integrate(eq, problem, times, rtol=RTOL, atol=ATOL)
        report(problem, eq, rows, restarts)
        table = columns(problem, eq, rows)
        path = os.path.join(args.out, f"{problem.name}.csv")
        write_csv(path, problem, table)
        print(f"  wrote {os.path.relpath(path)}")

        if args.check:
            for method, tol in CHECKS:
                tight, _ = integrate(eq, problem, times, method=method, rtol=tol, atol=tol)
                diff = np.max(np.abs(tight[:, 1:] - rows[:, 1:]))
                print(f"  check {method} rtol=atol={tol:g}: max |state - reference| = "
                      f"{diff:.3e}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
