//! Mode switches: located to the tolerance, honoured together with print times; chattering
//! is reported instead of ground through.

mod common;

use common::{run, SignModed, SignSwitched};
use ergon_solve::{IntegrationError, Method, OdeSystem, Settings, SystemError};

/// x'' = -sign(1, x): a bang-bang oscillator. From x = 1, v = 0 the quarter period is √2,
/// so x crosses zero at (2k - 1)·√2.
struct BangBang;

impl SignModed for BangBang {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, mode: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -mode;
    }
}

fn bang_bang_exact(t: f64) -> f64 {
    let q = 2f64.sqrt();
    let tau = t.rem_euclid(4.0 * q);
    if tau <= q {
        1.0 - tau * tau / 2.0
    } else if tau <= 3.0 * q {
        -1.0 + (tau - 2.0 * q).powi(2) / 2.0
    } else {
        1.0 - (tau - 4.0 * q).powi(2) / 2.0
    }
}

#[test]
fn bang_bang_crossings_are_located_to_1e10() {
    let q = 2f64.sqrt();
    for (method, fixed) in [
        (Method::Dopri5, None),
        (Method::Rk4, Some(0.1)),
        (Method::Leans(3), None),
        (Method::Dop853, None),
        (Method::Leans(7), None),
    ] {
        let mut sys = SignSwitched::new(BangBang, 0);
        let s = Settings {
            t1: 12.0,
            print_interval: 0.25,
            method,
            fixed_step: fixed,
            rtol: 1e-10,
            atol: 1e-12,
            ..Settings::default()
        };
        let (rows, stats) = run(&mut sys, &[1.0, 0.0], &s).unwrap();
        // Crossings at √2, 3√2, 5√2, 7√2 ≈ 9.9 inside [0, 12].
        assert_eq!(sys.switches.len(), 4, "{}", method.name());
        assert_eq!(stats.switches, 4);
        for (k, &t) in sys.switches.iter().enumerate() {
            let want = (2 * k + 1) as f64 * q;
            assert!(
                (t - want).abs() < 1e-10,
                "{}: switch {k} at {t}",
                method.name()
            );
            // The switch lands on the far side of the surface.
            assert!(t >= want - 1e-13);
        }
        // Print times stay exact across switches, and the state there is right: quadratic
        // arcs are integrated exactly by these methods.
        assert_eq!(rows.len(), 49);
        for (k, (t, y)) in rows.iter().enumerate() {
            assert_eq!(*t, k as f64 * 0.25);
            assert!(
                (y[0] - bang_bang_exact(*t)).abs() < 1e-9,
                "{} at {t}",
                method.name()
            );
        }
    }
}

/// y' = 0 before t = 0.5 and 1 after: a pure time switch with guard 0.5 - t, then t - 0.5.
struct TimeSwitch {
    after: bool,
    switched_at: Option<f64>,
}

impl OdeSystem for TimeSwitch {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = if self.after { 1.0 } else { 0.0 };
        Ok(())
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&mut self, t: f64, _y: &[f64], g: &mut [f64]) -> Result<(), SystemError> {
        g[0] = if self.after { t - 0.5 } else { 0.5 - t };
        Ok(())
    }
    fn update_modes(&mut self, t: f64, _y: &[f64]) -> Result<(), SystemError> {
        let after = t >= 0.5;
        if after && !self.after {
            self.switched_at = Some(t);
        }
        self.after = after;
        Ok(())
    }
}

#[test]
fn time_switch_is_located_exactly() {
    for method in [
        Method::Dopri5,
        Method::Euler,
        Method::Leans(1),
        Method::Leans(6),
    ] {
        let mut sys = TimeSwitch {
            after: false,
            switched_at: None,
        };
        let s = Settings {
            t1: 1.0,
            // 0.5 is not a print time, so the switch must be found inside a step.
            print_interval: 0.3,
            method,
            ..Settings::default()
        };
        let (rows, stats) = run(&mut sys, &[0.0], &s).unwrap();
        let ts = sys.switched_at.expect("no switch");
        assert!(ts >= 0.5 && ts - 0.5 < 1e-10, "{}: {ts}", method.name());
        assert_eq!(stats.switches, 1);
        let (t_end, y_end) = rows.last().unwrap();
        assert_eq!(*t_end, 1.0);
        assert!(
            (y_end[0] - 0.5).abs() < 1e-10,
            "{}: {}",
            method.name(),
            y_end[0]
        );
        // Before the switch y stays exactly 0.
        assert_eq!(rows[1].1[0], 0.0);
    }
}

/// x' = -sign(1, x) from x = 1: reaches 0 at t = 1 and then chatters about it.
struct Chatter {
    mode: f64,
}

impl OdeSystem for Chatter {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = -self.mode;
        Ok(())
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SystemError> {
        g[0] = self.mode * y[0];
        Ok(())
    }
    fn update_modes(&mut self, _t: f64, y: &[f64]) -> Result<(), SystemError> {
        self.mode = if y[0] >= 0.0 { 1.0 } else { -1.0 };
        Ok(())
    }
}

#[test]
fn chattering_is_reported() {
    for method in [Method::Dopri5, Method::Rk4, Method::Leans(3)] {
        let s = Settings {
            t1: 3.0,
            print_interval: 0.1,
            method,
            ..Settings::default()
        };
        match run(&mut Chatter { mode: 1.0 }, &[1.0], &s) {
            Err(IntegrationError::Chattering { t, y, guard }) => {
                assert!((t - 1.0).abs() < 1e-6, "{}: t = {t}", method.name());
                assert!(y[0].abs() < 1e-6);
                assert_eq!(guard, 0);
            }
            other => panic!("{}: expected Chattering, got {other:?}", method.name()),
        }
    }
}
