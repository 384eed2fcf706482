//! Errors of the symbolic core.

use thiserror::Error;

/// Everything that can go wrong in the symbolic core.
#[derive(Error, Debug, Clone, PartialEq)]
pub enum SymError {
    /// A function was applied to the wrong number of arguments.
    #[error("{func} takes {expected} argument(s), got {got}")]
    Arity {
        /// The function's name as written in the language.
        func: &'static str,
        /// A description of the accepted count ("1", "2", "at least 1").
        expected: &'static str,
        /// The number of arguments given.
        got: usize,
    },
    /// `eval` met a symbol the environment has no value for.
    #[error("no value for symbol `{0}`")]
    UnknownSymbol(String),
}
