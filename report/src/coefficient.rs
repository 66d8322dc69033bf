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

    /// a for a plant (τ1, τ2), crossover ωc and phase margin φm (the model does not depend on
    /// φm; it is only checked against the fitted range), with a note on how it was obtained:
    /// the model's typical error over the grid, and a warning for each input outside the
    /// fitted ranges (an extrapolation).
    pub fn a(&self, tau1: f64, tau2: f64, wc: f64, pm_deg: f64) -> (f64, String) {
        match self {
            ASource::Model(model) => match model.predict(tau1, tau2, wc) {
                Ok((a, warnings)) if a.is_finite() && a > 0.0 => {
                    let s = &model.stats;
                    let mut note = format!(
                        "a = {a:.4} from the estimation model (eqs. 21–23, fitted on {} design points; its error against the φm-median optimum of a grid cell: median {:.1} %, 95th percentile {:.1} %; against individual design points {:.1} % / {:.1} %, because the optimum also depends on φm, which the model, like the paper's, ignores)",
                        s.points_used,
                        s.median_rel_error_median * 100.0,
                        s.p95_rel_error_median * 100.0,
                        s.median_rel_error_points * 100.0,
                        s.p95_rel_error_points * 100.0,
                    );
                    let mut warnings: Vec<String> = warnings.iter().map(|w| w.to_string()).collect();
                    let pm_range = model.ranges.pm;
                    if !(pm_range[0]..=pm_range[1]).contains(&pm_deg) {
                        warnings.push(format!(
                            "pm = {pm_deg} is outside the fitted range [{}, {}]: the estimate of a is an extrapolation",
                            pm_range[0], pm_range[1]
                        ));
                    }
                    for w in warnings {
                        note.push_str(&format!("; warning: {w}"));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_the_fitted_ranges_the_note_has_no_warning() {
        let source = ASource::shipped();
        let (a, note) = source.a(127.38, 9995.678, 40.0, 55.0);
        // The README's brute force at the PMSM, (40 rad/s, 55°): a = 10.547; the model is
        // within its documented 5 % of it.
        assert!((a / 10.547 - 1.0).abs() < 0.05, "{a}");
        assert!(
            note.contains("median") && !note.contains("warning"),
            "{note}"
        );
    }

    #[test]
    fn outside_the_fitted_ranges_each_input_is_named() {
        let source = ASource::shipped();
        let (_, note) = source.a(50.0, 9995.678, 80.0, 70.0);
        for name in ["tau1 = 50", "wc = 80", "pm = 70"] {
            assert!(
                note.contains(&format!("warning: {name} is outside")),
                "{note}"
            );
        }
        assert!(!note.contains("tau2 ="), "{note}");
    }
}
