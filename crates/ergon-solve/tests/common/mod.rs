//! Hand-written systems with known solutions, shared by the integration tests.
#![allow(dead_code)]

use ergon_solve::{integrate, Flow, IntegrationError, OdeSystem, Settings, Stats, SystemError};

/// y' = y·cos t, y(0) = 1: y = exp(sin t). Non-autonomous and nonlinear in t, so wrong
/// nodes c_i show up in the order.
pub struct ExpSin;

impl OdeSystem for ExpSin {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        dy[0] = y[0] * t.cos();
        Ok(())
    }
}

pub fn exp_sin(t: f64) -> f64 {
    t.sin().exp()
}

/// x'' = -x as (x, v); from (1, 0): x = cos t, v = -sin t.
pub struct Oscillator;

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

/// The observed (t, y) rows of a run.
pub type Rows = Vec<(f64, Vec<f64>)>;

/// Every observed (t, y) row.
pub fn run(
    sys: &mut dyn OdeSystem,
    y0: &[f64],
    s: &Settings,
) -> Result<(Rows, Stats), IntegrationError> {
    let mut rows = Vec::new();
    let stats = integrate(sys, y0, s, &mut |t, y| {
        rows.push((t, y.to_vec()));
        Flow::Continue
    })?;
    Ok((rows, stats))
}

/// The final state of a run.
pub fn final_state(sys: &mut dyn OdeSystem, y0: &[f64], s: &Settings) -> Vec<f64> {
    let (rows, _) = run(sys, y0, s).expect("integration failed");
    rows.last().expect("no rows").1.clone()
}
