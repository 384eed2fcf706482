//! `ergon derive` output under snapshot tests. Each snapshot was checked against the
//! equations derived by hand (written beside each test), and the printed equations are also
//! checked numerically against those hand derivations.

mod common;

use ergon_engine::{Backend, RunOptions};
use ergon_sym::Pool;

fn derive_text(model: &str) -> String {
    let mut c = common::compile(model, Backend::Interpreter);
    ergon_engine::equations_text(&mut c)
}

/// m1 q1'' = -k1 q1 + k2 (q2 - q1) - c1 q1' + c2 (q2' - q1') - f sign(1, q1')
/// m2 q2'' = -k2 (q2 - q1) - c2 (q2' - q1') - f sign(1, q2')
#[test]
fn thesis_sample1() {
    insta::assert_snapshot!(derive_text("thesis/sample1.erg"));
}

/// m1 l^2 q1'' = -m1 g l sin q1 - 1/4 k1 l^2 sin q1 cos q1 - 1/4 c1 l^2 q1'
#[test]
fn thesis_sample2() {
    insta::assert_snapshot!(derive_text("thesis/sample2.erg"));
}

/// (m1 + m2) l1^2 th1'' + m2 l1 l2 cos(th1 - th2) th2'' = -m2 l1 l2 sin(th1 - th2) th2'^2 - (m1 + m2) g l1 sin th1
/// m2 l1 l2 cos(th1 - th2) th1'' + m2 l2^2 th2'' = m2 l1 l2 sin(th1 - th2) th1'^2 - m2 g l2 sin th2
#[test]
fn double_pendulum() {
    insta::assert_snapshot!(derive_text("double_pendulum.erg"));
}

#[test]
fn double_pendulum_latex() {
    let mut c = common::compile("double_pendulum.erg", Backend::Interpreter);
    insta::assert_snapshot!(ergon_engine::equations_latex(&mut c));
}

/// The printed (simplified) equations equal the hand derivations at random states.
#[test]
fn printed_equations_equal_hand_derivations() {
    let mut c = common::compile("double_pendulum.erg", Backend::Interpreter);
    let text = ergon_engine::equations_text(&mut c);
    // Parse every printed M entry and f back and evaluate it.
    let m = &mut c.model;
    let grab = |prefix: &str| -> String {
        text.lines()
            .find_map(|l| l.trim().strip_prefix(prefix).map(|s| s.to_string()))
            .unwrap_or_else(|| panic!("no line {prefix}"))
    };
    let names = [
        "M[th1, th1] = ",
        "M[th1, th2] = ",
        "M[th2, th2] = ",
        "f[th1] = ",
        "f[th2] = ",
    ];
    let exprs: Vec<_> = names
        .iter()
        .map(|n| m.parse_expr(&grab(n)).expect("printed text parses"))
        .collect();
    let (m1, m2, l1, l2, g) = (1.0, 1.0, 1.0, 1.0, 9.81);
    for k in 0..20 {
        let (q1, q2, w1, w2) = (
            0.3 * k as f64 - 2.0,
            1.0 - 0.2 * k as f64,
            0.1 * k as f64,
            -0.05 * k as f64,
        );
        let want = [
            (m1 + m2) * l1 * l1,
            m2 * l1 * l2 * (q1 - q2).cos(),
            m2 * l2 * l2,
            -m2 * l1 * l2 * (q1 - q2).sin() * w2 * w2 - (m1 + m2) * g * l1 * q1.sin(),
            m2 * l1 * l2 * (q1 - q2).sin() * w1 * w1 - m2 * g * l2 * q2.sin(),
        ];
        let coords = &m.coords;
        let params = &m.params;
        let env = |s| {
            if s == coords[0].q {
                Some(q1)
            } else if s == coords[1].q {
                Some(q2)
            } else if s == coords[0].qd {
                Some(w1)
            } else if s == coords[1].qd {
                Some(w2)
            } else {
                params
                    .iter()
                    .find(|p| p.symbol == s)
                    .map(|p| if p.name == "g" { g } else { 1.0 })
            }
        };
        for (e, w) in exprs.iter().zip(want) {
            let v = m.pool.eval(*e, &env).unwrap();
            assert!((v - w).abs() < 1e-12 * (1.0 + w.abs()), "{v} vs {w}");
        }
    }
}

/// Printed with its shared subexpressions named, an expression is a fraction of its length
/// and means the same: the names as `let`s of a model, and both texts as its outputs, give
/// the same numbers.
#[test]
fn shared_subexpressions_print_once_and_mean_the_same() {
    // e_k = (e_{k-1} + x)*(e_{k-1} - y), k = 1..8: 25 nodes, a tree of about 2^9.
    let mut p = Pool::new();
    let (x, y) = (p.symbol("x"), p.symbol("y"));
    let mut e = p.add(x, y);
    for _ in 0..8 {
        let a = p.add(e, x);
        let b = p.sub(e, y);
        e = p.mul(a, b);
    }
    let names = p.shared_names(&[e], 3, "w");
    assert!(!names.is_empty());
    let full = p.display(e).to_string();
    let named = p.display_named(e, &names).to_string();
    assert!(
        named.len() * 20 < full.len(),
        "{} against {} characters",
        named.len(),
        full.len()
    );
    assert!(p.tree_size(&[e]) > 500, "{}", p.tree_size(&[e]));
    let mut src = String::from("param x = 0.3, y = 0.7\ncoord q = 0, q' = 0\nT = 1/2*q'^2\n");
    for (name, d) in names.definitions() {
        src.push_str(&format!(
            "let {name} = {}\n",
            p.display_definition(d, &names)
        ));
    }
    src.push_str(&format!(
        "output named = {named}, whole = {full}\nsim stop = 0.1, print = 0.1\n"
    ));
    let loaded = ergon_engine::load(&src).unwrap_or_else(|d| panic!("{d:?}\n{src}"));
    let c = ergon_engine::compile(loaded.model, Backend::Interpreter).expect("compiles");
    let run = c.run(&RunOptions::default()).expect("runs");
    let (a, b) = (run.rows[0][1], run.rows[0][2]);
    assert!(a.is_finite() && a != 0.0, "{a}");
    assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} against {b}");
}

/// The DDTS table's equations, 167 MB written out whole, print in a few hundred kilobytes
/// (before, the expansion for printing ran the machine out of memory).
#[test]
fn the_ddts_equations_print_with_their_shared_subexpressions_named() {
    let text = derive_text("ddts/active_table.erg");
    assert!(text.len() < 1_000_000, "{} bytes", text.len());
    assert!(
        text.contains("\nShared subexpressions ("),
        "{}",
        &text[..500]
    );
    assert!(text.contains("\n  M[X, X] = "));
    assert!(text.contains("\n  ze[6]: "));
}
