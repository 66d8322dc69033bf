//! The estimation model itself: coefficients, fitted ranges and statistics (what
//! `data/estimation_model.json` holds), loading, saving, the shipped model and prediction.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::io_error;
use crate::{EstimationError, Result};

use super::fit::monomials;

/// The fitted model (what `data/estimation_model.json` holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimationModel {
    /// Eq. 22 coefficients.
    pub m: f64,
    pub p: f64,
    pub n: f64,
    pub q: f64,
    /// Eq. 23 coefficients in the order p00, p10, p01, p20, p11, p02, p30, p21, p12.
    pub b_coefficients: [f64; 9],
    /// Ranges of the data the model was fitted on.
    pub ranges: FittedRanges,
    /// Quality of the fit.
    pub stats: FitStats,
}

/// Inclusive ranges of the fitted data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FittedRanges {
    pub tau1: [f64; 2],
    pub tau2: [f64; 2],
    pub wc: [f64; 2],
    pub pm: [f64; 2],
}

/// Goodness of fit of each stage and of the final model. R² values are of ln a (or of the
/// stage's own quantity), relative errors are |a_model/a − 1|.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitStats {
    /// Eq. 21: R² of ln(median a) against ln A + B ωc, pooled over all plants.
    pub r2_stage1_pooled: f64,
    /// Eq. 21: the worst per-plant R² (of ln a).
    pub r2_stage1_worst_plant: f64,
    /// Eq. 22: R² of A against τ2/τ1.
    pub r2_stage2: f64,
    /// Eq. 23: R² of B against (τ1, τ2).
    pub r2_stage3: f64,
    /// Stages 1–3 chained (before the joint refinement): R² of ln(median a).
    pub r2_staged: f64,
    /// Final model against ln(median a over φm) per (plant, ωc).
    pub r2_final: f64,
    /// Final model against the median a over φm: worst, median and 95th percentile relative
    /// error.
    pub worst_rel_error_median: f64,
    pub median_rel_error_median: f64,
    pub p95_rel_error_median: f64,
    /// Final model against every branch-optimal a of the sweep: worst, median and 95th
    /// percentile relative error.
    pub worst_rel_error_points: f64,
    pub median_rel_error_points: f64,
    pub p95_rel_error_points: f64,
    /// The floor of any model without φm (the paper's simplifying assumption): median and 95th
    /// percentile of |median over φm / a − 1| over the same points.
    pub median_rel_error_points_floor: f64,
    pub p95_rel_error_points_floor: f64,
    /// Design points used (status ok with a branch optimum) and skipped.
    pub points_used: usize,
    pub points_skipped: usize,
    /// Design points whose branch optimum lies at the search bound a_max (the ITAE still falls
    /// as a grows: the derivative term is not worth having, a → ∞).
    pub points_at_bound: usize,
    /// (plant, ωc) cells left out because at least half of their φm are at the bound (their
    /// median is unknown, only ≥ a_max); the relative errors above exclude their points.
    pub cells_at_bound: usize,
}

/// A reason to distrust a prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ModelWarning {
    /// An input lies outside the range the model was fitted on (extrapolation).
    OutsideFittedRange {
        name: &'static str,
        value: f64,
        range: [f64; 2],
    },
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelWarning::OutsideFittedRange { name, value, range } => write!(
                f,
                "{name} = {value} is outside the fitted range [{}, {}]: the estimate of a is an extrapolation",
                range[0], range[1]
            ),
        }
    }
}

/// The model shipped with the crate (fitted on the full paper grid).
const SHIPPED_JSON: &str = include_str!("../../../data/estimation_model.json");

impl EstimationModel {
    /// Loads a model JSON written by [`EstimationModel::save`] (or `fopid fit`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        Self::from_json(&path.display().to_string(), &text)
    }

    fn from_json(origin: &str, text: &str) -> Result<Self> {
        let model: Self = serde_json::from_str(text).map_err(|e| EstimationError::BadModel {
            path: origin.to_string(),
            reason: e.to_string(),
        })?;
        let all = [model.m, model.p, model.n, model.q]
            .into_iter()
            .chain(model.b_coefficients);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(EstimationError::BadModel {
                path: origin.to_string(),
                reason: "a coefficient is not a finite number".into(),
            });
        }
        Ok(model)
    }

    /// The model in `data/estimation_model.json`, compiled in.
    pub fn shipped() -> Self {
        Self::from_json("data/estimation_model.json (shipped)", SHIPPED_JSON)
            .expect("the shipped model is valid JSON (checked by a test)")
    }

    /// Writes the model as pretty JSON, atomically.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("model serialises");
        crate::sweep::write_atomic(path.as_ref(), &(text + "\n"))
    }

    /// A(τ1, τ2) of eq. 22.
    pub fn coefficient_a(&self, tau1: f64, tau2: f64) -> f64 {
        let x = tau2 / tau1;
        self.m * (self.p * x).exp() + self.n * (self.q * x).exp()
    }

    /// B(τ1, τ2) of eq. 23.
    pub fn coefficient_b(&self, tau1: f64, tau2: f64) -> f64 {
        monomials(tau1, tau2)
            .iter()
            .zip(&self.b_coefficients)
            .map(|(m, c)| m * c)
            .sum()
    }

    /// The estimated optimal a = A e^{B ωc} (eq. 21), with warnings when an input is outside
    /// the fitted ranges. Errors on non-finite or non-positive inputs.
    pub fn predict(&self, tau1: f64, tau2: f64, wc: f64) -> Result<(f64, Vec<ModelWarning>)> {
        crate::error::check_positive("tau1", tau1)?;
        crate::error::check_positive("tau2", tau2)?;
        crate::error::check_positive("wc", wc)?;
        let mut warnings = Vec::new();
        for (name, value, range) in [
            ("tau1", tau1, self.ranges.tau1),
            ("tau2", tau2, self.ranges.tau2),
            ("wc", wc, self.ranges.wc),
        ] {
            if value < range[0] || value > range[1] {
                warnings.push(ModelWarning::OutsideFittedRange { name, value, range });
            }
        }
        let a = self.coefficient_a(tau1, tau2) * (self.coefficient_b(tau1, tau2) * wc).exp();
        Ok((a, warnings))
    }
}
