//! MODEL.md §12 K3: the actuator's effective masses and bending, `M_l, M_c, MQ, S_φ, k_e, ω_e`
//! at the strokes 0, 20.05 (neutral) and 40 in, read from the model's own `let`s: the model is
//! run from a pose that gives the stroke (the table raised or lowered along X) and the lets
//! are extra outputs of the row at t = 0. The closed forms are also checked against the
//! integrals they stand for, by quadrature of the bending shape (§4.3): the Gram integrals,
//! S_φ and the strain energy of φ for k_e.

mod ddts_common;

use ddts_common::{column, compile_with, pairs, param};
use ergon_solve::{Method, Settings};

/// One row of the K3 table: stroke, L, M_l, M_c, MQ, S_φ, k_e, ω_e, and the number of
/// decimals printed for each of the last six.
struct Row {
    stroke: f64,
    length: f64,
    values: [f64; 6],
}

const DECIMALS: [i32; 6] = [4, 4, 4, 4, 0, 1];
const NAMES: [&str; 6] = ["Ml", "Mc", "MQ", "Sphi", "ke", "omegae"];

// MODEL.md's numbers (S_φ = 0.3927 at neutral is not π/8).
#[allow(clippy::approx_constant)]
const TABLE: [Row; 3] = [
    Row {
        stroke: 0.0,
        length: 62.0,
        values: [0.1995, 0.2137, 0.2392, 0.3579, 444_135.0, 1362.7],
    },
    Row {
        stroke: 20.05,
        length: 82.051,
        values: [0.1810, 0.2077, 0.2841, 0.3927, 18_044.0, 252.0],
    },
    Row {
        stroke: 40.0,
        length: 102.0,
        values: [0.1795, 0.2013, 0.3071, 0.4017, 5_565.0, 134.6],
    },
];

#[test]
fn effective_masses_and_bending_match_model_k3() {
    let c = {
        // Columns of their own (`k3Ml[1]`, ...), whatever the model's output list holds.
        let items: Vec<String> = NAMES
            .iter()
            .chain(&["La"])
            .map(|n| format!("k3{n}[i] = {n}[i] for i in 1..6"))
            .collect();
        compile_with(&format!("output {}", items.join(", ")))
    };
    let base = c.model.values(&[]).expect("values");
    let p = |n: &str| param(&c, &base, n);
    // Actuator 1's horizontal reach from its floor swivel at the level pose (Y = Z = 0).
    let reach2 = (p("RY[1]") - p("FY[1]")).powi(2) + (p("RZ[1]") - p("FZ[1]")).powi(2);
    let settings = Settings {
        t0: 0.0,
        t1: 1e-4,
        print_interval: 1e-4,
        method: Method::Dopri5,
        ..Settings::default()
    };
    for row in &TABLE {
        // The neutral row is the model's own pose (X0 = 78); the others put actuator 1 at
        // exactly the stroke, the table level.
        let overrides = if row.stroke == 20.05 {
            Vec::new()
        } else {
            let x0 = -p("RXA") + (row.length * row.length - reach2).sqrt();
            pairs(&[("X0", x0)])
        };
        let values = c.model.values(&overrides).expect("values");
        // The outputs at t = 0 are those of the initial state (no init needed: the lets
        // depend on the pose only).
        let run = c.run_with(&values, &settings, Method::Dopri5);
        let r = &run.rows[0];
        assert_eq!(r[0], 0.0);
        let col = |n: &str| r[column(&run.columns, n)];
        let length = col("k3La[1]");
        eprintln!(
            "stroke {:6.2}: L = {length:.4}, Ml = {:.5}, Mc = {:.5}, MQ = {:.5}, Sphi = {:.5}, ke = {:.1}, omegae = {:.2}",
            length - p("LO"),
            col("k3Ml[1]"),
            col("k3Mc[1]"),
            col("k3MQ[1]"),
            col("k3Sphi[1]"),
            col("k3ke[1]"),
            col("k3omegae[1]")
        );
        assert!((length - row.length).abs() < 5e-4, "L = {length}");
        for (k, name) in NAMES.iter().enumerate() {
            // To the printed digits: within half a unit of the last one.
            let v = col(&format!("k3{name}[1]"));
            let half = 0.5 * 10f64.powi(-DECIMALS[k]);
            assert!(
                (v - row.values[k]).abs() <= half,
                "stroke {}: {name} = {v}, MODEL.md {} (±{half})",
                row.stroke,
                row.values[k]
            );
            // The other actuators are at the same length to 3e-5 in (the §11 table is
            // rounded to four decimals), so their values agree to that.
            for i in 2..=6 {
                let w = col(&format!("k3{name}[{i}]"));
                assert!(
                    (w - v).abs() <= 1e-3 * v.abs(),
                    "{name}[{i}] = {w}, {name}[1] = {v}"
                );
            }
        }
        // The closed forms are the integrals they stand for (MODEL.md §4.3), evaluated here
        // by Gauss-Legendre quadrature of the shape φ (exact for these polynomials) at each
        // actuator's length: the Gram integrals of the rigid lateral field s/L and φ, the
        // first moment S_φ and the rod's strain energy k_e = EIR·∫φ''² for a unit deflection.
        for i in 1..=6 {
            let want = gram_integrals(&|n| p(n), col(&format!("k3La[{i}]")));
            for (k, name) in NAMES[..5].iter().enumerate() {
                let v = col(&format!("k3{name}[{i}]"));
                assert!(
                    (v - want[k]).abs() <= 1e-12 * want[k].abs(),
                    "actuator {i}: {name} = {v}, by quadrature {}",
                    want[k]
                );
            }
        }
        // Cauchy-Schwarz for the Gram integrals: the actuator's 2x2 kinetic form of
        // (lateral end velocity, bending velocity) is positive definite.
        for i in 1..=6 {
            let (ml, mc, mq) = (
                col(&format!("k3Ml[{i}]")),
                col(&format!("k3Mc[{i}]")),
                col(&format!("k3MQ[{i}]")),
            );
            let margin = (ml * mq - mc * mc) / (ml * mq);
            assert!(
                margin > 0.01,
                "actuator {i}: Ml*MQ - Mc^2 = {}",
                ml * mq - mc * mc
            );
            if i == 1 {
                eprintln!("    1 - Mc^2/(Ml*MQ) = {margin:.4}");
            }
        }
    }
}

