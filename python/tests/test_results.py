"""A run from Python equals `ergon run`'s CSV to the last bit, for the same model and
settings; the API's names and shapes."""

import csv
import subprocess

import numpy as np
import pytest

import ergon


def run_csv(ergon_bin, tmp_path, model, *flags):
    out = tmp_path / "run.csv"
    subprocess.run([ergon_bin, "run", str(model), "-q", "-o", str(out), *flags], check=True)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:] if r and not r[0].startswith("#")])
    return header, data


@pytest.mark.parametrize(
    "model, kwargs, flags",
    [
        ("models/double_pendulum.erg", {}, []),
        ("models/double_pendulum.erg", {"stop": 3.5, "params": {"m2": 2.5}, "initial": {"th1": 0.3}},
         ["--stop", "3.5", "--set", "m2=2.5", "--set", "th1=0.3"]),
        ("models/thesis/sample2.erg", {"method": "dop853", "rtol": 1e-10, "atol": 1e-12, "print_interval": 0.05},
         ["--method", "dop853", "--rtol", "1e-10", "--atol", "1e-12", "--print", "0.05"]),
        ("models/hydraulic_servo.erg", {"stop": 0.05, "method": "rodas"}, ["--stop", "0.05", "--method", "rodas"]),
        ("tests/decks/thesis1.deck", {}, []),
    ],
)
def test_simulate_equals_ergon_run_to_the_bit(root, ergon_bin, tmp_path, model, kwargs, flags):
    header, expected = run_csv(ergon_bin, tmp_path, root / model, *flags)
    r = ergon.load(root / model).simulate(**kwargs)
    assert r.columns == header
    assert r.data.shape == expected.shape
    # Bit for bit: the CSV's numbers are shortest round-trip decimals.
    assert np.array_equal(r.data, expected), np.max(np.abs(r.data - expected))
    assert np.array_equal(r.t, expected[:, 0])
    assert np.array_equal(r[header[1]], expected[:, 1])


def test_the_api_names(root):
    m = ergon.load(root / "models/double_pendulum.erg")
    assert m.parameters == {"m1": 1.0, "m2": 1.0, "l1": 1.0, "l2": 1.0, "g": 9.81}
    assert m.coordinates == ["th1", "th2"]
    assert m.outputs == ["th1", "th1'", "th2", "th2'", "E"]
    r = m.simulate(stop=1)
    assert r.columns == ["t"] + m.outputs
    assert r.t[-1] == 1.0 and len(r) == len(r.t)
    assert r.stats["steps"] > 0 and r.stats["rhs_evals"] > r.stats["steps"]
    assert r.stats["method"] == "dopri5"
    df = r.to_pandas()
    assert list(df.columns) == r.columns and np.array_equal(df["th1"].to_numpy(), r["th1"])
    with pytest.raises(KeyError):
        r["nope"]
    eq = m.equations()
    assert "M[th1, th1]" in str(eq)
    assert eq._repr_latex_().startswith("$$") and "\\begin{aligned}" in eq._repr_latex_()


def test_values_change_without_a_new_compilation(root):
    m = ergon.load(root / "models/double_pendulum.erg")
    a = m.simulate(stop=1, params={"m2": 1.0})
    b = m.simulate(stop=1, params={"m2": 3.0})
    c = m.simulate(stop=1, params={"m2": 1.0})
    assert not np.array_equal(a["th1"], b["th1"])
    assert np.array_equal(a.data, c.data)
    # The model's own values are untouched by a run's.
    assert m.parameters["m2"] == 1.0


def test_linearize_matches_a_pendulum(root):
    # A simple pendulum of length l under g: ω = sqrt(g/l), no damping.
    m = ergon.loads(
        "param g = 9.81\nparam l = 2\ncoord th = 0\nT = 1/2*l^2*th'^2\nV = -g*l*cos(th)\n"
    )
    lin = m.linearize()
    assert lin.A.shape == (2, 2)
    w = np.sqrt(9.81 / 2)
    assert np.allclose(sorted(abs(lin.eigenvalues.imag)), [w, w], rtol=1e-12)
    assert np.allclose(lin.natural_hz, [w / (2 * np.pi)], rtol=1e-12)
    assert np.allclose(lin.damping_ratio, [0.0], atol=1e-12)
