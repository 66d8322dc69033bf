//! `fopid fit`: the estimation model of a (eqs. 21–23) fitted to a sweep CSV.

use std::path::PathBuf;

use clap::Args;
use estimation::model;
use estimation::sweep;

/// Fit a = A(τ1,τ2)·e^{B(τ1,τ2)·ωc} (eq. 21, on the mean optimal a over φm per ωc),
/// A = M e^{P τ2/τ1} + N e^{Q τ2/τ1} (eq. 22) and B = cubic polynomial in (τ2, τ1) with terms
/// p00 p10 p01 p20 p11 p02 p30 p21 p12 (eq. 23; p10 multiplies τ2). Prints R² of each stage and
/// the worst relative error of the final model against the sweep; writes the coefficients and
/// the fitted ranges as JSON.
#[derive(Args)]
pub struct FitArgs {
    /// Sweep CSV written by `fopid sweep`
    sweep: PathBuf,
    /// Output model JSON
    #[arg(long, default_value = "estimation_model.json")]
    out: PathBuf,
}

pub fn run(args: FitArgs) -> anyhow::Result<()> {
    let records = sweep::read_csv(&args.sweep)?;
    let fitted = model::fit(&records)?;
    fitted.save(&args.out)?;
    let s = &fitted.stats;
    println!(
        "fitted on {} design points ({} skipped: no optimum)",
        s.points_used, s.points_skipped
    );
    println!(
        "eq. 21  a = A e^(B wc):          R² pooled {:.5}, worst plant {:.5}",
        s.r2_stage1_pooled, s.r2_stage1_worst_plant
    );
    println!(
        "eq. 22  A = M e^(P x) + N e^(Q x): R² {:.5}  (M={:.6e}, P={:.6e}, N={:.6e}, Q={:.6e})",
        s.r2_stage2, fitted.m, fitted.p, fitted.n, fitted.q
    );
    println!("eq. 23  B cubic in (tau2, tau1):  R² {:.5}", s.r2_stage3);
    println!(
        "final model vs mean a over pm: R² {:.5}, worst relative error {:.2} %",
        s.r2_final_mean,
        100.0 * s.worst_rel_error_mean
    );
    println!(
        "final model vs every a_opt:    worst relative error {:.2} %",
        100.0 * s.worst_rel_error_points
    );
    println!("model -> {}", args.out.display());
    Ok(())
}
