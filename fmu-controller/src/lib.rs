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

use std::sync::LazyLock;

use fmi2_export::{CoSimModel, DefaultExperiment, ModelInfo, Variability, Variable};
use fopid::fractional::DEFAULT_GL_MEMORY;
use fopid::plant::Plant;
use fopid::tuning::{tune_fopid, Spec};
use fopid::{Approximation, ControllerConfig, DiscreteFopid, FopidParams, OutputLimits};
use serde::{Deserialize, Serialize};

/// Value references, in the order of the interface (Reals, then Integers, then Booleans).
pub mod vr {
    pub const REFERENCE: u32 = 0;
    pub const MEASUREMENT: u32 = 1;
    pub const U: u32 = 2;
    pub const KP: u32 = 3;
    pub const KI: u32 = 4;
    pub const KD: u32 = 5;
    pub const LAMBDA: u32 = 6;
    pub const MU: u32 = 7;
    pub const SAMPLE_PERIOD: u32 = 8;
    pub const U_MIN: u32 = 9;
    pub const U_MAX: u32 = 10;
    pub const OUSTALOUP_WB: u32 = 11;
    pub const OUSTALOUP_WH: u32 = 12;
    pub const WC: u32 = 13;
    pub const PM: u32 = 14;
    pub const A: u32 = 15;
    pub const PLANT_K: u32 = 16;
    pub const PLANT_TAU1: u32 = 17;
    pub const PLANT_TAU2: u32 = 18;
    pub const ACTIVE_KP: u32 = 19;
    pub const ACTIVE_KI: u32 = 20;
    pub const ACTIVE_KD: u32 = 21;
    pub const ACTIVE_LAMBDA: u32 = 22;
    pub const ACTIVE_MU: u32 = 23;
    pub const APPROXIMATION: u32 = 24;
    pub const OUSTALOUP_ORDER: u32 = 25;
    pub const GL_MEMORY: u32 = 26;
    pub const DESIGN_MODE: u32 = 27;
    pub const LIMIT_OUTPUT: u32 = 28;
}

/// `approximation` values.
pub const APPROXIMATION_OUSTALOUP: i32 = 1;
pub const APPROXIMATION_GRUNWALD_LETNIKOV: i32 = 2;

/// Relative tolerance for h being a multiple of Ts.
pub const SAMPLE_TOLERANCE: f64 = 1e-9;

/// What the active gains depend on at initialization.
const GAIN_SOURCES: &[&str] = &[
    "Kp",
    "Ki",
    "Kd",
    "lambda",
    "mu",
    "wc",
    "pm",
    "a",
    "plant_K",
    "plant_tau1",
    "plant_tau2",
    "design_mode",
];

