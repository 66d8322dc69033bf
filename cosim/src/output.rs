//! CSV output: a header `time,component.variable,...` and one line per communication point.
//!
//! Lines are formatted whole into an in-memory buffer, and the buffer goes to the file only at
//! line boundaries (every 64 KiB, at [`CsvWriter::finish`] and on drop), so the file never ends
//! in the middle of a row, whether the run finishes, fails or is interrupted between writes.
//! Numbers are written in their shortest round-trip form (the `zmij` formatter: `0.0`, `1.5`,
//! `5.762580342433549e-6`, `1e+16`; `NaN`, `inf`, `-inf`), which reads back bit-exactly.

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
    numbers: zmij::Buffer,
}

impl CsvWriter {
    /// Creates (truncates) the file.
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        Ok(CsvWriter {
            path: path.to_path_buf(),
            file: Some(file),
            buffer: String::with_capacity(FLUSH_AT + 4096),
            numbers: zmij::Buffer::new(),
        })
    }

    /// Writes the complete lines buffered so far to the file.
    pub fn flush(&mut self) -> Result<()> {
        if let (Some(file), false) = (self.file.as_mut(), self.buffer.is_empty()) {
            file.write_all(self.buffer.as_bytes())
                .map_err(|e| Error::io(&self.path, e))?;
            self.buffer.clear();
        }
        Ok(())
    }

    /// Flushes and closes the file.
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        // Devices and pipes (/dev/null, /dev/stdout, a FIFO) cannot be synced.
        let file = self.file.take();
        if let Some(file) = file.filter(|f| f.metadata().is_ok_and(|m| m.is_file())) {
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
                self.buffer
                    .push_str(&format!("\"{}\"", name.replace('"', "\"\"")));
            } else {
                self.buffer.push_str(name);
            }
        }
        self.end_line()
    }

    fn row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        self.buffer.push_str(self.numbers.format(time));
        for &v in values {
            self.buffer.push(',');
            self.buffer.push_str(self.numbers.format(v));
        }
        self.end_line()
    }
}

impl Drop for CsvWriter {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_number_reads_back_bit_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rows.csv");
        let values = [
            0.0,
            -0.0,
            1.0,
            0.1 + 0.2,
            1.0 / 3.0,
            -722.933889927288,
            5.762580342433549e-6,
            1e16,
            1e22,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Communication points as the master computes them: start + k·h.
        let times: Vec<f64> = (0..2000).map(|k| 0.25 + k as f64 * 1e-4).collect();
        let mut writer = CsvWriter::create(&path).unwrap();
        writer
            .header(&["a.x".to_string(), "b,\"y\"".to_string()])
            .unwrap();
        for (k, &t) in times.iter().enumerate() {
            let v = values[k % values.len()];
            writer.row(t, &[v, -v * 1.5]).unwrap();
        }
        writer.row(1.0, &[f64::NAN, 2.0]).unwrap();
        writer.finish().unwrap();

        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("time,a.x,\"b,\"\"y\"\"\""));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), times.len() + 1);
        for (k, row) in rows[..times.len()].iter().enumerate() {
            let v = values[k % values.len()];
            assert_eq!(row[0].to_bits(), times[k].to_bits(), "time of row {k}");
            assert_eq!(row[1].to_bits(), v.to_bits(), "row {k}");
            assert_eq!(row[2].to_bits(), (-v * 1.5).to_bits(), "row {k}");
        }
        let last = &rows[times.len()];
        assert!(last[1].is_nan());
        assert_eq!((last[0], last[2]), (1.0, 2.0));
        // Shortest form: no digit strings longer than 17 significant digits plus exponent.
        assert!(text.lines().all(|l| l.split(',').all(|f| f.len() <= 24)));
    }
}
