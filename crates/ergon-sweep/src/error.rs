//! Errors that stop a sweep before (or after) its cases run; a failing case is not one of
//! them: it is recorded in its [`crate::CaseReport`] and the others go on.

use ergon_syntax::Diagnostic;

/// Why a sweep could not be set up or its files written.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--param` argument that does not parse.
    #[error("--param `{text}`: {why}")]
    BadParam {
        /// The argument as given.
        text: String,
        /// What is wrong with it.
        why: String,
    },
    /// The same name swept twice.
    #[error("`{0}` is swept twice: give each name one --param")]
    DuplicateParam(String),
    /// The same name swept and fixed by `--set`.
    #[error("`{0}` is both swept and set with --set: drop one of them")]
    SweptAndSet(String),
    /// The product of the value lists is too long.
    #[error("the sweep has more than {limit} cases (value counts {sizes:?})")]
    TooManyCases {
        /// [`crate::MAX_CASES`].
        limit: usize,
        /// The number of values of each swept name.
        sizes: Vec<usize>,
    },
    /// No `--param` given.
    #[error("nothing to sweep: give at least one --param NAME=v1,v2,...")]
    NoCases,
    /// A swept name the model does not know, or that it cannot change after elaboration
    /// (the size of a family).
    #[error("--param {name}: {why}")]
    BadName {
        /// The swept name.
        name: String,
        /// The engine's reason, in the user's terms.
        why: String,
    },
    /// `--omega` (or `--omega-hz`) does not name a parameter of the model.
    #[error("--{flag} `{name}` is not a parameter of the model")]
    BadOmega {
        /// `omega` or `omega-hz`.
        flag: &'static str,
        /// The name given.
        name: String,
    },
    /// A `--response` or `--input` that is neither an output nor an expression of the model.
    #[error("--{flag} `{text}` is neither an output nor a valid expression of the model")]
    BadSignal {
        /// `response` or `input`.
        flag: &'static str,
        /// The text given.
        text: String,
        /// The diagnostics of the expression (spans into `text`).
        diagnostics: Vec<Diagnostic>,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} worker threads: {why}")]
    Threads {
        /// The number asked for.
        threads: usize,
        /// The system's reason.
        why: String,
    },
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] ergon_output::OutputError),
    /// The output directory could not be created.
    #[error("cannot create the directory `{path}`: {source}")]
    Dir {
        /// The directory.
        path: std::path::PathBuf,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A `--shard` argument that is not `I/N` with 1 ≤ I ≤ N.
    #[error("--shard `{text}`: {why}")]
    BadShard {
        /// The argument as given.
        text: String,
        /// What is wrong with it.
        why: String,
    },
    /// The shards given to `--merge` do not make one whole sweep.
    #[error("cannot merge: {0}")]
    Merge(String),
}
