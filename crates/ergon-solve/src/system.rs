//! The interface between the integrator and a compiled model.

/// A failure reported by the model while evaluating its right-hand side, its guards or its
/// modes (for example "mass matrix is singular").
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SystemError {
    /// Human-readable description of what went wrong.
    pub message: String,
    /// What failed, for callers that act on it (a report's "error while inverting the mass
    /// matrix").
    pub kind: SystemErrorKind,
}

/// What a [`SystemError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SystemErrorKind {
    /// The model's own evaluation (a value that is not finite, a mode that cannot settle).
    #[default]
    Model,
    /// The mass-matrix solve: M singular or badly conditioned.
    MassMatrix,
}

impl SystemError {
    /// Builds an error of the model's evaluation from any message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            kind: SystemErrorKind::Model,
        }
    }

    /// Builds an error of the mass-matrix solve.
    pub fn mass_matrix(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            kind: SystemErrorKind::MassMatrix,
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

    /// The Jacobian ∂f/∂y at (t, y) for the current (frozen) modes, row-major
    /// (`jac[i * dim + j]` = ∂f_i/∂y_j). Returns `Ok(false)` when the system has none; the
    /// stiff method then forms it by forward differences and says so in
    /// [`Stats::jacobian_fd`](crate::Stats::jacobian_fd).
    fn jacobian(&mut self, _t: f64, _y: &[f64], _jac: &mut [f64]) -> Result<bool, SystemError> {
        Ok(false)
    }

    /// The partial derivative ∂f/∂t at (t, y) for the current modes (zero for an autonomous
    /// system). Returns `Ok(false)` when the system does not provide it; the stiff method then
    /// takes one forward difference in t per Jacobian and says so in
    /// [`Stats::time_derivative_fd`](crate::Stats::time_derivative_fd).
    fn time_derivative(
        &mut self,
        _t: f64,
        _y: &[f64],
        _dfdt: &mut [f64],
    ) -> Result<bool, SystemError> {
        Ok(false)
    }

    /// Re-derive the discrete modes from the state; afterwards every guard is >= 0.
    /// Called at the initial point and right after each located switch.
    fn update_modes(&mut self, _t: f64, _y: &[f64]) -> Result<(), SystemError> {
        Ok(())
    }

    /// Called right after each located switch, once [`update_modes`](Self::update_modes)
    /// has run: the place for events. The system may change the state (a reset such as
    /// `when x < 0: set x' = -e*x'`; its modes are re-derived afterwards) or end the run
    /// with [`Flow::Stop`](crate::Flow::Stop) (`when x > xmax: stop "..."`), in which case
    /// the observer sees the state at the switch time as the last row and
    /// [`Stats::stopped_at`](crate::Stats::stopped_at) is set.
    fn after_switch(&mut self, _t: f64, _y: &mut [f64]) -> Result<crate::Flow, SystemError> {
        Ok(crate::Flow::Continue)
    }

    /// Called after each accepted step with the state at its end (a located switch calls
    /// [`after_switch`](Self::after_switch) instead): the system may move the state, such
    /// as a projection onto the manifold of holonomic constraints. Returns true when it
    /// changed `y`; the step engine then evaluates `f` afresh at the new state.
    fn after_step(&mut self, _t: f64, _y: &mut [f64]) -> Result<bool, SystemError> {
        Ok(false)
    }
}
