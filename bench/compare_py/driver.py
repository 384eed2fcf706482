"""Side-by-side benchmark of Ergon against SymPy + SciPy and CasADi (issue 6).

Run through ``bench/compare``, which builds the Ergon timing example and the criterion
figures first. For each n it runs Ergon's timing example and one worker process per peer
(peer_sympy.py, peer_casadi.py) under a time limit, checks that each pair computed the same
thing (equations at random states, final states of the simulation), and only then prints the
ratio. Writes compare.md, compare.json and derivation.png into --out.
"""

import argparse
import datetime
import json
import os
import platform
import signal
import subprocess
import sys
import threading
import time

import numpy as np

import checks
import report

HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = {"sympy": "peer_sympy.py", "casadi": "peer_casadi.py"}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--timing", help="the built timing example")
    p.add_argument("--rerender", action="store_true",
                   help="only rewrite compare.md and derivation.png from --out/compare.json")
    p.add_argument("--out", required=True)
    p.add_argument("--criterion", help="criterion output directory (target/criterion)")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--limit", type=float, default=120.0, help="seconds per peer and n")
    p.add_argument("--sizes", help="comma-separated n (default 2,5,10,15,20,30; quick 2,5,10)")
    p.add_argument("--rtol", type=float, default=1e-8)
    p.add_argument("--atol", type=float, default=1e-10)
    p.add_argument("--command", default="bench/compare", help="the command line, for the table")
    return p.parse_args(argv)


def machine():
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "loadavg_start": load,
    }


def versions():
    import casadi
    import scipy
    import sympy

    return {"numpy": np.__version__, "scipy": scipy.__version__, "sympy": sympy.__version__,
            "casadi": casadi.__version__}


def run_lines(cmd, limit, cwd=None):
    """Run `cmd`, collecting (seconds since start, parsed line) until it exits or `limit`.

    Returns (records, whole_seconds_or_None, finished, stderr). The process runs in its own
    session so that a stop at the limit also ends what it started (a C compiler).
    """
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    records, err = [], []

    def read_out():
        for line in proc.stdout:
            stamp = time.perf_counter() - start
            try:
                records.append((stamp, json.loads(line)))
            except json.JSONDecodeError:
                err.append(line)

    def read_err():
        err.extend(proc.stderr)

    threads = [threading.Thread(target=read_out), threading.Thread(target=read_err)]
    for t in threads:
        t.start()
    finished = True
    try:
        proc.wait(timeout=limit)
    except subprocess.TimeoutExpired:
        finished = False
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    for t in threads:
        t.join()
    whole = next((s for s, r in records if r.get("event") == "first_run_done"), None)
    if finished and proc.returncode != 0:
        finished = False
        err.append(f"exit status {proc.returncode}")
    return [r for _, r in records], whole, finished, "".join(err)


def collect(records):
    """The last record of each phase (repetitions refine the first-run figure)."""
    out = {}
    for r in records:
        if "phase" not in r:
            continue
        key = r["phase"] if r["phase"] != "simulate" else "simulate:" + r["method"]
        out[key] = r
    out["done"] = any(r.get("event") == "done" for r in records)
    return out


def points(n, count, seed):
    rng = np.random.default_rng(seed)
    return np.hstack([rng.uniform(-1.0, 1.0, (count, n)), rng.uniform(-2.0, 2.0, (count, n))])


def run_ergon(a, n, pts_path, repeats, whole_runs):
    cmd = [a.timing, "--n", str(n), "--repeats", str(repeats), "--rtol", repr(a.rtol),
           "--atol", repr(a.atol), "--methods", "dopri5,dop853", "--points", pts_path]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    data = json.loads(res.stdout)
    whole = []
    for _ in range(whole_runs):
        start = time.perf_counter()
        subprocess.run([a.timing, "--whole", "--n", str(n), "--rtol", repr(a.rtol), "--atol",
                        repr(a.atol), "--methods", "dop853"], capture_output=True, check=True)
        whole.append(time.perf_counter() - start)
    data["whole_s"] = float(np.median(whole))
    data["whole_runs"] = whole_runs
    return data


