//! Sweep throughput (cases per second) at 1 and 2 worker threads, and the speed-up.
//! Run with `cargo bench -p freepiston-sweep`. Each case is a full `riofrio-barth` shot
//! (build the scenario text, validate, simulate, collect the metrics), as `freepiston sweep`
//! runs it, without the journal. The best of several repetitions is reported, which is
//! the least disturbed by other work on the machine.

use std::time::Instant;

use freepiston_sweep::{generate, parse_vary, run_cases, Base, Sampling};

fn main() {
    let base = Base::preset("riofrio-barth").expect("preset");
    let mut vars = vec![parse_vary("piston.mass=200g..300g:48", true).expect("vary")];
    base.check(&mut vars).expect("check");
    let cases = generate(&vars, &Sampling::Grid).expect("cases");
    let reps = 5;
    let measure = |threads: usize| -> f64 {
        let mut best = f64::INFINITY;
        for _ in 0..reps {
            let t = Instant::now();
            run_cases(&base, &vars, &cases, Some(threads), |r| {
                std::hint::black_box(r);
                Ok(())
            })
            .expect("run");
            best = best.min(t.elapsed().as_secs_f64());
        }
        cases.len() as f64 / best
    };
    measure(1); // warm-up
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let one = measure(1);
    println!(
        "sweep throughput, riofrio-barth shots, {} cases, best of {reps}:",
        cases.len()
    );
    println!(
        "  1 thread : {one:7.1} cases/s ({:.2} ms per case)",
        1e3 / one
    );
    let mut n = 2;
    while n <= cores.max(2) {
        let r = measure(n);
        println!(
            "  {n} threads: {r:7.1} cases/s, speed-up {:.2}x over 1 thread ({cores} cores available)",
            r / one
        );
        n *= 2;
    }
}
