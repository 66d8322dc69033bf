//! Where the simplified FOPID's coefficient a comes from: the shipped estimation model
//! (`estimation::EstimationModel::shipped`, eqs. 21–23) when it has been fitted, else the
//! paper's a = 9.968 of C1 with a message saying so.

use estimation::EstimationModel;

/// The paper's a for C1 (eq. 30), the fallback.
pub const PAPER_A_C1: f64 = 9.968;

/// The source of a.
#[derive(Debug, Clone, PartialEq)]
pub enum ASource {
    Model(Box<EstimationModel>),
    /// No usable model: a = [`PAPER_A_C1`]; `reason` says why.
    PaperFallback {
        reason: String,
    },
}

impl ASource {
    /// The shipped model if it was fitted on a sweep (a placeholder has no points), else the
    /// fallback.
    pub fn shipped() -> Self {
        let model = EstimationModel::shipped();
        if model.stats.points_used == 0 {
            return ASource::PaperFallback {
                reason: "the shipped estimation model (data/estimation_model.json) has not been fitted yet (0 design points)".into(),
            };
        }
        match model.predict(127.38, 9995.678, 40.0) {
            Ok((a, _)) if a.is_finite() && a > 0.0 => ASource::Model(Box::new(model)),
            Ok((a, _)) => ASource::PaperFallback {
                reason: format!(
                    "the shipped estimation model predicts a = {a} for the PMSM plant at 40 rad/s"
                ),
            },
            Err(e) => ASource::PaperFallback {
                reason: format!("the shipped estimation model fails: {e}"),
            },
        }
    }

    /// a for a plant (τ1, τ2) and crossover ωc, with a note on how it was obtained.
    pub fn a(&self, tau1: f64, tau2: f64, wc: f64) -> (f64, String) {
        match self {
            ASource::Model(model) => match model.predict(tau1, tau2, wc) {
                Ok((a, warnings)) if a.is_finite() && a > 0.0 => {
                    let mut note = format!("a = {a:.4} from the estimation model (eqs. 21–23)");
                    for w in warnings {
                        note.push_str(&format!("; warning: {w}"));
                    }
                    let worst = model.stats.worst_rel_error_points;
                    if worst > 0.5 {
                        note.push_str(&format!(
                            "; warning: the fitted model's worst relative error against the sweep's optima is {:.0} % (see estimation/README.md); the paper's a for C1 is {PAPER_A_C1}",
                            worst * 100.0
                        ));
                    }
                    (a, note)
                }
                Ok((a, _)) => (
                    PAPER_A_C1,
                    format!("the estimation model gives a = {a} here; using the paper's a = {PAPER_A_C1}"),
                ),
                Err(e) => (
                    PAPER_A_C1,
                    format!("the estimation model fails here ({e}); using the paper's a = {PAPER_A_C1}"),
                ),
            },
            ASource::PaperFallback { reason } => (
                PAPER_A_C1,
                format!("{reason}; using the paper's a = {PAPER_A_C1} (C1, eq. 30)"),
            ),
        }
    }
}
