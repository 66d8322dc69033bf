//! Figs. 4–9 of the paper: the optimal a against ωc for one plant (τ1 = 100, τ2 = 6800), its
//! per-plant fit a = A e^{B ωc} (eq. 21), A against τ2/τ1 (eq. 22) and B over (τ1, τ2) (eq. 23),
//! plus the PMSM points (paper's a, the sweep's optimum at the plant, the shipped model).
//!
//! This module only draws and tabulates; the data and the fits come from
//! [`crate::estimation_data`] (the estimation crate's own fit stages, run on the chosen sweep).

use estimation::model::{eq22, eq23, PlantFit};

use estimation::EstimationModel;

use crate::document::Document;
use crate::error::Result;
use crate::estimation_data::key;
use crate::plot::{Figure, LegendPosition, LineChart, Panel, Series, Stroke};
use crate::table::Table;

pub use crate::estimation_data::{
    load_sweep, pmsm_points, staged_fit, sub_grid, OptimalA, PmsmPoint, StagedFit, SweepData,
    DEFAULT_SWEEP,
};

fn sorted_unique(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| key(*a) == key(*b));
    v
}

/// At most `n` values spread evenly over `values` (first and last included).
fn spread(values: &[f64], n: usize) -> Vec<f64> {
    if values.len() <= n {
        return values.to_vec();
    }
    (0..n)
        .map(|i| values[(i * (values.len() - 1) + (n - 1) / 2) / (n - 1)])
        .collect()
}

fn pct(v: f64) -> String {
    format!("{:+.1} %", v * 100.0)
}

