//! The compiled symbolic Jacobian against central finite differences of the right-hand side,
//! at pseudo-random states, with the modes frozen as the integrator freezes them.

mod common;

use ergon_engine::{Backend, Compiled, RunOptions};
use ergon_solve::OdeSystem;

/// A small deterministic generator (no dependency), uniform in [-1, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn compile_src(src: &str, backend: Backend) -> Compiled {
    let loaded = ergon_engine::load(src).unwrap_or_else(|d| panic!("{d:?}"));
    ergon_engine::compile(loaded.model, backend).unwrap()
}

/// Compare at `count` states `y0 + scale*r` (r uniform in [-1, 1) per component).
fn check(c: &Compiled, scale: &dyn Fn(usize, f64) -> f64, count: usize, seed: u64) {
    let (values, ..) = c.prepare(&RunOptions::default()).unwrap();
    let mut sys = c.system(&values.params);
    let y0 = values.y0();
    let dim = y0.len();
    let mut rng = Lcg(seed);
    for _ in 0..count {
        let t = 0.3 * (rng.next() + 1.0);
        let y: Vec<f64> = (0..dim).map(|k| y0[k] + scale(k, rng.next())).collect();
        sys.update_modes(t, &y).unwrap();
        let mut jac = vec![0.0; dim * dim];
        assert!(sys.jacobian(t, &y, &mut jac).unwrap());
        let mut fd = vec![0.0; dim * dim];
        let (mut fp, mut fm) = (vec![0.0; dim], vec![0.0; dim]);
        for k in 0..dim {
            let h = 1e-6 * y[k].abs().max(1e-3);
            let mut yp = y.clone();
            yp[k] += h;
            sys.rhs(t, &yp, &mut fp).unwrap();
            let mut ym = y.clone();
            ym[k] -= h;
            sys.rhs(t, &ym, &mut fm).unwrap();
            for i in 0..dim {
                fd[i * dim + k] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        for i in 0..dim {
            let row = &jac[i * dim..(i + 1) * dim];
            let size = row.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-12);
            for k in 0..dim {
                let (a, b) = (row[k], fd[i * dim + k]);
                assert!(
                    (a - b).abs() <= 1e-6 * size,
                    "d(y{i})'/d(y{k}) at {y:?}: exact {a}, finite differences {b} (row size {size})"
                );
            }
        }
    }
}

#[test]
fn double_pendulum_and_nlink5() {
    for (model, backend) in [
        ("double_pendulum.erg", Backend::Jit),
        ("nlink5.erg", Backend::Interpreter),
        ("nlink5.erg", Backend::Jit),
    ] {
        let c = common::compile(model, backend);
        check(&c, &|_, r| r, 5, 7);
    }
}

#[test]
fn model_with_states_and_accelerations_in_them() {
    let src = "
param m = 2, k = 40, A = 1e-2, V0 = 2e-3, beta = 1e6, Q = 1e-3, tau = 0.05
coord x = 0.1, x' = 0.2
state p = 1e3 : p' = beta/(V0 + A*x)*(Q - A*x' - 1e-6*p*x^2)
state f = 0 : f' = (x'' + p*x - f)/tau
T = 1/2*m*x'^2*(1 + 0.1*sin(x))
V = 1/2*k*x^2
F(x) = p*A*cos(x)
";
    let c = compile_src(src, Backend::Jit);
    check(&c, &|k, r| if k == 2 { 500.0 * r } else { r }, 6, 11);
}

#[test]
fn frozen_sign_terms_use_the_frozen_modes() {
    // Coulomb friction through sign and abs, and a min of two terms.
    let src = "
param m = 1, k = 10, mu = 2
coord x = 0.5, x' = 0.7
state z = 0.3 : z' = min(x', 2*z) - abs(z)*x
T = 1/2*m*x'^2
V = 1/2*k*x^2
F(x) = -mu*sign(1, x') - 0.3*abs(x)*x' + z
";
    let c = compile_src(src, Backend::Interpreter);
    assert!(c.discs().len() >= 2 && !c.rate_discs().is_empty());
    check(&c, &|_, r| 0.2 * r, 6, 3);
    // The Jacobian follows the frozen mode, not the point: with the sign of x' frozen
    // positive, the friction term's slope is zero and the abs term's slope is -0.3*x'.
    let (values, ..) = c.prepare(&RunOptions::default()).unwrap();
    let mut sys = c.system(&values.params);
    let y = values.y0();
    sys.update_modes(0.0, &y).unwrap();
    let mut crossed = y.clone();
    crossed[0] = -0.5; // abs(x) is frozen as +x
    let mut jac = vec![0.0; 9];
    sys.jacobian(0.0, &crossed, &mut jac).unwrap();
    // d(x'')/dx = -k - 0.3*x' (frozen abs(x) = x) = -10 - 0.21.
    assert!((jac[3] - (-10.0 - 0.21)).abs() < 1e-12, "{jac:?}");
}

#[test]
fn hydraulic_servo() {
    let c = common::compile("hydraulic_servo.erg", Backend::Jit);
    // y = [s, s', P1, P2, ep1, ep2, Q0, Q0d].
    let scale = |k: usize, r: f64| match k {
        0 => 2.0 * r,
        1 => 3.0 * r,
        2 | 3 => 300.0 * r,
        4 | 5 => 0.5 * r,
        _ => 20.0 * r,
    };
    check(&c, &scale, 6, 5);
}
