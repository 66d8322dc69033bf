//! The data behind the report's estimation section (Figs. 4–9): a sweep CSV (the committed
//! full-grid `data/sweep_paper.csv` by default, any sweep CSV given instead, or a small
//! sub-grid sweep run here when neither exists), its stage-1–3 fit, and the PMSM points.
//!
//! The fits are not computed independently: they are the estimation crate's own stages
//! (`estimation::model::{fit_plants, fit_eq22, fit_eq23}`), run on the report's data with the
//! same rules as `fopid fit` (median over φm of the branch optimum, cells mostly at the search
//! bound left out). On the committed sweep their R² therefore equal the shipped model's
//! `stats`, which the report's tests check; the figures only draw them.

use std::path::Path;

use estimation::model::PlantFit;
use estimation::search::{SearchConfig, Status};
use estimation::sweep::{Grid, Shard, SweepConfig};
use estimation::EstimationModel;

use crate::error::{ReportError, Result};

/// The committed full-grid sweep, relative to the repository root.
pub const DEFAULT_SWEEP: &str = "data/sweep_paper.csv";

/// One design point with its optima.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalA {
    pub tau1: f64,
    pub tau2: f64,
    pub wc: f64,
    pub pm: f64,
    /// Global optimum (the paper's definition).
    pub a_opt: f64,
    /// λ of the tuning at `a_opt`.
    pub lambda: f64,
    /// Best a with λ ≤ 1 (NaN when the data have no branch column or there is none).
    pub a_branch: f64,
}

/// The sweep the figures are drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepData {
    /// Rows with status ok.
    pub points: Vec<OptimalA>,
    /// Rows without an optimum (no root or unstable).
    pub skipped: usize,
    /// Whether the data carry the λ ≤ 1 branch optimum (CSVs older than it do not).
    pub has_branch: bool,
    /// Upper end of the search of a (optima within 0.1 % of it are censored).
    pub a_max: f64,
    /// Where the data came from (one sentence for the report).
    pub description: String,
}

/// The sub-grid swept when no CSV exists: 4 × 4 plants including (100, 6800), ωc every
/// 4 rad/s, φm every 10°: 640 of the paper's 79,040 points.
pub fn sub_grid() -> Grid {
    Grid {
        tau1: vec![90.0, 100.0, 140.0, 180.0],
        tau2: vec![6000.0, 6800.0, 8400.0, 11000.0],
        wc: (0..10).map(|i| 34.0 + 4.0 * i as f64).collect(),
        pm: vec![30.0, 40.0, 50.0, 60.0],
    }
}

fn est(e: estimation::EstimationError) -> ReportError {
    ReportError::Estimation(e.to_string())
}

/// Reads `csv` if given (an error names it), else `default` if that file exists, else sweeps
/// [`sub_grid`] (paper's search of a: [0.001, 500], σ = 0.001).
pub fn load_sweep(csv: Option<&Path>, default: &Path) -> Result<SweepData> {
    let a_max = SearchConfig::default().a_max;
    let path = csv.or_else(|| default.is_file().then_some(default));
    let (rows, has_branch, description): (Vec<(OptimalA, bool)>, bool, String) = match path {
        Some(path) => {
            let records = estimation::sweep::read_csv(path).map_err(est)?;
            let has_branch = !records.is_empty() && records.iter().all(|r| r.has_branch);
            let rows = records
                .iter()
                .map(|r| {
                    let p = OptimalA {
                        tau1: r.tau1,
                        tau2: r.tau2,
                        wc: r.wc,
                        pm: r.pm,
                        a_opt: r.a_opt,
                        lambda: r.lambda,
                        a_branch: if r.has_branch { r.a_branch } else { f64::NAN },
                    };
                    (p, r.status == Status::Ok && r.a_opt > 0.0)
                })
                .collect();
            let which = if csv.is_some() {
                "the sweep CSV given with --sweep"
            } else {
                "the committed full-grid sweep"
            };
            (
                rows,
                has_branch,
                format!("{which} {} ({} rows)", path.display(), records.len()),
            )
        }
        None => {
            let grid = sub_grid();
            let config = SweepConfig {
                grid: grid.clone(),
                k: fopid::Plant::PMSM.k,
                search: SearchConfig::default(),
                shard: Shard::ALL,
                threads: None,
                progress: false,
            };
            let outcome = estimation::sweep::run(&config).map_err(est)?;
            let rows = outcome
                .rows
                .iter()
                .map(|r| {
                    let o = &r.optimum;
                    let p = OptimalA {
                        tau1: r.tau1,
                        tau2: r.tau2,
                        wc: r.wc,
                        pm: r.pm,
                        a_opt: o.a_opt,
                        lambda: o.params.lambda,
                        a_branch: o.branch.a,
                    };
                    (p, o.status == Status::Ok && o.a_opt > 0.0)
                })
                .collect();
            (
                rows,
                true,
                format!(
                    "a sub-grid sweep run by the report ({} not found, no --sweep CSV given): τ1 ∈ {:?}, τ2 ∈ {:?}, ωc = 34…70 step 4 rad/s, φm ∈ {:?}° ({} points of the paper's 79,040), a searched in [0.001, 500] to 0.001 on the ITAE of the exact unit-step response",
                    default.display(), grid.tau1, grid.tau2, grid.pm, grid.len()
                ),
            )
        }
    };
    let skipped = rows.iter().filter(|(_, ok)| !ok).count();
    Ok(SweepData {
        points: rows
            .into_iter()
            .filter(|(_, ok)| *ok)
            .map(|(p, _)| p)
            .collect(),
        skipped,
        has_branch,
        a_max,
        description,
    })
}

