"""Correctness checks before ratios, and the floors of issue 6.

Every ratio in the report is peer time / Ergon time of the same phase at the same n, and is
given only when the pair's check passed: the equations of both tools equal at random states
(relative 1e-9), or the final states of the simulation within AGREE_FACTOR·rtol of each other.
"""

import glob
import json
import os

import numpy as np

EQ_TOL = 1e-9
# The final state after 10 s is not the local tolerance: the global error of a method run at
# rtol grows over the run. Two tools are said to agree when their final states differ by at
# most this many rtol (max-norm); each tool's distance from a tight reference (Ergon dop853 at
# rtol 1e-13) is reported beside it.
AGREE_FACTOR = 1000.0

FLOOR_DERIVE_COMPILE_N20 = 0.100
FLOOR_SYMPY_N10 = 500.0
FLOOR_RHS = 1.3
FLOOR_SIM = 100.0

SIM_PAIRS = [
    # (peer, peer method, Ergon method): the same formulas where the peer has them.
    ("sympy", "DOP853", "dop853"),
    ("sympy", "RK45", "dopri5"),
    ("casadi", "CVODES", "dop853"),
    ("casadi", "CVODES", "dopri5"),
]
PEER_NAMES = {"sympy": "SymPy + SciPy", "casadi": "CasADi"}


def equations_diff(ergon_evals, peer_evals):
    """Largest relative difference of M and f over the states (None if not comparable)."""
    if not peer_evals or len(peer_evals) != len(ergon_evals):
        return None
    worst = 0.0
    for e, p in zip(ergon_evals, peer_evals):
        for key in ("mass", "f"):
            a = np.asarray(e[key], dtype=float)
            b = np.asarray(p[key], dtype=float)
            if a.shape != b.shape:
                return float("inf")
            worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a)))))
    return worst


def ratio(peer_s, ergon_s):
    if peer_s is None or ergon_s is None or ergon_s <= 0:
        return None
    return peer_s / ergon_s


def skip_reason(peer, phase_present):
    if "skipped" in peer:
        return peer["skipped"]
    if not phase_present:
        if not peer.get("finished", False) and not peer.get("stderr"):
            return "skipped: > limit"
        if peer.get("stderr") and not peer.get("finished", False):
            return "failed" if "exit status" in peer["stderr"] else "skipped: > limit"
        return "not run"
    return None


def apply_pairs(row, pairs):
    """The row's times and ratio from its (peer, Ergon) pairs of seconds taken side by side:
    medians of each side, and the median of the pairs' ratios, so that a slow stretch of the
    machine that fell on both runs of a pair leaves its ratio alone. Without pairs, the ratio
    of the row's own `peer_s` and `ergon_s`. No ratio when the row has a status."""
    row["pairs"] = len(pairs)
    if pairs:
        row["peer_s"] = float(np.median([p for p, _ in pairs]))
        row["ergon_s"] = float(np.median([e for _, e in pairs]))
        paired = float(np.median([p / e for p, e in pairs]))
        row["ratio"] = paired if row["status"] is None else None
    else:
        row["ratio"] = ratio(row["peer_s"], row["ergon_s"]) if row["status"] is None else None


