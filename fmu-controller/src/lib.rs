//! `fmu-controller`: **FopidController**, the simplified FOPID of the paper,
//! C(s) = Kp (1 + Ki s^−λ + Kd s^μ), as an FMI 2.0 co-simulation FMU built on `fmi2-export`.
//!
//! Gains: the manual parameters `Kp, Ki, Kd, lambda, mu` (defaults: C1 of eq. 30), or, with
//! `design_mode = true`, the paper's tuning `fopid::tuning::tune_fopid` from `wc`, `pm`, `a`
//! and the plant model `plant_K, plant_tau1, plant_tau2`, computed in
//! fmi2ExitInitializationMode (an infeasible specification is fmi2Error with the core crate's
//! message). The gains in use are the calculated parameters `active_*`.
//!
//! doStep semantics: the controller samples at t0 + k·Ts (Ts = `sample_period`). `u` after
//! initialization is the first sample, computed from the inputs set before
//! fmi2ExitInitializationMode. `fmi2DoStep(t, h)` reads the inputs set before it, runs the
//! samples in (t, t+h] holding those inputs, and leaves `u` = the output of the last one; h must
//! be a positive multiple of Ts within 1e-9 relative (otherwise fmi2Error), so with h = Ts it
//! is exactly one sample at t + h. A Gauss–Seidel master stepping the plant first gets
//! sampled-data control without extra delay.

use fmi_export::units::{BaseUnit, DisplayUnitDecl, SI_ONE};
use fmi_export::{DefaultExperiment, Model, ModelError, ModelInfo, UnitDecl, Variables};
use fopid::fractional::DEFAULT_GL_MEMORY;
use fopid::plant::Plant;
use fopid::tuning::{tune_fopid, Spec};
use fopid::{Approximation, ControllerConfig, DiscreteFopid, FopidParams, OutputLimits};
use serde::{Deserialize, Serialize};

/// `approximation` values.
pub const APPROXIMATION_OUSTALOUP: i32 = 1;
pub const APPROXIMATION_GRUNWALD_LETNIKOV: i32 = 2;

/// Relative tolerance for h being a multiple of Ts.
pub const SAMPLE_TOLERANCE: f64 = 1e-9;

/// The units the controller's variables use.
pub const UNITS: &[UnitDecl] = &[
    UnitDecl {
        name: "rpm",
        // rpm = rad/s · π/30
        base_unit: BaseUnit {
            s: -1,
            rad: 1,
            factor: std::f64::consts::PI / 30.0,
            ..SI_ONE
        },
        display_units: &[DisplayUnitDecl {
            name: "rad/s",
            factor: std::f64::consts::PI / 30.0,
            offset: 0.0,
        }],
    },
    UnitDecl::new("A", BaseUnit { a: 1, ..SI_ONE }),
    UnitDecl::new("s", BaseUnit { s: 1, ..SI_ONE }),
    UnitDecl::new(
        "rad/s",
        BaseUnit {
            s: -1,
            rad: 1,
            ..SI_ONE
        },
    ),
    UnitDecl::new(
        "deg",
        BaseUnit {
            rad: 1,
            factor: std::f64::consts::PI / 180.0,
            ..SI_ONE
        },
    ),
    UnitDecl::new("1/s", BaseUnit { s: -1, ..SI_ONE }),
    UnitDecl::new("1/s2", BaseUnit { s: -2, ..SI_ONE }),
];

/// The core's default Oustaloup band and order (the start values of the interface).
fn default_oustaloup() -> (f64, f64, usize) {
    match Approximation::default() {
        Approximation::Oustaloup { wb, wh, order } => (wb, wh, order),
        // The core documents Oustaloup as its default; should that change, the band of
        // Oustaloup's filter keeps the values of the paper's study.
        _ => (1.0e-2, 1.0e5, 5),
    }
}

