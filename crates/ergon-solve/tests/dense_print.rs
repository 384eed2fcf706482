//! Printing from the continuous extension (Dormand–Prince 5(4)'s of order 4, DOP853's of
//! order 7): the steps are the error control's alone, the print interval changes neither
//! them nor the switches, and the printed rows are as accurate as the steps.

use ergon_solve::{integrate, Flow, Method, OdeSystem, Settings, SystemError};

/// The forced Duffing oscillator x'' + 0.2x' + x + x^3 = 0.3 cos(t).
struct Duffing;

impl OdeSystem for Duffing {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = y[1];
        dy[1] = -0.2 * y[1] - y[0] - y[0].powi(3) + 0.3 * t.cos();
        Ok(())
    }
}

/// x'' = -x, x(0) = 0, x'(0) = 1: x = sin(t).
struct Oscillator;

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

fn rows(sys: &mut dyn OdeSystem, y0: &[f64], s: &Settings) -> (Vec<(f64, Vec<f64>)>, u64, u64) {
    let mut out = Vec::new();
    let stats = integrate(sys, y0, s, &mut |t, y, _| {
        out.push((t, y.to_vec()));
        Flow::Continue
    })
    .expect("runs");
    (out, stats.steps, stats.rhs_evals)
}

#[test]
fn the_print_interval_does_not_choose_the_steps() {
    for method in [Method::Dopri5, Method::Dop853] {
        let mut counts = Vec::new();
        for print in [0.002, 0.37, 1.0, 50.0] {
            let s = Settings {
                t1: 50.0,
                print_interval: print,
                method,
                ..Settings::default()
            };
            let (r, steps, evals) = rows(&mut Duffing, &[1.0, 0.0], &s);
            // Every t0 + k·print, and t1 when it is not one of them.
            assert_eq!(
                r.len(),
                (50.0 / print - 1e-9).ceil() as usize + 1,
                "print {print}"
            );
            counts.push((steps, evals));
        }
        // Landing on every print time of 0.002 took 25,000 steps.
        assert!(counts[0].0 < 1000, "{method:?}: {counts:?}");
        let steps: Vec<u64> = counts.iter().map(|c| c.0).collect();
        assert!(
            steps.windows(2).all(|w| w[0] == w[1]),
            "{method:?}: {counts:?}"
        );
        if method == Method::Dopri5 {
            // Its extension is free: not one evaluation more.
            assert!(counts.windows(2).all(|w| w[0] == w[1]), "{counts:?}");
        }
    }
}

#[test]
fn rows_from_the_extension_are_as_accurate_as_the_steps() {
    for (method, rtol) in [
        (Method::Dopri5, 1e-6),
        (Method::Dopri5, 1e-10),
        (Method::Dop853, 1e-6),
        (Method::Dop853, 1e-12),
    ] {
        let s = |print: f64| Settings {
            t1: 20.0,
            print_interval: print,
            method,
            rtol,
            atol: rtol * 1e-2,
            ..Settings::default()
        };
        let (fine, ..) = rows(&mut Oscillator, &[0.0, 1.0], &s(0.001));
        let worst = fine
            .iter()
            .map(|(t, y)| (y[0] - t.sin()).abs().max((y[1] - t.cos()).abs()))
            .fold(0.0, f64::max);
        // The error at the ends of the steps, where no interpolation is involved: the last
        // row (t = 20 is a step end) and the run's error there.
        let (coarse, ..) = rows(&mut Oscillator, &[0.0, 1.0], &s(20.0));
        let (t, y) = coarse.last().unwrap();
        let at_end = (y[0] - t.sin()).abs().max((y[1] - t.cos()).abs());
        eprintln!("{method:?} rtol {rtol:e}: rows {worst:.2e}, step end {at_end:.2e}");
        assert!(
            worst < 100.0 * rtol,
            "rtol {rtol:e}: worst row error {worst:e}"
        );
        assert!(
            worst < 5.0 * at_end.max(rtol * 1e-2),
            "rows {worst:e}, step end {at_end:e}"
        );
        // The same steps print the same rows: t = 1, 2, ... in both runs.
        let (unit, ..) = rows(&mut Oscillator, &[0.0, 1.0], &s(1.0));
        for (t, y) in &unit[..unit.len() - 1] {
            let k = (t * 1000.0).round() as usize;
            assert_eq!(fine[k].0, *t);
            assert!((fine[k].1[0] - y[0]).abs() <= 1e-15, "t = {t}");
        }
    }
}

#[test]
fn fixed_step_and_landing_methods_still_land_on_every_print_time() {
    for method in [Method::Rk4, Method::Leans(3), Method::Rodas] {
        let s = Settings {
            t1: 1.0,
            print_interval: 0.1,
            method,
            ..Settings::default()
        };
        let (r, ..) = rows(&mut Oscillator, &[0.0, 1.0], &s);
        assert_eq!(r.len(), 11, "{method:?}");
        for (k, (t, y)) in r.iter().enumerate() {
            assert!((t - 0.1 * k as f64).abs() < 1e-12, "{method:?}: {t}");
            assert!((y[0] - t.sin()).abs() < 1e-3, "{method:?}");
        }
    }
}
