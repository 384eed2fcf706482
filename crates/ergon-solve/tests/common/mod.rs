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
    let stats = integrate(sys, y0, s, &mut |t, y, _| {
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

/// An autonomous system with one mode ±1, the sign of state component `on`: the shape of
/// `sign(1, y)` terms. [`SignSwitched`] supplies the guard and records the switches, so each
/// test system states only its equations.
pub trait SignModed {
    /// Number of state components.
    fn dim(&self) -> usize;
    /// dy = f(y) for the frozen mode.
    fn rhs(&self, mode: f64, y: &[f64], dy: &mut [f64]);
    /// ∂f/∂y for the frozen mode, row-major; `false` when the system gives none.
    fn jacobian(&self, _mode: f64, _y: &[f64], _jac: &mut [f64]) -> bool {
        false
    }
    /// ∂f/∂t; `false` when the system gives none.
    fn time_derivative(&self, _dfdt: &mut [f64]) -> bool {
        false
    }
}

/// A [`SignModed`] system whose mode is the sign of `y[on]` (+1 at zero), with guard
/// `mode·y[on]`; `switches` holds the time of every change of mode.
pub struct SignSwitched<S> {
    /// The equations.
    pub sys: S,
    /// The component whose sign is the mode.
    pub on: usize,
    /// The current mode.
    pub mode: f64,
    /// When the mode changed, in order.
    pub switches: Vec<f64>,
}

impl<S> SignSwitched<S> {
    /// Start in mode +1 with no switches.
    pub fn new(sys: S, on: usize) -> Self {
        Self {
            sys,
            on,
            mode: 1.0,
            switches: Vec::new(),
        }
    }
}

impl<S: SignModed> OdeSystem for SignSwitched<S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        self.sys.rhs(self.mode, y, dy);
        Ok(())
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut [f64]) -> Result<bool, SystemError> {
        Ok(self.sys.jacobian(self.mode, y, jac))
    }
    fn time_derivative(&mut self, _t: f64, _y: &[f64], d: &mut [f64]) -> Result<bool, SystemError> {
        Ok(self.sys.time_derivative(d))
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SystemError> {
        g[0] = self.mode * y[self.on];
        Ok(())
    }
    fn update_modes(&mut self, t: f64, y: &[f64]) -> Result<(), SystemError> {
        let m = if y[self.on] >= 0.0 { 1.0 } else { -1.0 };
        if m != self.mode {
            self.switches.push(t);
        }
        self.mode = m;
        Ok(())
    }
}
