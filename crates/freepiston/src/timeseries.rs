//! Named time-series columns of a run: derived quantities first, then every state, each with
//! its SI unit in the header (`chamber.combustion.pressure [Pa]`).

use crate::network::{Network, Node};
use crate::solver::RunOutput;

/// Column-major table of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    /// Header names with units.
    pub names: Vec<String>,
    /// One vector per column, all of the same length.
    pub data: Vec<Vec<f64>>,
}

impl Columns {
    /// The column whose name starts with `prefix` followed by a space (the unit).
    pub fn get(&self, prefix: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| {
                n == prefix || n.strip_prefix(prefix).is_some_and(|r| r.starts_with(" ["))
            })
            .map(|i| self.data[i].as_slice())
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.first().map_or(0, |c| c.len())
    }
}

fn unit_of_state(name: &str) -> &'static str {
    if name.contains(".mass.")
        || name.ends_with(".fuel_burned")
        || name.ends_with(".mass")
        || name.ends_with(".fresh_mass")
    {
        "kg"
    } else if name.ends_with(".ignition_integral") {
        "mol/m^3"
    } else if name.ends_with(".position") {
        "m"
    } else if name.ends_with(".velocity") {
        "m/s"
    } else {
        "J"
    }
}

/// Build the columns of a run (derived quantities are re-evaluated at every recorded state).
pub fn columns(net: &Network, out: &RunOutput) -> Columns {
    let mut names = vec!["time [s]".to_string()];
    for c in &net.chambers {
        for (q, u) in [
            ("pressure", "Pa"),
            ("temperature", "K"),
            ("volume", "m^3"),
            ("mass", "kg"),
            ("gamma", "-"),
        ] {
            names.push(format!("chamber.{}.{q} [{u}]", c.name));
        }
    }
    for b in &net.bodies {
        names.push(format!("body.{}.position [m]", b.name));
        names.push(format!("body.{}.velocity [m/s]", b.name));
        names.push(format!("body.{}.acceleration [m/s^2]", b.name));
        names.push(format!("body.{}.net_force [N]", b.name));
    }
    for f in &net.flows {
        names.push(format!("flow.{}.mass_flow [kg/s]", f.name));
    }
    for c in &net.combustions {
        names.push(format!("combustion.{}.burn_rate [kg/s]", c.name));
    }
    names.push("energy.kinetic [J]".into());
    names.push("energy.balance_residual [J]".into());
    for s in net.state_names() {
        let u = unit_of_state(&s);
        names.push(format!("state.{s} [{u}]"));
    }
    let mut data = vec![Vec::with_capacity(out.times.len()); names.len()];
    // The balance is taken from the first recorded state, whose accumulated boundary input is
    // subtracted too: a record may start late in a run (the HCCI engine keeps its last cycles),
    // while the accumulators count from the run's start.
    let y0 = &out.states[0];
    let e0 = net.stored_energy(y0).total() - net.boundary_energy(y0).net_input();
    for (i, y) in out.states.iter().enumerate() {
        let t = out.times[i];
        let mut row = Vec::with_capacity(names.len());
        row.push(t);
        let ok = net.eval(t, y, &out.modes[i], None).is_ok();
        let e = net.last_eval();
        let nan = f64::NAN;
        for (k, _) in net.chambers.iter().enumerate() {
            let c = &e.chambers[k];
            if ok {
                row.extend([
                    c.pressure,
                    c.temperature,
                    c.volume,
                    c.mass,
                    c.props.cp / c.props.cv,
                ]);
            } else {
                row.extend([nan; 5]);
            }
        }
        for (b, body) in net.bodies.iter().enumerate() {
            let latched = out.modes[i].latched.get(b).copied().flatten().is_some();
            let f = if ok { e.force[b] } else { nan };
            let a = if latched { 0.0 } else { f / body.mass };
            row.extend([e.x[b], e.v[b], a, f]);
        }
        for f in 0..net.flows.len() {
            row.push(if ok { e.mass_flow[f] } else { nan });
        }
        for k in 0..net.combustions.len() {
            row.push(if ok { e.burn_rate[k] } else { nan });
        }
        drop(e);
        let parts = net.stored_energy(y);
        row.push(parts.kinetic);
        row.push(parts.total() - e0 - net.boundary_energy(y).net_input());
        row.extend_from_slice(y);
        for (c, v) in data.iter_mut().zip(row) {
            c.push(v);
        }
    }
    let _ = Node::Chamber(0);
    Columns { names, data }
}
