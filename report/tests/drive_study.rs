//! The "current limit and anti-windup" section: the scenario does what it claims, the linear
//! loop matches the exact reference, and anti-windup settles faster than windup.

use report::drive_study::{drive_section, run_drive_study, DriveStudySettings, InProcessDriveLoop};

#[test]
fn anti_windup_settles_faster_than_windup_and_the_linear_loop_is_exact() {
    let s = DriveStudySettings::default();
    let study = run_drive_study(&InProcessDriveLoop, s).unwrap();
    for c in [&study.linear, &study.anti_windup, &study.drive_only] {
        eprintln!(
            "{}: overshoot {:.3} %, settling {:.4} s, peak iq {:.1} A, peak iq_ref {:.1} A, drop {:.4} %, recovery {:.4} s",
            c.label, c.step.overshoot_pct, c.step.settling_time, c.peak_iq, c.peak_iq_ref,
            c.load.speed_drop_pct, c.load.recovery_time
        );
    }
    eprintln!(
        "linear vs exact: {:.4} rpm, {:.3} A",
        study.linear_speed_deviation, study.linear_current_deviation
    );
    // The step reaches the limit: the linear loop asks for far more current.
    assert!(study.linear.peak_iq > 2.0 * s.iq_max);
    // The drive honours the limit (the current loop may overshoot the clamped reference a little).
    assert!(study.anti_windup.peak_iq < 1.2 * s.iq_max);
    assert!(study.drive_only.peak_iq < 1.2 * s.iq_max);
    // The linear loop follows the exact continuous response (0.5 % of the step, as for eq. 29).
    assert!(study.linear_speed_deviation < 0.005 * s.reference_rpm);
    // The claim of the section.
    let aw = study.anti_windup.step;
    let wu = study.drive_only.step;
    assert!(
        aw.settling_time < wu.settling_time,
        "{} vs {}",
        aw.settling_time,
        wu.settling_time
    );
    assert!(aw.overshoot_pct < wu.overshoot_pct);
    let (figures, doc) = drive_section(&study).unwrap();
    assert_eq!(figures.len(), 2);
    assert!(doc.to_markdown().contains("anti-windup"));
}

#[test]
fn the_anti_windup_case_returns_to_the_reference_slowly_but_surely() {
    let study = run_drive_study(&InProcessDriveLoop, DriveStudySettings::default()).unwrap();
    let tail = &study.anti_windup_tail;
    eprintln!("{tail:?}");
    // Monotone approach, and the linear loop has no such tail at the load time.
    assert!(tail.windows(2).all(|w| w[1].1.abs() < w[0].1.abs()));
    assert!(tail.last().unwrap().1.abs() < 0.2);
    let s = DriveStudySettings::default();
    assert!(report::drive_study::error_before_load(&study.linear, &s).abs() < 0.05);
}
