//! Prints ITAE(a) and the tuned λ(a) of one design point on a log grid of a over [0.001, 500],
//! to inspect the basins of the loss (README, "The two basins"):
//! `cargo run --release -p estimation --example landscape -- TAU1 TAU2 WC PM [A...]` (with
//! values of a after the design point, only those are printed).

use estimation::response::ItaeEngine;
use estimation::search::{loss, Loss};
use fopid::Plant;

fn main() -> Result<(), String> {
    let usage = "usage: landscape TAU1 TAU2 WC PM [A...] (numbers > 0)";
    let args = std::env::args()
        .skip(1)
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| format!("{s:?} is not a number; {usage}"))
        })
        .collect::<Result<Vec<f64>, String>>()?;
    let [tau1, tau2, wc, pm, ref given @ ..] = args[..] else {
        return Err(usage.into());
    };
    if !args.iter().all(|v| v.is_finite() && *v > 0.0) {
        return Err(usage.into());
    }
    let plant = Plant {
        k: 47979.257,
        tau1,
        tau2,
    };
    let engine = ItaeEngine::paper_default();
    let n = 81;
    let (lo, hi) = (0.001f64.ln(), 500f64.ln());
    let grid: Vec<f64> = (0..n)
        .map(|i| (lo + (hi - lo) * i as f64 / (n - 1) as f64).exp())
        .collect();
    for &a in if given.is_empty() { &grid[..] } else { given } {
        match loss(&engine, &plant, wc, pm, a) {
            Loss::Value(j, p) => println!("a {a:10.4}  itae {j:.6e}  lambda {:.4}", p.lambda),
            other => println!("a {a:10.4}  {other:?}"),
        }
    }
    Ok(())
}
