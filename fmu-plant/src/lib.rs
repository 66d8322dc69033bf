//! `fmu-plant`: **PmsmPlant**, the PMSM speed servo of the paper (eq. 29) as an FMI 2.0
//! co-simulation FMU, built on the shared layer `fmi2-export`.
//!
//! G(s) = K/(s³ + τ1 s² + τ2 s) from q-axis current (A) to speed (rpm); the load torque enters
//! as an equivalent current T_L/C_m subtracted from iq (eq. 25).
//!
//! doStep semantics: the inputs `iq_ref` and `load_torque` set before `fmi2DoStep(t, h)` are
//! held constant over (t, t+h] and the state is propagated by the exact matrix exponential
//! (`fopid::plant::PlantSim`), so the result is exact for piecewise-constant inputs and any
//! h > 0. `speed` has no direct feedthrough (ModelStructure dependencies=""). At t0 the plant
//! is at rest at `initial_speed`.

use std::sync::LazyLock;

use fmi2_export::{CoSimModel, DefaultExperiment, ModelInfo, Variability, Variable};
use fopid::plant::{Plant, PlantSim};
use serde::{Deserialize, Serialize};

/// Value references (Reals, in the order of the interface).
pub mod vr {
    pub const IQ_REF: u32 = 0;
    pub const LOAD_TORQUE: u32 = 1;
    pub const SPEED: u32 = 2;
    pub const K: u32 = 3;
    pub const TAU1: u32 = 4;
    pub const TAU2: u32 = 5;
    pub const TORQUE_CONSTANT: u32 = 6;
    pub const INITIAL_SPEED: u32 = 7;
}

static VARIABLES: LazyLock<Vec<Variable>> = LazyLock::new(|| {
    let pmsm = Plant::PMSM;
    vec![
        Variable::real_input(vr::IQ_REF, "iq_ref", Some("A"), 0.0)
            .describe("q-axis current reference"),
        Variable::real_input(vr::LOAD_TORQUE, "load_torque", Some("N.m"), 0.0)
            .describe("load torque T_L"),
        Variable::real_output(vr::SPEED, "speed", Some("rpm"), Variability::Continuous)
            .describe("motor speed n")
            .depends_on(&[])
            .initially_depends_on(&["initial_speed"]),
        Variable::real_parameter(vr::K, "K", None, pmsm.k)
            .describe("plant gain K of G(s)=K/(s^3+tau1 s^2+tau2 s)"),
        Variable::real_parameter(vr::TAU1, "tau1", Some("1/s"), pmsm.tau1).describe("tau1 = 1/T_l"),
        Variable::real_parameter(vr::TAU2, "tau2", Some("1/s2"), pmsm.tau2)
            .describe("tau2 = K_s/(R T_s T_l)"),
        Variable::real_parameter(vr::TORQUE_CONSTANT, "torque_constant", Some("N.m/A"), 1.0)
            .describe("C_m: the load enters as T_L/C_m subtracted from iq (eq. 25)"),
        Variable::real_parameter(vr::INITIAL_SPEED, "initial_speed", Some("rpm"), 0.0)
            .describe("speed at t0 (plant otherwise at rest)"),
    ]
});

/// The plant model behind the FMU.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PmsmPlant {
    iq_ref: f64,
    load_torque: f64,
    k: f64,
    tau1: f64,
    tau2: f64,
    torque_constant: f64,
    initial_speed: f64,
    /// Present after initialization.
    sim: Option<PlantSim>,
}

impl CoSimModel for PmsmPlant {
    const MODEL_IDENTIFIER: &'static str = "PmsmPlant";

    fn info() -> ModelInfo {
        ModelInfo {
            description: "PMSM speed servo G(s)=K/(s^3+tau1 s^2+tau2 s) from q-axis current (A) to speed (rpm), load torque as T_L/C_m subtracted from iq",
            semantics_html: "<p>fmi2DoStep(t, h) holds <code>iq_ref</code> and <code>load_torque</code> \
                (the values set before the call) constant over (t, t+h] and propagates the plant exactly \
                (zero-order hold, matrix exponential), for any h &gt; 0. The plant input is \
                iq_ref − load_torque/torque_constant. <code>speed</code> has no direct feedthrough: \
                it changes only in fmi2DoStep. At the start time the plant is at rest at \
                <code>initial_speed</code>.</p>",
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
        PmsmPlant {
            iq_ref: 0.0,
            load_torque: 0.0,
            k: 0.0,
            tau1: 0.0,
            tau2: 0.0,
            torque_constant: 0.0,
            initial_speed: 0.0,
            sim: None,
        }
    }

    #[inline]
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let slot = match vr {
            vr::IQ_REF => &mut self.iq_ref,
            vr::LOAD_TORQUE => &mut self.load_torque,
            vr::K => &mut self.k,
            vr::TAU1 => &mut self.tau1,
            vr::TAU2 => &mut self.tau2,
            vr::TORQUE_CONSTANT => &mut self.torque_constant,
            vr::INITIAL_SPEED => &mut self.initial_speed,
            _ => return Err(format!("value reference {vr} cannot be set")),
        };
        *slot = value;
        Ok(())
    }

    #[inline]
    fn get_real(&self, vr: u32) -> Result<f64, String> {
        Ok(match vr {
            vr::IQ_REF => self.iq_ref,
            vr::LOAD_TORQUE => self.load_torque,
            vr::SPEED => self
                .sim
                .as_ref()
                .map_or(self.initial_speed, PlantSim::speed),
            vr::K => self.k,
            vr::TAU1 => self.tau1,
            vr::TAU2 => self.tau2,
            vr::TORQUE_CONSTANT => self.torque_constant,
            vr::INITIAL_SPEED => self.initial_speed,
            _ => return Err(format!("unknown value reference {vr}")),
        })
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        if self.torque_constant <= 0.0 {
            return Err(format!(
                "torque_constant = {} must be > 0",
                self.torque_constant
            ));
        }
        let plant = Plant::new(self.k, self.tau1, self.tau2).map_err(|e| e.to_string())?;
        self.sim = Some(PlantSim::new(plant, self.initial_speed).map_err(|e| e.to_string())?);
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let load_current = self.load_torque / self.torque_constant;
        match &mut self.sim {
            Some(sim) => sim
                .advance(self.iq_ref, load_current, h)
                .map_err(|e| e.to_string()),
            None => Err("the plant is not initialized".into()),
        }
    }
}

fmi2_export::export_fmi2!(PmsmPlant);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variable_table_is_consistent() {
        fmi2_export::validate_table(PmsmPlant::variables()).unwrap();
    }
}
