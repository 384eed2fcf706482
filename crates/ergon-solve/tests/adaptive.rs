//! Adaptive runs meet their tolerance; print times are exact; failures are reported.

mod common;

use common::{exp_sin, run, ExpSin, Oscillator};
use ergon_solve::{
    integrate, ErrorNorm, Flow, IntegrationError, Method, OdeSystem, Settings, SystemError,
};

fn oscillator_error(s: &Settings) -> (f64, u64) {
    let (rows, stats) = run(&mut Oscillator, &[1.0, 0.0], s).unwrap();
    let err = rows
        .iter()
        .map(|(t, y)| (y[0] - t.cos()).abs().max((y[1] + t.sin()).abs()))
        .fold(0.0, f64::max);
    (err, stats.steps)
}

#[test]
fn modern_methods_meet_tolerance_on_oscillator() {
    for method in [Method::Dopri5, Method::Dop853] {
        let mut prev = f64::INFINITY;
        for tol in [1e-6, 1e-9] {
            let s = Settings {
                t1: 20.0,
                print_interval: 0.5,
                method,
                rtol: tol,
                atol: tol,
                ..Settings::default()
            };
            let (err, steps) = oscillator_error(&s);
            // Global error over ~3 periods stays within a modest multiple of the tolerance.
            assert!(
                err < 50.0 * tol,
                "{}: error {err:e} at tol {tol:e}",
                method.name()
            );
            assert!(err < prev);
            prev = err;
            assert!(steps > 10);
        }
    }
}

#[test]
fn leans_methods_meet_tolerance_on_oscillator() {
    for n in 1..=7u8 {
        for norm in [ErrorNorm::Abs, ErrorNorm::Mixed] {
            let s = Settings {
                t1: 6.0,
                print_interval: 0.5,
                method: Method::Leans(n),
                rtol: 1e-7,
                atol: 1e-7,
                norm,
                ..Settings::default()
            };
            let (err, _) = oscillator_error(&s);
            // A per-step tolerance of 1e-7 accumulates over the steps; Euler (1) needs
            // tens of thousands of them.
            let bound = if n == 1 { 1e-2 } else { 1e-4 };
            assert!(err < bound, "leans{n} {norm:?}: error {err:e}");
            assert!(err > 0.0);
        }
    }
}

#[test]
fn leans_rel_norm_runs_through_zero_crossings() {
    // x = cos t passes through zero; the REL floor keeps the rule from demanding h -> 0.
    let s = Settings {
        t1: 6.0,
        print_interval: 0.5,
        method: Method::Leans(3),
        rtol: 1e-8,
        norm: ErrorNorm::Rel,
        ..Settings::default()
    };
    let (err, _) = oscillator_error(&s);
    assert!(err < 1e-5, "error {err:e}");
}

/// The restricted three-body problem (Arenstorf orbit, HNW I §II.0); periodic with period T.
struct Arenstorf;

const MU: f64 = 0.012277471;
const ARENSTORF_T: f64 = 17.065_216_560_157_96;
const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];

impl OdeSystem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        let mup = 1.0 - MU;
        let d1 = ((y[0] + MU).powi(2) + y[1].powi(2)).powf(1.5);
        let d2 = ((y[0] - mup).powi(2) + y[1].powi(2)).powf(1.5);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = y[0] + 2.0 * y[3] - mup * (y[0] + MU) / d1 - MU * (y[0] - mup) / d2;
        dy[3] = y[1] - 2.0 * y[2] - mup * y[1] / d1 - MU * y[1] / d2;
        Ok(())
    }
}

#[test]
fn arenstorf_orbit_closes() {
    for (method, tol, bound) in [(Method::Dopri5, 1e-10, 1e-5), (Method::Dop853, 1e-12, 1e-6)] {
        let s = Settings {
            t1: ARENSTORF_T,
            print_interval: ARENSTORF_T,
            method,
            rtol: tol,
            atol: tol,
            ..Settings::default()
        };
        let (rows, stats) = run(&mut Arenstorf, &ARENSTORF_Y0, &s).unwrap();
        let y = &rows.last().unwrap().1;
        let err = (y[0] - ARENSTORF_Y0[0]).hypot(y[1] - ARENSTORF_Y0[1]);
        assert!(err < bound, "{}: orbit misses by {err:e}", method.name());
        assert!(stats.rejected > 0, "the close approaches force rejections");
    }
}

