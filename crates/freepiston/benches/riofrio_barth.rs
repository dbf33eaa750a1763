//! Wall-clock time of one `riofrio-barth` shot (build, integrate, metrics), and of the
//! prototype shot. Run with `cargo bench -p freepiston`.

use criterion::{criterion_group, criterion_main, Criterion};
use freepiston::fpc::simulate;
use freepiston::scenario::presets;
use freepiston::Scenario;

fn shots(c: &mut Criterion) {
    for name in ["riofrio-barth", "riofrio-barth-experiment"] {
        let Scenario::Fpc(s) = presets::load(name).expect("preset") else {
            panic!("{name} is a free-piston-compressor preset")
        };
        c.bench_function(&format!("{name} shot"), |b| {
            b.iter(|| {
                let run = simulate(&s).expect("run");
                assert!(run.failure.is_none());
                std::hint::black_box(run.shots[0].eta_sys)
            })
        });
    }
}

criterion_group!(benches, shots);
criterion_main!(benches);