/// The controller model behind the FMU: one field per variable (declared here, numbered in
/// this order), plus the discrete controller built at initialization.
#[derive(Debug, Clone, Serialize, Deserialize, Variables)]
#[fmi(dependency_set(gain_sources = [
    "Kp", "Ki", "Kd", "lambda", "mu", "wc", "pm", "a", "plant_K", "plant_tau1", "plant_tau2",
    "design_mode",
]))]
pub struct FopidController {
    /// speed reference
    #[variable(causality = input, unit = "rpm", quantity = "AngularVelocity", start = 0.0)]
    reference: f64,
    /// measured speed
    #[variable(causality = input, unit = "rpm", quantity = "AngularVelocity", start = 0.0)]
    measurement: f64,
    /// q-axis current reference (controller output)
    #[variable(
        causality = output,
        variability = discrete,
        unit = "A",
        quantity = "ElectricCurrent",
        depends_on = ["reference", "measurement"]
    )]
    u: f64,
    /// manual proportional gain (C1, eq. 30)
    #[variable(name = "Kp", causality = parameter, start = 8.032)]
    kp: f64,
    /// manual integral gain
    #[variable(name = "Ki", causality = parameter, start = 13.207)]
    ki: f64,
    /// manual derivative gain
    #[variable(name = "Kd", causality = parameter, start = 0.0076)]
    kd: f64,
    /// manual integral order
    #[variable(causality = parameter, start = 0.983)]
    lambda: f64,
    /// manual derivative order
    #[variable(causality = parameter, start = 0.983)]
    mu: f64,
    /// controller sample period Ts
    #[variable(causality = parameter, unit = "s", quantity = "Time", start = 1e-4)]
    sample_period: f64,
    /// lower output limit (active only if limit_output)
    #[variable(causality = parameter, unit = "A", quantity = "ElectricCurrent", start = -1e6)]
    u_min: f64,
    /// upper output limit (active only if limit_output)
    #[variable(causality = parameter, unit = "A", quantity = "ElectricCurrent", start = 1e6)]
    u_max: f64,
    /// lower edge of the Oustaloup band
    #[variable(
        causality = parameter,
        unit = "rad/s",
        quantity = "AngularFrequency",
        start = default_oustaloup().0
    )]
    oustaloup_wb: f64,
    /// upper edge of the Oustaloup band
    #[variable(
        causality = parameter,
        unit = "rad/s",
        quantity = "AngularFrequency",
        start = default_oustaloup().1
    )]
    oustaloup_wh: f64,
    /// design crossover (design mode)
    #[variable(causality = parameter, unit = "rad/s", quantity = "AngularFrequency", start = 40.0)]
    wc: f64,
    /// design phase margin (design mode)
    #[variable(causality = parameter, unit = "deg", quantity = "Angle", start = 55.0)]
    pm: f64,
    /// design coefficient a of Kd = 1/(a Ki) (design mode)
    #[variable(causality = parameter, start = 9.968)]
    a: f64,
    /// plant gain K for design mode
    #[variable(name = "plant_K", causality = parameter, start = Plant::PMSM.k)]
    plant_k: f64,
    /// plant tau1 for design mode
    #[variable(causality = parameter, unit = "1/s", start = Plant::PMSM.tau1)]
    plant_tau1: f64,
    /// plant tau2 for design mode
    #[variable(causality = parameter, unit = "1/s2", start = Plant::PMSM.tau2)]
    plant_tau2: f64,
    /// proportional gain in use
    #[variable(name = "active_Kp", causality = calculated_parameter, initial_depends_on = gain_sources)]
    active_kp: f64,
    /// integral gain in use
    #[variable(name = "active_Ki", causality = calculated_parameter, initial_depends_on = gain_sources)]
    active_ki: f64,
    /// derivative gain in use
    #[variable(name = "active_Kd", causality = calculated_parameter, initial_depends_on = gain_sources)]
    active_kd: f64,
    /// integral order in use
    #[variable(causality = calculated_parameter, initial_depends_on = gain_sources)]
    active_lambda: f64,
    /// derivative order in use
    #[variable(causality = calculated_parameter, initial_depends_on = gain_sources)]
    active_mu: f64,
    /// approximation of s^alpha: 1 = Oustaloup, 2 = Gruenwald-Letnikov
    #[variable(causality = parameter, min = 1, max = 2, start = APPROXIMATION_OUSTALOUP)]
    approximation: i32,
    /// Oustaloup order N (2N+1 sections)
    #[variable(causality = parameter, start = default_oustaloup().2 as i32)]
    oustaloup_order: i32,
    /// Gruenwald-Letnikov memory (samples)
    #[variable(causality = parameter, start = DEFAULT_GL_MEMORY as i32)]
    gl_memory: i32,
    /// tune the gains from wc, pm, a and the plant model instead of using Kp..mu
    #[variable(causality = parameter, start = false)]
    design_mode: bool,
    /// saturate u to [u_min, u_max] (with anti-windup)
    #[variable(causality = parameter, start = false)]
    limit_output: bool,
    /// Set by initialization.
    controller: Option<DiscreteFopid>,
    /// (h, Ts, samples per step) of the last accepted step: a fixed-step run checks h once.
    /// Not part of the FMU state (recomputed after deserialization).
    #[serde(skip)]
    last_step: Option<(f64, f64, u64)>,
}