#[test]
fn print_times_are_exact_and_include_t1() {
    for method in [
        Method::Dopri5,
        Method::Rk4,
        Method::Leans(7),
        Method::Dop853,
    ] {
        let s = Settings {
            t0: 0.5,
            t1: 1.55,
            print_interval: 0.1,
            method,
            rtol: 1e-10,
            atol: 1e-12,
            ..Settings::default()
        };
        let (rows, _) = run(&mut ExpSin, &[exp_sin(0.5)], &s).unwrap();
        let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let mut want: Vec<f64> = (0..=10).map(|k| 0.5 + k as f64 * 0.1).collect();
        want.push(1.55);
        assert_eq!(times, want, "{}", method.name());
        for (t, y) in &rows {
            assert!(
                (y[0] - exp_sin(*t)).abs() < 1e-7,
                "{} at {t}",
                method.name()
            );
        }
    }
}

#[test]
fn a_print_time_within_rounding_of_t1_is_t1() {
    let s = Settings {
        t1: 0.3,
        print_interval: 0.1,
        ..Settings::default()
    };
    let (rows, _) = run(&mut ExpSin, &[1.0], &s).unwrap();
    let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
    assert_eq!(times, [0.0, 0.1, 0.2, 0.3]);
}

#[test]
fn observer_can_stop_the_run() {
    let mut calls = 0;
    let stats = integrate(&mut ExpSin, &[1.0], &Settings::default(), &mut |_, _, _| {
        calls += 1;
        if calls == 3 {
            Flow::Stop
        } else {
            Flow::Continue
        }
    })
    .unwrap();
    assert_eq!(calls, 3);
    assert!(stats.steps >= 2 && stats.steps < 100);
}

#[test]
fn nmax_floor_forces_steps_instead_of_failing() {
    // An unreachable EMAX: Merson keeps halving down to print/NMAX and then steps anyway.
    let s = Settings {
        t1: 1.0,
        print_interval: 0.1,
        method: Method::Leans(3),
        atol: 1e-30,
        norm: ErrorNorm::Abs,
        nmax: Some(8),
        ..Settings::default()
    };
    let (rows, stats) = run(&mut Oscillator, &[1.0, 0.0], &s).unwrap();
    assert_eq!(rows.len(), 11);
    // Every step is forced at h = 0.1/8: 80 of them.
    assert_eq!(stats.forced_min_steps, 80);
    assert_eq!(stats.steps, 80);
    assert!((rows[10].1[0] - 1f64.cos()).abs() < 1e-8);
}

#[test]
fn leans_steps_double_up_to_the_print_interval() {
    // y' = 0 has zero error estimates, so after the first step every step is a whole interval.
    struct Still;
    impl OdeSystem for Still {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _: f64, _: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
            dy[0] = 0.0;
            Ok(())
        }
    }
    let s = Settings {
        t1: 1.0,
        print_interval: 0.25,
        method: Method::Leans(7),
        ..Settings::default()
    };
    let (_, stats) = run(&mut Still, &[1.0], &s).unwrap();
    assert_eq!(stats.steps, 4);
    assert_eq!(stats.rhs_evals, 4 * 9);
}

struct Failing {
    nan_after: f64,
    err_after: f64,
}

impl OdeSystem for Failing {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        if t > self.err_after {
            return Err(SystemError::new("mass matrix is singular"));
        }
        dy[0] = if t > self.nan_after { f64::NAN } else { 1.0 };
        Ok(())
    }
}

