//! Cost of one ITAE evaluation and of one tuning (the two inner-loop operations of the sweep).

use criterion::{criterion_group, criterion_main, Criterion};
use estimation::response::ItaeEngine;
use estimation::tune::tune_simplified;
use fopid::Plant;

fn bench(c: &mut Criterion) {
    let engine = ItaeEngine::paper_default();
    let plant = Plant::PMSM;
    let params = tune_simplified(&plant, 40.0, 55.0, 9.968).expect("C1 tunes");
    c.bench_function("itae_default_engine", |b| {
        b.iter(|| engine.itae(std::hint::black_box(&params), &plant))
    });
    c.bench_function("tune_simplified", |b| {
        b.iter(|| tune_simplified(&plant, 40.0, 55.0, std::hint::black_box(9.968)))
    });
    c.bench_function("stability_count", |b| {
        b.iter(|| {
            estimation::response::closed_loop_unstable_poles(std::hint::black_box(&params), &plant)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
