//! Runs the whole study ([`run_study`]) and writes it ([`write_report`]) as `index.md`,
//! `index.html` and one SVG per figure.

use std::path::{Path, PathBuf};

use fopid::Plant;

use crate::document::Document;
use crate::error::{io, Result};
use crate::loops::LoopRunner;
use crate::paper::{self, PaperController};
use crate::plot::Figure;
use crate::study::{
    bode, bode_figure, design_rectangle, feasibility, feasibility_figure, response_chart, run_case,
    Bode, Family, Feasibility, FeasibilityMap, LoopCase, StudySettings,
};
use crate::table::Table;

/// The plant-gain factors of Fig. 14.
pub const GAIN_SCALES: [f64; 3] = [0.8, 1.0, 1.2];

/// How the simplified FOPID's a is chosen for the feasible-region map (Fig. 12).
pub struct ACoefficient<'a> {
    /// One sentence for the report ("a from the shipped estimation model", "fixed a = …").
    pub description: String,
    /// a for (ωc, φm) on the plant τ1 = 90, τ2 = 11000.
    pub a_of: &'a dyn Fn(f64, f64) -> f64,
}

/// Everything the report shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    pub settings: StudySettings,
    /// Which loop produced the time responses.
    pub source: String,
    pub source_short: String,
    pub bode_c1: Bode,
    /// C1 with the plant gain scaled by [`GAIN_SCALES`] (Fig. 14).
    pub gain_c1: Vec<LoopCase>,
    /// The same for C3, to compare the spread of overshoot.
    pub gain_c3: Vec<LoopCase>,
    /// [C3, C4]: Figs. 15–16, Tables 1–2.
    pub c3_c4: Vec<LoopCase>,
    /// [C5, C6]: Figs. 17–18, Tables 3–4.
    pub c5_c6: Vec<LoopCase>,
    /// FOPI, integer PID, simplified FOPID (Figs. 10–12).
    pub feasibility: Vec<FeasibilityMap>,
    pub a_description: String,
    /// (a, feasible and stable, feasible unstable, no root) of the simplified FOPID for fixed
    /// values of a: the evidence of how Fig. 12 depends on a.
    pub fopid_coverage: Vec<(f64, usize, usize, usize)>,
}

/// The fixed values of a tried for the coverage table.
pub const COVERAGE_A: [f64; 7] = [1.0, 3.0, 5.0, 7.0, 9.968, 15.0, 30.0];

impl Study {
    /// Largest minus smallest overshoot (percentage points) over the gain cases.
    pub fn overshoot_spread(cases: &[LoopCase]) -> f64 {
        let os = cases.iter().map(|c| c.step.overshoot_pct);
        os.clone().fold(f64::NEG_INFINITY, f64::max) - os.fold(f64::INFINITY, f64::min)
    }
}

fn label(c: &PaperController) -> String {
    format!("{} {}", c.id, c.name)
}

fn scaled(plant: &Plant, factor: f64) -> Plant {
    Plant {
        k: plant.k * factor,
        ..*plant
    }
}

