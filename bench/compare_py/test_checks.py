"""Tests of the checks that stand between a timing and its ratio.

    bench/.venv-compare/bin/python -m unittest discover -s bench/compare_py
"""

import json
import os
import sys
import tempfile
import unittest

import checks
import common


def ergon_entry(final, ref, evals):
    return {"load_s": 1e-3, "derive_s": 1e-3, "codegen_s": 2e-3, "pipeline_s": 4e-3,
            "whole_s": 5e-3, "whole_runs": 1, "tape_ops": 10, "evaluations": evals,
            "reference_final": ref,
            "simulate": {m: {"seconds": 1e-3, "steps": 10, "final": final}
                         for m in ("dopri5", "dop853")}}


EVALS = [{"mass": [2.0, 0.5, 0.5, 1.0], "f": [0.1, -8.0]}]


class EquationCheck(unittest.TestCase):
    def test_equal_equations_pass_and_give_the_ratio(self):
        d = checks.equations_diff(EVALS, [{"mass": [2.0, 0.5, 0.5, 1.0], "f": [0.1, -8.0]}])
        self.assertEqual(d, 0.0)

    def test_a_sign_error_in_f_is_caught(self):
        d = checks.equations_diff(EVALS, [{"mass": [2.0, 0.5, 0.5, 1.0], "f": [-0.1, 8.0]}])
        self.assertAlmostEqual(d, 2.0)
        self.assertGreater(d, checks.EQ_TOL)

    def test_relative_for_large_entries(self):
        big = [{"mass": [1e6], "f": [1e6]}]
        d = checks.equations_diff(big, [{"mass": [1e6 * (1 + 1e-12)], "f": [1e6]}])
        self.assertLess(d, checks.EQ_TOL)


class PairRatios(unittest.TestCase):
    def entry(self, peer_final, peer_f):
        return {
            "ergon": ergon_entry([0.0, 1.0], [0.0, 1.0], EVALS),
            "sympy": {"finished": True, "derive": {"seconds": 2.0, "runs": 3},
                      "codegen": {"seconds": 0.2}, "whole_s": 3.0, "whole_runs": 1,
                      "evaluations": {"values": [{"mass": [2.0, 0.5, 0.5, 1.0], "f": peer_f}]},
                      "simulate:DOP853": {"seconds": 0.5, "final": peer_final, "steps": 10},
                      "simulate:RK45": {"seconds": 1.0, "final": peer_final, "steps": 50}},
            "casadi": {"skipped": "skipped: > limit at n = 5"},
        }

    def test_ratios_only_after_agreement(self):
        out = checks.evaluate_n(self.entry([0.0, 1.0 + 1e-7], [0.1, -8.0]), 1e-8)
        self.assertAlmostEqual(out["derive"]["sympy"]["ratio"], 1000.0)
        dop = next(r for r in out["simulate"] if r["peer_method"] == "DOP853")
        self.assertAlmostEqual(dop["ratio"], 500.0)
        self.assertIsNone(out["derive"]["casadi"]["ratio"])
        self.assertEqual(out["derive"]["casadi"]["status"], "skipped: > limit at n = 5")

    def test_paired_samples_give_the_median_of_the_pairs_ratios(self):
        e = self.entry([0.0, 1.0], [0.1, -8.0])
        # A slow stretch doubles both sides of the second pair: its ratio is unchanged, and
        # the unpaired Ergon figure (1 ms) is no longer used.
        e["sympy"]["simulate:RK45"]["pairs"] = [
            {"peer": 1.0, "ergon": {"dopri5": 4e-3, "dop853": 2e-3}},
            {"peer": 2.0, "ergon": {"dopri5": 8e-3, "dop853": 4e-3}},
            {"peer": 1.0, "ergon": {"dopri5": 5e-3, "dop853": 2e-3}},
        ]
        out = checks.evaluate_n(e, 1e-8)
        rk = next(r for r in out["simulate"] if r["peer_method"] == "RK45")
        self.assertAlmostEqual(rk["ratio"], 250.0)
        self.assertAlmostEqual(rk["ergon_s"], 5e-3)
        self.assertEqual(rk["pairs"], 3)
        dop = next(r for r in out["simulate"] if r["peer_method"] == "DOP853")
        self.assertEqual(dop["pairs"], 0)
        self.assertAlmostEqual(dop["ratio"], 500.0)

    def test_paired_samples_of_a_disagreeing_pair_give_no_ratio(self):
        e = self.entry([0.0, 1.1], [0.1, -8.0])
        e["sympy"]["simulate:RK45"]["pairs"] = [
            {"peer": 1.0, "ergon": {"dopri5": 4e-3, "dop853": 2e-3}}]
        out = checks.evaluate_n(e, 1e-8)
        rk = next(r for r in out["simulate"] if r["peer_method"] == "RK45")
        self.assertEqual(rk["status"], "disagree")
        self.assertIsNone(rk["ratio"])

    def test_paired_derivations_give_the_median_of_the_pairs_ratios(self):
        e = self.entry([0.0, 1.0], [0.1, -8.0])
        # Ergon's phase figure (2 ms) would give 1000x; the pairs give 2.0/1.6e-3 = 1250x
        # and 4.0/4e-3 = 1000x and 2.0/1.5e-3 = 1333x, median 1250x.
        e["sympy"]["derive"]["pairs"] = [{"peer": 2.0, "ergon": 1.6e-3},
                                         {"peer": 4.0, "ergon": 4e-3},
                                         {"peer": 2.0, "ergon": 1.5e-3}]
        out = checks.evaluate_n(e, 1e-8)
        d = out["derive"]["sympy"]
        self.assertAlmostEqual(d["ratio"], 1250.0)
        self.assertEqual(d["pairs"], 3)
        self.assertAlmostEqual(d["ergon_s"], 1.6e-3)

    def test_paired_derivations_of_disagreeing_equations_give_no_ratio(self):
        e = self.entry([0.0, 1.0], [0.1, 8.0])
        e["sympy"]["derive"]["pairs"] = [{"peer": 2.0, "ergon": 1.6e-3}]
        out = checks.evaluate_n(e, 1e-8)
        self.assertEqual(out["derive"]["sympy"]["status"], "disagree")
        self.assertIsNone(out["derive"]["sympy"]["ratio"])

    def test_disagreeing_final_state_has_no_ratio(self):
        out = checks.evaluate_n(self.entry([0.0, 1.1], [0.1, -8.0]), 1e-8)
        dop = next(r for r in out["simulate"] if r["peer_method"] == "DOP853")
        self.assertEqual(dop["status"], "disagree")
        self.assertIsNone(dop["ratio"])

    def test_disagreeing_equations_have_no_derivation_ratio(self):
        out = checks.evaluate_n(self.entry([0.0, 1.0], [0.1, 8.0]), 1e-8)
        self.assertEqual(out["derive"]["sympy"]["status"], "disagree")
        self.assertIsNone(out["derive"]["sympy"]["ratio"])
        self.assertIsNone(out["codegen"]["sympy"]["codegen"]["ratio"])


