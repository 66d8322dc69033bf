//! The approximations of s^r side by side: Oustaloup, the refined Oustaloup filter of Xue and
//! Chen, Grünwald–Letnikov and Chen's impulse response invariant discretisation (IRID, the
//! paper's experimental realisation), each at the report's Ts with its documented defaults.
//!
//! * Error tables: magnitude (dB) and phase (°) of the discrete operator against (jω)^r, worst
//!   case over [1 rad/s, π/Ts] (the grid stops at 0.999 π/Ts, where the trapezoidal integrator of
//!   a split order has its zero) and over the servo band [1, 1000] rad/s, for the orders
//!   [`TABLE_ORDERS`] and the operators s^(1−λ), s^μ of C1, C3 and C5.
//! * A Bode-error figure for two orders.
//! * The closed loops C1, C3, C5 (in process, unit step, 0–1 s) with each approximation against
//!   the exact continuous response (`fopid::reference`), as a table and a figure of y − y_exact.
//! * The cost per sample as multiplications (from the operators themselves); the measured time
//!   is the criterion bench `cargo bench -p fopid --bench controller`.

use fopid::fractional::{Approximation, FractionalOperator};
use fopid::sim::Scenario;
use fopid::{ControllerConfig, FopidParams, Plant};
use num_complex::Complex64;

use crate::document::Document;
use crate::error::{core, Result};
use crate::loops::{exact_response, REPORT_TS};
use crate::paper::{C1, C3, C5};
use crate::plot::{Figure, LegendPosition, LineChart, Panel, Series, Stroke};
use crate::table::Table;

/// The orders of the error table (besides the controllers' own).
pub const TABLE_ORDERS: [f64; 5] = [-0.3, -0.017, 0.4, 0.56, 0.98];

/// Orders drawn in the Bode-error figure.
pub const FIGURE_ORDERS: [f64; 2] = [-0.3, 0.56];

/// Frequency points per error curve (log-spaced).
const POINTS: usize = 400;

/// The approximations compared, with their report labels: each one's documented default.
pub fn approximations() -> Vec<(&'static str, Approximation)> {
    vec![
        ("Oustaloup", Approximation::default()),
        (
            "refined Oustaloup",
            Approximation::default_refined_oustaloup(),
        ),
        (
            "Grünwald–Letnikov",
            Approximation::default_grunwald_letnikov(),
        ),
        ("IRID", Approximation::default_irid()),
    ]
}

/// Worst |magnitude error| (dB) and |phase error| (°) of one operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatorError {
    pub db: f64,
    pub deg: f64,
}

/// Log-spaced frequencies on [lo, hi].
fn grid(lo: f64, hi: f64) -> Vec<f64> {
    (0..=POINTS)
        .map(|i| lo * (hi / lo).powf(i as f64 / POINTS as f64))
        .collect()
}

/// (magnitude error dB, phase error °) of `op` against (jω)^r at each ω.
pub fn error_curve(op: &FractionalOperator, r: f64, w: &[f64]) -> (Vec<f64>, Vec<f64>) {
    w.iter()
        .map(|&w| {
            let exact = Complex64::from_polar(w.powf(r), r * std::f64::consts::FRAC_PI_2);
            let ratio = op.freq_response(w) / exact;
            (20.0 * ratio.norm().log10(), ratio.arg().to_degrees())
        })
        .unzip()
}

/// The worst errors over [lo, hi].
pub fn worst_error(op: &FractionalOperator, r: f64, lo: f64, hi: f64) -> OperatorError {
    let (db, deg) = error_curve(op, r, &grid(lo, hi));
    OperatorError {
        db: db.iter().fold(0.0f64, |m, v| m.max(v.abs())),
        deg: deg.iter().fold(0.0f64, |m, v| m.max(v.abs())),
    }
}

/// Top of the "[1, π/Ts]" band: just below Nyquist (see the module docs).
pub fn nyquist_band_top(ts: f64) -> f64 {
    0.999 * std::f64::consts::PI / ts
}