static VARIABLES: LazyLock<Vec<Variable>> = LazyLock::new(|| {
    let Approximation::Oustaloup { wb, wh, order } = Approximation::default() else {
        unreachable!("the core's default approximation is Oustaloup")
    };
    let pmsm = Plant::PMSM;
    let p = Variable::real_parameter;
    vec![
        Variable::real_input(vr::REFERENCE, "reference", Some("rpm"), 0.0)
            .describe("speed reference"),
        Variable::real_input(vr::MEASUREMENT, "measurement", Some("rpm"), 0.0)
            .describe("measured speed"),
        Variable::real_output(vr::U, "u", Some("A"), Variability::Discrete)
            .describe("q-axis current reference (controller output)")
            .depends_on(&["reference", "measurement"]),
        p(vr::KP, "Kp", None, 8.032).describe("manual proportional gain (C1, eq. 30)"),
        p(vr::KI, "Ki", None, 13.207).describe("manual integral gain"),
        p(vr::KD, "Kd", None, 0.0076).describe("manual derivative gain"),
        p(vr::LAMBDA, "lambda", None, 0.983).describe("manual integral order"),
        p(vr::MU, "mu", None, 0.983).describe("manual derivative order"),
        p(vr::SAMPLE_PERIOD, "sample_period", Some("s"), 1e-4)
            .describe("controller sample period Ts"),
        p(vr::U_MIN, "u_min", Some("A"), -1e6)
            .describe("lower output limit (active only if limit_output)"),
        p(vr::U_MAX, "u_max", Some("A"), 1e6)
            .describe("upper output limit (active only if limit_output)"),
        p(vr::OUSTALOUP_WB, "oustaloup_wb", Some("rad/s"), wb)
            .describe("lower edge of the Oustaloup band"),
        p(vr::OUSTALOUP_WH, "oustaloup_wh", Some("rad/s"), wh)
            .describe("upper edge of the Oustaloup band"),
        p(vr::WC, "wc", Some("rad/s"), 40.0).describe("design crossover (design mode)"),
        p(vr::PM, "pm", Some("deg"), 55.0).describe("design phase margin (design mode)"),
        p(vr::A, "a", None, 9.968).describe("design coefficient a of Kd = 1/(a Ki) (design mode)"),
        p(vr::PLANT_K, "plant_K", None, pmsm.k).describe("plant gain K for design mode"),
        p(vr::PLANT_TAU1, "plant_tau1", Some("1/s"), pmsm.tau1)
            .describe("plant tau1 for design mode"),
        p(vr::PLANT_TAU2, "plant_tau2", Some("1/s2"), pmsm.tau2)
            .describe("plant tau2 for design mode"),
        Variable::real_calculated_parameter(vr::ACTIVE_KP, "active_Kp", None)
            .describe("proportional gain in use")
            .initially_depends_on(GAIN_SOURCES),
        Variable::real_calculated_parameter(vr::ACTIVE_KI, "active_Ki", None)
            .describe("integral gain in use")
            .initially_depends_on(GAIN_SOURCES),
        Variable::real_calculated_parameter(vr::ACTIVE_KD, "active_Kd", None)
            .describe("derivative gain in use")
            .initially_depends_on(GAIN_SOURCES),
        Variable::real_calculated_parameter(vr::ACTIVE_LAMBDA, "active_lambda", None)
            .describe("integral order in use")
            .initially_depends_on(GAIN_SOURCES),
        Variable::real_calculated_parameter(vr::ACTIVE_MU, "active_mu", None)
            .describe("derivative order in use")
            .initially_depends_on(GAIN_SOURCES),
        Variable::integer_parameter(vr::APPROXIMATION, "approximation", APPROXIMATION_OUSTALOUP)
            .describe("approximation of s^alpha: 1 = Oustaloup, 2 = Gruenwald-Letnikov")
            .range(1.0, 2.0),
        Variable::integer_parameter(vr::OUSTALOUP_ORDER, "oustaloup_order", order as i32)
            .describe("Oustaloup order N (2N+1 sections)"),
        Variable::integer_parameter(vr::GL_MEMORY, "gl_memory", DEFAULT_GL_MEMORY as i32)
            .describe("Gruenwald-Letnikov memory (samples)"),
        Variable::boolean_parameter(vr::DESIGN_MODE, "design_mode", false)
            .describe("tune the gains from wc, pm, a and the plant model instead of using Kp..mu"),
        Variable::boolean_parameter(vr::LIMIT_OUTPUT, "limit_output", false)
            .describe("saturate u to [u_min, u_max] (with anti-windup)"),
    ]
});

/// The controller model behind the FMU.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FopidController {
    /// Real variables other than `u` and `active_*`, indexed by value reference.
    reals: [f64; 19],
    approximation: i32,
    oustaloup_order: i32,
    gl_memory: i32,
    design_mode: bool,
    limit_output: bool,
    /// Set by initialization.
    active: Option<FopidParams>,
    controller: Option<DiscreteFopid>,
    u: f64,
    /// (h, Ts, samples per step) of the last accepted step: a fixed-step run checks h once.
    /// Not part of the FMU state (recomputed after deserialization).
    #[serde(skip)]
    last_step: Option<(f64, f64, u64)>,
}

impl FopidController {
    fn real(&self, vr: u32) -> f64 {
        self.reals[vr as usize]
    }

