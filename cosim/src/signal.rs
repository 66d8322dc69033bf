//! External signals for inputs that no connection drives.
//!
//! Syntax of [`Signal::parse`] (what a CLI may take as a signal argument):
//! * `const:V`: V at all times;
//! * `step:T0:V0:V1`: V0 before T0, V1 from T0 on;
//! * `csv:FILE` or `csv:FILE:linear` (also `csv:FILE:hold`, the default): a table with time in
//!   the first column and the value in the second, comma-, semicolon- or whitespace-separated;
//!   lines that do not start with a number (a header) and `#` comments are skipped. Piecewise
//!   constant by default (the value of the last row at or before t); `linear` interpolates.
//!   Before the first row the first value holds, after the last row the last value. A table is
//!   read up to [`MAX_TABLE_BYTES`]; a larger file, or one that is not a regular file (such as
//!   `/dev/zero`), is an error naming it before it is read.
//!
//! The master evaluates a signal once per communication step, at the communication point at the
//! *start* of the step, and holds it over the step. Time comparisons allow a relative slack of
//! 1e-12 so that a communication point computed as t0 + k·h that lands a rounding error before a
//! switching time still counts as "at" it.

use std::path::Path;

use crate::{Error, Result};

/// Largest `csv:` table read (64 MiB, as an XML document): about three million rows, kept as
/// 16 bytes a row.
pub const MAX_TABLE_BYTES: u64 = 64 * 1024 * 1024;

/// How a table signal is evaluated between its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// The value of the last row at or before t (zero-order hold).
    Hold,
    /// Linear between the two rows around t.
    Linear,
}

/// A scalar signal of time.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    Constant(f64),
    Step {
        time: f64,
        before: f64,
        after: f64,
    },
    Table {
        times: Vec<f64>,
        values: Vec<f64>,
        interpolation: Interpolation,
    },
}

/// Slack for "t has reached a switching time": communication points are t0 + k·h in floating
/// point, so they can land an ulp or so before the intended instant.
fn reached(t: f64, switch: f64) -> bool {
    t >= switch - 1e-12 * switch.abs().max(1.0)
}

impl Signal {
    /// Parses a signal specification; relative CSV paths are taken relative to `base_dir`.
    pub fn parse(spec: &str, base_dir: &Path) -> Result<Signal> {
        let bad = |message: String| Error::Signal {
            spec: spec.to_string(),
            message,
        };
        let number = |what: &str, text: &str| {
            let not_a_number = || bad(format!("{what} '{text}' is not a number"));
            text.trim().parse::<f64>().map_err(|_| not_a_number())
        };
        let (kind, rest) = spec.split_once(':').ok_or_else(|| {
            bad("expected const:V, step:T0:V0:V1 or csv:FILE[:linear|:hold]".to_string())
        })?;
        match kind {
            "const" => Ok(Signal::Constant(number("value", rest)?)),
            "step" => {
                let parts: Vec<&str> = rest.split(':').collect();
                let [time, before, after] = parts[..] else {
                    let n = parts.len();
                    return Err(bad(format!("a step takes three fields T0:V0:V1, got {n}")));
                };
                let time = number("step time", time)?;
                if !time.is_finite() {
                    return Err(bad(format!("step time {time} is not finite")));
                }
                Ok(Signal::Step {
                    time,
                    before: number("value before the step", before)?,
                    after: number("value after the step", after)?,
                })
            }
            "csv" => {
                let (file, interpolation) = match rest.rsplit_once(':') {
                    Some((f, "linear")) => (f, Interpolation::Linear),
                    Some((f, "hold")) => (f, Interpolation::Hold),
                    _ => (rest, Interpolation::Hold),
                };
                if file.is_empty() {
                    return Err(bad("missing file name after csv:".to_string()));
                }
                let path = base_dir.join(file);
                let text = crate::fsutil::read_text_bounded(&path, MAX_TABLE_BYTES)
                    .map_err(|e| bad(format!("cannot read table {}: {e}", path.display())))?;
                let (times, values) =
                    parse_table(&text).map_err(|m| bad(format!("{}: {m}", path.display())))?;
                Ok(Signal::Table {
                    times,
                    values,
                    interpolation,
                })
            }
            other => Err(bad(format!(
                "unknown signal kind '{other}' (expected const, step or csv)"
            ))),
        }
    }

