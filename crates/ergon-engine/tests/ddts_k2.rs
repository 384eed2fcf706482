//! MODEL.md §12 K2: the open-loop ("locked valve") frequencies of the table on its fluid
//! columns, from the exact linearization (`Compiled::linearize`, as `ergon linearize --set
//! KG=0 --set FF=0`) at the INITIL point of §8; and the NULL_BIAS flag of §6: without the
//! null trim the table settles by the valve's null shift Q0_eq/(KG·KF).

mod ddts_common;

use ddts_common::{column, compile_text, compile_with, param, set, source};
use ergon_engine::Oscillation;

/// §12 K2: the six table modes (Hz), ±0.5 %.
const TABLE_HZ: [f64; 6] = [10.51, 10.52, 15.80, 20.39, 20.49, 22.09];

#[test]
fn locked_valve_frequencies_match_model_k2() {
    let mut c = compile_text(&source());
    // KG = 0 locks the valve (no flow whatever the error voltage); FF = 0 removes the
    // Coulomb band, whose slope FF/V_bw would otherwise be a 5000 lb s/in damper.
    let lin = c
        .linearize(&set(&[("KG", 0.0), ("FF", 0.0)]), None)
        .expect("the INITIL point and its linearization");
    let mut osc: Vec<Oscillation> = lin.oscillations.clone();
    osc.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    for o in &osc {
        eprintln!(
            "  {:8.3} Hz  zeta {:.4}  (damped {:.3} Hz)",
            o.natural_hz, o.damping_ratio, o.damped_hz
        );
    }
    // The table modes: every oscillation between 5 and 30 Hz, exactly six of them.
    let table: Vec<&Oscillation> = osc
        .iter()
        .filter(|o| o.natural_hz > 5.0 && o.natural_hz < 30.0)
        .collect();
    assert_eq!(table.len(), 6, "table modes: {table:?}");
    for (o, want) in table.iter().zip(TABLE_HZ) {
        let rel = o.natural_hz / want - 1.0;
        eprintln!(
            "table mode {:.3} Hz (MODEL.md {want}): {:+.3} %, zeta {:.4}",
            o.natural_hz,
            100.0 * rel,
            o.damping_ratio
        );
        assert!(rel.abs() < 5e-3, "{} Hz vs {want} Hz", o.natural_hz);
        // ζ ≈ 0.021–0.023 from BP, CP and KC.
        assert!(
            o.damping_ratio > 0.020 && o.damping_ratio < 0.024,
            "zeta {}",
            o.damping_ratio
        );
    }
    // The bending modes: twelve between 30 and 60 Hz, 40.1–41.5 Hz (±0.5 %), ζ = 0.020.
    let bending: Vec<&Oscillation> = osc
        .iter()
        .filter(|o| o.natural_hz > 30.0 && o.natural_hz < 60.0)
        .collect();
    assert_eq!(bending.len(), 12, "bending modes: {bending:?}");
    let (lo, hi) = (bending[0].natural_hz, bending[11].natural_hz);
    eprintln!("bending modes {lo:.3} .. {hi:.3} Hz (MODEL.md 40.1 .. 41.5)");
    assert!(
        (lo / 40.1 - 1.0).abs() < 5e-3,
        "lowest bending mode {lo} Hz"
    );
    assert!(
        (hi / 41.5 - 1.0).abs() < 5e-3,
        "highest bending mode {hi} Hz"
    );
    for o in &bending {
        assert!(
            (o.damping_ratio - 0.020).abs() < 1e-3,
            "bending zeta {}",
            o.damping_ratio
        );
    }
    // The point is §8's INITIL pose: the neutral pose at rest with the K1 pressures.
    let p1 = lin.state[lin.state_names.iter().position(|n| n == "P1[1]").unwrap()];
    assert!((p1 - 1203.81).abs() < 0.12, "P1[1] = {p1}");
    // Every mode decays, except the slow drift of the pose on leaking locked columns:
    // six real eigenvalues within 0.01 1/s of zero (the valve no longer holds the position;
    // the geometric stiffness of the piston forces and gravity is all there is). Two of them
    // are equal to 6e-9 1/s, and rounding may split such a pair into a complex one with an
    // imaginary part of that size.
    let drift: Vec<f64> = lin
        .eigenvalues
        .iter()
        .filter(|e| e.1.abs() < 1e-6 && e.0 != 0.0 && e.0.abs() < 0.01)
        .map(|e| e.0)
        .collect();
    eprintln!("slow pose drift eigenvalues (1/s): {drift:?}");
    assert_eq!(drift.len(), 6);
    for &(re, im) in &lin.eigenvalues {
        assert!(
            re < 0.0 || (im.abs() < 1e-6 && re.abs() < 0.01),
            "eigenvalue {re} + {im}i"
        );
    }
}