impl FopidController {
    fn positive_count(name: &str, value: i32) -> Result<usize, String> {
        usize::try_from(value)
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| format!("{name} = {value} must be at least 1"))
    }

    /// The gains: manual, or the paper's tuning in design mode.
    fn gains(&self) -> Result<FopidParams, String> {
        if self.design_mode {
            let plant = Plant::new(self.plant_k, self.plant_tau1, self.plant_tau2)
                .map_err(|e| format!("design mode: {e}"))?;
            let spec = Spec {
                wc: self.wc,
                pm_deg: self.pm,
            };
            let tuned = tune_fopid(&plant, spec, self.a)
                .map_err(|e| format!("design mode (wc, pm, a): {e}"))?;
            Ok(tuned.params)
        } else {
            let params = FopidParams {
                kp: self.kp,
                ki: self.ki,
                kd: self.kd,
                lambda: self.lambda,
                mu: self.mu,
            };
            params
                .validate()
                .map_err(|e| format!("manual gains (Kp, Ki, Kd, lambda, mu): {e}"))?;
            Ok(params)
        }
    }

    fn config(&self, params: FopidParams) -> Result<ControllerConfig, String> {
        let approximation = match self.approximation {
            APPROXIMATION_OUSTALOUP => Approximation::Oustaloup {
                wb: self.oustaloup_wb,
                wh: self.oustaloup_wh,
                order: Self::positive_count("oustaloup_order", self.oustaloup_order)?,
            },
            APPROXIMATION_GRUNWALD_LETNIKOV => Approximation::GrunwaldLetnikov {
                memory: Self::positive_count("gl_memory", self.gl_memory)?,
            },
            other => {
                return Err(format!(
                    "approximation = {other} is not 1 (Oustaloup) or 2 (Gruenwald-Letnikov)"
                ))
            }
        };
        let limits = self.limit_output.then_some(OutputLimits {
            min: self.u_min,
            max: self.u_max,
        });
        Ok(ControllerConfig {
            params,
            ts: self.sample_period,
            approximation,
            limits,
        })
    }

    fn error_signal(&self) -> f64 {
        self.reference - self.measurement
    }
}

impl Model for FopidController {
    const MODEL_IDENTIFIER: &'static str = "FopidController";
    const UNITS: &'static [UnitDecl] = UNITS;

