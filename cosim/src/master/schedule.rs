//! The plan flattened for stepping: one [`Stage`] per component in stepping order, every
//! fetched value in one array, so that the step loop does no lookups and no allocation.

use super::plan::{Plan, Wiring};
use crate::{Error, Result, Signal, Slave};

/// A connected input's source: `factor · outputs[slot] + offset`.
#[derive(Clone, Copy)]
struct Source {
    /// Index into [`Schedule::outputs`].
    slot: usize,
    factor: f64,
    offset: f64,
}

/// One component's share of a communication step, resolved to flat indices once so that the
/// step loop does no lookups and no nested indexing.
pub(super) struct Stage {
    /// Index of the component in `System::components`.
    pub component: usize,
    /// Connected inputs: written with one `fmi2SetReal` per step.
    input_vrs: Vec<u32>,
    input_vals: Vec<f64>,
    input_sources: Vec<Source>,
    /// Inputs fed by external signals: written with one `fmi2SetReal` per step.
    external_vrs: Vec<u32>,
    external_vals: Vec<f64>,
    external_signals: Vec<usize>,
    /// Every external signal of this stage is a constant: its values are evaluated (and
    /// checked) once, at the start time, and only written afterwards.
    externals_constant: bool,
    /// Value references read with one `fmi2GetReal` after each step, into
    /// `outputs[output_start..output_start + output_vrs.len()]`.
    output_vrs: Vec<u32>,
    output_start: usize,
}

impl Stage {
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
        if all || !self.externals_constant {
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
    pub(super) fn new(plan: Plan, order: &[usize]) -> Schedule {
        // Each component's fetched values go to one contiguous range, in component order.
        let mut output_start = Vec::with_capacity(plan.wiring.len());
        let mut total = 0;
        for w in &plan.wiring {
            output_start.push(total);
            total += w.fetch_vrs.len();
        }
        let mut wiring: Vec<Option<Wiring>> = plan.wiring.into_iter().map(Some).collect();
        let stages = order
            .iter()
            .filter_map(|&c| {
                let w = wiring[c].take()?;
                let externals_constant = w
                    .external_signals
                    .iter()
                    .all(|&s| matches!(plan.signals[s].1, Signal::Constant(_)));
                Some(Stage {
                    component: c,
                    input_sources: w
                        .input_sources
                        .iter()
                        .map(|&(from, slot, factor, offset)| Source {
                            slot: output_start[from] + slot,
                            factor,
                            offset,
                        })
                        .collect(),
                    input_vals: vec![0.0; w.input_vrs.len()],
                    input_vrs: w.input_vrs,
                    external_vals: vec![0.0; w.external_vrs.len()],
                    external_vrs: w.external_vrs,
                    external_signals: w.external_signals,
                    externals_constant,
                    output_vrs: w.fetch_vrs,
                    output_start: output_start[c],
                })
            })
            .collect();
        Schedule {
            stages,
            outputs: vec![0.0; total],
            signals: plan.signals,
            record: plan
                .record
                .iter()
                .map(|&(c, slot)| output_start[c] + slot)
                .collect(),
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
    let mut before = Vec::new();
    for _ in 0..=stages.len() {
        let mut changed = false;
        for (stage, slave) in stages.iter_mut().zip(slaves.iter_mut()) {
            stage.set_connected(*slave, outputs)?;
            let range = stage.output_start..stage.output_start + stage.output_vrs.len();
            before.clear();
            before.extend_from_slice(&outputs[range.clone()]);
            stage.fetch(*slave, outputs)?;
            changed |= before
                .iter()
                .zip(&outputs[range])
                .any(|(a, b)| a.to_bits() != b.to_bits());
        }
        if !changed {
            break;
        }
    }
    Ok(())
}
