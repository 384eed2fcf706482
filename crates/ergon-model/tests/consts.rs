//! `const`: numbers fixed at elaboration. An `if` on one chooses its branch there, a range
//! may use one, and `--set` of one is applied before elaboration (it is structural).

use ergon_model::{elaborate_with, ElabOptions, Model};

fn model(src: &str, overrides: &[(&str, f64)]) -> Model {
    let (module, diags) = ergon_syntax::parse(src);
    assert!(
        !diags
            .iter()
            .any(|d| d.severity == ergon_syntax::Severity::Error),
        "{}",
        ergon_syntax::render(&diags, src, "test.erg", false)
    );
    let opts = ElabOptions {
        overrides: overrides.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        ..ElabOptions::default()
    };
    elaborate_with(&module, src, &opts)
        .map(|(m, _)| m)
        .unwrap_or_else(|d| panic!("{}", ergon_syntax::render(&d, src, "test.erg", false)))
}

const SRC: &str = "\
const MODE = 2
param k = 3, m = 1
coord x = 1, x' = 0
let stiff = if MODE == 2 then 2*k else sqrt(k)
T = 1/2*m*x'^2
V = 1/2*stiff*x^2
";

fn potential(m: &Model) -> String {
    let v = m.energies.potential.expect("V is given");
    m.pool.display(v).to_string()
}

#[test]
fn an_if_on_a_const_keeps_one_branch() {
    let m = model(SRC, &[]);
    assert_eq!(potential(&m), "k*x^2");
    assert_eq!(m.structural, vec![("MODE".to_string(), 2.0)]);
    // `--set MODE=1` before elaboration takes the other branch.
    let m = model(SRC, &[("MODE", 1.0)]);
    assert_eq!(potential(&m), "1/2*sqrt(k)*x^2");
    // At run time the const may be "set" only to the value it was elaborated with.
    assert!(m.values(&[("MODE".into(), 1.0)]).is_ok());
    assert!(m.values(&[("MODE".into(), 2.0)]).is_err());
}

#[test]
fn a_const_may_size_a_family_and_be_computed_from_parameters() {
    let src = "\
param base = 2
const N = base + 1
param m[1..N] = 1
coord q[1..N] = 0, q[1..N]' = 0
T = 1/2*sum(m[i]*q[i]'^2 for i in 1..N)
";
    let m = model(src, &[]);
    assert_eq!(m.coords.len(), 3);
    // The parameter it is computed from becomes structural with it.
    assert!(m.structural.iter().any(|(n, v)| n == "base" && *v == 2.0));
    assert_eq!(model(src, &[("N", 5.0)]).coords.len(), 5);
}

#[test]
fn initial_freezes_the_coordinates_and_keeps_the_velocities() {
    // `initial(e)`: e with every coordinate at its declared initial value.
    let src = "\
param m = 2, x0 = 3
coord x = x0, x' = 0
T = initial(1/2*m*x^2*x'^2)
";
    let m = model(src, &[]);
    let t = m.energies.kinetic.expect("T is given");
    assert_eq!(m.pool.display(t).to_string(), "1/2*m*x'^2*x0^2");
}

#[test]
fn the_parameters_of_an_option_that_is_off_are_not_reported_unused() {
    // `gas` is read only through the lets `ratio` and `soft`, which only the branch of the
    // option that is off names; `lonely` is used by nothing and is reported.
    let src = "\
const GAS = 0
param k = 3, m = 1, gas = 0.01, patm = 14.7, lonely = 2
coord x = 1, x' = 0
let ratio = gas*patm/(patm + x^2)
let soft = k/(1 + ratio)
let stiff = if GAS == 1 then soft else k
T = 1/2*m*x'^2
V = 1/2*stiff*x^2
";
    let (module, _) = ergon_syntax::parse(src);
    let (_, diags) = elaborate_with(&module, src, &ElabOptions::default()).expect("elaborates");
    let unused: Vec<&str> = diags
        .iter()
        .filter(|d| d.message.ends_with("is never used"))
        .map(|d| d.message.as_str())
        .collect();
    assert_eq!(unused, vec!["parameter `lonely` is never used"]);
}
