//! `fopid sim`: co-simulate an SSP system (.ssd or .ssp) of FMUs with the `cosim` master.
//!
//! Prints a summary (or, with `--json`, one JSON object) with the final values and the core
//! crate's step metrics of one recorded variable (by default the one behind the system's first
//! output connector, so that the metrics describe the system's response rather than an internal
//! signal such as the controller output); writes the trajectories as CSV with `--out`.
//! A failing run still leaves every row written so far in the CSV, whole.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use cosim::master::parse_assignment;
use cosim::output::CsvWriter;
use cosim::{Algorithm, LogLevel, NoSink, RowSink, Signal, SimulationOptions, System};

#[derive(Args)]
pub struct SimArgs {
    /// The system structure: a .ssd file (component sources relative to it) or a .ssp archive.
    pub system: PathBuf,
    /// Start time (s); default the system's DefaultExperiment startTime, else 0.
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<f64>,
    /// Stop time (s); default the system's DefaultExperiment stopTime.
    #[arg(long, allow_hyphen_values = true)]
    pub stop: Option<f64>,
    /// Communication step size (s); default the smallest FMU DefaultExperiment stepSize.
    #[arg(long, allow_hyphen_values = true)]
    pub step: Option<f64>,
    /// Coupling: gauss-seidel (components stepped in connection order) or jacobi.
    #[arg(long, default_value = "gauss-seidel")]
    pub algorithm: String,
    /// A parameter or start value, `component.variable=VALUE` (repeatable).
    #[arg(long = "set", value_name = "COMP.VAR=VALUE")]
    pub sets: Vec<String>,
    /// An external signal for an input no connection drives (repeatable):
    /// `component.variable=SIGNAL` or `SYSTEM_CONNECTOR=SIGNAL`, SIGNAL one of `const:V`,
    /// `step:T0:V0:V1`, `csv:FILE[:linear]`. Evaluated at the start of each step.
    #[arg(long = "input", value_name = "TARGET=SIGNAL")]
    pub inputs: Vec<String>,
    /// Variables to record, `component.variable` (repeatable); default every output.
    #[arg(long = "record", value_name = "COMP.VAR")]
    pub record: Vec<String>,
    /// Write the recorded trajectories here as CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object (metrics, final values, stop time, steps, wall time) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Which FMU log messages to show on stderr: error, warning, info or debug.
    #[arg(long, default_value = "warning")]
    pub log: String,
    /// Recorded variable for the step metrics (overshoot, settling, rise time, ITAE). Default:
    /// the component variable that drives the system's first output connector (plant.speed
    /// for the shipped speed loop, via its `speed` output); if the system has no output
    /// connector, the first recorded variable.
    #[arg(long, value_name = "COMP.VAR")]
    pub metrics: Option<String>,
    /// What sets the step size for the metrics: a component variable `COMP.VAR` or a system
    /// input connector `NAME`, whose value in the last step (the final value of the signal or
    /// start value driving it) is the step. Default: the system input connector `reference`
    /// (i.e. the component input it feeds, controller.reference for the shipped system); if
    /// there is none, the first component input named `reference`.
    #[arg(long, value_name = "COMP.VAR|NAME")]
    pub reference: Option<String>,
}

/// The variable the step metrics are computed on: `--metrics`, else the source of the system's
/// first output connector, else the first recorded variable. The second value says why.
pub fn metrics_variable(
    explicit: Option<&str>,
    system: &System,
    recorded: &[String],
) -> Option<(String, String)> {
    if let Some(var) = explicit {
        return Some((var.to_string(), "--metrics".to_string()));
    }
    if let Some((output, source)) = system.structure().output_sources().into_iter().next() {
        return Some((source, format!("drives system output '{output}'")));
    }
    recorded
        .first()
        .map(|var| (var.clone(), "first recorded variable".to_string()))
}

/// The component variable whose final value is the step size: `--reference` (a component
/// variable, or a system input connector resolved to the first component input it feeds),
/// else the system input connector `reference`, else the first component input named
/// `reference`. `Ok(None)` if there is no such variable (metrics are then not computed).
pub fn reference_variable(
    explicit: Option<&str>,
    system: &System,
) -> anyhow::Result<Option<String>> {
    let structure = system.structure();
    match explicit {
        Some(text) if text.contains('.') => return Ok(Some(text.to_string())),
        Some(name) => {
            return match structure.input_targets(name).into_iter().next() {
                Some(target) => Ok(Some(target)),
                None => anyhow::bail!(
                    "invalid --reference: '{name}' is neither component.variable nor a system input connector that feeds a component input"
                ),
            }
        }
        None => {}
    }
    if let Some(target) = structure.input_targets("reference").into_iter().next() {
        return Ok(Some(target));
    }
    Ok(system.components().iter().find_map(|c| {
        c.slave
            .description()
            .variable("reference")
            .filter(|v| v.causality == model_description::Causality::Input)
            .map(|_| format!("{}.reference", c.name))
    }))
}

