//! The sweep's costs: one ITAE evaluation (the lane loop over 48 nodes × 400 times, with the
//! plant table cached as in the sweep), building that table, the core's tuning and stability
//! count (the rest of one loss evaluation), one whole loss evaluation, and the 304-point
//! sub-grid of one plant (τ1 = 100, τ2 = 6800: every ωc and φm of the paper's grid) on the
//! default thread pool. `cargo bench -p estimation`.

use criterion::{criterion_group, criterion_main, Criterion};
use estimation::response::{ItaeEngine, Kernel};
use estimation::search::{loss, SearchConfig};
use estimation::sweep::{self, Grid, Shard, SweepConfig};
use fopid::tuning::{tune_fopid, Spec};
use fopid::Plant;

fn evaluation(c: &mut Criterion) {
    let engine = ItaeEngine::paper_default();
    let plant = Plant::PMSM;
    let spec = Spec {
        wc: 40.0,
        pm_deg: 55.0,
    };
    let params = tune_fopid(&plant, spec, 9.968).expect("C1 tunes").params;
    c.bench_function("itae_one_evaluation", |b| {
        b.iter(|| engine.itae(std::hint::black_box(&params), &plant))
    });
    let baseline = engine.clone().with_kernel(Kernel::Baseline);
    c.bench_function("itae_one_evaluation_sse2_kernel", |b| {
        b.iter(|| baseline.itae(std::hint::black_box(&params), &plant))
    });
    c.bench_function("itae_scalar_core_talbot", |b| {
        let contour = engine.contour();
        let mut e = vec![0.0; contour.times().len()];
        b.iter(|| contour.step_error(std::hint::black_box(&params), &plant, &mut e))
    });
    let other = Plant {
        tau1: 100.0,
        ..plant
    };
    c.bench_function("plant_table_build", |b| {
        // Alternating plants defeats the per-thread cache: every call builds a table.
        let mut flip = false;
        b.iter(|| {
            flip = !flip;
            engine.plant_table(if flip { &plant } else { &other })
        })
    });
    c.bench_function("tune_fopid", |b| {
        b.iter(|| tune_fopid(&plant, spec, std::hint::black_box(9.968)))
    });
    c.bench_function("stability_count", |b| {
        b.iter(|| estimation::response::closed_loop_unstable(std::hint::black_box(&params), &plant))
    });
    c.bench_function("loss_one_evaluation", |b| {
        b.iter(|| loss(&engine, &plant, 40.0, 55.0, std::hint::black_box(9.968)))
    });
}

fn sub_grid(c: &mut Criterion) {
    let mut grid = Grid::paper();
    grid.tau1 = vec![100.0];
    grid.tau2 = vec![6800.0];
    let config = SweepConfig {
        grid,
        k: 47979.257,
        search: SearchConfig::default(),
        shard: Shard::ALL,
        threads: None,
        progress: false,
    };
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("sub_grid_304_points", |b| {
        b.iter(|| sweep::run(&config).expect("sweep runs"))
    });
    group.finish();
}

criterion_group!(benches, evaluation, sub_grid);
criterion_main!(benches);
