//! Criterion benchmarks on a recorded pick-and-place run of HRPCable (6 s,
//! 600 control periods): the whole replay through the generated and the
//! reference controller, and the 600 QPs through each solver. Per-call
//! figures with percentiles come from `cdpr bench`; these give criterion's
//! statistics and change detection. `cargo bench -p cdpr-bench`.

use cdpr_bench::{generated, record};
use cdpr_reference::controller::Controller;
use cdpr_reference::qp::active_set::solve;
use cdpr_reference::qp::clarabel::ClarabelSolver;
use cdpr_reference::qp::BoxQpSolver;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn benches(c: &mut Criterion) {
    let robot = cdpr_codegen::check_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/hrpcable.yaml"
    ))
    .unwrap()
    .robot;
    let recording = record(&robot, 6.0);
    let prepared = generated(&robot.name).unwrap().prepare(&recording);
    let qps: Vec<_> = recording
        .steps
        .iter()
        .filter_map(|s| s.qp.clone())
        .collect();

    let mut steps = c.benchmark_group("step");
    steps.throughput(Throughput::Elements(recording.steps.len() as u64));
    steps.bench_function("generated", |b| b.iter(|| prepared.replay()));
    steps.bench_function("reference", |b| {
        b.iter(|| {
            let mut controller = Controller::new(robot.clone());
            for s in &recording.steps {
                std::hint::black_box(controller.step(&s.measurements, &s.reference));
            }
        })
    });
    steps.finish();

    let mut qp = c.benchmark_group("qp");
    qp.throughput(Throughput::Elements(qps.len() as u64));
    qp.bench_function("generated", |b| b.iter(|| prepared.solve_all()));
    qp.bench_function("reference", |b| {
        b.iter(|| {
            for (q, warm) in &qps {
                std::hint::black_box(solve(q, Some(warm), robot.mpc.qp_max_iterations));
            }
        })
    });
    qp.sample_size(10);
    qp.bench_function("clarabel", |b| {
        b.iter(|| {
            for (q, _) in &qps {
                let _ = std::hint::black_box(ClarabelSolver.solve_box_qp(q, None));
            }
        })
    });
    qp.finish();
}

criterion_group!(controller, benches);
criterion_main!(controller);
