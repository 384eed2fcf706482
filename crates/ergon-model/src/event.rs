//! Events of a model: `when CONDITION: stop "message"` and `when CONDITION: set x' = ...`,
//! after elaboration (loops expanded, one [`Event`] per element).

use ergon_sym::ExprId;
use ergon_syntax::{NumberFormat, Span};

/// One event: an action taken when its condition becomes true (a rising edge).
#[derive(Clone, Debug)]
pub struct Event {
    /// The condition, a boolean expression (1 when true) in `t`, coordinates, velocities,
    /// states and parameters.
    pub condition: ExprId,
    /// A continuous switching quantity for locating the edge: positive where the condition
    /// holds, negative where it does not (`a - b` for `a > b`, the `min` of both for `and`).
    pub guard: ExprId,
    /// What happens.
    pub action: EventAction,
    /// The condition as the user reads it, loop indices substituted (`s[3] > smax`).
    pub what: String,
    /// The `when` statement.
    pub span: Span,
}

/// What an [`Event`] does.
#[derive(Clone, Debug)]
pub enum EventAction {
    /// End the run with this message.
    Stop(Vec<MessagePiece>),
    /// Report this message and go on.
    Warn(Vec<MessagePiece>),
    /// Reset coordinates, velocities or states, every new value computed from the values
    /// just before the event.
    Set(Vec<Reset>),
}

/// One `NAME = EXPR` of a `set` action.
#[derive(Clone, Debug)]
pub struct Reset {
    /// What is set.
    pub target: ResetTarget,
    /// The new value (an expression in the values before the event).
    pub value: ExprId,
}

/// A component of the state vector `[q, q', s]` that an event may set.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ResetTarget {
    /// The position of coordinate `i`.
    Position(usize),
    /// The velocity of coordinate `i`.
    Velocity(usize),
    /// First-order state `i`.
    State(usize),
}

impl ResetTarget {
    /// Index of the component in the state vector `[q, q', s]` of a model with `n`
    /// coordinates.
    pub fn index(self, n: usize) -> usize {
        match self {
            ResetTarget::Position(i) => i,
            ResetTarget::Velocity(i) => n + i,
            ResetTarget::State(i) => 2 * n + i,
        }
    }
}

/// A piece of a stop message.
#[derive(Clone, Debug, PartialEq)]
pub enum MessagePiece {
    /// Literal text (loop indices and constants are already written in).
    Text(String),
    /// A value known only at the event, and how to write it.
    Value(ExprId, NumberFormat),
}

/// The text of a message, given the values of its [`MessagePiece::Value`]s in order.
pub fn render_message(pieces: &[MessagePiece], values: &[f64]) -> String {
    let mut out = String::new();
    let mut values = values.iter();
    for p in pieces {
        match p {
            MessagePiece::Text(s) => out.push_str(s),
            MessagePiece::Value(_, f) => {
                out.push_str(&f.apply(values.next().copied().unwrap_or(f64::NAN)))
            }
        }
    }
    out
}

impl Event {
    /// Every expression of the event (condition, guard, values), for uses of names.
    pub fn roots(&self) -> Vec<ExprId> {
        let mut v = vec![self.condition, self.guard];
        match &self.action {
            EventAction::Stop(pieces) | EventAction::Warn(pieces) => {
                v.extend(pieces.iter().filter_map(|p| match p {
                    MessagePiece::Value(e, _) => Some(*e),
                    MessagePiece::Text(_) => None,
                }))
            }
            EventAction::Set(resets) => v.extend(resets.iter().map(|r| r.value)),
        }
        v
    }
}
