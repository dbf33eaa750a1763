//! Speed of the HCCI engine: one `tian2009` run from its start to the converged limit cycle,
//! reported by criterion as time per run and, below, as engine cycles per wall-clock second
//! (the figure of merit; goal ≥ 3000 cycles/s on one core). Run with
//! `cargo bench -p freepiston --bench tian2009`.

use criterion::{criterion_group, criterion_main, Criterion};
use freepiston::hcci::simulate;
use freepiston::scenario::presets;
use freepiston::Scenario;

/// Engine cycles per second of one scenario (the fastest of several runs: this machine's timing
/// noise only ever adds time), printed with the machine-independent work per cycle.
fn throughput(label: &str, s: &freepiston::scenario::HcciScenario) {
    let probe = simulate(s).expect("run");
    let cycles = probe.cycles.len();
    let per_run = (0..7)
        .map(|_| {
            let t0 = std::time::Instant::now();
            std::hint::black_box(simulate(s).expect("run"));
            t0.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let per_cycle = |n: usize| n as f64 / cycles as f64;
    println!(
        "{label}: {cycles} cycles, {:.0} steps/cycle ({:.0} rejected), {:.0} RHS evaluations/cycle ({:.2} us each with the solver's share), {:.1} ms per run = {:.0} engine cycles per second (goal 3000)",
        per_cycle(probe.steps),
        per_cycle(probe.rejected_steps),
        per_cycle(probe.rhs_evaluations),
        per_run / probe.rhs_evaluations as f64 * 1e6,
        per_run * 1e3,
        cycles as f64 / per_run
    );
}

fn tian2009(c: &mut Criterion) {
    let Scenario::Hcci(s) = presets::load("tian2009").expect("preset") else {
        panic!("tian2009 is an HCCI scenario");
    };
    let mut g = c.benchmark_group("tian2009");
    g.sample_size(10);
    g.bench_function("start to limit cycle", |b| {
        b.iter(|| std::hint::black_box(simulate(&s).expect("run").cycles.len()))
    });
    // The right-hand side alone, over the states of one converged cycle as the integrator
    // visited them (the per-evaluation cost without the integrator's share).
    let run = simulate(&s).expect("run");
    let net = run.model.network().expect("network");
    let last = run.cycles.last().expect("a cycle");
    let o = &run.output;
    let visits: Vec<usize> = (0..o.times.len())
        .filter(|&i| o.times[i] >= last.t_start && o.times[i] < last.t_end)
        .collect();
    let mut dy = vec![0.0; o.states[0].len()];
    g.bench_function(
        format!("rhs over one cycle ({} states)", visits.len()),
        |b| {
            b.iter(|| {
                for &i in &visits {
                    net.rhs(o.times[i], &o.states[i], &o.modes[i], &mut dy);
                }
                std::hint::black_box(dy[0])
            })
        },
    );
    g.finish();
    throughput("tian2009", &s);
    // the same engine on the plain port laws (the open ports' microsecond pressure equalisation
    // integrated as it is; docs/performance.md compares the two)
    let mut plain = s.clone();
    plain.simulation.port_relaxation_time = freepiston::scenario::quantity::Q::new(0.0);
    throughput("tian2009, port_relaxation_time 0 (plain port laws)", &plain);
}

criterion_group!(benches, tian2009);
criterion_main!(benches);
