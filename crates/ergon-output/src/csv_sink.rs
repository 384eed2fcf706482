//! CSV output that never leaves a half-written file looking complete.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::{OutputError, Table};

/// Distinguishes temporary files of sinks created by one process for the same target.
static SINK_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The reason written when a sink is dropped without `finish` or `finish_incomplete`, which
/// happens when the caller returns early with an error or unwinds.
const DROPPED_REASON: &str = "output stopped before the end of the run";

/// CSV output that never leaves a half-written file looking complete: rows go to a temporary
/// file in the same directory; `finish` renames it into place. On failure the rows computed so
/// far are kept and a last line `# incomplete: <reason>` marks the file as incomplete.
///
/// The header is the column names exactly (quoted by the csv crate only where CSV needs it).
/// Numbers are written in Rust's shortest round-trip form (`0.1`, `1e-5`, `-3.0`, `NaN`,
/// `inf`, `-inf`), so parsing them back gives the same bits. A sink dropped unfinished is
/// closed as by `finish_incomplete` with a generic reason, on the same grounds: the rows are
/// worth keeping, and the marker says they are not the whole run.
#[derive(Debug)]
pub struct CsvSink {
    target: PathBuf,
    temp: PathBuf,
    columns: usize,
    writer: Option<csv::Writer<File>>,
}

impl CsvSink {
    /// Create the temporary file beside `path` and write the header.
    pub fn create(path: &Path, columns: &[String]) -> Result<CsvSink, OutputError> {
        let name = path.file_name().ok_or_else(|| {
            OutputError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
            )
        })?;
        // Same directory as the target, so that the final rename never crosses file systems.
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let n = SINK_COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}-{n}.part", std::process::id()));
        let temp = dir.join(temp_name);
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| OutputError::io(&temp, e))?;
        let mut sink = CsvSink {
            target: path.to_path_buf(),
            temp,
            columns: columns.len(),
            writer: Some(csv::Writer::from_writer(file)),
        };
        if let Some(w) = sink.writer.as_mut() {
            w.write_record(columns)?;
        }
        Ok(sink)
    }

    /// The path the file will have once finished.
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
            .map_err(|e| OutputError::io(&self.temp, e.into_error()))?;
        let io = |e| OutputError::io(&self.temp, e);
        if let Some(reason) = incomplete {
            let reason = reason.replace(['\r', '\n'], " ");
            writeln!(file, "# incomplete: {reason}").map_err(io)?;
        }
        file.sync_all().map_err(io)?;
        drop(file);
        std::fs::rename(&self.temp, &self.target).map_err(|e| OutputError::io(&self.target, e))
    }
}

impl Drop for CsvSink {
    fn drop(&mut self) {
        // Nothing can be reported from drop; if closing fails the rows stay in the temporary
        // file, which is better than losing them.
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