#[test]
fn without_the_null_bias_the_table_settles_by_the_null_shift() {
    // MODEL.md §6: e_null = Q0_eq/KG trims the valve null (NULL_BIAS, default on); without it
    // the static length error is Q0_eq/(KG·KF). The run starts from INITIL's pressures and
    // settles there.
    let c = compile_with("output k2lerr = lc[1] - La[1], k2rise = X - X0");
    let opts = set(&[("DLTAI", 0.0), ("NULL_BIAS", 0.0)]);
    let (values, _, method, settings) = c.prepare(&opts).expect("prepares");
    let q0eq = param(&c, &values, "Q0eq[1]");
    let enull = param(&c, &values, "enull[1]");
    let want = q0eq / (param(&c, &values, "KG[1]") * param(&c, &values, "KF[1]"));
    eprintln!(
        "Q0eq = {q0eq:.5} in^3/s, e_null = {enull}, expected length error {:.4} mil",
        1e3 * want
    );
    assert!((q0eq + 1.4548).abs() < 1e-3, "Q0eq = {q0eq}");
    assert_eq!(enull, 0.0);
    // The common-mode pressure relaxes through the leakage in about 0.5 s.
    let settings = ergon_solve::Settings {
        t1: 4.0,
        print_interval: 0.1,
        ..settings
    };
    let run = c.run_with(&values, &settings, method);
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let at = |k: usize, n: &str| run.rows[k][column(&run.columns, n)];
    let last = run.rows.len() - 1;
    let err = at(last, "k2lerr");
    eprintln!(
        "NULL_BIAS = 0: length error {:.4} mil at t = {} (MODEL.md §12 K1 prints -3.637 mil), c.g. rise {:.4} mil",
        1e3 * err,
        run.rows[last][0],
        1e3 * at(last, "k2rise")
    );
    assert!(at(0, "k2lerr").abs() < 1e-12);
    assert!((err - want).abs() < 1e-3 * want.abs(), "{err} vs {want}");
    // Settled: the error no longer moves over the last 0.5 s.
    for k in [10, 20, 30] {
        eprintln!("  t = {}: {:.5} mil", run.rows[k][0], 1e3 * at(k, "k2lerr"));
    }
    let before = at(last - 5, "k2lerr");
    assert!(
        (err - before).abs() < 1e-5 * want.abs(),
        "{before} -> {err}"
    );
}

/// The locked-valve table modes (Hz) of a model text, sorted.
fn table_modes(text: &str) -> Vec<f64> {
    let mut c = compile_text(text);
    let lin = c
        .linearize(&set(&[("KG", 0.0), ("FF", 0.0)]), None)
        .expect("the INITIL point and its linearization");
    let mut hz: Vec<f64> = lin
        .oscillations
        .iter()
        .map(|o| o.natural_hz)
        .filter(|&f| f > 5.0 && f < 30.0)
        .collect();
    hz.sort_by(f64::total_cmp);
    hz
}

#[test]
fn the_1_2_3_euler_sequence_gives_the_same_table_modes() {
    // MODEL.md §2's alternative (`const EULER = 123`): the angles mean rotations about other
    // axes, the physics is the same, so at the neutral pose (all angles zero) the modes are.
    let base = source();
    let alt = base.replace("const EULER = 231", "const EULER = 123");
    assert_ne!(alt, base, "the model declares `const EULER = 231`");
    let (a, b) = (table_modes(&base), table_modes(&alt));
    assert_eq!(a.len(), 6, "{a:?}");
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x / y - 1.0).abs() < 1e-9,
            "2-3-1 {a:?} against 1-2-3 {b:?}"
        );
    }
}

#[test]
fn the_uniform_sine_bending_model_gives_the_18_hz_mode_of_model_section_4_8() {
    // MODEL.md §4.8 (`const BENDING = 1`): k_e = 6560 lb/in, MQ = 0.515, ω_e = 112.9 rad/s
    // (18.0 Hz) in the sample, against 40.1 Hz for the default shape. The six bending pairs
    // that are not coupled to the table sit at ω_e itself.
    let text = source().replace("const BENDING = 0", "const BENDING = 1");
    assert_ne!(text, source(), "the model declares `const BENDING = 0`");
    let mut c = compile_text(&text);
    let lin = c
        .linearize(&set(&[("KG", 0.0), ("FF", 0.0)]), None)
        .expect("the INITIL point and its linearization");
    let want = 112.9 / std::f64::consts::TAU;
    let at_omega_e = lin
        .oscillations
        .iter()
        .filter(|o| (o.natural_hz / want - 1.0).abs() < 1e-3)
        .count();
    let hz: Vec<f64> = lin.oscillations.iter().map(|o| o.natural_hz).collect();
    assert_eq!(at_omega_e, 6, "bending modes near {want} Hz: {hz:?}");
}

#[test]
fn p_delta_softens_the_bending_stiffness_by_about_0_4_percent() {
    // MODEL.md §4.7 (`const PDELTA = 1`): k_e,eff = k_e − FP·L/(LC·a) under compression,
    // "about 0.4 % in the sample"; the bending frequencies fall by half of that.
    let lowest_bending = |text: &str| {
        let mut c = compile_text(text);
        let lin = c
            .linearize(&set(&[("KG", 0.0), ("FF", 0.0)]), None)
            .expect("the INITIL point and its linearization");
        lin.oscillations
            .iter()
            .map(|o| o.natural_hz)
            .filter(|&f| f > 30.0)
            .fold(f64::INFINITY, f64::min)
    };
    let base = source();
    let soft = base.replace("const PDELTA = 0", "const PDELTA = 1");
    assert_ne!(soft, base, "the model declares `const PDELTA = 0`");
    let ratio = (lowest_bending(&soft) / lowest_bending(&base)).powi(2);
    eprintln!("k_e,eff / k_e = {ratio:.5}");
    assert!((0.993..0.999).contains(&ratio), "stiffness ratio {ratio}");
}
