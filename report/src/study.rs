//! The computations behind each figure and table of the paper's simulation study, as plain
//! data (so tests can check the conclusions) plus the figure builders that draw them.

use fopid::metrics::{LoadMetrics, StepMetrics};
use fopid::sim::Scenario;
use fopid::tuning::{Margins, Spec};
use fopid::{FopidParams, Plant};

use crate::error::{core, ReportError, Result};
use crate::loops::{compare_with_exact, Compared, LoopRunner, Trace};
use crate::plot::{
    Annotation, Figure, LegendPosition, LineChart, Panel, RegionMap, Series, Stroke,
};

/// The wide recovery band, 5 % of the peak drop: electric-drive textbooks (the paper's [23])
/// define the recovery time as the time until the speed stays within ±5 % (or ±2 %) of a base
/// value, usually the peak drop.
pub const WIDE_RECOVERY_BAND_OF_DROP: f64 = 0.05;

/// The simulation conditions the paper leaves out, stated once and used everywhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudySettings {
    /// Speed reference step at t = 0 (rpm).
    pub reference_rpm: f64,
    /// Time of the load step (s). 2 s by default: C3's and C5's fractional integrators
    /// (λ ≈ 1.3) leave a slow tail that is still ~0.1 % off at 1 s, and the load must act on a
    /// settled loop.
    pub load_time: f64,
    /// Load step as the equivalent q-axis current T_L/C_m (A), eq. 25. The default, 200 A, gives
    /// speed drops of the paper's order (1–2 % of 1000 rpm); the loop is linear, so the drop
    /// scales with it and nothing else does.
    pub load_current: f64,
    /// End of every run (s).
    pub stop_time: f64,
    /// Recovery band after the load step, as a fraction of the peak speed drop
    /// (`fopid::metrics::load_metrics_relative`).
    pub recovery_band_of_drop: f64,
    /// The wider recovery band of the paper's reference [23] (±5 % of the drop), reported
    /// beside the 2 % one.
    pub wide_recovery_band_of_drop: f64,
    /// The exact reference is evaluated at every `exact_stride`-th controller sample.
    pub exact_stride: usize,
}

impl Default for StudySettings {
    fn default() -> Self {
        StudySettings {
            reference_rpm: 1000.0,
            load_time: 2.0,
            load_current: 200.0,
            stop_time: 3.0,
            recovery_band_of_drop: fopid::metrics::DEFAULT_RECOVERY_BAND_OF_DROP,
            wide_recovery_band_of_drop: WIDE_RECOVERY_BAND_OF_DROP,
            exact_stride: 10,
        }
    }
}

impl StudySettings {
    /// Reference step at t = 0, then the load step.
    pub fn scenario(&self) -> Scenario {
        Scenario {
            reference: self.reference_rpm,
            load_step: Some((self.load_time, self.load_current)),
            stop_time: self.stop_time,
        }
    }

    /// Reference step only, up to the load time (for the gain-robustness figure).
    pub fn step_scenario(&self) -> Scenario {
        Scenario {
            reference: self.reference_rpm,
            load_step: None,
            stop_time: self.load_time,
        }
    }
}

/// One closed-loop run with its exact reference and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopCase {
    pub label: String,
    pub params: FopidParams,
    pub plant: Plant,
    pub compared: Compared,
    /// Step metrics over [0, load time).
    pub step: StepMetrics,
    /// Load metrics from the load time on (recovery band
    /// [`StudySettings::recovery_band_of_drop`]), if the scenario has a load step.
    pub load: Option<LoadMetrics>,
    /// The same with the band [`StudySettings::wide_recovery_band_of_drop`].
    pub load_wide: Option<LoadMetrics>,
}