def run_peer(a, peer, n, pts_path, repeats, whole_runs):
    py = sys.executable
    base = [py, PEERS[peer], "--n", str(n), "--points", pts_path, "--rtol", repr(a.rtol),
            "--atol", repr(a.atol), "--repeats", str(repeats),
            "--budget", str(max(1.0, a.limit / 6))]
    if peer == "casadi":
        base.append("--codegen-c")
    # Ergon's simulations sampled after each of the peer's (see common.paired_repeat).
    pair = [a.timing, "--simulate-only", "--n", str(n), "--rtol", repr(a.rtol), "--atol",
            repr(a.atol), "--methods", "dopri5,dop853", "--repeats", "3", "--span", "0.25"]
    # And Ergon's derivation after each of the peer's (see common.paired_derivations).
    pair_derive = [a.timing, "--derive-only", "--n", str(n), "--repeats", "5"]
    base += ["--pair-with", json.dumps(pair), "--pair-derive-with", json.dumps(pair_derive)]
    records, whole, finished, err = run_lines(base, a.limit, cwd=HERE)
    res = collect(records)
    res["finished"] = finished
    res["stderr"] = err[-2000:]
    wholes = [whole] if whole is not None else []
    # More whole-process samples only where one run is cheap next to the limit.
    while wholes and len(wholes) < whole_runs and sum(wholes) + wholes[0] < a.limit / 4:
        _, w, ok, _ = run_lines(base + ["--whole-only"], a.limit, cwd=HERE)
        if not ok or w is None:
            break
        wholes.append(w)
    res["whole_s"] = float(np.median(wholes)) if wholes else None
    res["whole_runs"] = len(wholes)
    return res


def write_report(results, out):
    results["checks"] = checks.evaluate(results)
    with open(os.path.join(out, "compare.json"), "w") as f:
        json.dump(results, f, indent=1)
    md = report.markdown(results)
    with open(os.path.join(out, "compare.md"), "w") as f:
        f.write(md)
    report.plot(results, os.path.join(out, "derivation.png"))
    return md


def main(argv):
    a = parse_args(argv)
    if a.rerender:
        with open(os.path.join(a.out, "compare.json")) as f:
            results = json.load(f)
        results["n"] = {int(k): v for k, v in results["n"].items()}
        print(write_report(results, a.out))
        return
    if not a.timing:
        sys.exit("driver.py: --timing is required")
    os.makedirs(a.out, exist_ok=True)
    if a.sizes:
        sizes = [int(s) for s in a.sizes.split(",")]
    else:
        sizes = [2, 5, 10] if a.quick else [2, 5, 10, 15, 20, 30]
    repeats = 3 if a.quick else 5
    whole_runs = 1 if a.quick else 3
    results = {"machine": machine(), "versions": versions(), "command": a.command,
               "limit": a.limit, "rtol": a.rtol, "atol": a.atol, "quick": a.quick,
               "sizes": sizes, "n": {}}
    skipped = {p: None for p in PEERS}
    for n in sizes:
        pts = points(n, 5, seed=600 + n)
        pts_path = os.path.join(a.out, f"states_n{n}.txt")
        np.savetxt(pts_path, pts, fmt="%.17g")
        print(f"n = {n}: ergon", file=sys.stderr, flush=True)
        entry = {"ergon": run_ergon(a, n, pts_path, repeats, whole_runs)}
        for peer in PEERS:
            if skipped[peer] is not None:
                entry[peer] = {"skipped": f"skipped: > limit at n = {skipped[peer]}"}
                continue
            print(f"n = {n}: {peer}", file=sys.stderr, flush=True)
            res = run_peer(a, peer, n, pts_path, repeats, whole_runs)
            if not res["finished"]:
                skipped[peer] = n
            entry[peer] = res
        results["n"][n] = entry
        # Keep what is done if a later n is stopped by hand.
        with open(os.path.join(a.out, "compare.json"), "w") as f:
            json.dump(results, f, indent=1)
    results["machine"]["loadavg_end"] = os.getloadavg()
    if a.criterion:
        results["rhs"] = checks.criterion_rhs(a.criterion)
    print(write_report(results, a.out))


if __name__ == "__main__":
    main(sys.argv[1:])
