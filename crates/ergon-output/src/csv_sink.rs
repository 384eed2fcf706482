//! CSV output that never leaves a half-written file looking complete.

use std::path::Path;

use crate::file::OutputFile;
use crate::{OutputError, Table};

/// The reason written when a sink is dropped without `finish` or `finish_incomplete`, which
/// happens when the caller returns early with an error or unwinds.
const DROPPED_REASON: &str = "output stopped before the end of the run";

/// CSV output that never leaves a half-written file looking complete: rows go to a temporary
/// file in the same directory; `finish` renames it into place (a device or fifo is written
/// through instead, and a symbolic link is followed: see [`OutputFile`]). On failure the rows computed so
/// far are kept and a last line `# incomplete: <reason>` marks the file as incomplete.
///
/// The header is the column names exactly (quoted by the csv crate only where CSV needs it).
/// Numbers are written in Rust's shortest round-trip form (`0.1`, `1e-5`, `-3.0`, `NaN`,
/// `inf`, `-inf`), so parsing them back gives the same bits. A sink dropped unfinished is
/// closed as by `finish_incomplete` with a generic reason, on the same grounds: the rows are
/// worth keeping, and the marker says they are not the whole run.
#[derive(Debug)]
pub struct CsvSink {
    target: std::path::PathBuf,
    columns: usize,
    writer: Option<csv::Writer<OutputFile>>,
}

impl CsvSink {
    /// Open the output for `path` (a temporary file beside a regular file; a device or fifo
    /// is written through, see [`OutputFile`]) and write the header.
    pub fn create(path: &Path, columns: &[String]) -> Result<CsvSink, OutputError> {
        let file = OutputFile::create(path)?;
        let mut sink = CsvSink {
            target: file.target().to_path_buf(),
            columns: columns.len(),
            writer: Some(csv::Writer::from_writer(file)),
        };
        if let Some(w) = sink.writer.as_mut() {
            w.write_record(columns)?;
        }
        Ok(sink)
    }

    /// The path the file is written to (the end of the symbolic links at the path given).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Append one row; it must have one value per column.
    pub fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        if row.len() != self.columns {
            return Err(OutputError::RowLength {
                expected: self.columns,
                got: row.len(),
            });
        }
        if let Some(w) = self.writer.as_mut() {
            w.write_record(row.iter().map(|x| format!("{x:?}")))?;
        }
        Ok(())
    }

    /// Flush, sync and rename the file into place.
    pub fn finish(mut self) -> Result<(), OutputError> {
        self.close(None)
    }

    /// Keep the rows written so far, add the line `# incomplete: <reason>` and rename the file
    /// into place. Line breaks in `reason` become spaces so that the marker stays the last line.
    pub fn finish_incomplete(mut self, reason: &str) -> Result<(), OutputError> {
        self.close(Some(reason))
    }

    fn close(&mut self, incomplete: Option<&str>) -> Result<(), OutputError> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let mut file = writer
            .into_inner()
            .map_err(|e| OutputError::io(&self.target, e.into_error()))?;
        if let Some(reason) = incomplete {
            let reason = reason.replace(['\r', '\n'], " ");
            file.write_bytes(format!("# incomplete: {reason}\n").as_bytes())?;
        }
        file.commit()
    }
}

impl Drop for CsvSink {
    fn drop(&mut self) {
        // Nothing can be reported from drop; the rows are kept, marked incomplete.
        let _ = self.close(Some(DROPPED_REASON));
    }
}

/// Write a whole table as CSV through a [`CsvSink`]. Rows of the wrong length are refused
/// and leave the file marked incomplete.
pub fn write_csv(path: &Path, table: &Table) -> Result<(), OutputError> {
    let mut sink = CsvSink::create(path, &table.columns)?;
    for row in &table.rows {
        if let Err(e) = sink.push(row) {
            sink.finish_incomplete(&e.to_string())?;
            return Err(e);
        }
    }
    sink.finish()
}
