//! The error statistics stored with a fitted model: relative errors of the final model against
//! the φm-medians it was fitted on and against every branch optimum, and the floor that any
//! model without φm has (the φm-median itself against each point).

use crate::sweep::CsvRecord;

use super::estimation_model::EstimationModel;
use super::fit::{key, Observation};
use super::numerics::percentile;

/// Fills the relative-error fields of `model.stats` from the fit's observations (`data`) and
/// the sweep rows it used.
pub(crate) fn fill_error_stats(
    model: &mut EstimationModel,
    data: &[Observation],
    used: &[&CsvRecord],
) {
    let predict = |t1: f64, t2: f64, w: f64| {
        model.coefficient_a(t1, t2) * (model.coefficient_b(t1, t2) * w).exp()
    };
    let mut median_errors: Vec<f64> = data
        .iter()
        .map(|o| (predict(o.tau1, o.tau2, o.wc) / o.a - 1.0).abs())
        .collect();
    median_errors.sort_by(f64::total_cmp);
    // Cells left out (at the bound) are absent here, so their points are not counted.
    let cells: std::collections::HashMap<(i64, i64, i64), f64> = data
        .iter()
        .map(|o| ((key(o.tau1), key(o.tau2), key(o.wc)), o.a))
        .collect();
    let cell_median = |r: &CsvRecord| cells.get(&(key(r.tau1), key(r.tau2), key(r.wc))).copied();
    let mut point_errors = Vec::new();
    let mut floor_errors = Vec::new();
    for r in used {
        if let Some(median) = cell_median(r) {
            point_errors.push((predict(r.tau1, r.tau2, r.wc) / r.a_branch - 1.0).abs());
            floor_errors.push((median / r.a_branch - 1.0).abs());
        }
    }
    point_errors.sort_by(f64::total_cmp);
    floor_errors.sort_by(f64::total_cmp);
    let st = &mut model.stats;
    st.worst_rel_error_median = *median_errors.last().expect("non-empty");
    st.median_rel_error_median = percentile(&median_errors, 0.5);
    st.p95_rel_error_median = percentile(&median_errors, 0.95);
    st.worst_rel_error_points = *point_errors.last().expect("non-empty");
    st.median_rel_error_points = percentile(&point_errors, 0.5);
    st.p95_rel_error_points = percentile(&point_errors, 0.95);
    st.median_rel_error_points_floor = percentile(&floor_errors, 0.5);
    st.p95_rel_error_points_floor = percentile(&floor_errors, 0.95);
}