    fn info() -> ModelInfo {
        ModelInfo {
            description: "Simplified fractional-order PID speed controller C(s)=Kp(1+Ki s^-lambda+Kd s^mu), sampled at Ts, manual gains or tuned from (wc, pm, a)",
            semantics_html: "<p>The controller samples at t0 + k·Ts (Ts = <code>sample_period</code>) on the error \
                e = reference − measurement. After fmi2ExitInitializationMode, <code>u</code> is the first sample, \
                computed from the inputs set before that call (t = t0). fmi2DoStep(t, h) reads the inputs set \
                before it, runs the samples in (t, t+h] holding them, and leaves <code>u</code> = the output of \
                the last sample; with h = Ts that is exactly one sample at t + h. h must be a positive multiple \
                of Ts within 1e-9 relative, otherwise fmi2Error. A Gauss–Seidel master that steps the plant first \
                (measurement = y(t+h)) therefore gets sampled-data control with no extra delay.</p>\
                <p>With <code>design_mode</code> the gains are computed in fmi2ExitInitializationMode by the \
                paper's tuning (Kd = 1/(a·Ki), λ = μ) from <code>wc</code>, <code>pm</code>, <code>a</code> and the \
                plant model; an infeasible specification makes that call return fmi2Error with the reason. \
                <code>active_*</code> report the gains in use. The fractional operators are realised by \
                Oustaloup's filter on [oustaloup_wb, oustaloup_wh] with order N (approximation = 1) or by \
                Grünwald–Letnikov with gl_memory samples (approximation = 2).</p>",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 1e-4,
            },
        }
    }

    fn new() -> Self {
        FopidController {
            reference: 0.0,
            measurement: 0.0,
            u: 0.0,
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            lambda: 0.0,
            mu: 0.0,
            sample_period: 0.0,
            u_min: 0.0,
            u_max: 0.0,
            oustaloup_wb: 0.0,
            oustaloup_wh: 0.0,
            wc: 0.0,
            pm: 0.0,
            a: 0.0,
            plant_k: 0.0,
            plant_tau1: 0.0,
            plant_tau2: 0.0,
            active_kp: 0.0,
            active_ki: 0.0,
            active_kd: 0.0,
            active_lambda: 0.0,
            active_mu: 0.0,
            approximation: 0,
            oustaloup_order: 0,
            gl_memory: 0,
            design_mode: false,
            limit_output: false,
            controller: None,
            last_step: None,
        }
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        let params = self.gains()?;
        let config = self.config(params)?;
        let mut controller =
            DiscreteFopid::new(config).map_err(|e| ModelError::error(e.to_string()))?;
        // The first sample, at t0.
        self.u = controller.step(self.error_signal());
        self.active_kp = params.kp;
        self.active_ki = params.ki;
        self.active_kd = params.kd;
        self.active_lambda = params.lambda;
        self.active_mu = params.mu;
        self.controller = Some(controller);
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        let ts = self.sample_period;
        let samples = match self.last_step {
            Some((last_h, last_ts, samples)) if last_h == h && last_ts == ts => samples,
            _ => {
                let samples = Self::samples_per_step(h, ts)?;
                self.last_step = Some((h, ts, samples));
                samples
            }
        };
        let error = self.error_signal();
        let controller = self
            .controller
            .as_mut()
            .ok_or_else(|| ModelError::error("the controller is not initialized"))?;
        for _ in 0..samples {
            self.u = controller.step(error);
        }
        Ok(())
    }
}

impl FopidController {
    /// How many samples a step of `h` runs: h must be a positive multiple of Ts.
    fn samples_per_step(h: f64, ts: f64) -> Result<u64, String> {
        let ratio = h / ts;
        let samples = ratio.round();
        if samples < 1.0 || (ratio - samples).abs() > SAMPLE_TOLERANCE * samples {
            return Err(format!(
                "communicationStepSize h = {h} s is not a positive multiple of sample_period Ts = {ts} s (h/Ts = {ratio})"
            ));
        }
        Ok(samples as u64)
    }
}

fmi2_export::export_fmi2!(FopidController);
fmi3_export::export_fmi3!(FopidController);