/// `M_l, M_c, MQ, S_φ, k_e` of an actuator of length `len` by quadrature (MODEL.md §4.3):
/// the cylinder pinned at the floor (inertia IAC, first moment MC·XC), the rod's mass MP
/// uniform over [L − LR, L], the shape φ = s/LC in the cylinder and the clamped-pinned rod's
/// deflection beyond it.
fn gram_integrals(p: &dyn Fn(&str) -> f64, len: f64) -> [f64; 5] {
    const GAUSS: [(f64, f64); 5] = [
        (0.0, 0.568_888_888_888_888_9),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let (lc, lr, mp, iac) = (p("LC"), p("LR"), p("MP"), p("IAC"));
    let (mc, xc, eir) = (p("MC"), p("XC"), p("EIR"));
    let mu = mp / lr;
    let a = len - lc;
    // φ and φ'' at the station s.
    let shape = |s: f64| -> (f64, f64) {
        if s <= lc {
            (s / lc, 0.0)
        } else {
            let x = s - lc;
            (
                1.0 + x / lc - len / lc * x * x * (3.0 * a - x) / (2.0 * a.powi(3)),
                -3.0 * len * (a - x) / (lc * a.powi(3)),
            )
        }
    };
    let integral = |s0: f64, s1: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        let (mid, hw) = (0.5 * (s0 + s1), 0.5 * (s1 - s0));
        GAUSS.iter().map(|&(x, w)| w * hw * f(mid + hw * x)).sum()
    };
    let rod = |f: &dyn Fn(f64) -> f64| integral(len - lr, lc, f) + integral(lc, len, f);
    [
        iac / (len * len) + mu * rod(&|s| (s / len).powi(2)),
        iac / (lc * len) + mu * rod(&|s| s / len * shape(s).0),
        iac / (lc * lc) + mu * rod(&|s| shape(s).0.powi(2)),
        mc * xc / lc + mu * rod(&|s| shape(s).0),
        eir * integral(lc, len, &|s| shape(s).1.powi(2)),
    ]
}
