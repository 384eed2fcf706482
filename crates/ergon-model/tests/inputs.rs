//! Input signals: `step`, `ramp`, `pulse`, `interp`, and `input` statements.

use ergon_model::{elaborate_with, ElabOptions, Model};
use ergon_sym::ExprId;

fn model(src: &str, opts: &ElabOptions) -> Model {
    let (module, diags) = ergon_syntax::parse(src);
    assert!(
        diags.is_empty(),
        "{}",
        ergon_syntax::render(&diags, src, "t.erg", false)
    );
    match elaborate_with(&module, src, opts) {
        Ok((m, _)) => m,
        Err(d) => panic!("{}", ergon_syntax::render(&d, src, "t.erg", false)),
    }
}

const SRC: &str = "param w = 2
coord x = 0
input u = 3*step(t - 1) + ramp(t - 2) + pulse(t - 4, 0.5)
input tab = interp(t, [0, 1, 3], [0, 2, -2])
T = 1/2*x'^2
F(x) = u + w*tab
output u, tab
";

fn at(m: &Model, e: ExprId, t: f64) -> f64 {
    let env = |s: ExprId| {
        if s == m.time {
            return Some(t);
        }
        m.params.iter().position(|p| p.symbol == s).map(|_| 2.0)
    };
    m.pool.eval(e, &env).unwrap()
}

#[test]
fn signals_have_their_values() {
    let m = model(SRC, &ElabOptions::default());
    let (u, tab) = (m.outputs[0].expr, m.outputs[1].expr);
    for (t, want) in [
        (0.5, 0.0),
        (1.0, 3.0),
        (1.5, 3.0),
        (2.5, 3.5),
        (4.2, 6.2),
        (4.5, 5.5),
    ] {
        assert!((at(&m, u, t) - want).abs() < 1e-12, "u({t})");
    }
    for (t, want) in [
        (-1.0, 0.0),
        (0.5, 1.0),
        (1.0, 2.0),
        (2.0, 0.0),
        (3.0, -2.0),
        (9.0, -2.0),
    ] {
        assert!((at(&m, tab, t) - want).abs() < 1e-12, "tab({t})");
    }
    let names: Vec<&str> = m.inputs.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["u", "tab"]);
    assert_eq!(m.inputs[0].value, u, "the model uses the definition");
    let f = m.forces[0].unwrap();
    assert!((at(&m, f, 2.5) - (3.5 + 2.0 * (2.0 - 4.0 * 1.5 / 2.0))).abs() < 1e-12);
}

#[test]
fn inputs_can_stay_symbolic() {
    let opts = ElabOptions {
        symbolic_inputs: true,
        ..ElabOptions::default()
    };
    let m = model(SRC, &opts);
    assert_eq!(
        m.pool.display(m.forces[0].unwrap()).to_string(),
        "u + w*tab"
    );
    assert_eq!(m.pool.symbol_name(m.inputs[1].symbol), Some("tab"));
}
