//! Events through `OdeSystem::after_switch`: resets and stops at located crossings.

use ergon_solve::{integrate, Flow, Method, OdeSystem, Settings, SystemError};

const G: f64 = 9.81;

/// A ball dropped from `h0`: `when h < 0: set h' = -e*h'`, and optionally
/// `when h < stop_below: stop`.
struct Ball {
    e: f64,
    stop_below: Option<f64>,
    /// Per event: whether its condition held at the last mode update.
    holds: [bool; 2],
    bounces: Vec<f64>,
}

impl Ball {
    fn conditions(&self, y: &[f64]) -> [bool; 2] {
        [y[0] < 0.0, self.stop_below.is_some_and(|s| y[0] < s)]
    }
}

impl OdeSystem for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = y[1];
        dy[1] = -G;
        Ok(())
    }
    fn n_guards(&self) -> usize {
        2
    }
    fn guards(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SystemError> {
        let levels = [0.0, self.stop_below.unwrap_or(f64::NEG_INFINITY)];
        for k in 0..2 {
            let d = y[0] - levels[k];
            g[k] = if self.holds[k] { -d } else { d };
            if !g[k].is_finite() {
                g[k] = 1.0;
            }
        }
        Ok(())
    }
    fn update_modes(&mut self, _t: f64, _y: &[f64]) -> Result<(), SystemError> {
        Ok(())
    }
    fn after_switch(&mut self, t: f64, y: &mut [f64]) -> Result<Flow, SystemError> {
        let now = self.conditions(y);
        let fired = [now[0] && !self.holds[0], now[1] && !self.holds[1]];
        self.holds = now;
        if fired[1] {
            return Ok(Flow::Stop);
        }
        if fired[0] {
            self.bounces.push(t);
            y[1] *= -self.e;
            // The state is just below the floor: after the reset the ball rises through it.
            self.holds = self.conditions(y);
        }
        Ok(Flow::Continue)
    }
}

fn settings(method: Method, t1: f64) -> Settings {
    Settings {
        t1,
        print_interval: 0.1,
        method,
        rtol: 1e-10,
        atol: 1e-12,
        ..Settings::default()
    }
}

#[test]
fn a_bouncing_ball_bounces_at_the_analytic_times() {
    let h0 = 2.0;
    for method in [
        Method::Dopri5,
        Method::Dop853,
        Method::Leans(3),
        Method::Rodas,
    ] {
        let mut ball = Ball {
            e: 0.8,
            stop_below: None,
            holds: [false; 2],
            bounces: Vec::new(),
        };
        let mut rows = 0;
        let stats = integrate(
            &mut ball,
            &[h0, 0.0],
            &settings(method, 3.0),
            &mut |_, _, _| {
                rows += 1;
                Flow::Continue
            },
        )
        .unwrap();
        assert_eq!(rows, 31, "{method:?}");
        assert_eq!(stats.stopped_at, None);
        // First impact at sqrt(2 h0 / g), then flights of 2 e^k v1 / g.
        let v1 = (2.0 * G * h0).sqrt();
        let mut want = vec![v1 / G];
        let mut v = v1;
        loop {
            v *= 0.8;
            let next = want.last().unwrap() + 2.0 * v / G;
            if next > 3.0 {
                break;
            }
            want.push(next);
        }
        // 0.639, 1.660, 2.478; the fourth would be at 3.13.
        assert_eq!(
            ball.bounces.len(),
            want.len(),
            "{method:?}: {:?}",
            ball.bounces
        );
        for (got, want) in ball.bounces.iter().zip(&want) {
            assert!(
                (got - want).abs() < 1e-8,
                "{method:?}: bounce at {got}, analytic {want}"
            );
        }
    }
}

#[test]
fn a_stop_event_ends_the_run_at_the_crossing_with_the_rows_so_far() {
    let h0 = 2.0;
    let mut ball = Ball {
        e: 0.8,
        stop_below: Some(0.5),
        holds: [false; 2],
        bounces: Vec::new(),
    };
    let mut times = Vec::new();
    let stats = integrate(
        &mut ball,
        &[h0, 0.0],
        &settings(Method::Dopri5, 3.0),
        &mut |t, y, _| {
            times.push((t, y[0]));
            Flow::Continue
        },
    )
    .unwrap();
    let t_stop = (2.0 * (h0 - 0.5) / G).sqrt();
    let at = stats.stopped_at.expect("the event stopped the run");
    assert!((at - t_stop).abs() < 1e-9, "{at} vs {t_stop}");
    // Print times 0, 0.1, ..., 0.5 come before t_stop = 0.553; then the stop row.
    assert_eq!(times.len(), 7, "{times:?}");
    let (t_last, h_last) = *times.last().unwrap();
    assert_eq!(t_last, at);
    assert!((h_last - 0.5).abs() < 1e-9, "{h_last}");
    assert!(ball.bounces.is_empty());
}
