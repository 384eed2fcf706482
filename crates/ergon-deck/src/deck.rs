//! What a deck says, once read: the `.erg` syntax tree it stands for, and the 1973
//! settings that have no `.erg` statement of their own.

use ergon_syntax::{Diagnostic, Module, Span};

/// The outcome of [`crate::parse_deck`]: the deck when it has no errors, and every
/// diagnostic found (warnings and notes come with a successful deck too).
#[derive(Clone, Debug)]
pub struct DeckResult {
    /// The deck, or `None` when any diagnostic is an error.
    pub deck: Option<Deck>,
    /// Errors, warnings and notes, in the order of the cards they point at.
    pub diagnostics: Vec<Diagnostic>,
}

/// The system type on the first card.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DeckKind {
    /// `DISSIPATIVE SYSTEM`: T, V and D, then forces.
    Dissipative,
    /// `CONSERVATIVE SYSTEM`: the Lagrangian, no forces.
    Conservative,
}

/// The error measure of the run (`REL` or `ABS` card).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DeckNorm {
    /// `REL`: relative error, EMAX is `rtol`.
    Rel,
    /// `ABS`: absolute error, EMAX is `atol`.
    Abs,
}

/// What a print-list card asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PrintWhat {
    /// `T`
    Time,
    /// `Qi`: the coordinate's model name.
    Position(String),
    /// `DQiDT`: the velocity of the coordinate with this model name.
    Velocity(String),
}

/// One card of the print list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PrintItem {
    /// The item as on the card, blanks removed (`DQ1DT`).
    pub name: String,
    /// What it prints.
    pub what: PrintWhat,
    /// The card's text.
    pub span: Span,
}

/// A deck that was read without errors.
#[derive(Clone, Debug)]
pub struct Deck {
    /// The equivalent model as a syntax tree; its spans point into the deck text.
    pub module: Module,
    /// Dissipative or conservative.
    pub kind: DeckKind,
    /// The title card, trimmed.
    pub title: String,
    /// The print list, in card order (`T` included).
    pub print_list: Vec<PrintItem>,
    /// The LEANS III algorithm number, 1 to 7 (the model's method is `leansN`).
    pub algorithm: u8,
    /// The error print-out control, 0 to 4 (no equivalent in a model; kept for reports).
    pub error_printout: u8,
    /// `REL` or `ABS`.
    pub norm: DeckNorm,
    /// The largest allowable error.
    pub emax: f64,
    /// The largest ratio of print interval to integration step.
    pub nmax: u32,
    /// Initial time.
    pub t0: f64,
    /// Final time.
    pub t1: f64,
    /// Print interval.
    pub print_interval: f64,
    /// Deck constants whose model name differs (`("L", "L_")`), in card order.
    pub renamed: Vec<(String, String)>,
    /// Coordinates (model names) that had no initial-condition card for their position
    /// or velocity and start at 0: `("Q2", 0)` for the position, `("Q2", 1)` for the
    /// velocity.
    pub defaulted: Vec<(String, u8)>,
}
