//! CSV output: a header `time,component.variable,...` and one line per communication point.
//!
//! Lines are formatted whole into an in-memory buffer, and the buffer goes to the file only at
//! line boundaries (every 64 KiB, at [`CsvWriter::finish`] and on drop), so the file never ends
//! in the middle of a row, whether the run finishes, fails or is interrupted between writes.
//! Numbers are written in Rust's shortest round-trip form.

use std::fmt::Write as _;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::master::RowSink;
use crate::{Error, Result};

const FLUSH_AT: usize = 64 * 1024;

/// A [`RowSink`] writing CSV to a file.
pub struct CsvWriter {
    path: PathBuf,
    file: Option<File>,
    buffer: String,
}

impl CsvWriter {
    /// Creates (truncates) the file.
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        Ok(CsvWriter {
            path: path.to_path_buf(),
            file: Some(file),
            buffer: String::with_capacity(FLUSH_AT + 4096),
        })
    }

    /// Writes the complete lines buffered so far to the file.
    pub fn flush(&mut self) -> Result<()> {
        if let Some(file) = self.file.as_mut() {
            if !self.buffer.is_empty() {
                file.write_all(self.buffer.as_bytes())
                    .map_err(|e| Error::io(&self.path, e))?;
                self.buffer.clear();
            }
        }
        Ok(())
    }

    /// Flushes and closes the file.
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        if let Some(file) = self.file.take() {
            file.sync_all().map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(())
    }

    fn end_line(&mut self) -> Result<()> {
        self.buffer.push('\n');
        if self.buffer.len() >= FLUSH_AT {
            self.flush()?;
        }
        Ok(())
    }
}

impl RowSink for CsvWriter {
    fn header(&mut self, names: &[String]) -> Result<()> {
        self.buffer.push_str("time");
        for name in names {
            self.buffer.push(',');
            if name.contains([',', '"', '\n']) {
                self.buffer.push('"');
                self.buffer.push_str(&name.replace('"', "\"\""));
                self.buffer.push('"');
            } else {
                self.buffer.push_str(name);
            }
        }
        self.end_line()
    }

    fn row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        // Writing into a String cannot fail.
        let _ = write!(self.buffer, "{time}");
        for v in values {
            let _ = write!(self.buffer, ",{v}");
        }
        self.end_line()
    }
}

impl Drop for CsvWriter {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}