/// Runs every loop, map and frequency response of the study.
pub fn run_study(
    runner: &dyn LoopRunner,
    source_short: &str,
    settings: StudySettings,
    a: &ACoefficient<'_>,
) -> Result<Study> {
    let plant = Plant::PMSM;
    let bode_c1 = bode(&paper::C1.params, &plant, (1.0, 1e4), 400)?;
    let gain = |c: &PaperController| -> Result<Vec<LoopCase>> {
        GAIN_SCALES
            .iter()
            .map(|&f| {
                run_case(
                    runner,
                    &format!("{} ×{f}", c.id),
                    &c.params,
                    &scaled(&plant, f),
                    &settings.step_scenario(),
                    &settings,
                )
            })
            .collect()
    };
    let gain_c1 = gain(&paper::C1)?;
    let gain_c3 = gain(&paper::C3)?;
    let pair = |cs: [&PaperController; 2]| -> Result<Vec<LoopCase>> {
        cs.iter()
            .map(|c| {
                run_case(
                    runner,
                    &label(c),
                    &c.params,
                    &plant,
                    &settings.scenario(),
                    &settings,
                )
            })
            .collect()
    };
    let c3_c4 = pair([&paper::C3, &paper::C4])?;
    let c5_c6 = pair([&paper::C5, &paper::C6])?;
    let fplant = paper::feasibility_plant();
    let (wcs, pms) = design_rectangle();
    let fixed = |_: f64, _: f64| 1.0;
    let feasibility = vec![
        feasibility(&fplant, Family::Fopi, &wcs, &pms, &fixed)?,
        feasibility(&fplant, Family::IntegerPid, &wcs, &pms, &fixed)?,
        feasibility(&fplant, Family::SimplifiedFopid, &wcs, &pms, a.a_of)?,
    ];
    let mut fopid_coverage = Vec::new();
    for a in COVERAGE_A {
        let m = crate::study::feasibility(
            &fplant,
            Family::SimplifiedFopid,
            &wcs,
            &pms,
            &move |_, _| a,
        )?;
        fopid_coverage.push((
            a,
            m.count(Feasibility::FeasibleStable),
            m.count(Feasibility::FeasibleUnstable),
            m.count(Feasibility::Infeasible),
        ));
    }
    Ok(Study {
        fopid_coverage,
        settings,
        source: runner.describe(),
        source_short: source_short.to_string(),
        bode_c1,
        gain_c1,
        gain_c3,
        c3_c4,
        c5_c6,
        feasibility,
        a_description: a.description.clone(),
    })
}

fn f3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "not reached".into()
    }
}

fn f2(v: f64) -> String {
    format!("{v:.2}")
}

