//! The errors of this crate: a bad layout, a bad card, a bad parameter file.

/// A problem in a layout file, at a line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {why}")]
pub struct LayoutError {
    /// 1-based line of the layout.
    pub line: usize,
    /// What is wrong.
    pub why: String,
}

/// A problem in a card file: the card, the field and where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct CardError {
    /// The report's card number.
    pub card: u32,
    /// The card's field names, as the card is called in messages (`PS, BETAE, KC`).
    pub fields: String,
    /// The field value at fault (`BETAE`, `KG(3)`), when it is one field.
    pub field: Option<String>,
    /// 1-based line of the card file.
    pub line: usize,
    /// 1-based first and last column, when the problem has columns.
    pub columns: Option<(usize, usize)>,
    /// What is wrong.
    pub why: String,
    /// How to put it right, when that is not obvious.
    pub help: Option<String>,
    /// The data set (1-based) the card belongs to.
    pub data_set: usize,
}

impl std::fmt::Display for CardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "card {} ({})", self.card, self.fields)?;
        if self.data_set > 1 {
            write!(f, " of data set {}", self.data_set)?;
        }
        if let Some(field) = &self.field {
            write!(f, ", field {field}")?;
        }
        match self.columns {
            Some((a, b)) if a == b => write!(f, ", column {a} of line {}", self.line)?,
            Some((a, b)) => write!(f, ", columns {a}-{b} of line {}", self.line)?,
            None => write!(f, ", line {}", self.line)?,
        }
        write!(f, ": {}", self.why)
    }
}

impl std::error::Error for CardError {}

/// A problem in a parameter file, at a line and column.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}, column {column}: {why}")]
pub struct ParamsError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters) where the problem starts.
    pub column: usize,
    /// Characters of the faulty text (at least 1).
    pub length: usize,
    /// What is wrong.
    pub why: String,
}
