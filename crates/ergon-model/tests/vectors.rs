//! Vectors, matrices and rotations: expansion to scalar expressions, checked numerically.
#![allow(clippy::needless_range_loop)] // index loops mirror the matrix notation

use ergon_model::{elaborate, Model};
use ergon_sym::ExprId;

fn model(src: &str) -> Model {
    let (module, diags) = ergon_syntax::parse(src);
    assert!(
        diags.is_empty(),
        "{}",
        ergon_syntax::render(&diags, src, "t.erg", false)
    );
    match elaborate(&module, src) {
        Ok((m, _)) => m,
        Err(d) => panic!("{}", ergon_syntax::render(&d, src, "t.erg", false)),
    }
}

/// The values of the outputs, with the parameters at their values and the coordinates
/// at their initial values.
fn outputs(m: &Model) -> Vec<(String, f64)> {
    let v = m.values(&[]).unwrap();
    let env = |s: ExprId| {
        if let Some(i) = m.params.iter().position(|p| p.symbol == s) {
            return Some(v.params[i]);
        }
        if let Some(i) = m.coords.iter().position(|c| c.q == s) {
            return Some(v.x0[i]);
        }
        if let Some(i) = m.coords.iter().position(|c| c.qd == s) {
            return Some(v.v0[i]);
        }
        (s == m.time).then_some(0.7)
    };
    m.outputs
        .iter()
        .map(|o| (o.name.clone(), m.pool.eval(o.expr, &env).unwrap()))
        .collect()
}

fn rot(axis: char, a: f64) -> [[f64; 3]; 3] {
    let (c, s) = (a.cos(), a.sin());
    match axis {
        'x' => [[1., 0., 0.], [0., c, -s], [0., s, c]],
        'y' => [[c, 0., s], [0., 1., 0.], [-s, 0., c]],
        _ => [[c, -s, 0.], [s, c, 0.], [0., 0., 1.]],
    }
}

fn mul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

const SEQUENCES: [&str; 12] = [
    "xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
];

#[test]
fn all_twelve_sequences_are_products_of_elementary_rotations_and_orthogonal() {
    let (a, b, c) = (0.3, -1.1, 2.2);
    for seq in SEQUENCES {
        let src = format!(
            "param a = {a}, b = {b}, c = {c}\ncoord q = 0\nT = 1/2*q'^2\n\
             let R = rot(\"{seq}\", a, b, c)\nlet S = rot_{seq}(a, b, c)\n\
             let I = transpose(R)*R\noutput R, S, I\n"
        );
        let m = model(&src);
        let out = outputs(&m);
        let axes: Vec<char> = seq.chars().collect();
        let want = mul(mul(rot(axes[0], a), rot(axes[1], b)), rot(axes[2], c));
        for i in 0..3 {
            for j in 0..3 {
                let k = 3 * i + j;
                assert_eq!(out[k].0, format!("R[{},{}]", i + 1, j + 1));
                assert!((out[k].1 - want[i][j]).abs() < 1e-14, "{seq} {i}{j}");
                assert!((out[9 + k].1 - want[i][j]).abs() < 1e-14, "rot_{seq}");
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((out[18 + k].1 - id).abs() < 1e-14, "{seq} orthogonal");
            }
        }
    }
    // Digits name the same sequences.
    let m = model("param a = 1, b = 2, c = 3\ncoord q = 0\nT = 1/2*q'^2\noutput R = rot(\"231\", a, b, c) - rot_yzx(a, b, c)\n");
    assert!(outputs(&m).iter().all(|(_, v)| v.abs() < 1e-15));
}

#[test]
fn the_ddts_attitude_matrix_is_rot_yzx() {
    // MODEL.md §2: A = R2(θ)·R3(ψ)·R1(φ), written out.
    let (th, ps, ph) = (0.2f64, -0.4f64, 0.9f64);
    let src = format!(
        "param th = {th}, ps = {ps}, ph = {ph}\ncoord q = 0\nT = 1/2*q'^2\noutput A = rot(\"yzx\", th, ps, ph)\n"
    );
    let out = outputs(&model(&src));
    let (ct, st, cs, ss, cf, sf) = (th.cos(), th.sin(), ps.cos(), ps.sin(), ph.cos(), ph.sin());
    let want = [
        ct * cs,
        st * sf - ct * ss * cf,
        st * cf + ct * ss * sf,
        ss,
        cs * cf,
        -cs * sf,
        -st * cs,
        ct * sf + st * ss * cf,
        ct * cf - st * ss * sf,
    ];
    for (k, w) in want.iter().enumerate() {
        assert!((out[k].1 - w).abs() < 1e-14, "A entry {k}");
    }
}

#[test]
fn vector_algebra() {
    let m = model(
        "param a[1..3] = [1, 2, 3], b = [-2, 0.5, 4]
coord q = 0.3
let r = rot_z(q)*[2, 0, 0]
let M = [[1, 2, 0], [0, 1, 0], [3, 0, 1]]
T = 1/2*norm(r')^2
output c = cross(a, b), d = dot(a, b), s = skew(a)*b, n = norm(b), p = M*a - 2*a/4, r, rd = r', mm = M*transpose(M)
",
    );
    let out = outputs(&m);
    let get = |name: &str| out.iter().find(|(n, _)| n == name).unwrap().1;
    let (a, b) = ([1.0, 2.0, 3.0], [-2.0, 0.5, 4.0]);
    let c = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    for i in 0..3 {
        assert!((get(&format!("c[{}]", i + 1)) - c[i]).abs() < 1e-14);
        assert!(
            (get(&format!("s[{}]", i + 1)) - c[i]).abs() < 1e-14,
            "skew(a)*b = a x b"
        );
    }
    assert_eq!(get("d"), 11.0);
    assert!((get("n") - (4.0f64 + 0.25 + 16.0).sqrt()).abs() < 1e-14);
    assert_eq!([get("p[1]"), get("p[2]"), get("p[3]")], [4.5, 1.0, 4.5]);
    assert!((get("r[1]") - 2.0 * 0.3f64.cos()).abs() < 1e-14);
    assert!((get("r[2]") - 2.0 * 0.3f64.sin()).abs() < 1e-14);
    assert_eq!(get("rd[1]"), 0.0, "q' starts at 0");
    assert_eq!(
        [get("mm[1,1]"), get("mm[1,3]"), get("mm[3,3]")],
        [5.0, 3.0, 10.0]
    );
}

#[test]
fn common_subexpressions_stay_shared() {
    // Six actuator lengths of a table: every one uses the same rotation matrix.
    let m = model(
        "param b[1..6, 1..3] = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]]
coord th = 0.1, ps = 0.2, ph = 0.3, x = 0
let R = rot(\"yzx\", th, ps, ph)
let r[i in 1..6] = [x, 0, 0] + R*b[i]
let len[i in 1..6] = norm(r[i])
T = 1/2*(th'^2 + ps'^2 + ph'^2 + x'^2)
V = sum(len[i]^2 for i in 1..6)
output len
",
    );
    let roots: Vec<ExprId> = m.outputs.iter().map(|o| o.expr).collect();
    let shared = m.pool.count_ops(&roots);
    let separate: usize = roots.iter().map(|&r| m.pool.count_ops(&[r])).sum();
    assert!(shared < separate, "{shared} vs {separate}");
    assert_eq!(m.outputs[5].name, "len[6]");
    assert_eq!(
        m.lets.iter().filter(|(n, _)| n.starts_with("r[")).count(),
        18
    );
}
