//! Where recorded rows go. The master keeps one row (the current communication point) and hands
//! it to a [`RowSink`] as soon as it exists, so a run's memory does not depend on its length;
//! [`Trajectories`] is the sink that keeps everything, for callers that want the columns.

use crate::Result;

/// Receives the recorded rows as they are produced (e.g. a CSV writer).
pub trait RowSink {
    fn header(&mut self, names: &[String]) -> Result<()>;
    fn row(&mut self, time: f64, values: &[f64]) -> Result<()>;
    /// Whether [`RowSink::row`] should be called at all; a sink that drops rows says `false`
    /// so that the master does not assemble them.
    fn wants_rows(&self) -> bool {
        true
    }
}

impl<A: RowSink + ?Sized, B: RowSink + ?Sized> RowSink for (&mut A, &mut B) {
    fn header(&mut self, names: &[String]) -> Result<()> {
        self.0.header(names)?;
        self.1.header(names)
    }
    fn row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        if self.0.wants_rows() {
            self.0.row(time, values)?;
        }
        if self.1.wants_rows() {
            self.1.row(time, values)?;
        }
        Ok(())
    }
    fn wants_rows(&self) -> bool {
        self.0.wants_rows() || self.1.wants_rows()
    }
}

/// What a run did, whatever the sink kept.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// `component.variable` of each recorded column.
    pub names: Vec<String>,
    /// Number of communication steps taken.
    pub steps: u64,
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// The recorded values at the stop time, aligned with `names`.
    pub final_values: Vec<f64>,
    /// Wall-clock time of the run (initialization and stepping), in seconds.
    pub wall_time: f64,
}

/// The recorded trajectories of a run kept in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// `component.variable` of each column.
    pub names: Vec<String>,
    /// Communication points, starting with the start time.
    pub times: Vec<f64>,
    /// One vector per name, aligned with `times`.
    pub columns: Vec<Vec<f64>>,
    /// Number of communication steps taken.
    pub steps: u64,
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// Wall-clock time of the run (initialization and stepping), in seconds.
    pub wall_time: f64,
}

impl SimResult {
    /// The column of a recorded variable.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// A [`RowSink`] that keeps every row, row-major, and splits it into columns at the end.
#[derive(Debug, Default)]
pub struct Trajectories {
    names: Vec<String>,
    times: Vec<f64>,
    rows: Vec<f64>,
}

impl Trajectories {
    /// The kept rows with the run's summary, as columns.
    pub fn into_result(self, summary: RunSummary) -> SimResult {
        let width = self.names.len();
        let columns = (0..width)
            .map(|j| self.rows.iter().skip(j).step_by(width).copied().collect())
            .collect();
        SimResult {
            names: summary.names,
            times: self.times,
            columns,
            steps: summary.steps,
            start: summary.start,
            stop: summary.stop,
            step: summary.step,
            wall_time: summary.wall_time,
        }
    }
}

impl RowSink for Trajectories {
    fn header(&mut self, names: &[String]) -> Result<()> {
        self.names = names.to_vec();
        Ok(())
    }
    fn row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        self.times.push(time);
        self.rows.extend_from_slice(values);
        Ok(())
    }
}
