//! The syntax tree of events: `when CONDITION: stop "message"` and
//! `when CONDITION: set NAME = EXPR, ...`, with loops and interpolated messages.

use crate::ast::{Expr, IndexRange};
use crate::span::Span;

/// `when CONDITION [for i in a..b]: ACTION`: an action taken when the condition becomes
/// true along the trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct When {
    /// The condition: a comparison, or comparisons joined by `and`, `or`, `not` (the
    /// elaborator checks it).
    pub condition: Expr,
    /// The loops written after the condition (`for i in 1..6`); empty for one event.
    pub loops: Vec<IndexRange>,
    /// What happens when the condition becomes true.
    pub action: EventAction,
}

/// What an event does.
#[derive(Clone, Debug, PartialEq)]
pub enum EventAction {
    /// `stop "message"`: end the run with the message.
    Stop(Message),
    /// `warn "message"`: report the message and go on.
    Warn(Message),
    /// `set x = EXPR, x' = EXPR`: reset coordinates, velocities or states.
    Set(Vec<Assignment>),
}

/// One `NAME = EXPR` of a `set` action.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    /// What is set, as written: `x`, `x'`, `p`, `x[i]'` (the elaborator checks it).
    pub target: Expr,
    /// The new value, computed from the values just before the event.
    pub value: Expr,
}

/// A message with interpolations: `"actuator {i} stroked out at x = {x:.3}"`.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// Literal text and values, in order.
    pub parts: Vec<MessagePart>,
    /// The string literal, quotes included.
    pub span: Span,
}

/// A piece of a [`Message`].
#[derive(Clone, Debug, PartialEq)]
pub enum MessagePart {
    /// Text as written, escapes (`\"`, `\\`, `{{`, `}}`) resolved.
    Text(String),
    /// `{EXPR}` or `{EXPR:FORMAT}`.
    Value {
        /// The interpolated expression (spans point into the file).
        expr: Expr,
        /// How its value is written.
        format: NumberFormat,
        /// The braces and what is inside them.
        span: Span,
    },
}

/// How an interpolated value is written.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum NumberFormat {
    /// `{x}`: the shortest text that reads back as the same number (`3`, `0.25`, `1e-7`).
    Shortest,
    /// `{x:.3}`: fixed point with this many decimals.
    Fixed(u8),
    /// `{x:.3e}`: scientific notation with this many decimals.
    Scientific(u8),
}

impl NumberFormat {
    /// The value written in this format.
    pub fn apply(self, x: f64) -> String {
        match self {
            NumberFormat::Shortest => format!("{x}"),
            NumberFormat::Fixed(d) => format!("{x:.*}", d as usize),
            NumberFormat::Scientific(d) => format!("{x:.*e}", d as usize),
        }
    }
}
