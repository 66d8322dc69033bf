//! The plan flattened for stepping: one [`Stage`] per component in stepping order, every
//! fetched value in one array, so that the step loop does no lookups and no allocation.

use crate::{Error, Result, Signal, Slave};

/// A connected input's source: `factor · outputs[slot] + offset`.
#[derive(Clone, Copy)]
pub(super) struct Source {
    /// The component whose fetched value it is: `slot` counts its fetched values (the plan's
    /// [`Stage::fetch_slot`]) until [`Schedule::new`] makes it an index into
    /// [`Schedule::outputs`].
    pub component: usize,
    pub slot: usize,
    pub factor: f64,
    pub offset: f64,
}

/// One component's share of a communication step, resolved to flat indices once so that the
/// step loop does no lookups and no nested indexing. The plan fills one per component;
/// [`Schedule::new`] puts them in stepping order and allocates the value buffers.
#[derive(Default)]
pub(super) struct Stage {
    /// Index of the component in `System::components`.
    pub component: usize,
    /// Connected inputs: written with one `fmi2SetReal` per step.
    pub input_vrs: Vec<u32>,
    pub input_vals: Vec<f64>,
    pub input_sources: Vec<Source>,
    /// Inputs fed by external signals (signal indices): written with one `fmi2SetReal` per
    /// step.
    pub external_vrs: Vec<u32>,
    pub external_vals: Vec<f64>,
    pub external_signals: Vec<usize>,
    /// Some external signal of this stage is not a constant. If none is, their values are
    /// evaluated (and checked) once, at the start time, and only written afterwards.
    pub externals_vary: bool,
    /// Value references read with one `fmi2GetReal` after each step (connection sources and
    /// recorded variables), into `outputs[output_start..output_start + output_vrs.len()]`.
    pub output_vrs: Vec<u32>,
    pub output_start: usize,
}

impl Stage {
    /// The index of `vr` among the values read after each step (added if new).
    pub(super) fn fetch_slot(&mut self, vr: u32) -> usize {
        (self.output_vrs.iter().position(|&v| v == vr)).unwrap_or_else(|| {
            self.output_vrs.push(vr);
            self.output_vrs.len() - 1
        })
    }

    /// Computes the connected inputs from the latest outputs and writes them.
    #[inline(always)]
    pub(super) fn set_connected(&mut self, slave: &mut dyn Slave, outputs: &[f64]) -> Result<()> {
        if self.input_vrs.is_empty() {
            return Ok(());
        }
        for (value, source) in self.input_vals.iter_mut().zip(&self.input_sources) {
            *value = source.factor * outputs[source.slot] + source.offset;
        }
        slave.set_real(&self.input_vrs, &self.input_vals)
    }

    /// Evaluates the external signals at `t` (the constant ones only if `all`) and writes
    /// them.
    #[inline(always)]
    pub(super) fn set_external(
        &mut self,
        slave: &mut dyn Slave,
        signals: &[(String, Signal)],
        t: f64,
        all: bool,
    ) -> Result<()> {
        if self.external_vrs.is_empty() {
            return Ok(());
        }
        if all || self.externals_vary {
            self.evaluate_external(signals, t)?;
        }
        slave.set_real(&self.external_vrs, &self.external_vals)
    }

    #[inline(never)]
    fn evaluate_external(&mut self, signals: &[(String, Signal)], t: f64) -> Result<()> {
        for (value, &s) in self.external_vals.iter_mut().zip(&self.external_signals) {
            let (target, signal) = &signals[s];
            *value = signal.value_at(t);
            if !value.is_finite() {
                return Err(Error::Signal {
                    spec: target.clone(),
                    message: format!("value {value} at t = {t} is not finite"),
                });
            }
        }
        Ok(())
    }

    /// Reads this component's outputs into its range of `outputs`.
    #[inline(always)]
    pub(super) fn fetch(&self, slave: &mut dyn Slave, outputs: &mut [f64]) -> Result<()> {
        if self.output_vrs.is_empty() {
            return Ok(());
        }
        let end = self.output_start + self.output_vrs.len();
        slave.get_real(&self.output_vrs, &mut outputs[self.output_start..end])
    }
}

/// The plan flattened for stepping: stages in stepping order, every fetched value in one array.
pub(super) struct Schedule {
    pub stages: Vec<Stage>,
    /// The latest value of every fetched variable (all components, each in its own range).
    pub outputs: Vec<f64>,
    pub signals: Vec<(String, Signal)>,
    /// Index into `outputs` of each recorded column.
    pub record: Vec<usize>,
}

impl Schedule {
    /// The stages (one per component, in component order) in stepping `order`, their value
    /// buffers allocated; `signals` as the plan lists them; each recorded column as (component,
    /// fetch slot).
    pub(super) fn new(
        mut stages: Vec<Stage>,
        signals: Vec<(String, Signal)>,
        record: &[(usize, usize)],
        order: &[usize],
    ) -> Schedule {
        // Each component's fetched values go to one contiguous range, in component order.
        let mut total = 0;
        for stage in &mut stages {
            stage.output_start = total;
            total += stage.output_vrs.len();
        }
        let starts: Vec<usize> = stages.iter().map(|s| s.output_start).collect();
        for stage in &mut stages {
            for source in &mut stage.input_sources {
                source.slot += starts[source.component];
            }
            stage.input_vals = vec![0.0; stage.input_vrs.len()];
            stage.external_vals = vec![0.0; stage.external_vrs.len()];
        }
        Schedule {
            stages: order
                .iter()
                .map(|&c| std::mem::take(&mut stages[c]))
                .collect(),
            outputs: vec![0.0; total],
            signals,
            record: record.iter().map(|&(c, slot)| starts[c] + slot).collect(),
        }
    }

    /// The stage indices in component (SSD) order, for the calls made per component in that
    /// order during initialization.
    pub(super) fn component_order(&self) -> Vec<usize> {
        let mut indices: Vec<usize> = (0..self.stages.len()).collect();
        indices.sort_by_key(|&s| self.stages[s].component);
        indices
    }
}

/// The slaves in stepping order (`slaves[i]` steps with `stages[i]`).
pub(super) type Slaves<'a> = Vec<&'a mut (dyn Slave + 'static)>;

/// Propagates outputs to inputs in stepping order until nothing changes (bounded passes).
pub(super) fn propagate(slaves: &mut Slaves, schedule: &mut Schedule) -> Result<()> {
    let Schedule {
        stages, outputs, ..
    } = schedule;
    for _ in 0..=stages.len() {
        // Each stage writes only its own range of `outputs`, once a pass.
        let before = outputs.clone();
        for (stage, slave) in stages.iter_mut().zip(slaves.iter_mut()) {
            stage.set_connected(*slave, outputs)?;
            stage.fetch(*slave, outputs)?;
        }
        if before
            .iter()
            .zip(outputs.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits())
        {
            break;
        }
    }
    Ok(())
}