/// The rows of the error table: (label, order r).
pub fn table_rows() -> Vec<(String, f64)> {
    let mut rows: Vec<(String, f64)> = TABLE_ORDERS
        .iter()
        .map(|&r| (format!("s^{r}"), r))
        .collect();
    for c in [&C1, &C3, &C5] {
        let p = c.params;
        rows.push((
            format!("{} s^(1−λ) = s^{:.3}", c.id, 1.0 - p.lambda),
            1.0 - p.lambda,
        ));
        rows.push((format!("{} s^μ = s^{}", c.id, p.mu), p.mu));
    }
    rows
}

/// One closed loop with one approximation.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproximationLoop {
    pub controller: &'static str,
    pub approximation: &'static str,
    pub t: Vec<f64>,
    /// y − y_exact (fraction of the unit step) at `t`.
    pub deviation: Vec<f64>,
    pub max_deviation: f64,
    /// Multiplications per controller sample (both fractional operators).
    pub multiplies: usize,
}

/// Every sample compared is this many controller samples apart.
const STRIDE: usize = 10;

/// C1, C3, C5 with each approximation: unit step, 0–1 s at [`REPORT_TS`], against the exact
/// response at every [`STRIDE`]-th sample.
pub fn closed_loops() -> Result<Vec<ApproximationLoop>> {
    let scenario = Scenario {
        reference: 1.0,
        load_step: None,
        stop_time: 1.0,
    };
    let plant = Plant::PMSM;
    let mut out = Vec::new();
    for c in [&C1, &C3, &C5] {
        let times: Vec<f64> = (1..)
            .map(|k| (k * STRIDE) as f64 * REPORT_TS)
            .take_while(|&t| t <= scenario.stop_time + 1e-12)
            .collect();
        let exact = exact_response(&c.params, &plant, &scenario, &times)?;
        for (name, approximation) in approximations() {
            let config = ControllerConfig {
                params: c.params,
                ts: REPORT_TS,
                approximation,
                limits: None,
            };
            let (_, y) = fopid::sim::closed_loop(config, plant, scenario)
                .map_err(core("approximation closed loop"))?;
            let deviation: Vec<f64> = times
                .iter()
                .enumerate()
                .map(|(i, _)| y[(i + 1) * STRIDE] - exact[i])
                .collect();
            let max_deviation = deviation.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            out.push(ApproximationLoop {
                controller: c.id,
                approximation: name,
                t: times.clone(),
                deviation,
                max_deviation,
                multiplies: multiplies(&c.params, approximation)?,
            });
        }
    }
    Ok(out)
}

fn multiplies(p: &FopidParams, approximation: Approximation) -> Result<usize> {
    let a = FractionalOperator::new(1.0 - p.lambda, REPORT_TS, approximation)
        .map_err(core("operator s^(1-lambda)"))?;
    let b =
        FractionalOperator::new(p.mu, REPORT_TS, approximation).map_err(core("operator s^mu"))?;
    Ok(a.multiplies_per_sample() + b.multiplies_per_sample())
}

fn cell(e: OperatorError) -> String {
    format!("{:.3} dB / {:.2}°", e.db, e.deg)
}

fn error_table(caption: String, lo: f64, hi: f64) -> Result<Table> {
    let names: Vec<&str> = approximations().iter().map(|(n, _)| *n).collect();
    let mut headers = vec!["operator"];
    headers.extend(names.iter().copied());
    let mut t = Table::new(caption, &headers);
    for (label, r) in table_rows() {
        let mut row = vec![label];
        for (_, approximation) in approximations() {
            let op = FractionalOperator::new(r, REPORT_TS, approximation)
                .map_err(core("approximation of s^r"))?;
            row.push(cell(worst_error(&op, r, lo, hi)));
        }
        t.push_row(row);
    }
    Ok(t)
}

