//! The language-neutral pieces of a generated program (constants, routines) and the
//! [`Syntax`] each backend implements to spell them; `program.rs` walks the plan once and
//! asks the syntax for every line, so the four generators differ only in spelling.

use std::borrow::Cow;

use ergon_tape::Program;

use crate::insts::literal;
use crate::names::quoted;
use crate::Lang;

/// The integer range a constant needs; Rust's type names, since Rust is the strictest of
/// the four about them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Int {
    /// A size or an index bound.
    Usize,
    /// A small code (norm, control, discontinuity kind).
    U8,
    /// An order of accuracy.
    U32,
    /// A step count that may exceed 32 bits.
    U64,
    /// A signed value (a width, -1 for none).
    I64,
}

/// A constant derived from other sizes; spelled as an expression, not a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Derived {
    /// `NG` but at least 1, the length of the per-discontinuity arrays.
    AtLeastOneGuard,
    /// `NM + N + NG`, the number of outputs of the dynamics.
    DynamicsOutputs,
}

/// The value of a constant.
#[derive(Clone, Debug)]
pub(crate) enum Value {
    /// An integer of the given range.
    Int(i64, Int),
    /// A double.
    Real(f64),
    /// A flag.
    Bool(bool),
    /// A single character.
    Char(char),
    /// A string.
    Str(String),
    /// Doubles, of length `dim`.
    Reals(Vec<f64>, &'static str),
    /// A square matrix of `n` rows (spelled `dim`), row-major.
    Matrix(Vec<f64>, usize, &'static str),
    /// Strings, of length `dim`.
    Strs(Vec<String>, &'static str),
    /// Small codes, of length `dim`.
    Codes(Vec<u8>, &'static str),
    /// An expression of other sizes.
    Derived(Derived),
}

/// How a constant is named.
#[derive(Clone, Debug)]
pub(crate) enum Ident {
    /// One of the program's own constants, written in upper case; a language may respell it.
    Std(&'static str),
    /// A model parameter's identifier, kept exactly as `names` made it.
    Param(String),
}

/// One constant of the generated program.
#[derive(Clone, Debug)]
pub(crate) struct Const {
    /// Its name.
    pub ident: Ident,
    /// Its value.
    pub value: Value,
    /// A trailing comment.
    pub comment: Option<String>,
    /// C writes it as a preprocessor macro (the sizes, used as array bounds, and the table
    /// format's switches).
    pub macro_: bool,
    /// Only an array bound: a language without fixed-size arrays leaves it out.
    pub bound: bool,
}

impl Const {
    /// The name as the shared walk writes it (upper case for the program's own constants).
    pub fn name(&self) -> &str {
        match &self.ident {
            Ident::Std(s) => s,
            Ident::Param(s) => s,
        }
    }
}

/// One line (or several) of the constants part of a program.
#[derive(Clone, Debug)]
pub(crate) enum Item {
    /// A section heading.
    Section(String),
    /// A comment on a line of its own.
    Note(&'static str),
    /// Constants a language may declare in one statement (runs of equal
    /// [`Syntax::join_key`]); `comment` describes a joined statement.
    Group {
        members: Vec<Const>,
        comment: Option<&'static str>,
    },
    /// The end of a section (a blank line).
    End,
}

/// A routine evaluating one tape.
pub(crate) struct Routine<'a> {
    /// The routine's name (`dynamics`, `outputs`).
    pub name: &'static str,
    /// The array argument besides `t` and `y` (`mode` or `qdd`).
    pub extra: &'static str,
    /// A section heading before it, if any.
    pub heading: Option<&'static str>,
    /// The doc comment, one string per line.
    pub doc: &'static [&'static str],
    /// The tape.
    pub program: &'a Program,
}

/// How one language spells the pieces of a program.
pub(crate) trait Syntax {
    /// The language, for the instruction printer and literals.
    fn lang(&self) -> Lang;

    /// A double literal.
    fn lit(&self, x: f64) -> String {
        literal(x, self.lang())
    }

    /// Everything before the constants: the header comment (from `header`) and the prelude.
    fn opening(&self, header: &[String]) -> String;

    /// A section heading line.
    fn section(&self, title: &str) -> String;

    /// A comment on a line of its own, among the constants.
    fn note(&self, text: &str) -> String;

    /// `code` followed by the comment `text`, `gap` spaces after it, and a newline.
    fn trailing(&self, code: &str, gap: usize, text: &str) -> String;

    /// The gap before the comment of constant `name` (a language that aligns comments by
    /// hand says so here).
    fn gap(&self, name: &str) -> usize;

    /// A constant's comment as this language words it.
    fn wording<'t>(&self, text: &'t str) -> Cow<'t, str> {
        Cow::Borrowed(text)
    }

    /// Whether arrays have a declared length (which then must be at least 1, and needs the
    /// bounds).
    fn fixed_arrays(&self) -> bool {
        true
    }

    /// Constants with equal keys in a group are declared in one statement; `None` never.
    fn join_key(&self, c: &Const) -> Option<&'static str>;

    /// One constant's declaration, without comment or newline.
    fn declare(&self, c: &Const) -> String;

    /// Several constants in one statement, without comment or newline.
    fn declare_joined(&self, cs: &[&Const]) -> String;

    /// A declaration `code` with its comment (trailing, by default).
    fn commented(&self, c: &Const, code: &str, comment: &str) -> String {
        self.trailing(code, self.gap(c.name()), comment)
    }

    /// The scalar helpers, with the separation around them.
    fn helpers(&self) -> String;

    /// The routine's comment, signature and whatever precedes its body.
    fn routine_open(&self, r: &Routine) -> String;

    /// Declarations at the start of a body (for languages that need locals declared).
    fn locals(&self, _prog: &Program) -> String {
        String::new()
    }

    /// `array[i]` (0-based `i`).
    fn index(&self, array: &str, i: usize) -> String;

    /// The local `reg` defined as `rhs`, indented, without newline.
    fn assign(&self, reg: &str, rhs: &str) -> String;

    /// Output `k` of the routine set to `reg`, indented, without newline.
    fn store(&self, k: usize, reg: &str) -> String;

    /// Before the stores.
    fn stores_open(&self) -> &'static str {
        ""
    }

    /// After the stores, closing the routine.
    fn routine_close(&self, r: &Routine) -> String;

    /// After the routines, before the runtime.
    fn closing(&self) -> &'static str {
        ""
    }

    /// The fixed runtime text: the system, RK engine and step rules; switch location and
    /// the step attempt; the table and main.
    fn runtime(&self) -> [&'static str; 3];
}

/// `a, b, c` of `xs` as literals of `syn`.
pub(crate) fn reals(syn: &dyn Syntax, xs: &[f64]) -> Vec<String> {
    xs.iter().map(|&x| syn.lit(x)).collect()
}

/// `"a", "b"`: strings as C, Rust or Python literals.
pub(crate) fn strings(xs: &[String]) -> String {
    xs.iter()
        .map(|s| format!("\"{}\"", quoted(s, false)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The discontinuity kinds, comma-separated; a `fixed` array has at least one element, so
/// an empty list becomes one unused 0.
pub(crate) fn codes(ks: &[u8], fixed: bool) -> String {
    if ks.is_empty() && fixed {
        return "0".to_string();
    }
    ks.iter().map(u8::to_string).collect::<Vec<_>>().join(", ")
}
