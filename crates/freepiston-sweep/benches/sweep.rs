//! Sweep throughput (cases per second) at 1 and 2 worker threads, and the speed-up.
//! Run with `cargo bench -p freepiston-sweep`. Each case is a full `riofrio-barth` shot
//! (build the scenario text, validate, simulate, collect the metrics), as `freepiston sweep`
//! runs it, without the journal. The runs at 1 and 2 threads are interleaved and the best of
//! ten is reported, the least disturbed by other work on the machine. On Linux the process CPU time per case is printed
//! too: equal CPU time per case at 1 and 2 threads means the threads do not slow each other
//! down, so the wall-clock speed-up is what free cores allow (the load average at the start
//! says how busy the machine was).

use std::time::Instant;

use freepiston_sweep::{generate, parse_vary, run_cases, Base, Sampling};

/// User + system CPU time of this process [s], from /proc (Linux); `None` elsewhere.
fn cpu_time() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the parenthesised command name; utime and stime are the 12th and 13th
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

fn main() {
    let base = Base::preset("riofrio-barth").expect("preset");
    let mut vars = vec![parse_vary("piston.mass=200g..300g:48", true).expect("vary")];
    base.check(&mut vars).expect("check");
    let cases = generate(&vars, &Sampling::Grid).expect("cases");
    let reps = 10;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut threads = vec![1];
    while *threads.last().unwrap_or(&1) * 2 <= cores.max(2) {
        threads.push(threads.last().unwrap_or(&1) * 2);
    }
    let run = |n: usize| -> (f64, Option<f64>) {
        let cpu0 = cpu_time();
        let t = Instant::now();
        run_cases(&base, &vars, &cases, Some(n), |r| {
            std::hint::black_box(r);
            Ok(())
        })
        .expect("run");
        let wall = t.elapsed().as_secs_f64();
        (wall, cpu0.zip(cpu_time()).map(|(a, b)| b - a))
    };
    run(1); // warm-up
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    // interleaved, so that a disturbance hits every thread count alike; best of `reps`
    let mut best = vec![(f64::INFINITY, None::<f64>); threads.len()];
    for _ in 0..reps {
        for (k, &n) in threads.iter().enumerate() {
            let (wall, cpu) = run(n);
            if wall < best[k].0 {
                best[k] = (wall, cpu);
            }
        }
    }
    println!(
        "sweep throughput, riofrio-barth shots, {} cases, best of {reps} interleaved runs ({cores} cores, load average {load} at the start):",
        cases.len()
    );
    let n = cases.len() as f64;
    let cpu_text = |c: Option<f64>| {
        c.map_or(String::new(), |c| {
            format!(", CPU {:.2} ms per case", c / n * 1e3)
        })
    };
    let one = n / best[0].0;
    for (k, &t) in threads.iter().enumerate() {
        let r = n / best[k].0;
        if t == 1 {
            println!(
                "  1 thread : {r:7.1} cases/s ({:.2} ms per case{})",
                1e3 / r,
                cpu_text(best[k].1)
            );
        } else {
            println!(
                "  {t} threads: {r:7.1} cases/s, speed-up {:.2}x over 1 thread{}",
                r / one,
                cpu_text(best[k].1)
            );
        }
    }
}