fn bode_error_figure() -> Result<Figure> {
    let w = grid(1.0, nyquist_band_top(REPORT_TS));
    let mut panels = Vec::new();
    for r in FIGURE_ORDERS {
        let mut mag = LineChart::new(
            format!("s^{r}: magnitude error against (jω)^{r}"),
            "ω (rad/s)",
            "error (dB)",
        );
        let mut phase = LineChart::new(
            format!("s^{r}: phase error against (jω)^{r}"),
            "ω (rad/s)",
            "error (°)",
        );
        for chart in [&mut mag, &mut phase] {
            chart.log_x = true;
            chart.vlines = vec![1000.0];
            chart.hlines = vec![0.0];
            chart.legend = LegendPosition::UpperLeft;
        }
        mag.y_range = Some((-3.0, 3.0));
        phase.y_range = Some((-20.0, 20.0));
        for (i, (name, approximation)) in approximations().into_iter().enumerate() {
            let op = FractionalOperator::new(r, REPORT_TS, approximation)
                .map_err(core("approximation of s^r"))?;
            let (db, deg) = error_curve(&op, r, &w);
            mag.series
                .push(Series::new(name, w.clone(), db, Stroke::Solid, i));
            phase
                .series
                .push(Series::new(name, w.clone(), deg, Stroke::Solid, i));
        }
        panels.push(Panel::Lines(mag));
        panels.push(Panel::Lines(phase));
    }
    Ok(Figure::stacked(panels))
}

fn loops_figure(loops: &[ApproximationLoop]) -> Figure {
    let mut panels = Vec::new();
    for c in [&C1, &C3, &C5] {
        let mut chart = LineChart::new(
            format!("{} {}: unit step, y − y_exact", c.id, c.name),
            "t (s)",
            "deviation (% of the step)",
        );
        chart.hlines = vec![0.0, -1.0, 1.0];
        chart.y_range = Some((-1.2, 1.2));
        chart.legend = LegendPosition::UpperRight;
        for (i, l) in loops.iter().filter(|l| l.controller == c.id).enumerate() {
            chart.series.push(Series::new(
                format!("{}: max {:.3} %", l.approximation, 100.0 * l.max_deviation),
                l.t.clone(),
                l.deviation.iter().map(|v| 100.0 * v).collect(),
                Stroke::Solid,
                i,
            ));
        }
        panels.push(Panel::Lines(chart));
    }
    Figure::stacked(panels)
}