    /// The signal's value at time `t`.
    pub fn value_at(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(v) => *v,
            &Signal::Step { time, after, .. } if reached(t, time) => after,
            Signal::Step { before, .. } => *before,
            Signal::Table {
                times,
                values,
                interpolation,
            } => {
                // Number of rows at or before t (never 0 past the guard below).
                let n = times.partition_point(|&ti| reached(t, ti));
                if n == 0 {
                    return values[0];
                }
                if n == times.len() {
                    return values[n - 1];
                }
                let (t0, t1, v0, v1) = (times[n - 1], times[n], values[n - 1], values[n]);
                match interpolation {
                    Interpolation::Hold => v0,
                    Interpolation::Linear if t1 > t0 => lerp(v0, v1, fraction(t0, t1, t)),
                    Interpolation::Linear => v1,
                }
            }
        }
    }
}

/// (t − t0)/(t1 − t0) in [0, 1] for t0 < t1. The difference of two finite numbers overflows
/// to infinity when they are more than f64::MAX apart (rows at ±1e308); then all three are
/// halved first (exact but for subnormals), which cannot overflow.
fn fraction(t0: f64, t1: f64, t: f64) -> f64 {
    let span = t1 - t0;
    let f = if span.is_finite() {
        (t - t0) / span
    } else {
        (t / 2.0 - t0 / 2.0) / (t1 / 2.0 - t0 / 2.0)
    };
    f.clamp(0.0, 1.0)
}

/// v0 + (v1 − v0)·f for f in [0, 1], halved as in [`fraction`] when v1 − v0 overflows (the
/// result lies between v0 and v1, so doubling it back cannot overflow). Non-finite values
/// give what the plain formula gives.
fn lerp(v0: f64, v1: f64, f: f64) -> f64 {
    let change = v1 - v0;
    if change.is_finite() || !(v0.is_finite() && v1.is_finite()) {
        v0 + change * f
    } else {
        2.0 * (v0 / 2.0 + (v1 / 2.0 - v0 / 2.0) * f)
    }
}

