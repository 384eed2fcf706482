//! The n-link pendulum shared by the tests: symbols and kinetic energy built the way
//! Lagrange's method does, through `TimeDerivative`.

// Each test binary that includes this module uses a part of it.
#![allow(dead_code)]

use ergon_sym::{ExprId, Pool, TimeDerivative};

/// The symbols and kinetic energy of an n-link pendulum of equal links (mass m, length l).
pub struct NLink {
    pub m: ExprId,
    pub l: ExprId,
    pub q: Vec<ExprId>,
    pub qd: Vec<ExprId>,
    /// T = Σ ½ m |v_k|², with the link ends at Σ l (sin q, −cos q).
    pub kinetic: ExprId,
}

/// Builds the n-link pendulum's kinetic energy in `p`.
pub fn nlink(p: &mut Pool, n: usize) -> NLink {
    let t = p.symbol("t");
    let m = p.symbol("m");
    let l = p.symbol("l");
    let q: Vec<_> = (1..=n).map(|i| p.symbol(&format!("q{i}"))).collect();
    let qd: Vec<_> = (1..=n).map(|i| p.symbol(&format!("q{i}'"))).collect();
    let qdd: Vec<_> = (1..=n).map(|i| p.symbol(&format!("q{i}''"))).collect();
    let map = q
        .iter()
        .zip(&qd)
        .chain(qd.iter().zip(&qdd))
        .map(|(&a, &b)| (a, b));
    let mut dt = TimeDerivative::new(t, map);
    let half = p.rational(1, 2);
    let (mut x, mut y) = (p.zero(), p.zero());
    let mut terms = Vec::new();
    for &qk in &q {
        let (s, c) = (p.sin(qk), p.cos(qk));
        let (ls, lc) = (p.mul(l, s), p.mul(l, c));
        x = p.add(x, ls);
        y = p.sub(y, lc);
        let (vx, vy) = (dt.apply(p, x), dt.apply(p, y));
        let (vx2, vy2) = (p.powi(vx, 2), p.powi(vy, 2));
        let v2 = p.add(vx2, vy2);
        terms.push(p.product(&[half, m, v2]));
    }
    let kinetic = p.sum(&terms);
    NLink {
        m,
        l,
        q,
        qd,
        kinetic,
    }
}
