//! Closed-loop communication steps per second, measured in one run:
//! (a) the Rust master (`cosim`, Gauss–Seidel) stepping FopidController.fmu and PmsmPlant.fmu,
//! (c) the same sampled loop in process without FMI (`fopid::sim::closed_loop`).
//! Both: controller C1 (Oustaloup, core defaults), Ts = h = 1e-4 s, 1 s = 10 000 steps per
//! iteration, unit reference step. (The FMPy loop (b) is measured by the Python suite.)
//!
//! Run: `cargo run --release -p tools -- pack && cargo bench -p cosim --bench closed_loop`.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fopid::sim::{closed_loop, Scenario};
use fopid::{Approximation, ControllerConfig, FopidParams, Plant};

const STEPS: u64 = 10_000;

fn c1() -> FopidParams {
    FopidParams {
        kp: 8.032,
        ki: 13.207,
        kd: 0.0076,
        lambda: 0.983,
        mu: 0.983,
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop_1s_at_1e-4");
    group.throughput(Throughput::Elements(STEPS));
    group.sample_size(30);

    let ssd = Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems/pmsm_speed_loop.ssd");
    match cosim::System::load(&ssd) {
        Ok(mut system) => {
            let options = cosim::SimulationOptions {
                stop: Some(1.0),
                step: Some(1e-4),
                parameters: vec![cosim::Assignment::real("controller", "reference", 1.0)],
                record: Some(vec![cosim::VariableName::new("plant", "speed")]),
                ..Default::default()
            };
            group.bench_function("a_rust_master_on_fmus", |b| {
                b.iter(|| cosim::simulate(&mut system, &options).expect("co-simulation"))
            });
        }
        Err(e) => eprintln!("skipping (a): {e} (run `fopid pack` first)"),
    }

    let config = ControllerConfig {
        params: c1(),
        ts: 1e-4,
        approximation: Approximation::default(),
        limits: None,
    };
    let scenario = Scenario {
        reference: 1.0,
        load_step: None,
        stop_time: 1.0,
    };
    group.bench_function("c_in_process_no_fmi", |b| {
        b.iter(|| closed_loop(config, Plant::PMSM, scenario).expect("closed loop"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
