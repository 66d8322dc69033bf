//! **VanDerPol**: the Van der Pol oscillator x0' = x1, x1' = μ·(1 − x0²)·x1 − x0, with the
//! Reference FMUs' identifier, variable names, start values and default experiment (x0 = 2,
//! x1 = 0, mu = 1, 0 to 20 s in steps of 0.01 s).

#![deny(unsafe_code)]

use fmi_export::ode::{OdeModel, Tolerances};
use fmi_export::{DefaultExperiment, ModelInfo, Variables};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize, Variables)]
pub struct VanDerPol {
    /// the first state
    #[variable(causality = output, initial = exact, start = 2.0, depends_on = [])]
    x0: f64,
    #[variable(
        name = "der(x0)",
        causality = local,
        derivative = "x0",
        depends_on = ["x1"],
        initial_depends_on = ["x1"]
    )]
    der_x0: f64,
    /// the second state
    #[variable(causality = output, initial = exact, start = 0.0, depends_on = [])]
    x1: f64,
    #[variable(
        name = "der(x1)",
        causality = local,
        derivative = "x1",
        depends_on = ["x0", "x1"],
        initial_depends_on = ["x0", "x1", "mu"]
    )]
    der_x1: f64,
    /// damping
    #[variable(causality = parameter, start = 1.0)]
    mu: f64,
    #[tolerances]
    tolerances: Tolerances,
}

impl OdeModel for VanDerPol {
    const MODEL_IDENTIFIER: &'static str = "VanDerPol";

    fn info() -> ModelInfo {
        ModelInfo {
            description: "This model implements the van der Pol oscillator",
            semantics_html: "<p>x0' = x1, x1' = μ·(1 − x0²)·x1 − x0, integrated within each \
                DoStep by DOP853 to the tolerances <code>rtol</code> and <code>atol</code>.</p>",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 20.0,
                step_size: 0.01,
            },
        }
    }

    fn new() -> Self {
        VanDerPol {
            x0: 0.0,
            der_x0: 0.0,
            x1: 0.0,
            der_x1: 0.0,
            mu: 0.0,
            tolerances: Tolerances::DEFAULT,
        }
    }

    fn derivatives(&mut self, _t: f64) {
        self.der_x0 = self.x1;
        self.der_x1 = self.mu * (1.0 - self.x0 * self.x0) * self.x1 - self.x0;
    }
}

fmi_export::export_fmu!(ode: VanDerPol);
