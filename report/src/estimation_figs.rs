//! Figs. 4–9 of the paper: the optimal a against ωc for one plant (τ1 = 100, τ2 = 6800), its
//! per-plant fit a = A e^{B ωc} (eq. 21), A against τ2/τ1 (eq. 22) and B over (τ1, τ2) (eq. 23),
//! from a sweep CSV or from a small sub-grid sweep run here with the `estimation` crate.

use std::collections::BTreeMap;
use std::path::Path;

use estimation::search::{SearchConfig, Status};
use estimation::sweep::{Grid, Shard, SweepConfig};

use crate::document::Document;
use crate::error::{ReportError, Result};
use crate::plot::{Figure, LegendPosition, LineChart, Series, Stroke};
use crate::table::Table;

/// One design point with an optimal a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalA {
    pub tau1: f64,
    pub tau2: f64,
    pub wc: f64,
    pub pm: f64,
    pub a_opt: f64,
}

/// The sweep the figures are drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepData {
    /// Rows with status ok.
    pub points: Vec<OptimalA>,
    /// Rows without an optimum (no root or unstable).
    pub skipped: usize,
    /// Where the data came from (one sentence for the report).
    pub description: String,
}

/// The sub-grid swept when no CSV is given: 4 × 4 plants including (100, 6800), ωc every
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

/// Reads `csv` if given, else sweeps [`sub_grid`] (paper's search of a: [0.001, 500], σ = 0.001).
pub fn load_or_sweep(csv: Option<&Path>) -> Result<SweepData> {
    let (rows, description): (Vec<(OptimalA, bool)>, String) = match csv {
        Some(path) => {
            let records = estimation::sweep::read_csv(path).map_err(est)?;
            let rows = records
                .iter()
                .map(|r| {
                    (
                        OptimalA {
                            tau1: r.tau1,
                            tau2: r.tau2,
                            wc: r.wc,
                            pm: r.pm,
                            a_opt: r.a_opt,
                        },
                        r.status == Status::Ok && r.a_opt.is_finite() && r.a_opt > 0.0,
                    )
                })
                .collect();
            (
                rows,
                format!("the sweep CSV {} ({} rows)", path.display(), records.len()),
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
                    (
                        OptimalA {
                            tau1: r.tau1,
                            tau2: r.tau2,
                            wc: r.wc,
                            pm: r.pm,
                            a_opt: r.optimum.a_opt,
                        },
                        r.optimum.status == Status::Ok && r.optimum.a_opt > 0.0,
                    )
                })
                .collect();
            (
                rows,
                format!(
                    "a sub-grid sweep run by the report (no --sweep CSV given): τ1 ∈ {:?}, τ2 ∈ {:?}, ωc = 34…70 step 4 rad/s, φm ∈ {:?}° ({} points of the paper's 79,040), a searched in [0.001, 500] to 0.001 on the ITAE of the exact unit-step response",
                    grid.tau1, grid.tau2, grid.pm, grid.len()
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
        description,
    })
}

/// Per-plant fit of eq. 21 to the φm-mean optimal a at each ωc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantFit {
    pub tau1: f64,
    pub tau2: f64,
    pub a_coef: f64,
    pub b_coef: f64,
}

fn key(v: f64) -> i64 {
    (v * 1000.0).round() as i64
}

/// (ωc, mean a over φm) of one plant.
fn mean_curve(points: &[OptimalA], tau1: f64, tau2: f64) -> Vec<(f64, f64)> {
    let mut by_wc: BTreeMap<i64, (f64, f64, usize)> = BTreeMap::new();
    for p in points
        .iter()
        .filter(|p| key(p.tau1) == key(tau1) && key(p.tau2) == key(tau2))
    {
        let e = by_wc.entry(key(p.wc)).or_insert((p.wc, 0.0, 0));
        e.1 += p.a_opt;
        e.2 += 1;
    }
    by_wc
        .values()
        .map(|(wc, s, n)| (*wc, s / *n as f64))
        .collect()
}

/// Fits eq. 21 for every plant of the data that has at least 3 ωc values.
pub fn plant_fits(points: &[OptimalA]) -> Vec<PlantFit> {
    let mut plants: Vec<(f64, f64)> = Vec::new();
    for p in points {
        if !plants
            .iter()
            .any(|&(a, b)| key(a) == key(p.tau1) && key(b) == key(p.tau2))
        {
            plants.push((p.tau1, p.tau2));
        }
    }
    plants.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    plants
        .into_iter()
        .filter_map(|(tau1, tau2)| {
            let curve = mean_curve(points, tau1, tau2);
            if curve.len() < 3 {
                return None;
            }
            let (x, y): (Vec<f64>, Vec<f64>) = curve.into_iter().unzip();
            estimation::model::fit_exponential(&x, &y)
                .ok()
                .map(|(a_coef, b_coef)| PlantFit {
                    tau1,
                    tau2,
                    a_coef,
                    b_coef,
                })
        })
        .collect()
}

