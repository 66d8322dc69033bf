//! Cost of one ITAE evaluation and of one tuning and of the core's tuning and stability count (the inner-loop operations of the sweep).

use criterion::{criterion_group, criterion_main, Criterion};
use estimation::response::ItaeEngine;
use fopid::tuning::{tune_fopid, Spec};
use fopid::Plant;

fn bench(c: &mut Criterion) {
    let engine = ItaeEngine::paper_default();
    let plant = Plant::PMSM;
    let spec = Spec {
        wc: 40.0,
        pm_deg: 55.0,
    };
    let params = tune_fopid(&plant, spec, 9.968).expect("C1 tunes").params;
    c.bench_function("itae_default_engine", |b| {
        b.iter(|| engine.itae(std::hint::black_box(&params), &plant))
    });
    c.bench_function("tune_fopid", |b| {
        b.iter(|| tune_fopid(&plant, spec, std::hint::black_box(9.968)))
    });
    c.bench_function("stability_count", |b| {
        b.iter(|| estimation::response::closed_loop_unstable(std::hint::black_box(&params), &plant))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