/// Runs `params` on `plant` for `scenario` with `runner`, compares with the exact response and
/// measures the step (before the load) and the load disturbance.
pub fn run_case(
    runner: &dyn LoopRunner,
    label: &str,
    params: &FopidParams,
    plant: &Plant,
    scenario: &Scenario,
    settings: &StudySettings,
) -> Result<LoopCase> {
    let trace = runner.run(params, plant, scenario)?;
    let compared = compare_with_exact(trace, params, plant, scenario, settings.exact_stride)?;
    let t_step_end = scenario.load_step.map_or(f64::INFINITY, |(t, _)| t);
    let n_step = compared
        .trace
        .t
        .iter()
        .take_while(|&&t| t < t_step_end)
        .count();
    let step = fopid::metrics::step_metrics(
        &compared.trace.t[..n_step],
        &compared.trace.y[..n_step],
        scenario.reference,
    )
    .map_err(core(format!("step metrics of {label}")))?;
    let load_with = |band: f64| -> Result<Option<LoadMetrics>> {
        match scenario.load_step {
            Some((t_load, _)) => fopid::metrics::load_metrics_relative(
                &compared.trace.t,
                &compared.trace.y,
                t_load,
                scenario.reference,
                band,
            )
            .map(Some)
            .map_err(core(format!("load metrics of {label}"))),
            None => Ok(None),
        }
    };
    let load = load_with(settings.recovery_band_of_drop)?;
    let load_wide = load_with(settings.wide_recovery_band_of_drop)?;
    Ok(LoopCase {
        label: label.to_string(),
        params: *params,
        plant: *plant,
        compared,
        step,
        load,
        load_wide,
    })
}

/// Keeps at most ~`max_points` samples of `trace` inside [t0, t1] (for compact SVGs).
fn window(trace: &Trace, (t0, t1): (f64, f64), max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let idx: Vec<usize> = (0..trace.t.len())
        .filter(|&i| trace.t[i] >= t0 && trace.t[i] <= t1)
        .collect();
    let stride = (idx.len() / max_points.max(1)).max(1);
    idx.iter()
        .step_by(stride)
        .map(|&i| (trace.t[i], trace.y[i]))
        .unzip()
}

/// Time responses of several cases over `[t0, t1]`, each overlaid with its exact response
/// (black dashed); the legend gives each case's largest deviation from it.
pub fn response_chart(
    title: &str,
    cases: &[LoopCase],
    span: (f64, f64),
    source: &str,
) -> LineChart {
    let mut chart = LineChart::new(title, "time t (s)", "speed n (rpm)");
    chart.x_range = Some(span);
    for (i, case) in cases.iter().enumerate() {
        let (x, y) = window(&case.compared.trace, span, 1500);
        chart.series.push(Series::new(
            format!(
                "{} ({source}); max |dev| {:.3} rpm",
                case.label, case.compared.max_deviation
            ),
            x,
            y,
            Stroke::Solid,
            i,
        ));
    }
    for (i, case) in cases.iter().enumerate() {
        let (x, y) = window(&case.compared.exact, span, 1500);
        let label = if i == 0 {
            "exact (inverse Laplace)"
        } else {
            ""
        };
        chart
            .series
            .push(Series::new(label, x, y, Stroke::Dashed, 5));
    }
    chart
}

/// The open-loop frequency response of C·G on a log grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    pub w: Vec<f64>,
    pub magnitude_db: Vec<f64>,
    /// Continuous phase (degrees): controller phase plus the plant's continuous phase.
    pub phase_deg: Vec<f64>,
    pub margins: Margins,
}

