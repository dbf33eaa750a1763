//! `--constraint` bounds are checked against the unit of their metric: a unit of the wrong
//! kind, an unknown unit, or a unit on a metric whose unit is not known is refused, naming
//! the constraint, the unit given and the unit expected.

use freepiston_sweep::optimize::parse_constraint;
use freepiston_sweep::SweepError;

/// The error of `text`, which must be a unit error: its key, unit, `given` and message.
fn unit_error(text: &str) -> (String, String, String, String) {
    let e = parse_constraint(text).expect_err(text);
    let msg = e.to_string();
    match e {
        SweepError::ConstraintUnit {
            key, unit, given, ..
        } => (key, unit, given, msg),
        other => panic!("{text}: expected a unit error, got {other:?}"),
    }
}

#[test]
fn a_unit_of_the_wrong_kind_is_refused() {
    let (key, unit, given, msg) = unit_error("peak_piston_speed<=8 kg");
    assert_eq!((key.as_str(), unit.as_str()), ("peak_piston_speed", "kg"));
    assert!(given.contains("mass"), "{given}");
    assert!(
        msg.contains("peak_piston_speed<=8 kg") && msg.contains("m/s") && msg.contains("velocity"),
        "{msg}"
    );
    // a pressure for an efficiency, a length for a frequency
    let (_, unit, _, msg) = unit_error("eta_sys >= 3 kPa");
    assert_eq!(unit, "kPa");
    assert!(msg.contains("dimensionless"), "{msg}");
    let (_, _, _, msg) = unit_error("frequency_hz>=280 mm");
    assert!(msg.contains("Hz") && msg.contains("length"), "{msg}");
}

#[test]
fn an_unknown_unit_is_refused_with_the_expected_one() {
    let (_, unit, given, msg) = unit_error("peak_piston_speed<=8 furlongs");
    assert_eq!(unit, "furlongs");
    assert!(given.contains("not a unit"), "{given}");
    assert!(msg.contains("m/s"), "{msg}");
}

#[test]
fn a_unit_on_a_metric_of_unknown_unit_is_refused() {
    let (key, _, _, msg) = unit_error("no_such_metric<=8 kg");
    assert_eq!(key, "no_such_metric");
    assert!(msg.contains("plain number"), "{msg}");
    // without a unit the bound is taken as SI (and the key is checked when the runs start)
    assert_eq!(parse_constraint("no_such_metric<=8").unwrap().bound, 8.0);
}

#[test]
fn right_units_convert_to_si() {
    let b = |t: &str| parse_constraint(t).unwrap().bound;
    assert_eq!(b("peak_piston_speed<=8 m/s"), 8.0);
    assert!((b("peak_piston_speed<=36 km/h") - 10.0).abs() < 1e-12);
    assert_eq!(b("peak_piston_speed<=8"), 8.0);
    assert!((b("eta_sys>=15 %") - 0.15).abs() < 1e-15);
    assert!((b("frequency_hz>=18000 rpm") - 300.0).abs() < 1e-9);
    assert_eq!(b("energy_stored>=2.5 kJ"), 2500.0);
    assert!((b("x_tdc>=0.1 mm") - 1e-4).abs() < 1e-18);
    assert_eq!(b("air_power.tian>=1 kW"), 1000.0);
    assert!((b("delivered_mass>=30 mg") - 3e-5).abs() < 1e-18);
}

/// An efficiency's bare bound above 1 (`eta_sys>=15`, meant as 15 %) is refused with the
/// reading it would get and the two ways to write it, before any run; 0.15 and 15 % pass.
#[test]
fn a_bare_efficiency_bound_above_one_is_refused_with_the_percent_reading() {
    let e = parse_constraint("eta_sys>=15").unwrap_err().to_string();
    assert!(
        e.contains("efficiency") && e.contains("1500 %") && e.contains("'15 %' or 0.15"),
        "{e}"
    );
    let e = parse_constraint("overall_efficiency.tian>=6")
        .unwrap_err()
        .to_string();
    assert!(e.contains("600 %"), "{e}");
    assert!(parse_constraint("eta_sys>=0.15").is_ok());
    assert!(parse_constraint("eta_sys>=15 %").is_ok());
    // not an efficiency: a ratio above 1 is a plain bound
    assert!(parse_constraint("compression_ratio_actual>=30").is_ok());
}