class Sampling(unittest.TestCase):
    """common.paired_derivations against a stand-in for the timing example."""

    def fake_timing(self, d, seconds):
        path = os.path.join(d, "timing.py")
        with open(path, "w") as f:
            f.write("import json\n"
                    f"print(json.dumps({{'n': 3, 'derive': {{'seconds': {seconds}}}}}))\n")
        return [sys.executable, path]

    def sample(self, ergon_seconds, first_seconds, repeats, budget):
        """paired_derivations of a peer whose later derivations take no time."""
        calls = []
        with tempfile.TemporaryDirectory() as d:
            cmd = self.fake_timing(d, ergon_seconds)
            med, runs, pairs = common.paired_derivations(
                lambda: calls.append(1), first_seconds, repeats, budget, cmd)
        return med, runs, pairs, calls

    def test_every_derivation_is_paired_the_first_included(self):
        med, runs, pairs, calls = self.sample(2.5e-3, 0.01, 3, 10.0)
        self.assertEqual(runs, 3)
        self.assertEqual(len(calls), 2)  # the first derivation was made by the caller
        self.assertEqual(len(pairs), 3)
        self.assertEqual(pairs[0]["peer"], 0.01)
        self.assertTrue(all(q["ergon"] == 2.5e-3 for q in pairs))

    def test_a_slow_peer_is_derived_once_and_still_paired(self):
        med, runs, pairs, calls = self.sample(1e-3, 60.0, 3, 20.0)
        self.assertEqual((med, runs, len(calls), len(pairs)), (60.0, 1, 0, 1))

    def test_no_pairs_without_a_command(self):
        med, runs, pairs = common.paired_derivations(lambda: None, 0.01, 2, 10.0, None)
        self.assertEqual((runs, pairs), (2, []))


class Workers(unittest.TestCase):
    def test_every_name_a_worker_imports_from_common_exists(self):
        # The workers import sympy or casadi, which this environment need not have; their
        # imports from common are read from their source instead.
        import ast
        here = os.path.dirname(os.path.abspath(__file__))
        for worker in ("peer_sympy.py", "peer_casadi.py", "driver.py"):
            with open(os.path.join(here, worker)) as f:
                tree = ast.parse(f.read())
            for node in ast.walk(tree):
                if isinstance(node, ast.ImportFrom) and node.module == "common":
                    for alias in node.names:
                        self.assertTrue(hasattr(common, alias.name),
                                        f"{worker} imports {alias.name} from common")


class Criterion(unittest.TestCase):
    def test_reads_the_medians_of_the_rhs_group(self):
        with tempfile.TemporaryDirectory() as d:
            for fid, median in (("hand-written Rust (M, f only)", 100.0),
                                ("ergon compiled (M, f only)", 120.0)):
                path = os.path.join(d, "rhs nlink5", fid, "new")
                os.makedirs(path)
                with open(os.path.join(path, "benchmark.json"), "w") as f:
                    json.dump({"group_id": "rhs nlink5", "function_id": fid}, f)
                with open(os.path.join(path, "estimates.json"), "w") as f:
                    json.dump({"median": {"point_estimate": median}}, f)
            other = os.path.join(d, "derive+compile", "nlink", "new")
            os.makedirs(other)
            with open(os.path.join(other, "benchmark.json"), "w") as f:
                json.dump({"group_id": "derive+compile", "function_id": "nlink"}, f)
            got = checks.criterion_rhs(d)
        self.assertEqual(got, {"hand-written Rust (M, f only)": 100.0,
                               "ergon compiled (M, f only)": 120.0})


if __name__ == "__main__":
    unittest.main()
