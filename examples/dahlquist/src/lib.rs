//! **Dahlquist**: the test equation x' = −k·x, with the Reference FMUs' identifier, variable
//! names, start values and default experiment (x = 1, k = 1, 0 to 10 s in steps of 0.1 s).
//! Its exact solution x(t) = x(0)·e^(−k·t) makes it the check of the solver's accuracy.

#![deny(unsafe_code)]

use fmi_export::ode::{OdeModel, Tolerances};
use fmi_export::{DefaultExperiment, ModelInfo, Variables};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize, Variables)]
pub struct Dahlquist {
    /// the only state
    #[variable(causality = output, initial = exact, start = 1.0, depends_on = [])]
    x: f64,
    #[variable(
        name = "der(x)",
        causality = local,
        derivative = "x",
        depends_on = ["x"],
        initial_depends_on = ["x", "k"]
    )]
    der_x: f64,
    /// decay rate
    #[variable(causality = parameter, start = 1.0)]
    k: f64,
    #[tolerances]
    tolerances: Tolerances,
}

impl OdeModel for Dahlquist {
    const MODEL_IDENTIFIER: &'static str = "Dahlquist";

    fn info() -> ModelInfo {
        ModelInfo {
            description: "This model implements the Dahlquist test equation x' = -k*x",
            semantics_html: "<p>x' = −k·x, integrated within each DoStep by DOP853 to the \
                tolerances <code>rtol</code> and <code>atol</code>.</p>",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 0.1,
            },
        }
    }

    fn new() -> Self {
        Dahlquist {
            x: 0.0,
            der_x: 0.0,
            k: 0.0,
            tolerances: Tolerances::DEFAULT,
        }
    }

    fn derivatives(&mut self, _t: f64) {
        self.der_x = -self.k * self.x;
    }
}

fmi_export::export_fmu!(ode: Dahlquist);