impl SweepData {
    /// The a the fits use: the branch optimum when the data have it (as the shipped model),
    /// else the global one.
    fn fitted_a(&self, p: &OptimalA) -> f64 {
        if self.has_branch {
            p.a_branch
        } else {
            p.a_opt
        }
    }
}

/// Eqs. 21–23 fitted in stages to a sweep (stages 1–3 of the estimation crate, without its
/// joint refinement).
#[derive(Debug, Clone, PartialEq)]
pub struct StagedFit {
    pub plants: Vec<PlantFit>,
    /// (plant, ωc) cells left out because at least half of their φm are at the search bound.
    pub cells_left_out: usize,
    /// R² of ln(median a) against ln A + B ωc, pooled over all plants.
    pub r2_stage1_pooled: f64,
    /// Eq. 22 fitted to the plants' A: (M, P, N, Q) and the R² of A (needs ≥ 4 plants).
    pub eq22: Option<([f64; 4], f64)>,
    /// Eq. 23 fitted to the plants' B: its 9 coefficients and the R² of B (needs ≥ 9 plants).
    pub eq23: Option<([f64; 9], f64)>,
}

pub(crate) fn key(v: f64) -> i64 {
    (v * 1000.0).round() as i64
}

/// Fits eq. 21 for every plant with at least 3 usable ωc, then eqs. 22 and 23 to the A's and
/// B's when there are enough plants.
pub fn staged_fit(data: &SweepData) -> Result<StagedFit> {
    let points = data.points.iter().filter_map(|p| {
        let a = data.fitted_a(p);
        (a.is_finite() && a > 0.0).then_some((p.tau1, p.tau2, p.wc, a))
    });
    let stage1 = estimation::model::fit_plants(points, data.a_max, 3).map_err(est)?;
    Ok(StagedFit {
        r2_stage1_pooled: stage1.r2_pooled,
        eq22: estimation::model::fit_eq22(&stage1.plants).ok(),
        eq23: estimation::model::fit_eq23(&stage1.plants).ok(),
        plants: stage1.plants,
        cells_left_out: stage1.cells_left_out,
    })
}

/// One PMSM design point of the paper (eqs. 30, 32, 34) with the optima found at the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PmsmPoint {
    pub id: &'static str,
    pub wc: f64,
    pub pm: f64,
    pub paper_a: f64,
    /// Global optimum at the plant itself and its λ.
    pub global_a: f64,
    pub global_lambda: f64,
    /// Best a with λ ≤ 1 at the plant itself.
    pub branch_a: f64,
    /// The shipped model's a (NaN without a model).
    pub model_a: f64,
    /// ITAE at the paper's a relative to the ITAE at the global optimum, minus 1.
    pub paper_itae_excess: f64,
}

/// The paper's three a-FOPID design points searched at the PMSM plant itself (not on the
/// grid) with the estimation crate's search, beside the paper's a and the model's.
pub fn pmsm_points(model: Option<&EstimationModel>) -> Result<Vec<PmsmPoint>> {
    let plant = fopid::Plant::PMSM;
    let engine = estimation::response::ItaeEngine::paper_default();
    let search = SearchConfig::default();
    [crate::paper::C1, crate::paper::C4, crate::paper::C6]
        .iter()
        .map(|c| {
            let (wc, pm) = (c.spec.wc, c.spec.pm_deg);
            let paper_a = c.a.expect("C1, C4 and C6 are simplified FOPIDs");
            let optimum = estimation::search::optimal_a(&engine, &search, &plant, wc, pm);
            if optimum.status != Status::Ok {
                return Err(ReportError::Estimation(format!(
                    "no optimal a for the PMSM at ωc = {wc} rad/s, φm = {pm}° ({})",
                    optimum.status.as_str()
                )));
            }
            let paper_itae = estimation::search::loss(&engine, &plant, wc, pm, paper_a).value();
            let model_a = match model.map(|m| m.predict(plant.tau1, plant.tau2, wc)) {
                Some(Ok((a, _))) => a,
                Some(Err(e)) => return Err(est(e)),
                None => f64::NAN,
            };
            Ok(PmsmPoint {
                id: c.id,
                wc,
                pm,
                paper_a,
                global_a: optimum.a_opt,
                global_lambda: optimum.params.lambda,
                branch_a: optimum.branch.a,
                model_a,
                paper_itae_excess: paper_itae / optimum.itae - 1.0,
            })
        })
        .collect()
}
