//! The numbers printed in the paper (Zheng et al., Entropy 2021): its six controllers
//! (eqs. 30–34), their design specifications and its simulation tables 1–3.

use fopid::tuning::Spec;
use fopid::FopidParams;

/// A controller as printed in the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperController {
    /// Short id ("C1").
    pub id: &'static str,
    /// Name used in the paper's tables ("a-FOPID", "opt-FOPID", "BS-FOPID").
    pub name: &'static str,
    /// Where it is printed.
    pub equation: &'static str,
    pub params: FopidParams,
    /// Design specification (for C3/C5, the specification they are compared at).
    pub spec: Spec,
    /// The coefficient a of the simplified FOPID, if it is one.
    pub a: Option<f64>,
}

const fn fopid(kp: f64, ki: f64, lambda: f64, kd: f64, mu: f64) -> FopidParams {
    FopidParams {
        kp,
        ki,
        kd,
        lambda,
        mu,
    }
}

/// C1, eq. 30: the a-FOPID for ωc = 40 rad/s, φm = 55° (a = 9.968).
pub const C1: PaperController = PaperController {
    id: "C1",
    name: "a-FOPID",
    equation: "eq. 30",
    params: fopid(8.032, 13.207, 0.983, 0.0076, 0.983),
    spec: Spec {
        wc: 40.0,
        pm_deg: 55.0,
    },
    a: Some(9.968),
};

/// C3, eq. 31: the ITAE-optimal FOPID ("opt-FOPID").
pub const C3: PaperController = PaperController {
    id: "C3",
    name: "opt-FOPID",
    equation: "eq. 31",
    params: fopid(8.896, 29.815, 1.299, 0.0685, 0.403),
    spec: Spec {
        wc: 51.6,
        pm_deg: 50.0,
    },
    a: None,
};

/// C4, eq. 32: the a-FOPID at C3's crossover and phase margin (a = 5.047).
pub const C4: PaperController = PaperController {
    id: "C4",
    name: "a-FOPID",
    equation: "eq. 32",
    params: fopid(10.451, 21.017, 0.991, 0.0094, 0.991),
    spec: Spec {
        wc: 51.6,
        pm_deg: 50.0,
    },
    a: Some(5.047),
};

/// C5, eq. 33: the FOPID tuned by the bee-swarm method ("BS-FOPID").
pub const C5: PaperController = PaperController {
    id: "C5",
    name: "BS-FOPID",
    equation: "eq. 33",
    params: fopid(7.532, 49.843, 1.27, 0.0604, 0.556),
    spec: Spec {
        wc: 41.5,
        pm_deg: 55.7,
    },
    a: None,
};

/// C6, eq. 34: the a-FOPID at C5's crossover and phase margin (a = 9.128).
pub const C6: PaperController = PaperController {
    id: "C6",
    name: "a-FOPID",
    equation: "eq. 34",
    params: fopid(8.362, 13.628, 0.986, 0.008, 0.986),
    spec: Spec {
        wc: 41.5,
        pm_deg: 55.7,
    },
    a: Some(9.128),
};

/// A step-response row of the paper's tables 1 and 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedStep {
    pub settling_time: f64,
    pub overshoot_pct: f64,
}

/// A load-disturbance row of the paper's table 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedLoad {
    pub recovery_time: f64,
    pub speed_drop_pct: f64,
}

/// Table 1: C3 (opt-FOPID) and C4 (a-FOPID), step response.
pub const TABLE1: [PrintedStep; 2] = [
    PrintedStep {
        settling_time: 0.313,
        overshoot_pct: 19.49,
    },
    PrintedStep {
        settling_time: 0.255,
        overshoot_pct: 21.46,
    },
];

/// Table 2: C3 (opt-FOPID) and C4 (a-FOPID), load disturbance.
pub const TABLE2: [PrintedLoad; 2] = [
    PrintedLoad {
        recovery_time: 0.080,
        speed_drop_pct: 2.19,
    },
    PrintedLoad {
        recovery_time: 0.055,
        speed_drop_pct: 1.83,
    },
];

/// Table 3: C5 (BS-FOPID) and C6 (a-FOPID), step response. (Table 4, the load disturbance of
/// C5/C6, is not printed in the paper.)
pub const TABLE3: [PrintedStep; 2] = [
    PrintedStep {
        settling_time: 0.408,
        overshoot_pct: 24.24,
    },
    PrintedStep {
        settling_time: 0.292,
        overshoot_pct: 22.44,
    },
];

/// Plant of the feasible-region study (Figs. 10–12): τ1 = 90, τ2 = 11000, K of eq. 29.
pub fn feasibility_plant() -> fopid::Plant {
    fopid::Plant {
        k: fopid::Plant::PMSM.k,
        tau1: 90.0,
        tau2: 11000.0,
    }
}