/// Figures (file name, figure) and the report section.
pub fn approximation_section() -> Result<(Vec<(String, Figure)>, Document)> {
    let ts = REPORT_TS;
    let mut doc = Document::default();
    let mut figs = Vec::new();
    doc.heading(
        1,
        "Approximations of s^r: Oustaloup, refined Oustaloup, Grünwald–Letnikov, IRID",
    );
    doc.para(format!(
        "Each approximation at Ts = {ts} s with its documented default (`fopid::fractional`): Oustaloup and the refined Oustaloup filter on [1e-2, 1e5] rad/s with N = 5 (11 sections), the refined one with FOMCON's weights b = 10, d = 9; Grünwald–Letnikov with a memory of 10,000 samples; IRID of order 5. Integer parts of an order are exact (trapezoidal integrator, backward difference)."
    ));
    doc.bullets(vec![
        "Refined Oustaloup (Xue–Chen): K·(d s² + b ωh s)/(d(1−q)s² + b ωh s + d q)·Π(s + ω'_k)/(s + ω_k). As commonly coded, K = (d ωh/b)^q, which leaves the mid-band gain (d/b)^q too low (−0.82 dB at q = 0.9). Here K is renormalised so that the continuous filter has the exact gain ωc^q at the band's geometric centre ωc = √(ωb ωh) (≈ 31.6 rad/s). Negative orders run as s^(q−1)·s with q − 1 in (0, 1), as FOMCON splits them.".into(),
        "IRID (Chen, the paper's ref. [26]): the sampled impulse response of the integrator s^−q, h_0 = (7Ts/8)^q as in Chen's code and h_k = Ts^q k^(q−1)/Γ(q), fitted by an IIR of order 5 (Prony start, Steiglitz–McBride iterations, least squares by nalgebra's SVD) and run as a cascade of sections from the fitted roots. Two departures from Chen's code, both needed at 10 kHz: the fitted window is 0.5 s (5000 samples) instead of 200 samples (20 ms, which says nothing below ~50 rad/s: C3 and C5 then miss the exact step by 5–12 %), and Steiglitz–McBride refines Prony's fit. Differentiators up to r = 1/2 are the inverse of the integrator fit, as in Chen's code; above 1/2 they run as s·s^(r−1).".into(),
    ]);

    let full = error_table(
        format!(
            "Worst error against (jω)^r over [1, π/Ts] rad/s (grid to 0.999 π/Ts = {:.0} rad/s), magnitude / phase",
            nyquist_band_top(ts)
        ),
        1.0,
        nyquist_band_top(ts),
    )?;
    doc.table(full);
    doc.para("Near the Nyquist frequency every real-coefficient discrete filter has a real response, so the phase error there tends to |r|·90° for all of them; the refined filter runs negative orders as s^(q−1)·s with q − 1 > 0, and the trapezoidal integrator has its zero at π/Ts, hence its large magnitude errors there for negative orders (IRID's split differentiators, s·s^(r−1) above r = 1/2, carry the backward difference's lag ωTs/2 instead). Over the servo band, where the loop crosses over (40–52 rad/s) and the derivative acts, the errors are these:");
    doc.table(error_table(
        "Worst error against (jω)^r over [1, 1000] rad/s, magnitude / phase".into(),
        1.0,
        1000.0,
    )?);
    figs.push(("approx_bode_error.svg".to_string(), bode_error_figure()?));
    doc.figure(
        "approx_bode_error.svg",
        format!(
            "Bode error of each approximation against (jω)^r for r = {} and r = {} (C3's and C5's orders are near them), 1 rad/s to 0.999 π/Ts; the dotted line marks 1000 rad/s.",
            FIGURE_ORDERS[0], FIGURE_ORDERS[1]
        ),
    );

    let loops = closed_loops()?;
    let mut t = Table::new(
        "Closed loops in process (Ts = 1e-4 s, exact ZOH plant), unit step over 0–1 s: max |y − y_exact| in % of the step; multiplications per controller sample",
        &["controller", "approximation", "max |y − y_exact| (%)", "within 1 %", "multiplications per sample"],
    );
    for l in &loops {
        t.push_row([
            l.controller.to_string(),
            l.approximation.to_string(),
            format!("{:.3}", 100.0 * l.max_deviation),
            if l.max_deviation < 0.01 {
                "yes".into()
            } else {
                "NO".to_string()
            },
            l.multiplies.to_string(),
        ]);
    }
    doc.table(t);
    figs.push(("approx_closed_loops.svg".to_string(), loops_figure(&loops)));
    doc.figure(
        "approx_closed_loops.svg",
        "C1, C3, C5 with each approximation: deviation from the exact continuous step response (numerical inverse Laplace transform, no approximation of s^r).",
    );
    doc.para("Cost: the multiplications above are counted from the operators; the time per sample is measured by `cargo bench -p fopid --bench controller` (group DiscreteFopid::step, C1): IRID (5 sections per operator) needs the fewest multiplications and ran as fast as Oustaloup in the measurement that came with this section (91 ns against 96 ns per C1 step, loaded machine), the refined filter costs two sections more than Oustaloup per operator (124 ns), Grünwald–Letnikov one multiplication per memory sample (29 µs with 10,000). IRID's price is paid once, at design: two Steiglitz–McBride fits of 5000 samples each (group DiscreteFopid::new).");
    Ok((figs, doc))
}
