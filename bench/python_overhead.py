"""Per-case overhead of the Python API over the CLI's own sweep, on the 18 DDTS cases.

    python/.venv/bin/python bench/python_overhead.py [--repeats 5] [--ergon target/release/ergon]

The 18 command frequencies of models/ddts/sample.cards (0.5 to 20 Hz), swept over the
model's own values (the sample's case 1), run by `ergon sweep --param OMEGAC=...` and by
`ergon.sweep(model, {"OMEGAC": [...]})`, both on two worker threads. The CLI's figure is
the sweep's own time as it prints it ("18 cases in X s": the cases and their CSV files,
not the process start or the compilation); the Python figure is the `ergon.sweep` call
(the cases, and every time history converted to numpy arrays and the summary to a
DataFrame), on a model loaded before. The runs are made in pairs, CLI then Python, and the
overhead is the median of the pairs' ratios, so that a slow stretch of the shared machine
falls on both sides of a ratio. Build both in release first: `cargo build --release -p
ergon-cli` and `ERGON_PY_RELEASE=1 ./test` (or `pip install ./python`, which builds release).
"""

import argparse
import os
import pathlib
import re
import statistics
import subprocess
import tempfile
import time

import ergon

ROOT = pathlib.Path(__file__).resolve().parents[1]
MODEL = ROOT / "models/ddts/active_table.erg"
# Card 10 of models/ddts/sample.cards: the 18 command frequencies, rad/s.
OMEGAC = [3.1415927, 4.712389, 6.2831853, 9.424778, 12.566371, 15.707963, 18.849556,
          25.132741, 31.415927, 37.699112, 43.982297, 50.265482, 62.831853, 75.398224,
          87.964594, 100.53096, 113.09734, 125.66371]


def cli_sweep(exe, threads):
    with tempfile.TemporaryDirectory() as out:
        p = subprocess.run(
            [exe, "sweep", str(MODEL), "--param", "OMEGAC=" + ",".join(map(str, OMEGAC)),
             "-j", str(threads), "-o", out],
            capture_output=True, text=True,
        )
    m = re.search(r"(\d+) cases in ([0-9.]+) s", p.stderr)
    if not m:
        raise SystemExit(f"ergon sweep said:\n{p.stderr}")
    return float(m.group(2)), p.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    ap.add_argument("--ergon", default=str(target / "release/ergon"))
    args = ap.parse_args()

    start = time.perf_counter()
    model = ergon.load(MODEL)
    load_s = time.perf_counter() - start
    summary, _ = ergon.sweep(model, {"OMEGAC": OMEGAC}, threads=args.threads)  # warm-up
    cli_sweep(args.ergon, args.threads)
    pairs = []
    for _ in range(args.repeats):
        cli, _ = cli_sweep(args.ergon, args.threads)
        start = time.perf_counter()
        summary, results = ergon.sweep(model, {"OMEGAC": OMEGAC}, threads=args.threads)
        py = time.perf_counter() - start
        pairs.append((cli, py))
        print(f"CLI {cli:.3f} s, Python {py:.3f} s ({py / cli - 1:+.1%})")
    ratio = statistics.median(py / cli for cli, py in pairs)
    cli = statistics.median(c for c, _ in pairs)
    py = statistics.median(p for _, p in pairs)
    n = len(OMEGAC)
    print(f"statuses: {dict(summary['status'].value_counts())}")
    print(f"load + compile in Python: {load_s:.3f} s (once per model)")
    print(f"median per case: CLI {cli / n * 1e3:.1f} ms, Python {py / n * 1e3:.1f} ms; "
          f"overhead {(py - cli) / n * 1e3:+.2f} ms per case, median ratio {ratio - 1:+.1%} "
          f"(target < 5%)")


if __name__ == "__main__":
    main()
