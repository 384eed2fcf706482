#!/usr/bin/env python3
"""Write independent reference solutions of the card decks (tests/reference/decks/NAME.csv).

For every tests/decks/*.deck: deck_reader.py reads the cards (its own reader, not Ergon's),
derive.py forms Lagrange's equations with SymPy and solves the mass matrix symbolically,
switching.py integrates with SciPy's DOP853 at rtol = atol = 1e-12, restarting exactly at
every switch of SIGN, ABS, AINT, MOD, AMAX1 and AMIN1. The CSV header is the deck's print
list; one row per print time T0 + k*DT; values written with repr().

    bench/.venv/bin/python bench/reference/decks.py [--out DIR] [--only NAME ...] [--check]

--check also reruns every deck at tighter tolerances (and with Radau) and prints how far
the 1e-12 solution is from each. A deck whose friction sticks, or that the reader rejects,
is reported and gets no CSV; the exit status is then 1.
"""

import sys

# No __pycache__ beside the scripts: the repository's .gitignore does not cover it.
sys.dont_write_bytecode = True

import argparse  # noqa: E402
import csv  # noqa: E402
import glob  # noqa: E402
import os  # noqa: E402

import numpy as np  # noqa: E402

from deck_reader import COORD, VELOCITY, DeckError, read_deck  # noqa: E402
from derive import cross_check, derive  # noqa: E402
from switching import Stuck, SwitchError, Switched  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RTOL = ATOL = 1e-12
CHECKS = [("DOP853", 1e-13), ("DOP853", 2.5e-14), ("Radau", 1e-13)]


def print_times(deck):
    """T0 + k*DT for k = 0..N, N = (T1 - T0)/DT, which must be a whole number."""
    t0, t1, dt = deck.run["T0"], deck.run["T1"], deck.run["DT"]
    n = int(round((t1 - t0) / dt))
    if n < 1 or abs(n * dt - (t1 - t0)) > 1e-9 * max(1.0, abs(t1)):
        raise DeckError(0, f"T1 - T0 = {t1 - t0!r} is not a whole number of DT = {dt!r}")
    return [t0 + k * dt for k in range(n + 1)]


def columns(deck, rows):
    n = len(deck.coords)
    out = []
    for item in deck.print_list:
        if item == "T":
            out.append(rows[:, 0])
            continue
        m = COORD.match(item)
        if m:
            out.append(rows[:, 1 + deck.coords.index(item)])
            continue
        m = VELOCITY.match(item)
        out.append(rows[:, 1 + n + deck.coords.index("Q" + m.group(1))])
    return np.column_stack(out)


def write_csv(path, deck, table):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(deck.print_list)
        for row in table:
            w.writerow([repr(float(v)) for v in row])


def solve(path, name):
    deck = read_deck(path, name)
    q, T, V, D, Q = deck.q, deck.T, deck.V, deck.D, deck.forces
    sw0 = [s for sw in deck.switches for s in sw.symbols]
    eq = derive(q, T, V, D, Q, {}, sw0)
    system = Switched(deck, eq)
    times = print_times(deck)
    return deck, eq, system, times


def report(deck, eq, system, times, rows, restarts):
    y0 = [*deck.q0, *deck.v0]
    modes = system.initial_modes(times[0], np.array(y0))
    gap = cross_check(eq, times[0], y0, system.extra(modes))
    print(f"  {deck.system.lower()} system, coordinates {', '.join(deck.coords)}; "
          f"symbolic vs numeric solve of M q'' = -h at T0: {gap:.2e}")
    for sw in deck.switches:
        guards = ", ".join(str(g) for g in sw.guards)
        print(f"  switching term {sw.text} ({sw.kind}), guard {guards}")
    print(f"  rows {len(rows)}, restarts {len(restarts)}")
    for tt, what in restarts:
        print(f"    t = {tt!r}: {what}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--decks", default=os.path.join(ROOT, "tests", "decks"))
    ap.add_argument("--out", default=os.path.join(ROOT, "tests", "reference", "decks"))
    ap.add_argument("--check", action="store_true", help="compare with tighter tolerances")
    ap.add_argument("--only", nargs="*", help="deck names (default: all)")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    failed = []
    for path in sorted(glob.glob(os.path.join(args.decks, "*.deck"))):
        name = os.path.splitext(os.path.basename(path))[0]
        if args.only and name not in args.only:
            continue
        print(f"{name}:")
        try:
            deck, eq, system, times = solve(path, name)
            t_end = max(deck.run["T1"], times[-1])
            rows, restarts = system.integrate(times, t_end, rtol=RTOL, atol=ATOL)
        except (DeckError, Stuck, SwitchError) as e:
            print(f"  NO REFERENCE: {type(e).__name__}: {e}")
            failed.append(name)
            sys.stdout.flush()
            continue
        report(deck, eq, system, times, rows, restarts)
        out = os.path.join(args.out, f"{name}.csv")
        write_csv(out, deck, columns(deck, rows))
        print(f"  wrote {os.path.relpath(out)}")

        if args.check:
            for method, tol in CHECKS:
                tight, more = system.integrate(times, t_end, method=method, rtol=tol,
                                               atol=tol)
                diff = np.max(np.abs(tight[:, 1:] - rows[:, 1:]))
                print(f"  check {method} rtol=atol={tol:g}: max |state - reference| = "
                      f"{diff:.3e} ({len(more)} restarts)")
        sys.stdout.flush()
    if failed:
        print(f"no reference for: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
