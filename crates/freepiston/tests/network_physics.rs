//! Physical checks of the network engine against analytic solutions.

use std::sync::Arc;

use freepiston::network::*;
use freepiston::solver::{run, SolverOptions, StepControl};
use freepiston_gas::{dry_air_mole_fractions, Medium, PerfectGas, SpeciesSet};

fn air_set() -> (SpeciesSet, Vec<f64>) {
    let set = SpeciesSet::builtin()
        .subset(&["N2", "O2", "AR", "CO2"])
        .unwrap();
    let y = set
        .mass_fractions_from_moles(&dry_air_mole_fractions())
        .unwrap();
    (set, y)
}

/// The bare spring–mass network: a body on a linear spring alone, with no chamber and so no
/// gas force on it (the preset's 5 g piston on its 1800 N/m spring, not the engine), oscillates
/// at `f = √(k/m)/2π`. The period is measured between successive turning points found by the
/// root finder; with rtol 1e-10 the event times are accurate to ~1e-10 relative, so 1e-7 leaves
/// margin. Energy is conserved to the tolerance.
#[test]
fn spring_mass_oscillates_at_its_natural_frequency() {
    let (set, _) = air_set();
    let mut net = Network::new(set);
    let (k, m) = (1800.0, 0.005);
    let b = net.add_body(Body::new("piston", m, 0.003, 0.0).unwrap());
    net.add_force("spring", b, LinearSpring::new("spring", k, 0.0).unwrap());
    net.observers.push(Observer::TurningPoint {
        name: "tp".into(),
        body: b,
    });
    net.finalize().unwrap();
    let f0 = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
    let opts = SolverOptions {
        t_end: 5.2 / f0,
        rtol: 1e-10,
        ..Default::default()
    };
    let out = run(&net, &opts).unwrap();
    assert!(out.failure.is_none());
    let tps: Vec<f64> = out
        .events
        .iter()
        .filter(|e| e.element == "tp")
        .map(|e| e.time)
        .collect();
    assert!(tps.len() >= 9, "{tps:?}");
    // turning points come every half period
    let period = 2.0 * (tps[tps.len() - 1] - tps[0]) / (tps.len() - 1) as f64;
    let f = 1.0 / period;
    assert!((f / f0 - 1.0).abs() < 1e-7, "f = {f} Hz, expected {f0} Hz");
    assert!((f0 - 95.49).abs() < 0.01, "models.md §11: 95.49 Hz");
    let (_, y) = out.last();
    let e0 = net.stored_energy(&out.states[0]).total();
    let e1 = net.stored_energy(y).total();
    assert!(((e1 - e0) / e0).abs() < 1e-7);
}

