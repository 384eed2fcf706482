//! Butcher order conditions of every tableau, over all rooted trees up to order 8.

use ergon_solve::{
    ErrorEstimate, Tableau, DOP853, DOPRI5, ENGLAND_ONE_STEP, ENGLAND_TWO_STEP, EULER, MERSON, RK4,
};

/// A rooted tree as the sorted list of its subtrees' indices, with its order and density γ.
struct Tree {
    order: usize,
    children: Vec<usize>,
    gamma: f64,
}

/// All rooted trees up to `max_order`, each child list non-decreasing so every tree appears
/// once.
fn trees(max_order: usize) -> Vec<Tree> {
    let mut all = vec![Tree {
        order: 1,
        children: vec![],
        gamma: 1.0,
    }];
    for order in 2..=max_order {
        let mut forests = Vec::new();
        forests_of(&all, order - 1, 0, &mut Vec::new(), &mut forests);
        for children in forests {
            let gamma = order as f64 * children.iter().map(|&c| all[c].gamma).product::<f64>();
            all.push(Tree {
                order,
                children,
                gamma,
            });
        }
    }
    all
}

fn forests_of(
    all: &[Tree],
    remaining: usize,
    min_idx: usize,
    cur: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    if remaining == 0 {
        out.push(cur.clone());
        return;
    }
    for i in min_idx..all.len() {
        if all[i].order <= remaining {
            cur.push(i);
            forests_of(all, remaining - all[i].order, i, cur, out);
            cur.pop();
        }
    }
}