/// Bode data of C·G over [w_min, w_max] rad/s with `n` points.
pub fn bode(
    params: &FopidParams,
    plant: &Plant,
    (w_min, w_max): (f64, f64),
    n: usize,
) -> Result<Bode> {
    if !(w_min > 0.0 && w_max > w_min && n >= 2) {
        return Err(ReportError::InvalidInput(format!(
            "Bode grid needs 0 < w_min < w_max and n ≥ 2, got [{w_min}, {w_max}], n = {n}"
        )));
    }
    let margins = fopid::tuning::margins(params, plant).map_err(core("margins of C·G"))?;
    let mut w = Vec::with_capacity(n);
    let mut magnitude_db = Vec::with_capacity(n);
    let mut phase_deg = Vec::with_capacity(n);
    for i in 0..n {
        let wi = w_min * (w_max / w_min).powf(i as f64 / (n - 1) as f64);
        let c = params.eval(num_complex::Complex64::new(0.0, wi));
        let g = plant.freq_response(wi);
        w.push(wi);
        magnitude_db.push(20.0 * (c.norm() * g.norm()).log10());
        // arg C lies in (−π/2, π/2) for Kp, Ki, Kd > 0 and λ, μ in (0, 1]: the principal value
        // is continuous; the plant's phase is taken from its continuous formula.
        phase_deg.push((c.arg() + plant.phase(wi)).to_degrees());
    }
    Ok(Bode {
        w,
        magnitude_db,
        phase_deg,
        margins,
    })
}

/// Fig. 13: magnitude and phase panels with ωc, φm and the flat phase marked.
pub fn bode_figure(title: &str, bode: &Bode, spec: Spec) -> Figure {
    let m = bode.margins;
    let mut mag = LineChart::new(
        format!("{title}: magnitude"),
        "frequency ω (rad/s)",
        "|C(jω)G(jω)| (dB)",
    );
    mag.log_x = true;
    mag.series.push(Series::new(
        "|C1·G|",
        bode.w.clone(),
        bode.magnitude_db.clone(),
        Stroke::Solid,
        0,
    ));
    mag.hlines.push(0.0);
    mag.vlines.push(m.wc);
    mag.annotations.push(Annotation {
        x: m.wc,
        y: 0.0,
        text: format!(" ωc = {:.2} rad/s (spec {})", m.wc, spec.wc),
    });
    mag.legend = LegendPosition::UpperRight;
    let mut phase = LineChart::new(
        format!("{title}: phase"),
        "frequency ω (rad/s)",
        "arg C(jω)G(jω) (deg)",
    );
    phase.log_x = true;
    phase.series.push(Series::new(
        "arg C1·G",
        bode.w.clone(),
        bode.phase_deg.clone(),
        Stroke::Solid,
        0,
    ));
    let target = -180.0 + spec.pm_deg;
    phase.series.push(Series::new(
        "flat phase −180° + φm over [ωc/2, 2ωc]",
        vec![m.wc / 2.0, 2.0 * m.wc],
        vec![target, target],
        Stroke::Dashed,
        1,
    ));
    phase.hlines.push(-180.0);
    phase.vlines.push(m.wc);
    phase.annotations.push(Annotation {
        x: m.wc,
        y: -180.0 + m.pm_deg,
        text: format!(
            " φm = {:.2}° (spec {}°), dφ/dω = {:.1e} rad/(rad/s)",
            m.pm_deg, spec.pm_deg, m.phase_slope
        ),
    });
    phase.legend = LegendPosition::LowerLeft;
    let lo = bode
        .phase_deg
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .min(-190.0);
    let hi = bode
        .phase_deg
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    phase.y_range = Some((lo - 5.0, hi + 5.0));
    Figure::stacked(vec![Panel::Lines(mag), Panel::Lines(phase)])
}

/// Which controller family a feasible-region map is for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Family {
    Fopi,
    IntegerPid,
    /// The simplified FOPID with a given by [`AChoice`].
    SimplifiedFopid,
}

impl Family {
    pub fn name(&self) -> &'static str {
        match self {
            Family::Fopi => "FOPI",
            Family::IntegerPid => "integer PID",
            Family::SimplifiedFopid => "simplified FOPID",
        }
    }
}

/// The outcome of one (ωc, φm) point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feasibility {
    /// An admissible root exists and the closed loop is stable.
    FeasibleStable = 0,
    /// An admissible root exists but the closed loop has right-half-plane poles.
    FeasibleUnstable = 1,
    /// No admissible root of the tuning equations.
    Infeasible = 2,
}