/// Writes `index.md`, `index.html` and the SVG figures into `out_dir` (created if needed);
/// returns the paths written. `extra` blocks (e.g. the estimation model's section) are appended.
pub fn write_report(
    study: &Study,
    out_dir: &Path,
    extra: Vec<(String, Figure)>,
    extra_doc: Document,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let s = &study.settings;
    let src = &study.source_short;
    let mut written = Vec::new();
    let mut save = |name: &str, fig: &Figure| -> Result<()> {
        let path = out_dir.join(name);
        fig.write_svg(&path)?;
        written.push(path);
        Ok(())
    };
    let mut doc =
        Document::new("The PMSM simulation study of Zheng et al. (Entropy 2021), regenerated");
    doc.para(format!(
        "Every time response below comes from the {} and is overlaid with the exact continuous \
         response (numerical inverse Laplace transform of the loop, no approximation of s^λ, \
         `fopid::reference`), sampled every {} controller samples; the legends print the largest \
         deviation.",
        study.source, s.exact_stride
    ));
    doc.heading(1, "Simulation conditions (not stated in the paper)");
    doc.bullets(vec![
        format!("Plant: eq. 29, G(s) = 47979.257/(s³ + 127.38 s² + 9995.678 s), current (A) to speed (rpm)."),
        format!("Speed reference: a step of {} rpm at t = 0.", s.reference_rpm),
        format!(
            "Load: a step of the equivalent q-axis current T_L/C_m = {} A at t = {} s (eq. 25: subtracted from i_q); runs end at {} s.",
            s.load_current, s.load_time, s.stop_time
        ),
        "Settling time: last exit from the ±2 % band of the reference, measured on [0, load time).".into(),
        format!(
            "Recovery time: from the load step until the speed is back within ±{} % (and, wider, ±{} %) of the peak speed drop for good, the definition of the paper's reference [23] for its dynamic indexes (a band around the base value, usually the peak drop); speed drop in % of the reference speed.",
            s.recovery_band_of_drop * 100.0,
            s.wide_recovery_band_of_drop * 100.0
        ),
        "No output saturation: the loop is linear, so overshoot, settling and recovery times do not depend on the reference or load size, and the drop scales with load/reference.".into(),
        format!(
            "Controller: sampled at {} kHz, s^±λ by Oustaloup's filter (N = 5, band 1e-2…1e5 rad/s) with the integer part exact.",
            1e-3 / crate::loops::REPORT_TS
        ),
    ]);

    // Fig. 13.
    let m = study.bode_c1.margins;
    save(
        "fig13_bode_c1.svg",
        &bode_figure("Fig. 13: open loop C1·G", &study.bode_c1, paper::C1.spec),
    )?;
    doc.heading(1, "Fig. 13: open-loop Bode diagram of C1·G");
    doc.figure(
        "fig13_bode_c1.svg",
        "Fig. 13: Bode diagram of C1(jω)G(jω) with ωc, φm and the flat-phase target marked.",
    );
    let mut t = Table::new(
        "C1 (eq. 30) achieved margins",
        &["quantity", "ours", "paper's specification"],
    );
    t.push_row(["crossover ωc (rad/s)".to_string(), f3(m.wc), "40".into()]);
    t.push_row(["phase margin φm (°)".to_string(), f3(m.pm_deg), "55".into()]);
    t.push_row([
        "phase slope at ωc (rad per rad/s)".to_string(),
        format!("{:.2e}", m.phase_slope),
        "0 (flat phase)".into(),
    ]);
    doc.table(t);
    doc.para("The printed gains are rounded to 3–4 digits, which is why ωc and φm are not exactly 40 rad/s and 55°, and the slope is small but not zero.");

    // Fig. 14.
    let mut chart = response_chart(
        "Fig. 14: C1 step responses, plant gain ×0.8, ×1.0, ×1.2",
        &study.gain_c1,
        (0.0, 0.5),
        src,
    );
    for (i, c) in study.gain_c1.iter().enumerate() {
        chart.series[i].label = format!(
            "{}: overshoot {:.2} %, max |dev| {:.3} rpm",
            c.label, c.step.overshoot_pct, c.compared.max_deviation
        );
    }
    save("fig14_gain_c1.svg", &Figure::single(chart))?;
    let mut chart3 = response_chart(
        "C3 (opt-FOPID) step responses, plant gain ×0.8, ×1.0, ×1.2",
        &study.gain_c3,
        (0.0, 0.5),
        src,
    );
    for (i, c) in study.gain_c3.iter().enumerate() {
        chart3.series[i].label = format!(
            "{}: overshoot {:.2} %, max |dev| {:.3} rpm",
            c.label, c.step.overshoot_pct, c.compared.max_deviation
        );
    }
    save("fig14b_gain_c3.svg", &Figure::single(chart3))?;
    doc.heading(1, "Fig. 14: robustness to the plant gain");
    doc.figure(
        "fig14_gain_c1.svg",
        "Fig. 14: C1 with the plant gain K scaled by 0.8, 1.0, 1.2.",
    );
    doc.figure(
        "fig14b_gain_c3.svg",
        "For comparison: C3 (opt-FOPID) under the same gain changes.",
    );
    let mut t = Table::new(
        "Overshoot (%) under plant-gain changes",
        &["controller", "×0.8", "×1.0", "×1.2", "spread (points)"],
    );
    for (name, cases) in [
        ("C1 a-FOPID", &study.gain_c1),
        ("C3 opt-FOPID", &study.gain_c3),
    ] {
        let mut row = vec![name.to_string()];
        row.extend(cases.iter().map(|c| f2(c.step.overshoot_pct)));
        row.push(f2(Study::overshoot_spread(cases)));
        t.push_row(row);
    }
    doc.table(t);
    doc.para(format!(
        "The flat phase around ωc is what the tuning buys: the overshoot of C1 moves by {:.2} points over ±20 % gain, against {:.2} points for C3.",
        Study::overshoot_spread(&study.gain_c1),
        Study::overshoot_spread(&study.gain_c3)
    ));

    // Figs. 15–18 and Tables 1–4.
    let pairs = [
        (
            "15",
            "16",
            "1",
            "2",
            &study.c3_c4,
            [Some(paper::TABLE1), None],
            Some(paper::TABLE2),
        ),
        (
            "17",
            "18",
            "3",
            "4",
            &study.c5_c6,
            [Some(paper::TABLE3), None],
            None,
        ),
    ];
    for (fs, fl, ts, tl, cases, printed_step, printed_load) in pairs {
        let names = format!("{} against {}", cases[0].label, cases[1].label);
        let step_chart = response_chart(
            &format!("Fig. {fs}: step responses, {names}"),
            cases,
            (0.0, s.load_time.min(1.0)),
            src,
        );
        let load_chart = response_chart(
            &format!(
                "Fig. {fl}: load disturbance at t = {} s, {names}",
                s.load_time
            ),
            cases,
            (s.load_time - 0.05, s.stop_time),
            src,
        );
        let mut load_chart = load_chart;
        load_chart.legend = crate::plot::LegendPosition::LowerRight;
        save(&format!("fig{fs}_step.svg"), &Figure::single(step_chart))?;
        save(&format!("fig{fl}_load.svg"), &Figure::single(load_chart))?;
        doc.heading(1, format!("Figs. {fs}–{fl} and Tables {ts}–{tl}: {names}"));
        doc.figure(
            format!("fig{fs}_step.svg"),
            format!("Fig. {fs}: speed step of {} rpm.", s.reference_rpm),
        );
        doc.figure(
            format!("fig{fl}_load.svg"),
            format!(
                "Fig. {fl}: load step of {} A equivalent current at t = {} s.",
                s.load_current, s.load_time
            ),
        );
        let step_table = printed_step[0].expect("both pairs have a printed step table");
        let mut t = Table::new(
            format!("Table {ts}: step response"),
            &[
                "controller",
                "settling time (s), ours",
                "paper",
                "overshoot (%), ours",
                "paper",
                "max |y − exact| (rpm)",
            ],
        );
        for (c, p) in cases.iter().zip(step_table) {
            t.push_row([
                c.label.clone(),
                f3(c.step.settling_time),
                f3(p.settling_time),
                f2(c.step.overshoot_pct),
                f2(p.overshoot_pct),
                f3(c.compared.max_deviation),
            ]);
        }
        doc.table(t);
        let mut t = Table::new(
            format!("Table {tl}: load disturbance"),
            &[
                "controller",
                &format!(
                    "recovery time (s), ±{} % of drop",
                    s.recovery_band_of_drop * 100.0
                ),
                &format!(
                    "recovery time (s), ±{} % of drop",
                    s.wide_recovery_band_of_drop * 100.0
                ),
                "paper",
                "speed drop (%), ours",
                "paper",
            ],
        );
        for (i, c) in cases.iter().enumerate() {
            let l = c.load.expect("pair scenarios have a load step");
            let wide = c.load_wide.expect("pair scenarios have a load step");
            let (pr, pd) = match printed_load {
                Some(p) => (f3(p[i].recovery_time), f2(p[i].speed_drop_pct)),
                None => ("not printed".into(), "not printed".into()),
            };
            t.push_row([
                c.label.clone(),
                f3(l.recovery_time),
                f3(wide.recovery_time),
                pr,
                f2(l.speed_drop_pct),
                pd,
            ]);
        }
        doc.table(t);
        let recovery_note = match printed_load {
            Some(p) => {
                let shortest = cases
                    .iter()
                    .filter_map(|c| c.load_wide.map(|l| l.recovery_time))
                    .fold(f64::INFINITY, f64::min);
                let printed_max = p
                    .iter()
                    .map(|r| r.recovery_time)
                    .fold(f64::NEG_INFINITY, f64::max);
                format!(
                    " The paper's recovery times ({}–{} s) are {} than ours even with the ±{} % band (shortest {} s): its band or base value is not stated and must be wider.",
                    f3(p.iter().map(|r| r.recovery_time).fold(f64::INFINITY, f64::min)),
                    f3(printed_max),
                    if printed_max < shortest { "shorter" } else { "NOT all shorter" },
                    s.wide_recovery_band_of_drop * 100.0,
                    f3(shortest),
                )
            }
            None => String::new(),
        };
        doc.para(format!(
            "Recovery time as in the paper's reference [23]: the time from the load step until the speed stays within a band around its base value, here ±{} % and ±{} % of the peak drop.{recovery_note}",
            s.recovery_band_of_drop * 100.0,
            s.wide_recovery_band_of_drop * 100.0,
        ));
        let faster = cases[1].step.settling_time < cases[0].step.settling_time;
        doc.para(format!(
            "Conclusion: the a-FOPID {} settles {} than {} ({} s against {} s). Our values differ from the paper's because the paper does not state its reference, load size, settling and recovery bands, saturation or how it discretised s^λ (its experiments use Chen's impulse-response-invariant method); our loops are linear, sampled at 10 kHz and within the printed deviation of the exact continuous response, so the differences come from those unstated conditions, not from the discretisation. The speed drop scales with our chosen load.",
            cases[1].label,
            if faster { "faster" } else { "NOT faster" },
            cases[0].label,
            f3(cases[1].step.settling_time),
            f3(cases[0].step.settling_time),
        ));
    }

    // Figs. 10–12.
    doc.heading(
        1,
        "Figs. 10–12: feasible regions over the (ωc, φm) rectangle",
    );
    doc.para(format!(
        "Plant τ1 = 90, τ2 = 11000, K of eq. 29; ωc = 34…70 rad/s and φm = 30…60° in steps of 2. A point is feasible when the tuning equations (2)–(4) have an admissible root (λ in (0, 2), Ki > 0); we also count right-half-plane closed-loop poles by the argument principle and colour feasible-but-unstable points separately. Simplified FOPID: {}.",
        study.a_description
    ));
    let mut t = Table::new(
        "Feasible points (of 304)",
        &[
            "controller",
            "feasible and stable",
            "feasible, unstable",
            "no root",
        ],
    );
    for (i, map) in study.feasibility.iter().enumerate() {
        let fig = 10 + i;
        let name = format!(
            "fig{fig}_feasible_{}.svg",
            map.family.name().replace(' ', "_")
        );
        save(
            &name,
            &feasibility_figure(
                &format!(
                    "Fig. {fig}: feasible region of the {} (τ1 = 90, τ2 = 11000)",
                    map.family.name()
                ),
                map,
            ),
        )?;
        doc.figure(name, format!("Fig. {fig}: {}", map.family.name()));
        t.push_row([
            map.family.name().to_string(),
            map.count(Feasibility::FeasibleStable).to_string(),
            map.count(Feasibility::FeasibleUnstable).to_string(),
            map.count(Feasibility::Infeasible).to_string(),
        ]);
    }
    doc.table(t);
    let mut t = Table::new(
        "Simplified FOPID coverage of the rectangle for fixed a",
        &["a", "feasible and stable", "feasible, unstable", "no root"],
    );
    for (a, st, un, no) in &study.fopid_coverage {
        t.push_row([
            format!("{a}"),
            st.to_string(),
            un.to_string(),
            no.to_string(),
        ]);
    }
    doc.table(t);
    let full = |m: &FeasibilityMap| m.count(Feasibility::FeasibleStable) == m.total();
    doc.para(format!(
        "The paper's claim (the simplified FOPID covers the whole rectangle, FOPI and integer PID each miss a part): simplified FOPID, with the a stated above, {}; FOPI {}; integer PID {}.",
        if full(&study.feasibility[2]) { "covers it" } else { "does NOT cover it" },
        if full(&study.feasibility[0]) { "covers it (claim not reproduced)" } else { "misses a part" },
        if full(&study.feasibility[1]) { "covers it (claim not reproduced)" } else { "misses a part" },
    ));

    for (name, fig) in &extra {
        save(name, fig)?;
    }
    doc.blocks.extend(extra_doc.blocks);

    let (approx_figs, approx_doc) = crate::approximations::approximation_section()?;
    for (name, fig) in &approx_figs {
        save(name, fig)?;
    }
    doc.blocks.extend(approx_doc.blocks);

    let md = out_dir.join("index.md");
    std::fs::write(&md, doc.to_markdown()).map_err(io(&md))?;
    let html = out_dir.join("index.html");
    std::fs::write(&html, doc.to_html()).map_err(io(&html))?;
    written.push(md);
    written.push(html);
    Ok(written)
}