/// Figs. 4–6: a against ωc for one plant, global optimum (top) and λ ≤ 1 branch with the
/// eq. 21 fit and the shipped model (bottom).
fn fig_a_vs_wc(
    data: &SweepData,
    (t1, t2): (f64, f64),
    fit: Option<&PlantFit>,
    model: Option<&EstimationModel>,
) -> Figure {
    let plant_points: Vec<&OptimalA> = data
        .points
        .iter()
        .filter(|p| key(p.tau1) == key(t1) && key(p.tau2) == key(t2))
        .collect();
    let pms = spread(&sorted_unique(plant_points.iter().map(|p| p.pm)), 6);
    let curve = |pm: f64, value: &dyn Fn(&OptimalA) -> f64| -> (Vec<f64>, Vec<f64>) {
        let mut pts: Vec<(f64, f64)> = plant_points
            .iter()
            .filter(|p| key(p.pm) == key(pm))
            .map(|p| (p.wc, value(p)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.into_iter().unzip()
    };
    let top_max = plant_points.iter().map(|p| p.a_opt).fold(0.0, f64::max);
    let mut top = LineChart::new(
        format!("Global optimum a (paper's definition), τ1 = {t1}, τ2 = {t2}"),
        "crossover ωc (rad/s)",
        "optimal a (1)",
    );
    // Lower left is empty: a falls with ωc and jumps up only at high ωc.
    top.legend = LegendPosition::LowerLeft;
    for (i, &pm) in pms.iter().enumerate() {
        let (x, y) = curve(pm, &|p| p.a_opt);
        top.series
            .push(Series::new(format!("φm = {pm}°"), x, y, Stroke::Solid, i));
    }
    for (i, &pm) in pms.iter().enumerate() {
        let (x, y) = curve(pm, &|p| p.a_opt);
        top.series.push(Series::new("", x, y, Stroke::Markers, i));
    }
    let mut panels = vec![top];
    if data.has_branch {
        let mut bottom = LineChart::new(
            format!("Branch optimum a (best with λ ≤ 1), τ1 = {t1}, τ2 = {t2}"),
            "crossover ωc (rad/s)",
            "optimal a with λ ≤ 1 (1)",
        );
        bottom.legend = LegendPosition::UpperRight;
        for (i, &pm) in pms.iter().enumerate() {
            let (x, y) = curve(pm, &|p| p.a_branch);
            bottom
                .series
                .push(Series::new(format!("φm = {pm}°"), x, y, Stroke::Markers, i));
        }
        let (w0, w1) = plant_points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, p| {
                (r.0.min(p.wc), r.1.max(p.wc))
            });
        let ws: Vec<f64> = (0..=100)
            .map(|i| w0 + (w1 - w0) * i as f64 / 100.0)
            .collect();
        if let Some(f) = fit {
            let y = ws.iter().map(|w| f.a_coef * (f.b_coef * w).exp()).collect();
            bottom.series.push(Series::new(
                format!(
                    "eq. 21 fit of the φm-median: A = {:.3}, B = {:.4}",
                    f.a_coef, f.b_coef
                ),
                ws.clone(),
                y,
                Stroke::Solid,
                5,
            ));
        }
        if let Some(m) = model {
            let y = ws
                .iter()
                .map(|&w| m.predict(t1, t2, w).map_or(f64::NAN, |(a, _)| a))
                .collect();
            bottom.series.push(Series::new(
                "shipped model (eqs. 21–23, joint fit)",
                ws,
                y,
                Stroke::Dashed,
                6,
            ));
        }
        panels.push(bottom);
    }
    // One y range for both panels, so the jump of the global optimum reads against the branch.
    let y_max = panels
        .iter()
        .flat_map(|c| c.series.iter().flat_map(|s| s.y.iter()))
        .copied()
        .filter(|v| v.is_finite())
        .fold(top_max, f64::max);
    Figure::stacked(
        panels
            .into_iter()
            .map(|mut c| {
                c.y_range = Some((0.0, y_max * 1.05));
                Panel::Lines(c)
            })
            .collect(),
    )
}

/// Groups of τ1 for colouring (at most 5, two neighbouring τ1 per group on the paper grid).
fn tau1_groups(fits: &[PlantFit]) -> Vec<Vec<f64>> {
    let tau1s = sorted_unique(fits.iter().map(|f| f.tau1));
    let per = tau1s.len().div_ceil(5).max(1);
    tau1s.chunks(per).map(|c| c.to_vec()).collect()
}

fn group_label(group: &[f64]) -> String {
    match group {
        [one] => format!("τ1 = {one}"),
        _ => format!("τ1 = {}–{}", group[0], group[group.len() - 1]),
    }
}

/// Fig. 9: B over (τ1, τ2), one colour per τ1 group: markers per plant, eq. 23 lines.
fn fig_b_surface(
    fit: &StagedFit,
    groups: &[Vec<f64>],
    tau2s: &[f64],
    figs: &mut Vec<(String, Figure)>,
    doc: &mut Document,
) {
    let mut chart = LineChart::new("Eq. 23: B over (τ1, τ2)", "τ2 (1/s²)", "B (s/rad)");
    chart.legend = LegendPosition::LowerLeft;
    let shown: Vec<f64> = groups.iter().map(|g| g[0]).collect();
    for (i, tau1) in shown.iter().enumerate() {
        let (x, y): (Vec<f64>, Vec<f64>) = fit
            .plants
            .iter()
            .filter(|f| key(f.tau1) == key(*tau1))
            .map(|f| (f.tau2, f.b_coef))
            .unzip();
        chart.series.push(Series::new(
            format!("τ1 = {tau1}"),
            x,
            y,
            Stroke::Markers,
            i,
        ));
        if let Some((c, _)) = &fit.eq23 {
            let (lo, hi) = (tau2s[0], tau2s[tau2s.len() - 1]);
            let xs: Vec<f64> = (0..=100)
                .map(|k| lo + (hi - lo) * k as f64 / 100.0)
                .collect();
            let ys = xs.iter().map(|&x| eq23(c, *tau1, x)).collect();
            chart.series.push(Series::new("", xs, ys, Stroke::Solid, i));
        }
    }
    figs.push(("fig09_B_surface.svg".to_string(), Figure::single(chart)));
    doc.figure(
        "fig09_B_surface.svg",
        match &fit.eq23 {
            Some((_, r2)) => format!(
                "Fig. 9: the coefficient B of each plant's eq. 21 fit (markers) over (τ1, τ2), with the eq. 23 cubic fitted to all {} plants (lines, R² {r2:.3}); {} of the τ1 values are drawn.",
                fit.plants.len(),
                shown.len()
            ),
            None => format!(
                "Fig. 9: the coefficient B of each plant's eq. 21 fit over (τ1, τ2); {} plants are too few for the 9-term cubic of eq. 23, so it is not fitted.",
                fit.plants.len()
            ),
        },
    );
}

/// The figures and the report section of Figs. 4–9 and the PMSM table.
pub fn estimation_section(
    data: &SweepData,
    model: Option<&EstimationModel>,
) -> Result<(Vec<(String, Figure)>, Document)> {
    let mut figs = Vec::new();
    let mut doc = Document::default();
    doc.heading(1, "Figs. 4–9: the estimation model of a");
    doc.para(format!(
        "Data: {}. {} design points have an optimal a; {} have none (no admissible root or no stable loop).",
        data.description,
        data.points.len(),
        data.skipped
    ));
    if data.points.is_empty() {
        doc.para("No optimal a in the data: nothing to plot.");
        return Ok((figs, doc));
    }
    doc.para(if data.has_branch {
        "Two optima per design point: the global one (the paper's definition) and the branch one, the best a among tunings with λ ≤ 1. The ITAE has a kink at λ = 1, and for light damping and high ωc a second basin with λ ≈ 1.2–1.4 and larger a wins, so the global optimum jumps; no exponential in ωc follows that jump, so the fits below (like the shipped model) use the branch optimum, the basin continuous with the low-ωc optima (estimation/README.md)."
    } else {
        "These data have no λ ≤ 1 branch column (a sweep CSV written before it existed): the fits below use the global optimum."
    });
    let fit = staged_fit(data)?;
    let median_of = if data.has_branch {
        "median over φm of the branch optimum"
    } else {
        "median over φm of the global optimum"
    };

    // Figs. 4–6: one plant.
    let (t1, t2) = if data
        .points
        .iter()
        .any(|p| key(p.tau1) == key(100.0) && key(p.tau2) == key(6800.0))
    {
        (100.0, 6800.0)
    } else {
        (data.points[0].tau1, data.points[0].tau2)
    };
    let plant_fit = fit
        .plants
        .iter()
        .find(|f| key(f.tau1) == key(t1) && key(f.tau2) == key(t2));
    figs.push((
        "fig04_a_vs_wc.svg".to_string(),
        fig_a_vs_wc(data, (t1, t2), plant_fit, model),
    ));
    doc.figure(
        "fig04_a_vs_wc.svg",
        format!("Figs. 4–6: optimal a against ωc for τ1 = {t1}, τ2 = {t2} (6 of the φm values). Top: the global optimum, which jumps to the λ > 1 basin at high ωc (the larger φm, the earlier). Bottom: the branch optimum (λ ≤ 1) with the eq. 21 fit of its {median_of} and the shipped model."),
    );

    // Fig. 7: A against τ2/τ1.
    let groups = tau1_groups(&fit.plants);
    if let Some((c, r2)) = fit.eq22 {
        let mut chart =
            LineChart::new("Eq. 22: A against τ2/τ1", "τ2/τ1 (1/s)", "A (1, log scale)");
        chart.legend = LegendPosition::UpperLeft;
        chart.log_y = true;
        for (i, g) in groups.iter().enumerate() {
            let (x, y): (Vec<f64>, Vec<f64>) = fit
                .plants
                .iter()
                .filter(|f| g.iter().any(|t| key(*t) == key(f.tau1)))
                .map(|f| (f.tau2 / f.tau1, f.a_coef))
                .unzip();
            chart
                .series
                .push(Series::new(group_label(g), x, y, Stroke::Markers, i));
        }
        let (lo, hi) = fit
            .plants
            .iter()
            .map(|f| f.tau2 / f.tau1)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, x| {
                (r.0.min(x), r.1.max(x))
            });
        let xs: Vec<f64> = (0..=200)
            .map(|i| lo + (hi - lo) * i as f64 / 200.0)
            .collect();
        chart.series.push(Series::new(
            format!(
                "eq. 22 fit: M = {:.3e}, P = {:.4}, N = {:.3e}, Q = {:.4} (R² {r2:.3})",
                c[0], c[1], c[2], c[3]
            ),
            xs.clone(),
            xs.iter().map(|&x| eq22(&c, x)).collect(),
            Stroke::Solid,
            5,
        ));
        if let Some(m) = model {
            chart.series.push(Series::new(
                "shipped model's A (joint fit)",
                xs.clone(),
                xs.iter().map(|&x| m.coefficient_a(1.0, x)).collect(),
                Stroke::Dashed,
                6,
            ));
        }
        figs.push(("fig07_A_vs_ratio.svg".to_string(), Figure::single(chart)));
        doc.figure(
            "fig07_A_vs_ratio.svg",
            format!("Figs. 7–8: the coefficient A of each plant's eq. 21 fit against τ2/τ1, coloured by τ1, with the eq. 22 fit (R² {r2:.3}). At equal τ2/τ1 the τ1 groups lie on distinct curves: A is not a function of τ2/τ1 alone, which is why the shipped model refines all coefficients jointly (its A, dashed, trades accuracy here for B)."),
        );
    } else {
        doc.para("Fewer than 4 plants with an eq. 21 fit: eq. 22 is not fitted.");
    }

    // Fig. 9: B over (τ1, τ2), one colour per τ1 group: markers per plant, eq. 23 lines.
    let tau2s = sorted_unique(fit.plants.iter().map(|f| f.tau2));
    if tau2s.len() < 2 {
        doc.para("Fewer than 2 values of τ2 among the fitted plants: Fig. 9 is not drawn.");
    } else {
        fig_b_surface(&fit, &groups, &tau2s, &mut figs, &mut doc);
    }
    // Fit quality, ours (stages 1–3) beside the shipped model's.
    let mut t = Table::new(
        "Fit quality of eqs. 21–23 (stages fitted in turn, as in the paper)",
        &["stage", "R², these data", "R², shipped model's fit"],
    );
    let stat = |f: fn(&EstimationModel) -> f64| {
        model.map_or("no model".into(), |m| format!("{:.5}", f(m)))
    };
    let opt = |v: Option<f64>| v.map_or("not fitted".into(), |v| format!("{v:.5}"));
    t.push_row([
        "eq. 21 per plant, ln a (pooled)".to_string(),
        format!("{:.5}", fit.r2_stage1_pooled),
        stat(|m| m.stats.r2_stage1_pooled),
    ]);
    t.push_row([
        "eq. 22, A against τ2/τ1".to_string(),
        opt(fit.eq22.map(|e| e.1)),
        stat(|m| m.stats.r2_stage2),
    ]);
    t.push_row([
        "eq. 23, B over (τ1, τ2)".to_string(),
        opt(fit.eq23.map(|e| e.1)),
        stat(|m| m.stats.r2_stage3),
    ]);
    doc.table(t);
    doc.para(format!(
        "{} plants fitted; {} (plant, ωc) cells left out because at least half of their φm have the optimum at the search bound a = {} (the FOPI limit: derivative action not worth having).",
        fit.plants.len(),
        fit.cells_left_out,
        data.a_max
    ));

    // The PMSM points.
    let points = pmsm_points(model)?;
    let mut t = Table::new(
        "The PMSM plant (eq. 29): the paper's a, the optimum at the plant, the model",
        &[
            "controller",
            "ωc (rad/s)",
            "φm (°)",
            "paper's a",
            "global optimum a (λ)",
            "branch a (λ ≤ 1)",
            "model a",
            "model vs branch",
            "paper vs branch",
            "ITAE at paper's a vs optimum",
        ],
    );
    for p in &points {
        t.push_row([
            p.id.to_string(),
            format!("{}", p.wc),
            format!("{}", p.pm),
            format!("{}", p.paper_a),
            format!("{:.3} ({:.4})", p.global_a, p.global_lambda),
            format!("{:.3}", p.branch_a),
            format!("{:.3}", p.model_a),
            pct(p.model_a / p.branch_a - 1.0),
            pct(p.paper_a / p.branch_a - 1.0),
            pct(p.paper_itae_excess),
        ]);
    }
    doc.table(t);
    let worst_itae = points
        .iter()
        .map(|p| p.paper_itae_excess)
        .fold(0.0, f64::max);
    doc.para(format!(
        "The optima are searched at the plant itself (τ1 = 127.38, τ2 = 9995.678 is not on the grid) with the sweep's search; they sit at the λ = 1 kink of the ITAE, where it is so flat that the paper's a (predictions of its own model from a simulation it does not describe) costs at most {} ITAE, and the model differs from the optimum by its fit error (over the grid: median {:.1} % against the φm-median, {:.1} % against individual design points).",
        pct(worst_itae),
        model.map_or(f64::NAN, |m| m.stats.median_rel_error_median * 100.0),
        model.map_or(f64::NAN, |m| m.stats.median_rel_error_points * 100.0),
    ));

    // Per-plant table last: 260 rows on the full grid.
    let mut t = Table::new(
        format!("Eq. 21 per plant: a = A e^{{B ωc}} fitted to the {median_of}"),
        &["τ1", "τ2", "τ2/τ1", "A", "B (s/rad)"],
    );
    for f in &fit.plants {
        t.push_row([
            format!("{}", f.tau1),
            format!("{}", f.tau2),
            format!("{:.2}", f.tau2 / f.tau1),
            format!("{:.4}", f.a_coef),
            format!("{:.5}", f.b_coef),
        ]);
    }
    doc.table(t);
    Ok((figs, doc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn repo_file(rel: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
    }

    /// Stages 1–3 run by the report on the committed sweep (the estimation crate's functions,
    /// on the report's loading of the CSV) reproduce the statistics stored with the shipped
    /// model: the figures show the fit that was shipped.
    #[test]
    fn staged_fit_of_the_committed_sweep_matches_the_shipped_models_stats() {
        let data = load_sweep(None, &repo_file(DEFAULT_SWEEP)).unwrap();
        assert!(data.has_branch && data.points.len() == 79_040);
        let fit = staged_fit(&data).unwrap();
        let stats = EstimationModel::shipped().stats;
        assert_eq!(fit.plants.len(), 260);
        assert_eq!(fit.cells_left_out, stats.cells_at_bound);
        assert!((fit.r2_stage1_pooled - stats.r2_stage1_pooled).abs() < 1e-9);
        let (_, r2_22) = fit.eq22.unwrap();
        assert!((r2_22 - stats.r2_stage2).abs() < 1e-6, "{r2_22}");
        let (_, r2_23) = fit.eq23.unwrap();
        assert!((r2_23 - stats.r2_stage3).abs() < 1e-9, "{r2_23}");
    }

    #[test]
    fn a_missing_explicit_sweep_is_an_error_naming_it() {
        let err = load_sweep(Some(Path::new("no/such.csv")), Path::new("x")).unwrap_err();
        assert!(err.to_string().contains("no/such.csv"), "{err}");
    }

    #[test]
    fn spread_keeps_the_ends_and_the_count() {
        let v: Vec<f64> = (0..16).map(|i| 30.0 + 2.0 * i as f64).collect();
        assert_eq!(spread(&v, 6), vec![30.0, 36.0, 42.0, 48.0, 54.0, 60.0]);
        assert_eq!(spread(&v[..3], 6), v[..3].to_vec());
    }
}
