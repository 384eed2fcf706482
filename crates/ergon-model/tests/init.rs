//! Elaboration of `init`: unknowns resolved to coordinates, velocities, states and
//! parameters (families and loops expanded), residuals built, and the rules checked.

use ergon_model::{elaborate, Model, Unknown};

fn model(src: &str) -> (Model, Vec<String>) {
    let (module, diags) = ergon_syntax::parse(src);
    assert!(diags.is_empty(), "{diags:?}");
    match elaborate(&module, src) {
        Ok((m, warnings)) => (m, warnings.into_iter().map(|d| d.message).collect()),
        Err(d) => panic!("{}", ergon_syntax::render(&d, src, "test.erg", false)),
    }
}

fn errors(src: &str) -> Vec<String> {
    let (module, diags) = ergon_syntax::parse(src);
    assert!(diags.is_empty(), "{diags:?}");
    match elaborate(&module, src) {
        Ok(_) => Vec::new(),
        Err(d) => d.into_iter().map(|d| d.message).collect(),
    }
}

const BASE: &str = "param c = 2, w = 1
coord x = 1, x' = 0
state p[i in 1..3] = i : p[i]' = c*i - p[i]*x''
T = 1/2*x'^2
V = 1/2*x^2
";

#[test]
fn steady_expands_a_family_and_makes_state_derivatives_the_residuals() {
    let (m, _) = model(&format!("{BASE}init steady x, p\n"));
    let init = &m.inits[0];
    assert!(init.steady);
    assert_eq!(
        init.unknowns,
        [
            Unknown::Position(0),
            Unknown::State(0),
            Unknown::State(1),
            Unknown::State(2)
        ]
    );
    assert_eq!(init.at_rest, [0]);
    // x'' for the coordinate; each state's equation (not the symbol p[i]') for the states.
    assert_eq!(init.residuals[0], m.coords[0].qdd);
    for (k, s) in m.states.iter().enumerate() {
        assert_eq!(init.residuals[k + 1], s.rate);
    }
}

#[test]
fn solve_loops_arrays_and_parameters() {
    let (mut m, warnings) = model(&format!(
        "{BASE}param r = 5\ninit solve p[i] for i in 1..2, w, p[3] : p[i] = r*i for i in 1..2, [w, p[3]] = [3, 7]\n"
    ));
    let init = m.inits[0].clone();
    assert!(!init.steady);
    assert_eq!(
        init.unknowns,
        [
            Unknown::State(0),
            Unknown::State(1),
            Unknown::Param(1),
            Unknown::State(2)
        ]
    );
    // LHS - RHS of each element, in order.
    let want = ["p[1] - r", "p[2] - 2*r", "w - 3", "p[3] - 7"];
    for (r, w) in init.residuals.iter().zip(want) {
        let w = m.parse_expr(w).unwrap();
        assert_eq!(*r, w, "{}", m.pool.display(*r));
    }
    // `r` is used by the init equations only: it is not reported as unused.
    assert!(warnings.iter().all(|w| !w.contains("`r`")), "{warnings:?}");
}

#[test]
fn rules_of_the_unknowns_and_the_counts() {
    assert_eq!(
        errors(&format!("{BASE}init solve x, x' : x = 1\n")),
        ["`init solve` has 2 unknowns but 1 equation"]
    );
    assert_eq!(
        errors(&format!("{BASE}init steady x''\n")),
        ["`x''` is an acceleration: it follows from the equations of motion"]
    );
    assert_eq!(
        errors(&format!("{BASE}init steady p[1]'\n")),
        ["`p[1]'` is a state's derivative: it follows from its equation"]
    );
    assert_eq!(
        errors(&format!("{BASE}init steady t\n")),
        ["`t` is the time: it is computed, not given"]
    );
    assert_eq!(
        errors(&format!("{BASE}init steady p[2]\ninit steady p\n")),
        ["`p[2]` is solved for twice"]
    );
    assert_eq!(
        errors(&format!(
            "{BASE}param n = 2\nparam q[1..n] = 1\ninit solve n : n = 3\n"
        )),
        ["`n` fixes the size of the model and cannot be solved for"]
    );
}
