//! Speed of the HCCI engine: one `tian2009` run from its start to the converged limit cycle,
//! reported by criterion as time per run and, below, as engine cycles per wall-clock second
//! (the figure of merit; goal ≥ 3000 cycles/s on one core). Run with
//! `cargo bench -p freepiston --bench tian2009`.

use criterion::{criterion_group, criterion_main, Criterion};
use freepiston::hcci::simulate;
use freepiston::scenario::presets;
use freepiston::Scenario;

fn tian2009(c: &mut Criterion) {
    let Scenario::Hcci(s) = presets::load("tian2009").expect("preset") else {
        panic!("tian2009 is an HCCI scenario");
    };
    let probe = simulate(&s).expect("run");
    let cycles = probe.cycles.len();
    let steps = probe.steps;
    let mut g = c.benchmark_group("tian2009");
    g.sample_size(10);
    g.bench_function("start to limit cycle", |b| {
        b.iter(|| std::hint::black_box(simulate(&s).expect("run").cycles.len()))
    });
    g.finish();
    let t0 = std::time::Instant::now();
    let n = 5;
    for _ in 0..n {
        std::hint::black_box(simulate(&s).expect("run"));
    }
    let per_run = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "tian2009: {cycles} cycles, {steps} steps ({:.0} steps/cycle) in {:.1} ms per run = {:.0} engine cycles per second (goal 3000)",
        steps as f64 / cycles as f64,
        per_run * 1e3,
        cycles as f64 / per_run
    );
}

criterion_group!(benches, tian2009);
criterion_main!(benches);
