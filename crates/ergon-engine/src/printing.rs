//! The derived equations as text and LaTeX, for `ergon derive`.

use std::fmt::Write;

use ergon_sym::{ExprId, Node};

use crate::Compiled;

fn is_sum(c: &Compiled, e: ExprId) -> bool {
    matches!(c.model.pool.node(e), Node::Add(_))
}

/// Larger expressions are printed as derived: expanding them could take long and would
/// not make them readable anyway.
const SIMPLIFY_LIMIT: usize = 2000;

/// The equations in their most readable form (expanded, `sin² + cos²` reduced), when that
/// is smaller than the derived form.
fn readable(c: &mut Compiled) -> ergon_mech::Equations {
    let mut eq = c.equations.clone();
    let pool = &mut c.model.pool;
    let mut simplify = |e: ExprId| {
        if pool.count_ops(&[e]) <= SIMPLIFY_LIMIT {
            pool.simplify(e)
        } else {
            e
        }
    };
    for row in eq.mass.iter_mut() {
        for m in row.iter_mut() {
            *m = simplify(*m);
        }
    }
    for f in eq.rhs.iter_mut() {
        *f = simplify(*f);
    }
    eq
}

/// The mass matrix, right-hand side and each coordinate's equation, as plain text in the model
/// language's notation.
pub fn equations_text(c: &mut Compiled) -> String {
    let eq = &readable(c);
    let pool = &c.model.pool;
    let names: Vec<&str> = c.model.coords.iter().map(|k| k.name.as_str()).collect();
    let n = names.len();
    let mut s = String::new();
    if !c.model.title.is_empty() {
        let _ = writeln!(s, "{}", c.model.title);
    }
    let _ = writeln!(
        s,
        "Equations of motion M*q'' = f, q = ({})",
        names.join(", ")
    );
    let _ = writeln!(
        s,
        "\nMass matrix M (symmetric; entries on and above the diagonal):"
    );
    for i in 0..n {
        for j in i..n {
            let _ = writeln!(
                s,
                "  M[{}, {}] = {}",
                names[i],
                names[j],
                pool.display(eq.mass[i][j])
            );
        }
    }
    let _ = writeln!(s, "\nRight-hand side f:");
    for (name, f) in names.iter().zip(&eq.rhs) {
        let _ = writeln!(s, "  f[{name}] = {}", pool.display(*f));
    }
    let _ = writeln!(s, "\nEquations:");
    let zero_id = |e: ExprId| pool.as_number(e).is_some_and(|x| x.is_zero());
    for i in 0..n {
        let mut lhs = Vec::new();
        for (j, name) in names.iter().enumerate() {
            let m = eq.mass[i][j];
            if zero_id(m) {
                continue;
            }
            let acc = format!("{name}''");
            let term = if pool.as_number(m).is_some_and(|x| x.is_one()) {
                acc
            } else if is_sum(c, m) {
                format!("({})*{acc}", pool.display(m))
            } else {
                format!("{}*{acc}", pool.display(m))
            };
            lhs.push(term);
        }
        let _ = writeln!(
            s,
            "  {}: {} = {}",
            names[i],
            lhs.join(" + "),
            pool.display(eq.rhs[i])
        );
    }
    s
}

/// The same equations as a LaTeX `aligned` block.
pub fn equations_latex(c: &mut Compiled) -> String {
    let eq = &readable(c);
    let pool = &c.model.pool;
    let n = c.model.coords.len();
    let mut s = String::from("\\begin{aligned}\n");
    let zero_id = |e: ExprId| pool.as_number(e).is_some_and(|x| x.is_zero());
    for i in 0..n {
        let mut lhs = Vec::new();
        for j in 0..n {
            let m = eq.mass[i][j];
            if zero_id(m) {
                continue;
            }
            let accel = pool.latex(c.model.coords[j].qdd);
            let term = if pool.as_number(m).is_some_and(|x| x.is_one()) {
                accel
            } else if is_sum(c, m) {
                format!("\\left({}\\right) {accel}", pool.latex(m))
            } else {
                format!("{} {accel}", pool.latex(m))
            };
            lhs.push(term);
        }
        let sep = if i + 1 < n { " \\\\" } else { "" };
        let _ = writeln!(s, "  {} &= {}{sep}", lhs.join(" + "), pool.latex(eq.rhs[i]));
    }
    s.push_str("\\end{aligned}\n");
    s
}
