//! The checked model: what an Ergon model file means.
//!
//! This crate owns elaboration: it takes the syntax tree of a `.erg` file (from `ergon-syntax`),
//! resolves every name, checks what the user wrote against the rules of the language, and
//! builds a [`Model`]: parameters, generalized coordinates with their initial values, the energy
//! statements and forces as symbolic expressions (in an `ergon-sym` pool), the simulation
//! settings and the output list. Every problem becomes a [`Diagnostic`] with a span in the user's
//! file and a message in the user's terms. Other front ends (the 1973 card decks) build the same
//! [`Model`]. It must not depend on mechanics, compilation, numerics or output: a model is data.

mod elaborate;
mod values;

pub use elaborate::elaborate;
pub use values::{SimValues, Values, ValuesError};

use ergon_sym::{ExprId, Pool};
use ergon_syntax::Span;

pub use ergon_syntax::Diagnostic;

/// A parameter: a named constant whose value may be overridden at run time.
#[derive(Clone, Debug)]
pub struct Param {
    /// Name as written.
    pub name: String,
    /// Its symbol in the pool (equations keep parameters symbolic).
    pub symbol: ExprId,
    /// Its value: a constant expression in earlier parameters.
    pub value: ExprId,
    /// Unit text, if given.
    pub unit: Option<String>,
    /// Where it was declared.
    pub span: Span,
}

/// A generalized coordinate.
#[derive(Clone, Debug)]
pub struct Coord {
    /// Name as written.
    pub name: String,
    /// Position symbol `q`.
    pub q: ExprId,
    /// Velocity symbol `q'`.
    pub qd: ExprId,
    /// Acceleration symbol `q''`.
    pub qdd: ExprId,
    /// Initial position (a constant expression in the parameters); `None` means 0.
    pub init_pos: Option<ExprId>,
    /// Initial velocity; `None` means 0.
    pub init_vel: Option<ExprId>,
    /// Where it was declared.
    pub span: Span,
}

/// The energy statements, as given.
#[derive(Clone, Debug, Default)]
pub struct Energies {
    /// Kinetic energy `T`.
    pub kinetic: Option<ExprId>,
    /// Potential energy `V`.
    pub potential: Option<ExprId>,
    /// Rayleigh dissipation function `D`.
    pub dissipation: Option<ExprId>,
    /// Lagrangian `L` (instead of `T` and `V`).
    pub lagrangian: Option<ExprId>,
    /// Power statement `P`.
    pub power: Option<ExprId>,
}

/// One simulation setting: its value expression and where it was written.
#[derive(Clone, Debug)]
pub struct Setting {
    /// Constant expression in the parameters.
    pub value: ExprId,
    /// Span of the value in the source.
    pub span: Span,
}

/// The `sim` statement's settings; `None` means the default.
#[derive(Clone, Debug, Default)]
pub struct SimSpec {
    /// Initial time.
    pub start: Option<Setting>,
    /// Final time.
    pub stop: Option<Setting>,
    /// Print interval.
    pub print: Option<Setting>,
    /// Integration method name, as written, and its span.
    pub method: Option<(String, Span)>,
    /// Relative tolerance.
    pub rtol: Option<Setting>,
    /// Absolute tolerance.
    pub atol: Option<Setting>,
    /// Fixed step of the fixed-step methods.
    pub step: Option<Setting>,
    /// Largest ratio of print interval to integration step.
    pub nmax: Option<Setting>,
    /// Error measure: `mixed` (atol + rtol·|y|), `rel` or `abs` (the 1973 decks' REL/ABS).
    pub error: Option<(String, Span)>,
}

/// One column of the output list.
#[derive(Clone, Debug)]
pub struct Output {
    /// Column name exactly as written (`q'`, `E`).
    pub name: String,
    /// Its expression (may involve accelerations `q''`).
    pub expr: ExprId,
    /// Where it was written.
    pub span: Span,
}

/// A checked model, ready for derivation.
#[derive(Clone)]
pub struct Model {
    /// The symbolic pool that holds every expression of the model.
    pub pool: Pool,
    /// Title for tables and plots.
    pub title: String,
    /// The time symbol `t`.
    pub time: ExprId,
    /// Parameters in declaration order.
    pub params: Vec<Param>,
    /// Coordinates in declaration order.
    pub coords: Vec<Coord>,
    /// Named definitions, in order (name, expression in base symbols).
    pub lets: Vec<(String, ExprId)>,
    /// The energy statements.
    pub energies: Energies,
    /// The generalized force on each coordinate (`None` = zero).
    pub forces: Vec<Option<ExprId>>,
    /// Simulation settings.
    pub sim: SimSpec,
    /// The output list (never empty after elaboration: it defaults to every `q` and `q'`).
    pub outputs: Vec<Output>,
    /// Where each energy statement (`"T"`, `"V"`, `"D"`, `"L"`, `"P"`) was written.
    pub energy_spans: Vec<(&'static str, Span)>,
}

impl Model {
    /// Where the energy statement `name` (`"T"`, `"V"`, `"D"`, `"L"`, `"P"`) was written.
    pub fn energy_span(&self, name: &str) -> Option<Span> {
        self.energy_spans
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, s)| *s)
    }
}

impl Model {
    /// The Lagrangian: `L` if given, otherwise `T - V`.
    pub fn lagrangian(&mut self) -> ExprId {
        if let Some(l) = self.energies.lagrangian {
            return l;
        }
        let t = self.energies.kinetic.unwrap_or_else(|| self.pool.zero());
        match self.energies.potential {
            Some(v) => self.pool.sub(t, v),
            None => t,
        }
    }

    /// Names of the first-order state vector `[q1.., q1'..]`, for messages.
    pub fn state_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.coords.iter().map(|c| c.name.clone()).collect();
        v.extend(self.coords.iter().map(|c| format!("{}'", c.name)));
        v
    }
}

#[cfg(test)]
mod tests;
