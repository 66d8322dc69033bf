//! Sample instants of a discrete controller driven by communication steps of any size.
//!
//! The controller samples at t_k = t0 + k·Ts. A host advances it over communication steps
//! (t, t + h] of any length: a step may hold several samples, exactly one, or none (h < Ts, or
//! an h that is not a multiple of Ts); between samples the output is held (zero-order hold).
//! [`SampleClock`] counts the samples taken (sample 0, at t0, is taken at initialization) and
//! says how many fall into the next step, from the sample index alone, so that no error
//! accumulates over a long run of irregular steps.
//!
//! A sample at t_k counts as inside (t, t + h] when t_k ≤ t + h within a relative tolerance
//! ([`SAMPLE_TOLERANCE`] of the number of periods, at most a quarter period): communication
//! points accumulated by a host (t + h + h + …) land a few ulps off t0 + k·Ts, and a sample
//! must not slip into the next step because of that.

use serde::{Deserialize, Serialize};

use crate::error::{finite, positive};
use crate::{Error, Result};

/// Relative tolerance on the number of sample periods up to the end of a step.
pub const SAMPLE_TOLERANCE: f64 = 1e-9;

/// Which samples a communication step covers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampleClock {
    t0: f64,
    ts: f64,
    /// Index of the last sample taken (0: only the one at t0).
    taken: u64,
}

impl SampleClock {
    /// A clock with samples at `t0 + k·ts`, the sample at t0 taken.
    pub fn new(t0: f64, ts: f64) -> Result<Self> {
        finite("start time t0", t0)?;
        positive("sample period Ts", ts)?;
        Ok(SampleClock { t0, ts, taken: 0 })
    }

    /// A clock restored from its parts (e.g. a saved state), checked like [`SampleClock::new`].
    pub fn restore(t0: f64, ts: f64, taken: u64) -> Result<Self> {
        let mut clock = Self::new(t0, ts)?;
        clock.taken = taken;
        Ok(clock)
    }

    pub fn start_time(&self) -> f64 {
        self.t0
    }

    pub fn sample_period(&self) -> f64 {
        self.ts
    }

    /// Index of the last sample taken.
    pub fn taken(&self) -> u64 {
        self.taken
    }

    /// Time of the last sample taken.
    pub fn last_sample_time(&self) -> f64 {
        self.t0 + self.taken as f64 * self.ts
    }

    /// How many samples not yet taken lie at or before `t_end`, as a float: it may be far
    /// beyond any integer type for an absurd `t_end`, and the caller bounds it before running
    /// them. 0 when `t_end` is before the next sample (or not a number).
    pub fn due_until(&self, t_end: f64) -> f64 {
        let periods = (t_end - self.t0) / self.ts;
        let slack = (SAMPLE_TOLERANCE * periods.abs().max(1.0)).min(0.25);
        let last_due = (periods + slack).floor();
        let due = last_due - self.taken as f64;
        if due > 0.0 {
            due
        } else {
            0.0
        }
    }

    /// Marks `n` more samples as taken.
    pub fn advance(&mut self, n: u64) -> Result<()> {
        self.taken = self.taken.checked_add(n).ok_or_else(|| {
            Error::InvalidArgument(format!(
                "sample index overflows after {} + {n} samples",
                self.taken
            ))
        })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts the samples in (t, t + h] of each step by brute force in exact rational
    /// arithmetic on a grid of 1e-6 s (every time below is a whole number of microseconds).
    fn brute_force(ts_us: i64, steps_us: &[i64]) -> Vec<u64> {
        let mut t = 0i64;
        steps_us
            .iter()
            .map(|&h| {
                let n = ((t + 1)..=(t + h)).filter(|x| x % ts_us == 0).count() as u64;
                t += h;
                n
            })
            .collect()
    }

    #[test]
    fn irregular_steps_take_exactly_the_samples_inside_each_step() {
        let ts_us = 100;
        let steps_us = [
            250, 150, 37, 100, 63, 1, 99, 100, 1000, 7, 93, 200, 25, 25, 25, 25,
        ];
        let expected = brute_force(ts_us, &steps_us);
        let mut clock = SampleClock::new(0.0, ts_us as f64 * 1e-6).unwrap();
        let mut t = 0.0;
        for (i, &h_us) in steps_us.iter().enumerate() {
            let h = h_us as f64 * 1e-6;
            let n = clock.due_until(t + h);
            assert_eq!(n, expected[i] as f64, "step {i}: h = {h}");
            clock.advance(n as u64).unwrap();
            t += h;
        }
        assert_eq!(clock.taken(), expected.iter().sum::<u64>());
    }

    #[test]
    fn a_long_run_of_steps_equal_to_the_period_takes_one_sample_each() {
        // 10^6 accumulated steps of 1e-4: t drifts by many ulps from k·Ts.
        let mut clock = SampleClock::new(0.0, 1e-4).unwrap();
        let mut t = 0.0;
        for k in 0..1_000_000u64 {
            let n = clock.due_until(t + 1e-4);
            assert_eq!(n, 1.0, "step {k} at t = {t}");
            clock.advance(1).unwrap();
            t += 1e-4;
        }
    }

    #[test]
    fn absurd_step_ends_give_huge_counts_not_garbage() {
        let clock = SampleClock::new(0.0, 1e-4).unwrap();
        assert!(clock.due_until(1e300) > 1e303);
        assert_eq!(clock.due_until(-1.0), 0.0);
        assert_eq!(clock.due_until(f64::NAN), 0.0);
        assert!(SampleClock::new(0.0, 0.0).is_err());
        assert!(SampleClock::new(f64::INFINITY, 1e-4).is_err());
    }

    #[test]
    fn a_nonzero_start_time_shifts_the_grid() {
        let mut clock = SampleClock::new(0.5, 0.1).unwrap();
        assert_eq!(clock.due_until(0.55), 0.0);
        assert_eq!(clock.due_until(0.6), 1.0);
        clock.advance(1).unwrap();
        assert_eq!(clock.due_until(0.85), 2.0);
        assert!((clock.last_sample_time() - 0.6).abs() < 1e-15);
    }
}
