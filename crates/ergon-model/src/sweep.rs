//! The `sweep` statements of a model: the cases and the frequency-response request that
//! `ergon sweep` uses when its flags do not say otherwise.

use ergon_syntax::Span;

/// `sweep k = 1, 2, 4`: one swept parameter or initial value and its values, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepDecl {
    /// The swept name (a parameter or a coordinate's initial value).
    pub name: String,
    /// The values, evaluated at elaboration with the model's parameter values.
    pub values: Vec<f64>,
    /// The whole statement.
    pub span: Span,
}

/// Where a response request takes each case's frequency from.
#[derive(Clone, Debug, PartialEq)]
pub enum OmegaDecl {
    /// `omega = w`: the parameter holds ω in rad/s.
    RadPerSec(String),
    /// `omega_hz = f`: the parameter holds the frequency in Hz.
    Hertz(String),
}

/// `sweep response = x, input = F0*sin(w*t), omega = w, periods = 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseDecl {
    /// The response: an output or an expression, as written.
    pub response: String,
    /// The sinusoidal input it is measured against, as written.
    pub input: String,
    /// The parameter that holds each case's frequency.
    pub omega: OmegaDecl,
    /// Whole periods at the end of each run to fit (at least 1).
    pub periods: usize,
    /// The whole statement.
    pub span: Span,
}