/// The figures and the report section of Figs. 4–9.
pub fn estimation_section(data: &SweepData) -> Result<(Vec<(String, Figure)>, Document)> {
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
    // Fig. 4–6: one plant, a against ωc for each φm.
    let (t1, t2) = if data
        .points
        .iter()
        .any(|p| key(p.tau1) == key(100.0) && key(p.tau2) == key(6800.0))
    {
        (100.0, 6800.0)
    } else {
        (data.points[0].tau1, data.points[0].tau2)
    };
    let fits = plant_fits(&data.points);
    let mut chart = LineChart::new(
        format!("Optimal a against ωc, τ1 = {t1}, τ2 = {t2}"),
        "crossover ωc (rad/s)",
        "optimal a (1)",
    );
    chart.legend = LegendPosition::UpperRight;
    let mut pms: Vec<f64> = data.points.iter().map(|p| p.pm).collect();
    pms.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    pms.dedup_by(|a, b| key(*a) == key(*b));
    let mut pm_sel: Vec<f64> = pms.clone();
    if pm_sel.len() > 6 {
        let step = pm_sel.len().div_ceil(6);
        pm_sel = pm_sel.into_iter().step_by(step).collect();
    }
    for (i, pm) in pm_sel.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = data
            .points
            .iter()
            .filter(|p| key(p.tau1) == key(t1) && key(p.tau2) == key(t2) && key(p.pm) == key(*pm))
            .map(|p| (p.wc, p.a_opt))
            .collect();
        pts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
        let (x, y) = pts.into_iter().unzip();
        chart
            .series
            .push(Series::new(format!("φm = {pm}°"), x, y, Stroke::Markers, i));
    }
    let mut t = Table::new(
        "Eq. 21 per plant: a = A e^{B ωc} fitted to the φm-mean optimal a",
        &["τ1", "τ2", "τ2/τ1", "A", "B (s/rad)"],
    );
    if let Some(f) = fits
        .iter()
        .find(|f| key(f.tau1) == key(t1) && key(f.tau2) == key(t2))
    {
        let x: Vec<f64> = (0..=72).map(|i| 34.0 + 0.5 * i as f64).collect();
        let y = x.iter().map(|w| f.a_coef * (f.b_coef * w).exp()).collect();
        chart.series.push(Series::new(
            format!("fit A e^(Bωc): A = {:.3}, B = {:.4}", f.a_coef, f.b_coef),
            x,
            y,
            Stroke::Solid,
            5,
        ));
    }
    figs.push(("fig04_a_vs_wc.svg".to_string(), Figure::single(chart)));
    doc.figure("fig04_a_vs_wc.svg", format!("Figs. 4–6: optimal a against ωc for τ1 = {t1}, τ2 = {t2}, each φm, with the eq. 21 fit of the φm-mean."));
    for f in &fits {
        t.push_row([
            format!("{}", f.tau1),
            format!("{}", f.tau2),
            format!("{:.2}", f.tau2 / f.tau1),
            format!("{:.4}", f.a_coef),
            format!("{:.5}", f.b_coef),
        ]);
    }
    // Fig. 7: A against τ2/τ1.
    if fits.len() >= 2 {
        let mut chart =
            LineChart::new("Eq. 22: A against τ2/τ1", "τ2/τ1 (1/s)", "A (1, log scale)");
        chart.legend = LegendPosition::UpperLeft;
        chart.log_y = true;
        let mut xy: Vec<(f64, f64)> = fits.iter().map(|f| (f.tau2 / f.tau1, f.a_coef)).collect();
        xy.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
        let (x, y): (Vec<f64>, Vec<f64>) = xy.into_iter().unzip();
        if let Ok((m, p, n, q)) = estimation::model::fit_two_exponentials(&x, &y) {
            let lo = x[0];
            let hi = x[x.len() - 1];
            let xs: Vec<f64> = (0..=100)
                .map(|i| lo + (hi - lo) * i as f64 / 100.0)
                .collect();
            let ys = xs
                .iter()
                .map(|v| m * (p * v).exp() + n * (q * v).exp())
                .collect();
            chart.series.push(Series::new(
                format!(
                    "fit M e^(P x) + N e^(Q x): M = {m:.3e}, P = {p:.4}, N = {n:.3e}, Q = {q:.4}"
                ),
                xs,
                ys,
                Stroke::Solid,
                5,
            ));
        }
        chart.series.insert(
            0,
            Series::new("per-plant A (eq. 21 fits)", x, y, Stroke::Markers, 0),
        );
        figs.push(("fig07_A_vs_ratio.svg".to_string(), Figure::single(chart)));
        doc.figure(
            "fig07_A_vs_ratio.svg",
            "Fig. 7: the coefficient A of each plant against τ2/τ1, with the eq. 22 fit.",
        );
        // Figs. 8–9: B over (τ1, τ2), one line per τ1.
        let mut chart = LineChart::new("Eq. 23: B over (τ1, τ2)", "τ2 (1/s²)", "B (s/rad)");
        chart.legend = LegendPosition::UpperRight;
        let mut tau1s: Vec<f64> = fits.iter().map(|f| f.tau1).collect();
        tau1s.dedup_by(|a, b| key(*a) == key(*b));
        for (i, tau1) in tau1s.iter().enumerate() {
            let mut xy: Vec<(f64, f64)> = fits
                .iter()
                .filter(|f| key(f.tau1) == key(*tau1))
                .map(|f| (f.tau2, f.b_coef))
                .collect();
            xy.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
            let (x, y): (Vec<f64>, Vec<f64>) = xy.into_iter().unzip();
            chart.series.push(Series::new(
                format!("τ1 = {tau1}"),
                x.clone(),
                y.clone(),
                Stroke::Solid,
                i,
            ));
            chart.series.push(Series::new("", x, y, Stroke::Markers, i));
        }
        figs.push(("fig08_B_surface.svg".to_string(), Figure::single(chart)));
        doc.figure(
            "fig08_B_surface.svg",
            "Figs. 8–9: the coefficient B of each plant over (τ1, τ2), one line per τ1.",
        );
    }
    doc.table(t);
    doc.para("The paper fits eqs. 22–23 to all 260 plants of its grid; a sub-grid has too few plants for the 9-term cubic of eq. 23, so B is shown per plant rather than as the fitted surface.");
    Ok((figs, doc))
}