pub fn run(args: SimArgs) -> anyhow::Result<()> {
    let algorithm: Algorithm = args.algorithm.parse()?;
    // Obvious option errors first, before any FMU is loaded.
    if let Some(step) = args.step {
        if !(step.is_finite() && step > 0.0) {
            anyhow::bail!("invalid --step: step size {step} must be > 0");
        }
    }
    if let (Some(start), Some(stop)) = (args.start, args.stop) {
        if !(stop.is_finite() && stop > start) {
            anyhow::bail!(
                "invalid --stop: stop time {stop} must be finite and after the start time {start}"
            );
        }
    }
    let level: LogLevel = args.log.parse()?;
    let mut sets = Vec::new();
    for text in &args.sets {
        sets.push(parse_assignment(text, "--set")?);
    }
    let base_dir = std::env::current_dir().context("cannot read the current directory")?;
    let mut inputs = Vec::new();
    for text in &args.inputs {
        let (target, spec) = parse_assignment(text, "--input")?;
        inputs.push((target, Signal::parse(&spec, &base_dir)?));
    }
    let options = SimulationOptions {
        start: args.start,
        stop: args.stop,
        step: args.step,
        algorithm,
        sets,
        inputs,
        record: if args.record.is_empty() {
            None
        } else {
            Some(args.record.clone())
        },
        log_level: None,
    };
    let mut system = System::load_with_log(&args.system, level)?;
    // Resolved before the run so that a bad --reference fails fast.
    let reference_var = reference_variable(args.reference.as_deref(), &system)?;
    let result = match &args.out {
        Some(path) => {
            let mut csv = CsvWriter::create(path)?;
            let outcome = cosim::simulate_with(&mut system, &options, &mut csv);
            // Flush the complete rows written so far, whether or not the run succeeded.
            let flushed = csv.finish();
            let result = outcome?;
            flushed?;
            result
        }
        None => cosim::simulate_with(&mut system, &options, &mut NoSink as &mut dyn RowSink)?,
    };

    // Metrics: of the system's output (or the chosen variable) against the reference's final value.
    let metrics_var = metrics_variable(args.metrics.as_deref(), &system, &result.names);
    let mut metrics_json = serde_json::Value::Null;
    let mut metrics_text = String::from("step metrics: not computed (no recorded variable)");
    if let Some((var, why)) = &metrics_var {
        let column = result.column(var);
        if column.is_none() && args.metrics.is_some() {
            anyhow::bail!(
                "--metrics {var}: not a recorded variable (recorded: {})",
                result.names.join(", ")
            );
        }
        match (column, &reference_var) {
            (None, _) => {
                metrics_text = format!(
                    "step metrics of {var} ({why}): not computed ({var} is not recorded; add --record {var} or choose --metrics)"
                )
            }
            (Some(_), None) => {
                metrics_text = format!(
                    "step metrics of {var}: not computed (no reference input; give --reference)"
                )
            }
            (Some(column), Some(reference_name)) => {
                let reference = system.get_real(reference_name)?;
                match fopid::metrics::step_metrics(&result.times, column, reference) {
                    Ok(m) => {
                        metrics_text = format!(
                            "step metrics of {var} ({why}; step {reference} from {reference_name}): overshoot {:.3} %, settling time {:.4} s, rise time {:.4} s, ITAE {:.6}",
                            m.overshoot_pct, m.settling_time, m.rise_time, m.itae
                        );
                        metrics_json = serde_json::json!({
                            "variable": var,
                            "variable_chosen_as": why,
                            "reference_variable": reference_name,
                            "reference": reference,
                            "overshoot_pct": m.overshoot_pct,
                            "settling_time": m.settling_time,
                            "rise_time": m.rise_time,
                            "itae": m.itae,
                        });
                    }
                    Err(e) => {
                        metrics_text = format!("step metrics of {var}: not computed ({e})");
                    }
                }
            }
        }
    }
    let finals = result.final_values();
    if args.json {
        let final_values: serde_json::Map<String, serde_json::Value> = finals
            .iter()
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        let object = serde_json::json!({
            "system": args.system.display().to_string(),
            "algorithm": args.algorithm,
            "start_time": result.start,
            "stop_time": result.stop,
            "step_size": result.step,
            "steps": result.steps,
            "wall_time_s": result.wall_time,
            "final_values": final_values,
            "metrics": metrics_json,
            "csv": args.out.as_ref().map(|p| p.display().to_string()),
        });
        println!("{object}");
    } else {
        println!(
            "simulated {} from t = {} to {} in {} steps of {} s ({}), wall time {:.3} s",
            args.system.display(),
            result.start,
            result.stop,
            result.steps,
            result.step,
            args.algorithm,
            result.wall_time
        );
        for (name, value) in &finals {
            println!("  final {name} = {value}");
        }
        println!("{metrics_text}");
        if let Some(path) = &args.out {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