def evaluate_n(entry, rtol):
    ergon = entry["ergon"]
    out = {"derive": {}, "codegen": {}, "simulate": [], "whole": {}}
    ergon_derive = ergon["load_s"] + ergon["derive_s"]
    for name in ("sympy", "casadi"):
        peer = entry.get(name, {})
        diff = equations_diff(ergon["evaluations"], peer.get("evaluations", {}).get("values"))
        eq_ok = diff is not None and diff <= EQ_TOL
        d = peer.get("derive")
        row = {"peer_s": d and d["seconds"], "runs": d and d["runs"], "eq_diff": diff,
               "ok": eq_ok, "status": skip_reason(peer, d is not None)}
        if row["status"] is None and not eq_ok:
            row["status"] = "disagree" if diff is not None else "not checked (no evaluation)"
        row["ergon_s"] = ergon_derive
        # Timed side by side (common.paired_derivations).
        apply_pairs(row, [(q["peer"], q["ergon"]) for q in (d or {}).get("pairs", [])])
        out["derive"][name] = row
        gen = {}
        for phase in ("codegen", "integrator_setup", "codegen_c"):
            g = peer.get(phase)
            st = skip_reason(peer, g is not None)
            if st is None and not eq_ok:
                st = "disagree"
            if phase == "codegen_c" and g is not None and g.get("max_diff", 1) > EQ_TOL:
                st = "disagree (C code differs from the Function)"
            gen[phase] = {"peer_s": g and g["seconds"], "status": st,
                          "ratio": ratio(g and g["seconds"], ergon["codegen_s"])
                          if st is None else None}
        out["codegen"][name] = gen
        w = peer.get("whole_s")
        out["whole"][name] = {"peer_s": w, "runs": peer.get("whole_runs", 0),
                              "status": skip_reason(peer, w is not None),
                              "ratio": ratio(w, ergon["whole_s"])}
    ref = ergon.get("reference_final")
    ref = np.asarray(ref) if ref is not None else None
    for name, pm, em in SIM_PAIRS:
        peer = entry.get(name, {})
        s = peer.get("simulate:" + pm)
        e = ergon["simulate"][em]
        row = {"peer": name, "peer_method": pm, "ergon_method": em, "ergon_s": e["seconds"],
               "ergon_steps": e["steps"], "peer_s": s and s["seconds"],
               "peer_steps": s and s.get("steps"), "status": skip_reason(peer, s is not None)}
        ef = np.asarray(e["final"])
        row["ergon_err"] = float(np.max(np.abs(ef - ref))) if ref is not None else None
        if s is not None:
            pf = np.asarray(s["final"])
            row["diff"] = float(np.max(np.abs(pf - ef)))
            row["peer_err"] = float(np.max(np.abs(pf - ref))) if ref is not None else None
            row["agree"] = row["diff"] <= AGREE_FACTOR * rtol
            if not row["agree"]:
                row["status"] = "disagree"
        # Timed side by side (common.paired_repeat).
        apply_pairs(row, [(q["peer"], q["ergon"][em]) for q in (s or {}).get("pairs", [])
                          if em in q.get("ergon", {})])
        out["simulate"].append(row)
    return out


def criterion_rhs(root):
    """Medians (ns) of the `rhs nlink5` group of benches/pipeline.rs, by function name."""
    found = {}
    for bench in glob.glob(os.path.join(root, "*", "*", "new", "benchmark.json")):
        with open(bench) as f:
            meta = json.load(f)
        if not meta.get("group_id", "").startswith("rhs"):
            continue
        with open(os.path.join(os.path.dirname(bench), "estimates.json")) as f:
            est = json.load(f)
        found[meta["function_id"]] = est["median"]["point_estimate"]
    return found


def floors(results, per_n):
    rows = []
    n20 = results["n"].get(20) or results["n"].get("20")
    if n20:
        v = n20["ergon"]["pipeline_s"]
        rows.append(("n = 20 derive + compile < 100 ms", f"{v * 1e3:.1f} ms",
                     v < FLOOR_DERIVE_COMPILE_N20))
    else:
        rows.append(("n = 20 derive + compile < 100 ms", "n = 20 not run", None))
    c10 = per_n.get(10) or per_n.get("10")
    r = c10 and c10["derive"]["sympy"]["ratio"]
    if r is not None:
        rows.append(("n = 10 derivation >= 500x faster than SymPy", f"{r:,.0f}x", r >= FLOOR_SYMPY_N10))
    else:
        st = c10 and c10["derive"]["sympy"]["status"]
        rows.append(("n = 10 derivation >= 500x faster than SymPy", st or "n = 10 not run", None))
    rhs = results.get("rhs") or {}
    e, h = rhs.get("ergon compiled (M, f only)"), rhs.get("hand-written Rust (M, f only)")
    if e and h:
        rows.append(("compiled RHS (M, f) within 1.3x of hand-written (n = 5)",
                     f"{e / h:.2f}x ({e:.0f} ns / {h:.0f} ns)", e / h <= FLOOR_RHS))
    else:
        rows.append(("compiled RHS within 1.3x of hand-written", "criterion not run", None))
    sims = [(n, row) for n, c in per_n.items() for row in c["simulate"]
            if row["peer"] == "sympy"]
    done = [(n, r) for n, r in sims if r["ratio"] is not None]
    if done:
        n, worst = min(done, key=lambda x: x[1]["ratio"])
        bad = [f"n = {n} {r['peer_method']}" for n, r in sims if r["status"] == "disagree"]
        text = (f"min {worst['ratio']:,.0f}x (n = {n}, {worst['peer_method']} vs "
                f"{worst['ergon_method']}) over {len(done)} pairs")
        if bad:
            text += "; disagree: " + ", ".join(bad)
        rows.append(("10 s simulation >= 100x faster than SciPy + lambdify", text,
                     worst["ratio"] >= FLOOR_SIM and not bad))
    else:
        rows.append(("10 s simulation >= 100x faster than SciPy + lambdify", "no pair ran", None))
    return rows


def evaluate(results):
    per_n = {n: evaluate_n(e, results["rtol"]) for n, e in results["n"].items()}
    return {"per_n": per_n, "floors": floors(results, per_n)}
