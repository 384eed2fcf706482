//! Errors of the output crate.

use std::path::PathBuf;

/// Why a table, CSV file or plot could not be written.
#[derive(thiserror::Error, Debug)]
pub enum OutputError {
    /// A file could not be created, written, synced or renamed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file the operation was about.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The CSV writer failed.
    #[error("csv: {0}")]
    Csv(#[from] csv::Error),
    /// The plotting library failed while drawing or encoding.
    #[error("plot: {0}")]
    Plot(String),
    /// A plot path whose extension is neither `png` nor `svg`.
    #[error("cannot plot to `{0}`: the file name must end in .png or .svg")]
    UnsupportedExtension(String),
    /// A plot of a table with no rows.
    #[error("nothing to plot: the table `{0}` has no rows")]
    EmptyTable(String),
    /// A plot (or a panel) given no columns to draw.
    #[error("nothing to plot: no columns were selected")]
    NoColumns,
    /// A column index past the end of the table.
    #[error("column {index} does not exist (the table has {count} columns)")]
    ColumnOutOfRange {
        /// The index asked for.
        index: usize,
        /// How many columns the table has.
        count: usize,
    },
    /// A row whose length differs from the number of columns.
    #[error("a row has {got} values but there are {expected} columns")]
    RowLength {
        /// The number of columns.
        expected: usize,
        /// The number of values in the row.
        got: usize,
    },
}

impl OutputError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.into(),
            source,
        }
    }
}
