//! The report's drive section from the co-simulated FMUs (systems/pmsm_drive_loop.ssd) equals
//! the in-process loop, and its conclusion holds there too.

use crate::fmus;

use report::drive_study::{
    run_drive_study, CosimDriveLoop, DriveStudySettings, InProcessDriveLoop,
};

#[test]
fn cosimulated_drive_study_equals_the_in_process_one() {
    if !fmus::fmus_ready() {
        return;
    }
    let settings = DriveStudySettings::default();
    let system = fmus::workspace_root().join("systems/pmsm_drive_loop.ssd");
    let cosim = run_drive_study(&CosimDriveLoop { system }, settings).unwrap();
    let local = run_drive_study(&InProcessDriveLoop, settings).unwrap();
    for (a, b) in [
        (&cosim.linear, &local.linear),
        (&cosim.anti_windup, &local.anti_windup),
        (&cosim.drive_only, &local.drive_only),
        (&cosim.voltage_limited, &local.voltage_limited),
    ] {
        assert_eq!(a.trace.t.len(), b.trace.t.len(), "{}", a.label);
        let worst = a
            .trace
            .speed
            .iter()
            .zip(&b.trace.speed)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-9 * settings.reference_rpm,
            "{}: {worst:e} rpm",
            a.label
        );
        let worst_iq = a
            .trace
            .iq
            .iter()
            .zip(&b.trace.iq)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            worst_iq <= 1e-9 * settings.iq_max,
            "{}: {worst_iq:e} A",
            a.label
        );
        let worst_uq = a
            .trace
            .uq
            .iter()
            .zip(&b.trace.uq)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            worst_uq <= 1e-9 * settings.uq_max,
            "{}: {worst_uq:e} V",
            a.label
        );
    }
    assert!(cosim.voltage_limited.peak_uq <= settings.uq_max * (1.0 + 1e-12));
    assert!(cosim.anti_windup.step.settling_time < cosim.drive_only.step.settling_time);
}
