//! The interface between the integrator and a compiled model.

/// A failure reported by the model while evaluating its right-hand side, its guards or its
/// modes (for example "mass matrix is singular").
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SystemError {
    /// Human-readable description of what went wrong.
    pub message: String,
}

impl SystemError {
    /// Builds an error from any message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

/// A first-order system y' = f(t, y), possibly with discrete modes (the branches of
/// `sign`, `abs`, `min`, `max`, `if` and `aint` terms) that are frozen between switches.
///
/// Freezing the modes keeps the right-hand side smooth across a whole step, so the
/// integrator can take the step, notice from the guards that a switching surface was crossed,
/// and then locate the crossing instead of stepping blindly through a kink.
pub trait OdeSystem {
    /// Number of state components.
    fn dim(&self) -> usize;

    /// dy = f(t, y) using the current (frozen) discrete modes.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError>;

    /// Number of guard functions (switching surfaces of sign/abs/min/max/if/aint terms).
    fn n_guards(&self) -> usize {
        0
    }

    /// Guard values for the current modes: each is >= 0 while its mode holds and becomes < 0
    /// when the state crosses the switching surface. Continuous in (t, y) for frozen modes.
    fn guards(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) -> Result<(), SystemError> {
        Ok(())
    }

    /// Re-derive the discrete modes from the state; afterwards every guard is >= 0.
    /// Called at the initial point and right after each located switch.
    fn update_modes(&mut self, _t: f64, _y: &[f64]) -> Result<(), SystemError> {
        Ok(())
    }
}