/// Feasibility over the grid `wcs` × `pms`: `cells[ipm][iwc]`.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibilityMap {
    pub family: Family,
    pub wcs: Vec<f64>,
    pub pms: Vec<f64>,
    pub cells: Vec<Vec<Feasibility>>,
}

impl FeasibilityMap {
    pub fn count(&self, kind: Feasibility) -> usize {
        self.cells.iter().flatten().filter(|&&c| c == kind).count()
    }
    pub fn total(&self) -> usize {
        self.wcs.len() * self.pms.len()
    }
}

/// The paper's design rectangle: ωc = 34, 36, …, 70 rad/s and φm = 30, 32, …, 60°.
pub fn design_rectangle() -> (Vec<f64>, Vec<f64>) {
    (
        (0..19).map(|i| 34.0 + 2.0 * i as f64).collect(),
        (0..16).map(|i| 30.0 + 2.0 * i as f64).collect(),
    )
}

/// Tunes `family` at every grid point ("feasible" = the tuning equations have an admissible
/// root) and checks closed-loop stability by the argument principle. `a_of(ωc, φm)` gives a for
/// the simplified FOPID.
pub fn feasibility(
    plant: &Plant,
    family: Family,
    wcs: &[f64],
    pms: &[f64],
    a_of: &dyn Fn(f64, f64) -> f64,
) -> Result<FeasibilityMap> {
    let mut cells = Vec::with_capacity(pms.len());
    for &pm in pms {
        let mut row = Vec::with_capacity(wcs.len());
        for &wc in wcs {
            let spec = Spec { wc, pm_deg: pm };
            let tuned = match family {
                Family::Fopi => fopid::tuning::tune_fopi(plant, spec),
                Family::IntegerPid => fopid::tuning::tune_pid(plant, spec),
                Family::SimplifiedFopid => fopid::tuning::tune_fopid(plant, spec, a_of(wc, pm)),
            };
            // The paper's maps classify every root by stability alone (a second gain
            // crossover still counts as feasible there); the assessment is the one
            // `fopid tune` and the controller FMU apply (fopid::tuning::assess).
            let cell = match tuned {
                Ok(t) => match fopid::tuning::assess(&t.params, plant, &spec) {
                    Ok(found) if found.unstable_poles == 0 => Feasibility::FeasibleStable,
                    Ok(_) => Feasibility::FeasibleUnstable,
                    Err(e) => {
                        return Err(core(format!("stability at ωc = {wc}, φm = {pm}°"))(e))
                    }
                },
                Err(fopid::Error::Infeasible(_)) => Feasibility::Infeasible,
                Err(e) => {
                    return Err(core(format!(
                        "{} tuning at ωc = {wc}, φm = {pm}°",
                        family.name()
                    ))(e))
                }
            };
            row.push(cell);
        }
        cells.push(row);
    }
    Ok(FeasibilityMap {
        family,
        wcs: wcs.to_vec(),
        pms: pms.to_vec(),
        cells,
    })
}

/// Figs. 10–12: the map as coloured cells.
pub fn feasibility_figure(title: &str, map: &FeasibilityMap) -> Figure {
    let region = RegionMap {
        title: title.to_string(),
        x_label: "crossover ωc (rad/s)".into(),
        y_label: "phase margin φm (deg)".into(),
        x: map.wcs.clone(),
        y: map.pms.clone(),
        cells: map
            .cells
            .iter()
            .map(|r| r.iter().map(|&c| c as usize).collect())
            .collect(),
        categories: vec![
            (
                "feasible, stable".into(),
                plotters::style::RGBColor(102, 194, 120),
            ),
            (
                "feasible, unstable".into(),
                plotters::style::RGBColor(253, 174, 97),
            ),
            (
                "no admissible root".into(),
                plotters::style::RGBColor(215, 48, 39),
            ),
        ],
    };
    Figure {
        panels: vec![Panel::Regions(region)],
        width: 820,
        height: 480,
    }
}