/// Reads (time, value) rows; times must be finite and non-decreasing, at least one row.
fn parse_table(text: &str) -> std::result::Result<(Vec<f64>, Vec<f64>), String> {
    let mut times = Vec::new();
    let mut values = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let (n, line) = (index + 1, line.trim());
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut fields = line
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|f| !f.is_empty());
        let first = fields.next().unwrap_or("");
        let Ok(time) = first.parse::<f64>() else {
            if times.is_empty() {
                continue; // a header line
            }
            return Err(format!("line {n}: time '{first}' is not a number"));
        };
        let second = fields
            .next()
            .ok_or_else(|| format!("line {n}: missing the value column"))?;
        let value = second
            .parse::<f64>()
            .map_err(|_| format!("line {n}: value '{second}' is not a number"))?;
        if !time.is_finite() {
            return Err(format!("line {n}: time {time} is not finite"));
        }
        if let Some(&last) = times.last().filter(|&&last| time < last) {
            return Err(format!("line {n}: time {time} goes back before {last}"));
        }
        times.push(time);
        values.push(value);
    }
    if times.is_empty() {
        return Err("the table has no rows".to_string());
    }
    Ok((times, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_and_step() {
        let dir = Path::new(".");
        assert_eq!(Signal::parse("const:2.5", dir).unwrap().value_at(7.0), 2.5);
        let s = Signal::parse("step:0.5:1:3", dir).unwrap();
        assert_eq!(s.value_at(0.0), 1.0);
        assert_eq!(s.value_at(0.499), 1.0);
        assert_eq!(s.value_at(0.5), 3.0);
        // 5000 steps of 1e-4 accumulate to slightly less than 0.5 in floating point.
        let t = (0..5000).fold(0.0, |t, _| t + 1e-4);
        assert!(t != 0.5);
        assert_eq!(s.value_at(t), 3.0);
    }

    #[test]
    fn malformed_specs_are_rejected_with_the_spec_named() {
        let dir = Path::new(".");
        for spec in [
            "",
            "const",
            "const:x",
            "step:1:2",
            "ramp:1",
            "step:a:1:2",
            "csv:",
        ] {
            let err = Signal::parse(spec, dir).unwrap_err().to_string();
            assert!(err.contains(&format!("'{spec}'")), "{err}");
        }
    }

    #[test]
    fn a_table_larger_than_the_bound_or_not_a_file_is_refused_before_it_is_read() {
        let dir = tempfile::tempdir().unwrap();
        // 100 MiB, sparse: nothing of it is on disk, and nothing may be read.
        let big = dir.path().join("big.csv");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(100 << 20)
            .unwrap();
        let started = std::time::Instant::now();
        let err = Signal::parse("csv:big.csv", dir.path())
            .unwrap_err()
            .to_string();
        assert!(started.elapsed().as_secs() < 5);
        assert!(
            err.contains("big.csv")
                && err.contains("104857600 bytes, more than the limit of 67108864 bytes"),
            "{err}"
        );
        let err = Signal::parse("csv:/dev/zero", dir.path())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("/dev/zero") && err.contains("not a regular file"),
            "{err}"
        );
        let ok = dir.path().join("ok.csv");
        std::fs::write(&ok, "0,1\n1,2\n").unwrap();
        assert!(Signal::parse("csv:ok.csv", dir.path()).is_ok());
    }

    #[test]
    fn tables_hold_or_interpolate() {
        let (times, values) = parse_table("time,value\n0,0\n1,10\n# c\n2;30\n").unwrap();
        assert_eq!(times, vec![0.0, 1.0, 2.0]);
        let table = |interpolation| Signal::Table {
            times: times.clone(),
            values: values.clone(),
            interpolation,
        };
        let (hold, linear) = (table(Interpolation::Hold), table(Interpolation::Linear));
        assert_eq!(hold.value_at(-1.0), 0.0);
        assert_eq!(hold.value_at(0.5), 0.0);
        assert_eq!(hold.value_at(1.5), 10.0);
        assert_eq!(hold.value_at(9.0), 30.0);
        assert_eq!(linear.value_at(0.5), 5.0);
        assert_eq!(linear.value_at(1.25), 15.0);
        assert_eq!(linear.value_at(9.0), 30.0);
        assert!(parse_table("0,1\n-1,2\n").is_err());
    }

    #[test]
    fn linear_interpolation_spanning_more_than_the_largest_float_does_not_overflow() {
        let linear = |times: Vec<f64>, values: Vec<f64>| Signal::Table {
            times,
            values,
            interpolation: Interpolation::Linear,
        };
        // t1 − t0 = 2e308 is infinite in f64: the fraction came out 0 (and 0 · inf is NaN).
        let wide_times = linear(vec![-1e308, 1e308], vec![0.0, 1000.0]);
        assert_eq!(wide_times.value_at(0.0), 500.0);
        assert_eq!(wide_times.value_at(5e307), 750.0);
        assert_eq!(wide_times.value_at(-1e308), 0.0);
        assert_eq!(wide_times.value_at(1e308), 1000.0);
        // v1 − v0 = 2e308 likewise.
        let wide_values = linear(vec![0.0, 1.0], vec![-1e308, 1e308]);
        assert_eq!(wide_values.value_at(0.5), 0.0);
        assert_eq!(wide_values.value_at(0.75), 5e307);
        assert_eq!(wide_values.value_at(1.0), 1e308);
        assert_eq!(wide_values.value_at(0.0), -1e308);
        let both = linear(vec![-f64::MAX, f64::MAX], vec![f64::MAX, -f64::MAX]);
        assert_eq!(both.value_at(0.0), 0.0);
        assert!(both.value_at(1e300).is_finite());
        // Ordinary rows: the same numbers as the plain formula.
        let plain = linear(vec![0.0, 0.3, 1.7], vec![2.0, -1.0, 7.0]);
        for t in [0.1, 0.2, 0.29, 0.5, 1.0, 1.69] {
            let (t0, t1, v0, v1) = if t < 0.3 {
                (0.0, 0.3, 2.0, -1.0)
            } else {
                (0.3, 1.7, -1.0, 7.0)
            };
            assert_eq!(plain.value_at(t), v0 + (v1 - v0) * ((t - t0) / (t1 - t0)));
        }
        assert!(parse_table("0\n").is_err());
        assert!(parse_table("t,v\n").is_err());
    }
}