/// Stage vectors Φ(τ)_i: 1 for the single node, Π_children (A Φ(child))_i otherwise.
fn stage_weights(tab: &Tableau, trees: &[Tree]) -> Vec<Vec<f64>> {
    let s = tab.stages();
    let mut phi: Vec<Vec<f64>> = Vec::new();
    for t in trees {
        let mut v = vec![1.0; s];
        for &c in &t.children {
            for (i, vi) in v.iter_mut().enumerate() {
                let a_phi: f64 = tab.a[i].iter().zip(&phi[c]).map(|(a, p)| a * p).sum();
                *vi *= a_phi;
            }
        }
        phi.push(v);
    }
    phi
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Largest residual of b·Φ(τ) = 1/γ(τ) over the trees of exactly `order`.
fn residual(w: &[f64], trees: &[Tree], phi: &[Vec<f64>], order: usize) -> f64 {
    trees
        .iter()
        .zip(phi)
        .filter(|(t, _)| t.order == order)
        .map(|(t, p)| (dot(w, p) - 1.0 / t.gamma).abs())
        .fold(0.0, f64::max)
}

/// Largest |e·Φ(τ)| over the trees of exactly `order` (an error estimate must vanish there).
fn annihilation(e: &[f64], trees: &[Tree], phi: &[Vec<f64>], order: usize) -> f64 {
    trees
        .iter()
        .zip(phi)
        .filter(|(t, _)| t.order == order)
        .map(|(_, p)| dot(e, p).abs())
        .fold(0.0, f64::max)
}

const TOL: f64 = 1e-12;

fn check_tableau(tab: &Tableau) {
    let s = tab.stages();
    assert_eq!(tab.c.len(), s, "{}", tab.name);
    assert_eq!(tab.a.len(), s, "{}", tab.name);
    for (i, row) in tab.a.iter().enumerate() {
        assert_eq!(row.len(), i, "{} row {i}", tab.name);
        let sum: f64 = row.iter().sum();
        assert!((sum - tab.c[i]).abs() < TOL, "{}: row sum {i}", tab.name);
    }
    let ts = trees(tab.order as usize + 1);
    let phi = stage_weights(tab, &ts);
    let p = tab.order as usize;
    for order in 1..=p {
        let r = residual(tab.b, &ts, &phi, order);
        assert!(r < TOL, "{}: order-{order} residual {r:e}", tab.name);
    }
    // The order is exact: some order-(p+1) condition fails.
    let r = residual(tab.b, &ts, &phi, p + 1);
    assert!(r > 1e-6, "{}: also satisfies order {}", tab.name, p + 1);
    if tab.fsal {
        let last = &tab.a[s - 1];
        assert!(last.iter().zip(tab.b).all(|(a, b)| (a - b).abs() < TOL));
        assert_eq!(tab.b[s - 1], 0.0);
    }
}

#[test]
fn rooted_tree_counts_are_right() {
    let ts = trees(8);
    let counts: Vec<usize> = (1..=8)
        .map(|o| ts.iter().filter(|t| t.order == o).count())
        .collect();
    assert_eq!(counts, [1, 1, 2, 4, 9, 20, 48, 115]);
}

#[test]
fn propagated_solutions_have_their_order() {
    for tab in [
        &EULER,
        &RK4,
        &DOPRI5,
        &DOP853,
        &MERSON,
        &ENGLAND_ONE_STEP,
        &ENGLAND_TWO_STEP,
    ] {
        check_tableau(tab);
    }
}

/// The error weights vanish on every tree up to `q` and not on some tree of order q+1.
fn check_estimator(tab: &Tableau, e: &[f64], q: usize) {
    let ts = trees(q + 1);
    let phi = stage_weights(tab, &ts);
    for order in 1..=q {
        let r = annihilation(e, &ts, &phi, order);
        assert!(
            r < TOL,
            "{}: estimate nonzero at order {order} ({r:e})",
            tab.name
        );
    }
    assert!(annihilation(e, &ts, &phi, q + 1) > 1e-6, "{}", tab.name);
}

fn weights(tab: &Tableau) -> Vec<f64> {
    match tab.error {
        ErrorEstimate::Weights(e) => e.to_vec(),
        ErrorEstimate::Embedded(bh) => tab.b.iter().zip(bh).map(|(b, h)| b - h).collect(),
        _ => panic!("{} has no single estimate", tab.name),
    }
}

#[test]
fn error_estimates_have_their_order() {
    // Each estimate is O(h^(q+1)): it annihilates all trees up to order q.
    check_estimator(&DOPRI5, &weights(&DOPRI5), 4);
    check_estimator(&MERSON, &weights(&MERSON), 3);
    check_estimator(&ENGLAND_ONE_STEP, &weights(&ENGLAND_ONE_STEP), 4);
    check_estimator(&ENGLAND_TWO_STEP, &weights(&ENGLAND_TWO_STEP), 4);
}

#[test]
fn england_one_step_estimate_is_the_fifth_order_solution() {
    // b + e is England's b* = (14, 0, 0, 35, 162, 125)/336, a 5th-order solution.
    let e = weights(&ENGLAND_ONE_STEP);
    let bstar: Vec<f64> = ENGLAND_ONE_STEP
        .b
        .iter()
        .zip(&e)
        .map(|(b, e)| b + e)
        .collect();
    let ts = trees(5);
    let phi = stage_weights(&ENGLAND_ONE_STEP, &ts);
    for order in 1..=5 {
        assert!(residual(&bstar, &ts, &phi, order) < TOL);
    }
    let want = [14.0, 0.0, 0.0, 35.0, 162.0, 125.0].map(|v| v / 336.0);
    for (a, b) in bstar.iter().zip(want) {
        assert!((a - b).abs() < 1e-15);
    }
}

#[test]
fn merson_estimate_is_a_fifth_of_the_solution_difference() {
    // R = |y1 - y2|/5 with y1 the order-3 auxiliary solution (1/2, 0, -3/2, 2, 0).
    let e = weights(&MERSON);
    let aux = [0.5, 0.0, -1.5, 2.0, 0.0];
    for ((ei, bi), ai) in e.iter().zip(MERSON.b).zip(aux) {
        assert!((ei - 0.2 * (ai - bi)).abs() < 1e-15);
    }
}

#[test]
fn dop853_estimators_have_orders_five_and_three() {
    let ErrorEstimate::Dop853 { e5, b3 } = DOP853.error else {
        panic!("DOP853 lacks its estimators");
    };
    check_estimator(&DOP853, e5, 5);
    let ts = trees(4);
    let phi = stage_weights(&DOP853, &ts);
    for order in 1..=3 {
        assert!(residual(b3, &ts, &phi, order) < TOL, "b3 order {order}");
    }
    assert!(residual(b3, &ts, &phi, 4) > 1e-6);
}
