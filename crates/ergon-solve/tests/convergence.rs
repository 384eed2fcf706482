//! Observed order of every method with fixed steps h and h/2.

mod common;

use common::{exp_sin, final_state, ExpSin, Oscillator};
use ergon_solve::{Method, Settings};

fn error_at(method: Method, h: f64, t1: f64) -> f64 {
    let s = Settings {
        t1,
        print_interval: t1,
        method,
        fixed_step: Some(h),
        ..Settings::default()
    };
    (final_state(&mut ExpSin, &[1.0], &s)[0] - exp_sin(t1)).abs()
}

fn observed_order(method: Method, h: f64, t1: f64) -> f64 {
    let e1 = error_at(method, h, t1);
    let e2 = error_at(method, h / 2.0, t1);
    assert!(
        e2 > 1e-13,
        "{}: error {e2:e} too close to rounding",
        method.name()
    );
    (e1 / e2).log2()
}

fn check(method: Method, h: f64, nominal: f64) {
    let p = observed_order(method, h, 2.0);
    assert!(
        (p - nominal).abs() <= 0.3,
        "{}: observed order {p:.3}, nominal {nominal}",
        method.name()
    );
}

#[test]
fn euler_is_first_order() {
    check(Method::Euler, 0.01, 1.0);
}

#[test]
fn rk4_is_fourth_order() {
    check(Method::Rk4, 0.05, 4.0);
}

#[test]
fn dopri5_is_fifth_order() {
    check(Method::Dopri5, 0.1, 5.0);
}

#[test]
fn dop853_is_eighth_order() {
    check(Method::Dop853, 0.25, 8.0);
}

#[test]
fn leans_methods_have_their_propagated_order() {
    // 1-4: Merson 4 (1, 2 and 4 are undocumented and mapped to it); 5, 6: England one-step 4;
    // 7: England two-step (two RK4 half steps) 4.
    let cases = [
        (1, 0.05, 4.0),
        (2, 0.05, 4.0),
        (3, 0.05, 4.0),
        (4, 0.05, 4.0),
    ];
    let more = [(5, 0.05, 4.0), (6, 0.05, 4.0), (7, 0.1, 4.0)];
    for (n, h, p) in cases.into_iter().chain(more) {
        check(Method::Leans(n), h, p);
    }
}

#[test]
fn fixed_step_rk4_on_oscillator_matches_cosine() {
    let s = Settings {
        t1: 1.0,
        print_interval: 1.0,
        method: Method::Rk4,
        fixed_step: Some(0.01),
        ..Settings::default()
    };
    let y = final_state(&mut Oscillator, &[1.0, 0.0], &s);
    // RK4 global error here is about h^4/120·t ~ 1e-10.
    assert!((y[0] - 1f64.cos()).abs() < 1e-9);
    assert!((y[1] + 1f64.sin()).abs() < 1e-9);
}