/// Two rigid chambers of a calorically perfect gas joined by an orifice end at equal pressure.
/// With constant `cv`, `Σ p V/(γ−1)` is the sensible internal energy and is conserved, so the
/// final pressure is `Σ p_i V_i / Σ V_i` whatever the temperatures (an exact result). The
/// integration is tight (rtol 1e-10), so 1e-7 relative is a safe bound; the pressures must agree
/// to 1e-6 once the flow has died out (the linearised flow decays exponentially).
#[test]
fn two_chambers_joined_by_an_orifice_end_at_equal_pressure() {
    let (set, y) = air_set();
    let gas: Arc<dyn Medium> = Arc::new(PerfectGas::new(set.clone(), 1.4, 287.0).unwrap());
    let mut net = Network::new(set);
    let (va, vb) = (1e-4, 3e-4);
    let a = net.add_chamber(
        Chamber::new(
            "a",
            gas.clone(),
            VolumeLaw::fixed(va),
            GasState {
                pressure: 4e5,
                temperature: 300.0,
                mass_fractions: y.clone(),
            },
        )
        .unwrap(),
    );
    let b = net.add_chamber(
        Chamber::new(
            "b",
            gas.clone(),
            VolumeLaw::fixed(vb),
            GasState {
                pressure: 1e5,
                temperature: 450.0,
                mass_fractions: y.clone(),
            },
        )
        .unwrap(),
    );
    net.add_flow(
        "orifice",
        a,
        b,
        IsentropicOrifice::new("orifice", 2e-6, 0.8).unwrap(),
    );
    net.finalize().unwrap();
    // under both step-size controllers: the result is the controller's business only to the
    // tolerance
    for step_control in [StepControl::Integral, StepControl::Pi] {
        let out = run(
            &net,
            &SolverOptions {
                t_end: 2.0,
                rtol: 1e-10,
                step_control,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(out.failure.is_none(), "{:?}", out.failure);
        let (t, yend) = out.last();
        net.eval(t, yend, out.modes.last().unwrap(), None).unwrap();
        let e = net.last_eval();
        let (pa, pb) = (e.chambers[0].pressure, e.chambers[1].pressure);
        let expected = (4e5 * va + 1e5 * vb) / (va + vb);
        assert!(((pa - pb) / pb).abs() < 1e-6, "pa = {pa}, pb = {pb}");
        assert!((pa / expected - 1.0).abs() < 1e-7, "{pa} vs {expected}");
        // mass and energy are conserved exactly by construction (linear invariants of RK)
        let (m0, _) = net.mass_account(&out.states[0]);
        let (m1, _) = net.mass_account(yend);
        assert!(((m1 - m0) / m0).abs() < 1e-13);
        let u0 = net.stored_energy(&out.states[0]).internal;
        let u1 = net.stored_energy(yend).internal;
        assert!(((u1 - u0) / u0).abs() < 1e-12);
    }
}

/// A network at rest (a sealed rigid chamber) has every derivative exactly zero, so every
/// error estimate is exactly zero. diffsol's PI controller turns two zero error norms into a
/// NaN factor and halves the step each time; the driver's static-state guard doubles it
/// instead. From h0 = 1e-8 s, doubling reaches a 1 s end time in about 27 steps; the bound of
/// 60 catches a controller that shrinks or stalls (without the guard the run used up its
/// 2 000 000 steps before t = 1e-5 s). A real case: `riofrio-barth-experiment-run`, whose
/// piston waits at rest for its first spark, stalled so when it was tried under PI control.
#[test]
fn a_network_at_rest_runs_to_its_end_time_under_pi_control() {
    let (set, y) = air_set();
    let gas: Arc<dyn Medium> = Arc::new(PerfectGas::new(set.clone(), 1.4, 287.0).unwrap());
    let mut net = Network::new(set);
    let state = GasState {
        pressure: 2e5,
        temperature: 300.0,
        mass_fractions: y,
    };
    net.add_chamber(Chamber::new("a", gas, VolumeLaw::fixed(1e-4), state).unwrap());
    net.finalize().unwrap();
    for step_control in [StepControl::Integral, StepControl::Pi] {
        let out = run(
            &net,
            &SolverOptions {
                t_end: 1.0,
                step_control,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(out.failure.is_none(), "{:?}", out.failure);
        let (t, yend) = out.last();
        assert_eq!(t, 1.0, "{step_control:?}");
        assert!(out.stats.steps < 60, "{step_control:?}: {:?}", out.stats);
        assert_eq!(yend, &out.states[0][..], "nothing may change");
    }
}

/// A sealed gas spring (piston on a chamber of perfect gas) conserves energy and returns to its
/// start: a check of the pressure force `F = p ∂V/∂x` against the first law `dU = −p dV`.
#[test]
fn sealed_gas_spring_conserves_energy() {
    let (set, y) = air_set();
    let gas: Arc<dyn Medium> = Arc::new(PerfectGas::new(set.clone(), 1.4, 287.0).unwrap());
    let mut net = Network::new(set);
    let body = net.add_body(Body::new("piston", 0.01, 0.0, 5.0).unwrap());
    let area = 5e-5;
    let atm = net.add_boundary(
        Boundary::new(
            "atm",
            gas.clone(),
            GasState {
                pressure: 1e5,
                temperature: 300.0,
                mass_fractions: y.clone(),
            },
            vec![(body, area)],
        )
        .unwrap(),
    );
    let _ = atm;
    net.add_chamber(
        Chamber::new(
            "spring",
            gas,
            VolumeLaw {
                v0: 1e-6,
                terms: vec![(body, -area)],
            },
            GasState {
                pressure: 1e5,
                temperature: 300.0,
                mass_fractions: y,
            },
        )
        .unwrap(),
    );
    net.finalize().unwrap();
    let out = run(
        &net,
        &SolverOptions {
            t_end: 0.02,
            rtol: 1e-10,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(out.failure.is_none());
    for y in &out.states {
        let e0 = net.stored_energy(&out.states[0]).total();
        let res = net.stored_energy(y).total() - e0 - net.boundary_energy(y).net_input();
        // the kinetic energy is 0.125 J; 1e-8 J is 1e-7 of it (rtol 1e-10 per step)
        assert!(res.abs() < 1e-8, "{res}");
    }
}

/// A piston driven into a gas cushion hard enough to heat it beyond the gas data fails with an
/// error that names the chamber and the time, and keeps the states computed before.
#[test]
fn a_non_physical_state_is_reported_with_element_and_time() {
    let (set, y) = air_set();
    let gas: Arc<dyn Medium> = Arc::new(freepiston_gas::IdealGasMixture::new(set.clone()));
    let mut net = Network::new(set);
    let body = net.add_body(Body::new("piston", 0.01, 0.0, 50.0).unwrap());
    let area = 1e-4;
    net.add_chamber(
        Chamber::new(
            "cushion",
            gas,
            VolumeLaw {
                v0: 1e-6,
                terms: vec![(body, -area)],
            },
            GasState {
                pressure: 1e5,
                temperature: 300.0,
                mass_fractions: y,
            },
        )
        .unwrap(),
    );
    net.finalize().unwrap();
    let out = run(
        &net,
        &SolverOptions {
            t_end: 0.01,
            ..Default::default()
        },
    )
    .unwrap();
    let err = out.failure.expect("the run must fail");
    let msg = err.to_string();
    assert!(msg.contains("cushion") && msg.contains("t = "), "{msg}");
    assert!(
        out.times.len() > 3,
        "the states before the failure are kept"
    );
    assert!(out.states.iter().all(|s| s.iter().all(|v| v.is_finite())));
}

fn propane_charge() -> (SpeciesSet, Vec<f64>, usize) {
    let set = SpeciesSet::builtin()
        .subset(&["N2", "O2", "AR", "CO2", "H2O", "C3H8"])
        .unwrap();
    let air = set
        .mass_fractions_from_moles(&dry_air_mole_fractions())
        .unwrap();
    let f = set.require("C3H8").unwrap();
    let afr = freepiston_gas::stoichiometric_air_fuel_ratio(&set, f, &air).unwrap();
    let mut y: Vec<f64> = air.iter().map(|a| a * afr / (1.0 + afr)).collect();
    y[f] += 1.0 / (1.0 + afr);
    (set, y, f)
}

fn spark(set: &SpeciesSet, fuel: usize, ignition: Ignition, duration: f64) -> WiebeCombustion {
    WiebeCombustion {
        name: "spark".into(),
        chamber: 0,
        fuel,
        oxygen: set.require("O2").unwrap(),
        coefficients: freepiston_gas::reaction_mass_coefficients(set, fuel).unwrap(),
        lhv: freepiston_gas::lower_heating_value(set, fuel).unwrap(),
        heat_release_adjust: 0.0,
        ignition,
        wiebe: Wiebe::new(duration, 6.908, 2.0).unwrap(),
    }
}

/// Constant-volume combustion in a rigid chamber ends at the gas model's constant-volume
/// adiabatic flame temperature: the Wiebe burn conserves U exactly and converts the species to
/// complete-combustion products. With a 1 ms burn, 0.1 % of the fuel (e^-6.908) is still
/// unburned at 1 ms but ~0 by 3 ms; the flame solver converges to 1e-10 K, so 0.01 K is safe.
#[test]
fn constant_volume_combustion_reaches_the_adiabatic_flame_temperature() {
    let (set, y, f) = propane_charge();
    let gas: Arc<dyn Medium> = Arc::new(freepiston_gas::IdealGasMixture::new(set.clone()));
    let flame = freepiston_gas::adiabatic_flame_temperature(
        gas.as_ref(),
        &y,
        298.15,
        2.3e5,
        freepiston_gas::Constraint::Volume,
    )
    .unwrap();
    for duration in [0.0, 1e-3] {
        let mut net = Network::new(set.clone());
        net.add_chamber(
            Chamber::new(
                "bomb",
                gas.clone(),
                VolumeLaw::fixed(6.4e-6),
                GasState {
                    pressure: 2.3e5,
                    temperature: 298.15,
                    mass_fractions: y.clone(),
                },
            )
            .unwrap(),
        );
        net.combustions
            .push(spark(&set, f, Ignition::SparkAt(1e-4), duration));
        net.finalize().unwrap();
        let out = run(
            &net,
            &SolverOptions {
                t_end: 5e-3,
                rtol: 1e-10,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(out.failure.is_none(), "{:?}", out.failure);
        let (t, yend) = out.last();
        net.eval(t, yend, out.modes.last().unwrap(), None).unwrap();
        let tf = net.last_eval().chambers[0].temperature;
        assert!(
            (tf - flame.temperature).abs() < 0.01,
            "{duration}: {tf} vs {}",
            flame.temperature
        );
        let ign = out.events.iter().find(|e| e.element == "spark").unwrap();
        assert!((ign.time - 1e-4).abs() < 1e-12);
    }
}

/// A spark can be an event of the motion: it fires when the piston passes a position. A heavy
/// piston coasting at 2 m/s passes 3 mm after 1.5 ms (the root finder locates it to ~1e-12 s).
#[test]
fn spark_fires_when_the_piston_passes_a_position() {
    let (set, y, f) = propane_charge();
    let gas: Arc<dyn Medium> = Arc::new(freepiston_gas::IdealGasMixture::new(set.clone()));
    let mut net = Network::new(set.clone());
    let b = net.add_body(Body::new("piston", 1e6, 0.0, 2.0).unwrap());
    net.add_chamber(
        Chamber::new(
            "c",
            gas,
            VolumeLaw {
                v0: 1e-5,
                terms: vec![(b, 1e-4)],
            },
            GasState {
                pressure: 1e5,
                temperature: 300.0,
                mass_fractions: y,
            },
        )
        .unwrap(),
    );
    net.combustions.push(spark(
        &set,
        f,
        Ignition::SparkAtPosition {
            body: b,
            position: 0.003,
        },
        0.0,
    ));
    net.finalize().unwrap();
    let out = run(
        &net,
        &SolverOptions {
            t_end: 3e-3,
            rtol: 1e-10,
            ..Default::default()
        },
    )
    .unwrap();
    let ign = out
        .events
        .iter()
        .find(|e| e.element == "spark")
        .expect("spark");
    assert!((ign.time - 1.5e-3).abs() < 1e-9, "{}", ign.time);
}

/// A body pressed onto a stop by a preloaded spring (a reed on its seat) bounces with
/// restitution 0.3: each rebound is ~0.09 of the last in height, so after a few bounces a whole
/// rebound fits inside one integration step. The root finder must still see every return to
/// the stop; a body that sinks through it (as it did when the stop's root function was exactly
/// zero after an impact, so that no sign change was seen) is a missed impact. The body may pass
/// the stop only by the event tolerance (1e-9 of a 0.2 mm drop here is generous).
#[test]
fn a_body_bouncing_on_a_stop_never_sinks_through_it() {
    let (set, _) = air_set();
    let mut net = Network::new(set);
    let b = net.add_body(Body::new("reed", 1e-4, 0.2e-3, 0.0).unwrap());
    net.add_force(
        "spring",
        b,
        LinearSpring::new("spring", 100.0, -1e-3).unwrap(),
    );
    net.stops
        .push(EndStop::new("seat", b, 0.0, StopSide::Lower, 0.3, 1e-3).unwrap());
    net.finalize().unwrap();
    let out = run(
        &net,
        &SolverOptions {
            t_end: 0.02,
            rtol: 1e-7,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let l = net.layout();
    let lowest = out
        .states
        .iter()
        .map(|y| y[l.body[b]])
        .fold(f64::INFINITY, f64::min);
    assert!(lowest > -1e-9 * 0.2e-3 - 1e-15, "sank to {lowest} m");
    let impacts = out.events.iter().filter(|e| e.element == "seat").count();
    assert!(impacts >= 3, "{impacts} impacts");
}

/// A run continued in segments that end on a driven piston's turning point (whole periods, as
/// the crank-driven engine's segments do) carries on from each end without a failure and
/// without losing or doubling the turning-point events. (The solver also ends a segment at an
/// event that falls on its end time, rather than restarting the integrator with nothing left
/// to step.)
#[test]
fn an_event_exactly_at_the_end_time_ends_the_segment_cleanly() {
    let (set, _) = air_set();
    let mut net = Network::new(set);
    let f = 250.0;
    let motion = Motion::Sinusoid {
        centre: 4e-3,
        amplitude: 3e-3,
        frequency: f,
        phase: std::f64::consts::PI,
    };
    let b = net.add_body(Body::driven("piston", 5e-3, motion).unwrap());
    net.observers.push(Observer::TurningPoint {
        name: "tp".into(),
        body: b,
    });
    net.finalize().unwrap();
    let mut opts = SolverOptions {
        t_end: 4.0 / f,
        rtol: 1e-8,
        ..Default::default()
    };
    let first = run(&net, &opts).unwrap();
    assert!(first.failure.is_none(), "{:?}", first.failure);
    let (t, y) = first.last();
    opts.t0 = t;
    opts.t_end = t + 1.0 / f;
    let start = (y.to_vec(), first.modes.last().cloned().unwrap());
    let next = freepiston::solver::run_from(&net, &opts, Some(start)).unwrap();
    assert!(next.failure.is_none(), "{:?}", next.failure);
    assert!((next.last().0 - 5.0 / f).abs() < 1e-12);
    // two turning points per period over the five periods
    let tps = first
        .events
        .iter()
        .chain(&next.events)
        .filter(|e| e.element == "tp")
        .count();
    assert!((9..=11).contains(&tps), "{tps}");
}

/// The short-circuit bookkeeping handles two scavenged exhausts, each with a transfer connector
/// of its own: a network that asks for more (two exhausts short-circuiting one transfer flow, or
/// a transfer connector that does not exist) is refused when it is finalised, by name, instead
/// of being integrated with a bypass silently dropped or panicking on the index.
#[test]
fn an_exhaust_must_short_circuit_a_transfer_flow_of_its_own() {
    let (set, y) = air_set();
    let gas: Arc<dyn Medium> = Arc::new(PerfectGas::new(set.clone(), 1.4, 287.0).unwrap());
    let build = |transfers: &[usize]| {
        let mut net = Network::new(set.clone());
        let state = GasState {
            pressure: 1e5,
            temperature: 300.0,
            mass_fractions: y.clone(),
        };
        let a = net.add_chamber(
            Chamber::new("a", gas.clone(), VolumeLaw::fixed(1e-4), state.clone()).unwrap(),
        );
        let b =
            net.add_chamber(Chamber::new("b", gas.clone(), VolumeLaw::fixed(1e-4), state).unwrap());
        let orifice = || IsentropicOrifice::new("o", 1e-6, 0.7).unwrap();
        net.add_flow("transfer", a, b, orifice());
        for (k, &tr) in transfers.iter().enumerate() {
            net.add_flow(format!("exhaust{k}"), b, a, orifice());
            let last = net.flows.len() - 1;
            net.flows[last].scavenging = Some(Scavenging {
                displacement: 0.5,
                short_circuit: 0.1,
                transfer: tr,
                fresh_composition: y.clone(),
            });
        }
        net.finalize()
    };
    assert!(build(&[0]).is_ok());
    for bad in [&[0, 0][..], &[7][..]] {
        let e = build(bad).unwrap_err().to_string();
        assert!(
            e.contains("scavenging.transfer") && e.contains("exhaust"),
            "{bad:?}: {e}"
        );
    }
}

/// The figures' points between recorded steps (`refine::refined`, a cubic Hermite interpolant
/// from each step's ends and derivatives) follow the spring–mass body's analytic motion
/// `x = x₀ cos ωt`. The interpolant's error on a step of length `h` is at most
/// `h⁴ω⁴x₀/384` (the fourth derivative of the position is `ω⁴x`), so each interior point is
/// held to that bound plus the integration's own error (rtol 1e-9 over a few periods: below
/// 1e-7 x₀); the straight line the records alone draw is off by up to `h²ω²x₀/8`, which the test
/// shows to be far larger (measured: 6.7e-11 m against 9.2e-7 m over 371 steps). The records
/// themselves are kept, in order.
#[test]
fn points_between_steps_follow_the_analytic_motion() {
    let (set, _) = air_set();
    let mut net = Network::new(set);
    let (k, m, x0) = (1800.0, 0.005, 0.003);
    let b = net.add_body(Body::new("piston", m, x0, 0.0).unwrap());
    net.add_force("spring", b, LinearSpring::new("spring", k, 0.0).unwrap());
    net.finalize().unwrap();
    let w = (k / m).sqrt();
    let opts = SolverOptions {
        t_end: 3.0 * 2.0 * std::f64::consts::PI / w,
        rtol: 1e-9,
        ..Default::default()
    };
    let out = run(&net, &opts).unwrap();
    let per_step = 8;
    let r = freepiston::refine::refined(&net, &out, per_step);
    assert_eq!(r.times.len(), (out.times.len() - 1) * per_step + 1);
    assert!(r.times.windows(2).all(|p| p[0] < p[1]));
    let o = net.layout().body[b];
    let mut worst_linear: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for i in 0..out.times.len() - 1 {
        let (t0, t1) = (out.times[i], out.times[i + 1]);
        let h = t1 - t0;
        let bound = h.powi(4) * w.powi(4) * x0 / 384.0 + 1e-7 * x0;
        for j in 1..per_step {
            let q = i * per_step + j;
            let t = r.times[q];
            let exact = x0 * (w * t).cos();
            let err = (r.states[q][o] - exact).abs();
            assert!(err <= bound, "t = {t}: error {err:e} m above {bound:e} m");
            worst = worst.max(err);
            let s = (t - t0) / h;
            let line = (1.0 - s) * out.states[i][o] + s * out.states[i + 1][o];
            worst_linear = worst_linear.max((line - exact).abs());
        }
        assert_eq!(r.states[(i + 1) * per_step], out.states[i + 1]);
    }
    assert!(
        worst < 1e-3 * worst_linear,
        "interpolated {worst:e} m against straight {worst_linear:e} m"
    );
}