#[test]
fn failures_carry_time_and_state() {
    let s = Settings {
        t1: 1.0,
        ..Settings::default()
    };
    let mut sys = Failing {
        nan_after: 0.55,
        err_after: 2.0,
    };
    match run(&mut sys, &[0.0], &s) {
        Err(IntegrationError::NonFinite { t, y, index }) => {
            assert!(t > 0.55 && t <= 0.6 + 1e-12, "t = {t}");
            assert_eq!(index, 0);
            assert!((y[0] - t).abs() < 0.05 + 1e-9);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut sys = Failing {
        nan_after: 2.0,
        err_after: 0.3,
    };
    match run(&mut sys, &[0.0], &s) {
        Err(IntegrationError::System { t, source, .. }) => {
            assert!(t > 0.3 && t <= 0.4 + 1e-12);
            assert_eq!(source.message, "mass matrix is singular");
        }
        other => panic!("expected System, got {other:?}"),
    }
}

/// y' = y², y(0) = 1: y = 1/(1 - t) blows up at t = 1.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

#[test]
fn blow_up_gives_step_too_small_or_non_finite_near_the_singularity() {
    let s = Settings {
        t1: 2.0,
        print_interval: 0.5,
        ..Settings::default()
    };
    match run(&mut BlowUp, &[1.0], &s) {
        Err(IntegrationError::StepTooSmall { t, .. })
        | Err(IntegrationError::NonFinite { t, .. }) => {
            assert!((t - 1.0).abs() < 1e-3, "t = {t}")
        }
        other => panic!("expected a failure near t = 1, got {other:?}"),
    }
}

#[test]
fn too_many_steps_is_reported() {
    let s = Settings {
        max_steps: 5,
        ..Settings::default()
    };
    match run(&mut Oscillator, &[1.0, 0.0], &s) {
        Err(IntegrationError::TooManySteps { steps, t, .. }) => {
            assert_eq!(steps, 5);
            assert!(t > 0.0);
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
}

#[test]
fn invalid_settings_are_rejected() {
    let bad = [
        Settings {
            print_interval: 0.0,
            ..Settings::default()
        },
        Settings {
            t1: 0.0,
            ..Settings::default()
        },
        Settings {
            rtol: 0.0,
            ..Settings::default()
        },
        Settings {
            method: Method::Leans(8),
            ..Settings::default()
        },
    ];
    for s in bad {
        assert!(matches!(
            run(&mut Oscillator, &[1.0, 0.0], &s),
            Err(IntegrationError::InvalidSettings(_))
        ));
    }
    assert!(matches!(
        run(&mut Oscillator, &[1.0], &Settings::default()),
        Err(IntegrationError::InvalidSettings(_))
    ));
}

#[test]
fn method_names_round_trip_and_notices() {
    for m in [Method::Euler, Method::Rk4, Method::Dopri5, Method::Dop853]
        .into_iter()
        .chain((1..=7).map(Method::Leans))
    {
        assert_eq!(Method::from_name(&m.name()), Some(m));
    }
    assert_eq!(Method::from_name("leans0"), None);
    assert_eq!(Method::from_name("leans8"), None);
    assert_eq!(Method::from_name("DOPRI5"), Some(Method::Dopri5));
    let noticed: Vec<u8> = (1..=7)
        .filter(|&n| Method::Leans(n).notice().is_some())
        .collect();
    assert_eq!(noticed, [1, 2, 4, 5, 6]);
    assert_eq!(
        Method::Leans(4).notice().unwrap(),
        "LEANS method 4 (Runge-Kutta Tanaka-4) is undocumented; using Merson 4(3) instead"
    );
    assert!(Method::Dopri5.notice().is_none());
}

/// y' = -λ(y - 1) with λ = 1e5, whose right-hand side is NaN when |y| > 10 (as a model
/// with a square root of a pressure is, far off its solution). An explicit step too long for
/// λ overshoots into that region before its error estimate can reject it; the run must shrink
/// the step and go on, not report the NaN of a trial point.
struct StiffWithDomain;

impl OdeSystem for StiffWithDomain {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = if y[0].abs() > 10.0 {
            f64::NAN
        } else {
            -1e5 * (y[0] - 1.0)
        };
        Ok(())
    }
}

#[test]
fn a_failed_trial_stage_shrinks_the_step_instead_of_ending_the_run() {
    for method in [Method::Dopri5, Method::Dop853] {
        let s = Settings {
            t1: 0.01,
            print_interval: 0.005,
            method,
            rtol: 1e-6,
            atol: 1e-6,
            ..Settings::default()
        };
        let (rows, stats) = run(&mut StiffWithDomain, &[0.0], &s).unwrap();
        let (t, y) = rows.last().unwrap();
        assert!(
            (t - 0.01).abs() < 1e-15 && (y[0] - 1.0).abs() < 1e-6,
            "{method:?}: {y:?}"
        );
        assert!(stats.rejected > 0, "{method:?}: {stats:?}");
    }
}
