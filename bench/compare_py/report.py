"""The Markdown table and the log-log derivation plot of a comparison run."""

import checks


def secs(x):
    """A duration in the unit that reads best."""
    if x is None:
        return "—"
    if x < 1e-3:
        return f"{x * 1e6:.0f} µs"
    if x < 1:
        return f"{x * 1e3:.1f} ms"
    return f"{x:.2f} s"


def cell(peer_s, status, ratio):
    """`peer time (ratio)` or the reason there is no ratio."""
    if status:
        return status if peer_s is None else f"{secs(peer_s)} ({status})"
    if ratio is None:
        return secs(peer_s)
    # Below 10x the digits matter (a peer faster than Ergon shows as 0.23x).
    txt = f"{ratio:.2g}x" if ratio < 10 else f"{ratio:,.0f}x"
    return f"{secs(peer_s)} (**{txt}**)"


def sci(x):
    return "—" if x is None else f"{x:.1e}"


def markdown(r):
    m = r["machine"]
    per_n = r["checks"]["per_n"]
    v = r["versions"]
    out = []
    out.append("# Ergon side by side: SymPy + SciPy, CasADi (issue 6)\n")
    load = m.get("loadavg_start")
    load_s = f"{load[0]:.2f}" if load else "?"
    load_e = m.get("loadavg_end")
    load_e = f"{load_e[0]:.2f}" if load_e else "?"
    out.append(f"- machine: {m['cpu']}, {m['cores']} cores ({m['platform']}); "
               f"load average {load_s} at start, {load_e} at end (other builds share "
               "these cores, so every figure is noisy)")
    out.append(f"- date: {m['date']}")
    out.append(f"- command: `{r['command']}`" + (" (quick: fewer n, fewer repetitions)"
                                                 if r["quick"] else ""))
    out.append(f"- peers: Python {m['python']}, SymPy {v['sympy']}, SciPy {v['scipy']}, "
               f"NumPy {v['numpy']}, CasADi {v['casadi']}")
    out.append(f"- problem: n-link pendulum (m = l = 1, g = 9.81, all links at 0.2 rad, at "
               f"rest), simulation 0–10 s at rtol {r['rtol']:g}, atol {r['atol']:g}; "
               f"time limit {r['limit']:g} s per peer and n")
    out.append("- times are medians of in-process repetitions (runs in brackets where fewer "
               "than asked; Ergon's simulations of a few milliseconds repeat until they span 1 s, as a peer's runs do, "
               "and beside a peer they are timed between its runs, see section 3); "
               "ratios are peer / Ergon, printed only after the pair's check passed\n")

    out.append("## Floors\n")
    out.append("| floor | measured | result |\n|---|---|---|")
    for name, value, ok in r["checks"]["floors"]:
        res = "—" if ok is None else ("pass" if ok else "**FAIL**")
        out.append(f"| {name} | {value} | {res} |")
    out.append("")

    out.append("## 1. Derivation of the equations of motion\n")
    out.append("Ergon: parse + elaborate + Lagrange's equations. SymPy: `LagrangesMethod` "
               "(`mass_matrix`, `forcing`, for which M·q'' = forcing). CasADi: SX with "
               "`gradient`/`jacobian`/`jtimes`. Check: M and f at 5 random states, "
               f"relative difference ≤ {checks.EQ_TOL:g} (through each tool's generated "
               "code). The derivations are timed side by side, as the simulations are: "
               "after each of the peer's derivations a fresh Ergon process times five of its "
               "own (median; 'Ergon beside it'), and the ratio is the median of the pairs' "
               "ratios. 'Ergon alone' is the timing example's own phase median.\n")
    out.append("| n | Ergon alone | SymPy (ratio) | Ergon beside it | pairs | check "
               "| CasADi (ratio) | Ergon beside it | pairs | check |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for n, c in per_n.items():
        e = r["n"][n]["ergon"]
        row = [str(n), secs(e["load_s"] + e["derive_s"])]
        for name in ("sympy", "casadi"):
            d = c["derive"][name]
            runs = f" [{d['runs']} run]" if d["runs"] == 1 else ""
            row.append(cell(d["peer_s"], d["status"], d["ratio"]) + runs)
            row.append(secs(d["ergon_s"]) if d.get("pairs") else "—")
            row.append(str(d.get("pairs", 0)))
            row.append("—" if d["eq_diff"] is None else f"{d['eq_diff']:.0e}")
        out.append("| " + " | ".join(row) + " |")
    out.append("")

    out.append("## 2. Code generation\n")
    out.append("Ergon: lowering to the tape, optimisation and Cranelift JIT of M and f "
               "(the whole `load` + `compile` beside it). SymPy: `lambdify(cse=True)` after "
               "replacing the dynamic symbols. CasADi: `Function` creation (evaluated by its "
               "virtual machine); `CVODES` integrator creation; C code generation + `cc -O1` "
               "+ loading the library.\n")
    out.append("| n | Ergon codegen | Ergon load+compile | lambdify (ratio) | CasADi Function "
               "(ratio) | CasADi integrator setup | CasADi C + cc (ratio) | Ergon tape ops |")
    out.append("|---|---|---|---|---|---|---|---|")
    for n, c in per_n.items():
        e = r["n"][n]["ergon"]
        s, k = c["codegen"]["sympy"], c["codegen"]["casadi"]
        out.append("| " + " | ".join([
            str(n), secs(e["codegen_s"]), secs(e["pipeline_s"]),
            cell(s["codegen"]["peer_s"], s["codegen"]["status"], s["codegen"]["ratio"]),
            cell(k["codegen"]["peer_s"], k["codegen"]["status"], k["codegen"]["ratio"]),
            cell(k["integrator_setup"]["peer_s"], k["integrator_setup"]["status"], None),
            cell(k["codegen_c"]["peer_s"], k["codegen_c"]["status"], k["codegen_c"]["ratio"]),
            str(e["tape_ops"])]) + " |")
    out.append("")

    out.append("## 3. Simulation of 10 s\n")
    out.append("Only the initial and final states are asked for (Ergon's print interval is "
               "the whole run, `solve_ivp` without `t_eval`). SciPy: `solve_ivp` on the "
               "lambdified M, f with `numpy.linalg.solve` in the right-hand side. CasADi: "
               "CVODES (Adams, functional iteration) on [q', solve(M, f)]. Ergon: the JIT "
               "code with its Cholesky solve. |Δ| is the max-norm difference of the final "
               "states of the pair; the pair agrees when |Δ| ≤ "
               f"{checks.AGREE_FACTOR:g}·rtol; 'err' is each one's distance from Ergon "
               "dop853 at rtol 1e-13. The two are timed side by side: after each of the "
               "peer's runs a fresh Ergon process times its simulation (runs spanning "
               "0.25 s, median), and the ratio is the median of the pairs' ratios (pairs "
               "in the last column), so that a slow stretch of the shared machine falls on "
               "both sides of a ratio.\n")
    out.append("| n | peer | Ergon | Ergon time | peer time (ratio) | \\|Δ\\| | Ergon err | "
               "peer err | steps Ergon / peer | pairs |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for n, c in per_n.items():
        for row in c["simulate"]:
            peer = f"{checks.PEER_NAMES[row['peer']]} {row['peer_method']}"
            steps = f"{row['ergon_steps']} / {row['peer_steps'] if row['peer_steps'] is not None else '—'}"
            out.append("| " + " | ".join([
                str(n), peer, row["ergon_method"], secs(row["ergon_s"]),
                cell(row["peer_s"], row["status"], row["ratio"]), sci(row.get("diff")),
                sci(row["ergon_err"]), sci(row.get("peer_err")), steps,
                str(row.get("pairs", 0))]) + " |")
    out.append("")

    out.append("## 4. Right-hand side alone (criterion, `benches/pipeline.rs`, n = 5)\n")
    rhs = r.get("rhs") or {}
    if rhs:
        out.append("| what | median |\n|---|---|")
        for k in sorted(rhs):
            out.append(f"| {k} | {rhs[k]:.0f} ns |")
        pairs = [("M, f only", "ergon compiled (M, f only)", "hand-written Rust (M, f only)"),
                 ("M, f, solve", "ergon compiled (M, f, solve)", "hand-written Rust (M, f, solve)")]
        for label, a, b in pairs:
            if a in rhs and b in rhs:
                out.append(f"| ratio Ergon / hand-written ({label}) | {rhs[a] / rhs[b]:.2f}x |")
        out.append("\nBoth compute the same M and f (the engine's tests check "
                   "`nlink_hand_written` against the compiled code).")
    else:
        out.append("criterion was not run.")
    out.append("")

    out.append("## 5. Whole process, one full run\n")
    out.append("Wall time from process start to the end of one derivation + code generation "
               "+ simulation (SymPy: DOP853; CasADi: CVODES; Ergon: the timing example with "
               "`--whole`, dop853), interpreter start-up and imports included; median of the "
               "runs in brackets.\n")
    out.append("| n | Ergon | SymPy + SciPy (ratio) | CasADi (ratio) |\n|---|---|---|---|")
    for n, c in per_n.items():
        e = r["n"][n]["ergon"]
        row = [str(n), f"{secs(e['whole_s'])} [{e['whole_runs']}]"]
        for name in ("sympy", "casadi"):
            w = c["whole"][name]
            txt = cell(w["peer_s"], w["status"], w["ratio"])
            if w["peer_s"] is not None:
                txt += f" [{w['runs']}]"
            row.append(txt)
        out.append("| " + " | ".join(row) + " |")
    out.append("")
    return "\n".join(out) + "\n"


def plot(r, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    per_n = r["checks"]["per_n"]
    ns = list(per_n)
    xs = {n: int(n) for n in ns}
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    ergon = [r["n"][n]["ergon"]["load_s"] + r["n"][n]["ergon"]["derive_s"] for n in ns]
    ax.loglog([xs[n] for n in ns], ergon, "o-", label="Ergon (parse + elaborate + derive)")
    for name, label, style in (("sympy", "SymPy LagrangesMethod", "s-"),
                               ("casadi", "CasADi SX (jacobian/jtimes)", "^-")):
        pts = [(xs[n], per_n[n]["derive"][name]["peer_s"]) for n in ns
               if per_n[n]["derive"][name]["peer_s"] is not None]
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, label=label)
        skipped = [n for n in ns if per_n[n]["derive"][name]["peer_s"] is None]
        if skipped and pts:
            ax.annotate(f"> {r['limit']:g} s from n = {skipped[0]}", xy=pts[-1],
                        xytext=(5, 5), textcoords="offset points", fontsize=8)
    ax.set_xlabel("number of links n")
    ax.set_ylabel("derivation time [s]")
    ax.set_title("n-link pendulum: deriving the equations of motion")
    ax.set_xticks([xs[n] for n in ns])
    ax.set_xticklabels([str(n) for n in ns])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