    fn positive_count(name: &str, value: i32) -> Result<usize, String> {
        usize::try_from(value)
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| format!("{name} = {value} must be at least 1"))
    }

    /// The gains: manual, or the paper's tuning in design mode.
    fn gains(&self) -> Result<FopidParams, String> {
        if self.design_mode {
            let plant = Plant::new(
                self.real(vr::PLANT_K),
                self.real(vr::PLANT_TAU1),
                self.real(vr::PLANT_TAU2),
            )
            .map_err(|e| format!("design mode: {e}"))?;
            let spec = Spec {
                wc: self.real(vr::WC),
                pm_deg: self.real(vr::PM),
            };
            let tuned = tune_fopid(&plant, spec, self.real(vr::A))
                .map_err(|e| format!("design mode (wc, pm, a): {e}"))?;
            Ok(tuned.params)
        } else {
            let params = FopidParams {
                kp: self.real(vr::KP),
                ki: self.real(vr::KI),
                kd: self.real(vr::KD),
                lambda: self.real(vr::LAMBDA),
                mu: self.real(vr::MU),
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
                wb: self.real(vr::OUSTALOUP_WB),
                wh: self.real(vr::OUSTALOUP_WH),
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
            min: self.real(vr::U_MIN),
            max: self.real(vr::U_MAX),
        });
        Ok(ControllerConfig {
            params,
            ts: self.real(vr::SAMPLE_PERIOD),
            approximation,
            limits,
        })
    }

    fn error_signal(&self) -> f64 {
        self.real(vr::REFERENCE) - self.real(vr::MEASUREMENT)
    }
}

impl CoSimModel for FopidController {
    const MODEL_IDENTIFIER: &'static str = "FopidController";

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

    fn variables() -> &'static [Variable] {
        &VARIABLES
    }

    fn new() -> Self {
        FopidController {
            reals: [0.0; 19],
            approximation: 0,
            oustaloup_order: 0,
            gl_memory: 0,
            design_mode: false,
            limit_output: false,
            active: None,
            controller: None,
            u: 0.0,
            last_step: None,
        }
    }

    #[inline]
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        match vr {
            vr::U | vr::ACTIVE_KP..=vr::ACTIVE_MU => {
                Err(format!("value reference {vr} is calculated"))
            }
            _ => match self.reals.get_mut(vr as usize) {
                Some(slot) => {
                    *slot = value;
                    Ok(())
                }
                None => Err(format!("unknown Real value reference {vr}")),
            },
        }
    }

    #[inline]
    fn get_real(&self, vr: u32) -> Result<f64, String> {
        let active = |f: fn(&FopidParams) -> f64| {
            self.active
                .as_ref()
                .map(f)
                .ok_or_else(|| "the active gains are known after initialization".to_string())
        };
        match vr {
            vr::U => Ok(self.u),
            vr::ACTIVE_KP => active(|p| p.kp),
            vr::ACTIVE_KI => active(|p| p.ki),
            vr::ACTIVE_KD => active(|p| p.kd),
            vr::ACTIVE_LAMBDA => active(|p| p.lambda),
            vr::ACTIVE_MU => active(|p| p.mu),
            _ => self
                .reals
                .get(vr as usize)
                .copied()
                .ok_or_else(|| format!("unknown Real value reference {vr}")),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        match vr {
            vr::APPROXIMATION => self.approximation = value,
            vr::OUSTALOUP_ORDER => self.oustaloup_order = value,
            vr::GL_MEMORY => self.gl_memory = value,
            _ => return Err(format!("unknown Integer value reference {vr}")),
        }
        Ok(())
    }

    fn get_integer(&self, vr: u32) -> Result<i32, String> {
        match vr {
            vr::APPROXIMATION => Ok(self.approximation),
            vr::OUSTALOUP_ORDER => Ok(self.oustaloup_order),
            vr::GL_MEMORY => Ok(self.gl_memory),
            _ => Err(format!("unknown Integer value reference {vr}")),
        }
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        match vr {
            vr::DESIGN_MODE => self.design_mode = value,
            vr::LIMIT_OUTPUT => self.limit_output = value,
            _ => return Err(format!("unknown Boolean value reference {vr}")),
        }
        Ok(())
    }

    fn get_boolean(&self, vr: u32) -> Result<bool, String> {
        match vr {
            vr::DESIGN_MODE => Ok(self.design_mode),
            vr::LIMIT_OUTPUT => Ok(self.limit_output),
            _ => Err(format!("unknown Boolean value reference {vr}")),
        }
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        let params = self.gains()?;
        let config = self.config(params)?;
        let mut controller = DiscreteFopid::new(config).map_err(|e| e.to_string())?;
        // The first sample, at t0.
        self.u = controller.step(self.error_signal());
        self.active = Some(params);
        self.controller = Some(controller);
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let ts = self.real(vr::SAMPLE_PERIOD);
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
            .ok_or_else(|| "the controller is not initialized".to_string())?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variable_table_is_consistent_and_in_interface_order() {
        let vars = FopidController::variables();
        fmi2_export::validate_table(vars).unwrap();
        for (i, v) in vars.iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}
