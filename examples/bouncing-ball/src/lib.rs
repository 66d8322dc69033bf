//! **BouncingBall**: a ball dropped from `h` = 1 m, with the Reference FMUs' identifier,
//! variable names, start values and default experiment (h = 1, v = 0, g = −9.81, e = 0.7,
//! v_min = 0.1, 0 to 3 s in steps of 0.01 s).
//!
//! h' = v, v' = g. The event indicator is h: when the falling ball reaches the floor (a state
//! event, located within the step), it bounces with v = −e·v at h = 0, and it comes to rest
//! when the speed after a bounce is below `v_min`. The height never goes below 0.

#![deny(unsafe_code)]

use fmi_export::ode::{OdeModel, Tolerances};
use fmi_export::{DefaultExperiment, ModelError, ModelInfo, Variables};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize, Variables)]
pub struct BouncingBall {
    /// Position of the ball
    #[variable(causality = output, initial = exact, start = 1.0, unit = "m", depends_on = [])]
    h: f64,
    /// Derivative of h
    #[variable(
        name = "der(h)",
        causality = local,
        derivative = "h",
        unit = "m/s",
        depends_on = ["v"],
        initial_depends_on = ["v"]
    )]
    der_h: f64,
    /// Velocity of the ball
    #[variable(causality = output, initial = exact, start = 0.0, unit = "m/s", depends_on = [])]
    v: f64,
    /// Derivative of v
    #[variable(
        name = "der(v)",
        causality = local,
        derivative = "v",
        unit = "m/s2",
        depends_on = [],
        initial_depends_on = ["g"]
    )]
    der_v: f64,
    /// Gravity acting on the ball
    #[variable(causality = parameter, start = -9.81, unit = "m/s2")]
    g: f64,
    /// Coefficient of restitution
    #[variable(causality = parameter, variability = tunable, start = 0.7, min = 0.5, max = 1.0)]
    e: f64,
    /// Velocity below which the ball stops bouncing
    #[variable(causality = local, variability = constant, initial = exact, start = 0.1, unit = "m/s")]
    v_min: f64,
    #[tolerances]
    tolerances: Tolerances,
    /// Whether the ball has come to rest on the floor.
    resting: bool,
}

impl OdeModel for BouncingBall {
    const MODEL_IDENTIFIER: &'static str = "BouncingBall";
    const UNITS: &'static [fmi_export::UnitDecl] = &[
        fmi_export::UnitDecl::new(
            "m",
            fmi_export::units::BaseUnit {
                m: 1,
                ..fmi_export::units::SI_ONE
            },
        ),
        fmi_export::UnitDecl::new(
            "m/s",
            fmi_export::units::BaseUnit {
                m: 1,
                s: -1,
                ..fmi_export::units::SI_ONE
            },
        ),
        fmi_export::UnitDecl::new(
            "m/s2",
            fmi_export::units::BaseUnit {
                m: 1,
                s: -2,
                ..fmi_export::units::SI_ONE
            },
        ),
    ];
    const EVENT_INDICATORS: usize = 1;

    fn info() -> ModelInfo {
        ModelInfo {
            description: "This model calculates the trajectory, over time, of a ball dropped from a height of 1 m",
            semantics_html: "<p>h' = v, v' = g, integrated within each DoStep by DOP853 to the \
                tolerances <code>rtol</code> and <code>atol</code>. The floor contact h = 0 is a \
                state event located within the step: there v becomes −e·v, and below \
                <code>v_min</code> the ball rests at h = 0.</p>",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 3.0,
                step_size: 0.01,
            },
        }
    }

    fn new() -> Self {
        BouncingBall {
            h: 0.0,
            der_h: 0.0,
            v: 0.0,
            der_v: 0.0,
            g: 0.0,
            e: 0.0,
            v_min: 0.1,
            tolerances: Tolerances::DEFAULT,
            resting: false,
        }
    }

    fn derivatives(&mut self, _t: f64) {
        self.der_h = self.v;
        self.der_v = if self.resting { 0.0 } else { self.g };
    }

    fn event_indicators(&self, _t: f64, z: &mut [f64]) {
        z[0] = self.h;
    }

    fn event(&mut self, _t: f64) -> Result<(), ModelError> {
        if self.h <= 0.0 && self.v < 0.0 {
            self.h = 0.0;
            self.v = -self.e * self.v;
            if self.v < self.v_min {
                self.v = 0.0;
                self.resting = true;
            }
        }
        Ok(())
    }

    /// A restored ball is not below the floor, and one at rest lies still on it.
    fn check_restored(&self, _current: &Self) -> Result<(), ModelError> {
        if !(self.h >= 0.0) {
            return Err(ModelError::error(format!(
                "h = {} is below the floor",
                self.h
            )));
        }
        if self.resting && (self.h != 0.0 || self.v != 0.0) {
            return Err(ModelError::error(format!(
                "the ball is at rest but h = {} and v = {}",
                self.h, self.v
            )));
        }
        Ok(())
    }
}

fmi_export::export_fmu!(ode: BouncingBall);
