//! Axis ranges and tick label formatting (pure functions, no drawing).

/// Relative padding added on each side of the data range.
const PAD: f64 = 0.05;

/// A data range narrower than this, relative to its magnitude, is treated as
/// a constant and drawn flat in a ±5 % window: its ticks would need eight or
/// more significant digits, and in a simulation's results such a spread is
/// integration noise or round-off (a sweep's efficiency scattering by 1e-9
/// between cases), which an axis zoomed onto it would show as a trend.
pub(crate) const MIN_REL_SPAN: f64 = 1e-7;

/// Values smaller in magnitude than this are treated as zero when a range is
/// degenerate (keeps the arithmetic away from subnormal numbers).
const TINY: f64 = 1e-290;

/// The finite minimum and maximum of `values`, or `None` if there is none.
pub(crate) fn finite_min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A linear axis range: the data range `[min, max]` padded by 5 % of its span
/// on each side. A (numerically) constant range becomes `v ± 5 % |v|`, or
/// `[-1, 1]` around zero.
pub(crate) fn linear_range(min: f64, max: f64) -> (f64, f64) {
    let mag = min.abs().max(max.abs());
    let span = max - min;
    if span.is_finite() && span > MIN_REL_SPAN * mag && span > TINY {
        // 0.05 * max - 0.05 * min cannot overflow where max - min can.
        let pad = PAD * max - PAD * min;
        return ((min - pad).max(-f64::MAX), (max + pad).min(f64::MAX));
    }
    let centre = 0.5 * min + 0.5 * max;
    if centre.abs() < TINY {
        return ((-1.0f64).min(min), 1.0f64.max(max));
    }
    let d = PAD * centre.abs();
    // Near ±f64::MAX the window is shifted inwards rather than overflow.
    let (lo, hi) = ((centre - d).max(-f64::MAX), (centre + d).min(f64::MAX));
    (lo.min(min), hi.max(max))
}

/// A logarithmic axis range for positive data `[min, max]`: padded by 5 % of
/// the span in decades on each side (half a decade each side for a
/// constant).
pub(crate) fn log_range(min: f64, max: f64) -> (f64, f64) {
    let (lmin, lmax) = (min.log10(), max.log10());
    let span = lmax - lmin;
    let (a, b) = if span > 1e-9 {
        (lmin - PAD * span, lmax + PAD * span)
    } else {
        (lmin - 0.5, lmax + 0.5)
    };
    // Keep the range inside what f64 can represent, and around the data.
    let lo = 10f64.powf(a).max(f64::from_bits(1)).min(min);
    let hi = 10f64.powf(b).min(f64::MAX).max(max);
    (lo, hi)
}

/// Ticks of a linear axis `[lo, hi]`: the multiples of a 1-2-5 step (as
/// [`nice_step`] chooses it) inside the range, at most `max_points` of them.
/// Returns the ticks and the step.
pub(crate) fn linear_ticks(lo: f64, hi: f64, max_points: usize) -> (Vec<f64>, f64) {
    let step = nice_step(lo, hi, max_points);
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    let mut ticks = Vec::new();
    let mut i = first;
    while i <= last && ticks.len() < max_points.max(1) + 1 {
        ticks.push(i * step);
        i += 1.0;
    }
    (ticks, step)
}

/// Ticks of a logarithmic axis `[lo, hi]` (`0 < lo < hi`), at most
/// `max_points` of them: powers of ten when the range spans several decades
/// (thinned to every 2nd, 3rd, ... decade if needed), 1-2-5 or 1…9 multiples
/// of powers of ten on shorter ranges, and linear ticks on a range too
/// narrow to hold two such multiples.
pub(crate) fn log_ticks(lo: f64, hi: f64, max_points: usize) -> Vec<f64> {
    let max_points = max_points.max(2);
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |v: &f64| *v >= lo * (1.0 - 1e-12) && *v <= hi * (1.0 + 1e-12);
    let pick = |mults: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| mults.iter().map(move |m| m * 10f64.powi(k)))
            .filter(within)
            .collect()
    };
    let thin = |v: Vec<f64>| -> Vec<f64> {
        let stride = v.len().div_ceil(max_points).max(1);
        v.into_iter().step_by(stride).collect()
    };
    let decades = pick(&[1.0]);
    let one_two_five = pick(&[1.0, 2.0, 5.0]);
    if decades.len() >= 3 {
        // Every n-th decade, n dividing the exponents, so that 1 = 10^0 is
        // a tick whenever it is inside the range.
        let stride = decades.len().div_ceil(max_points).max(1) as i32;
        return decades
            .into_iter()
            .filter(|d| (d.log10().round() as i32).rem_euclid(stride) == 0)
            .collect();
    }
    let all = pick(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    // Within a decade or so the 1…9 multiples crowd below a power of ten and thin out above it
    // (4.5–17 mm gets 5, 6, …, 10 and nothing above): where they leave an end of the axis bare
    // over more than 30 % of its span, evenly spaced ticks label it better.
    let bare_end = |v: &[f64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) => {
            let span = (hi / lo).log10();
            (a / lo).log10().max((hi / b).log10()) > 0.3 * span
        }
        _ => true,
    };
    if all.len() >= 2 && all.len() <= max_points && !bare_end(&all) {
        return all;
    }
    if decades.len() < 2 && (hi / lo).log10() < 1.5 {
        let (lin, _) = linear_ticks(lo, hi, max_points);
        if lin.len() >= 2 && lin.iter().all(|t| *t > 0.0) && !bare_end(&lin) {
            return lin;
        }
    }
    if all.len() >= 2 && all.len() <= max_points {
        return all;
    }
    if one_two_five.len() >= 2 && one_two_five.len() <= max_points {
        return one_two_five;
    }
    if decades.len() >= 2 {
        return decades;
    }
    if all.len() >= 2 {
        return thin(all);
    }
    linear_ticks(lo, hi, max_points).0
}

/// A 1-2-5 tick spacing for a linear axis over `[lo, hi]` giving at most
/// `max_points` ticks: the same choice as plotters 0.3.7 makes (a copy of
/// the step selection of its `compute_f64_key_points`).
pub(crate) fn nice_step(lo: f64, hi: f64, max_points: usize) -> f64 {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !span.is_finite() || max_points == 0 {
        return 1.0;
    }
    fn rem_euclid(a: f64, b: f64) -> f64 {
        let ret = if b > 0.0 {
            a - (a / b).floor() * b
        } else {
            a - (a / b).ceil() * b
        };
        if (ret - b).abs() < f64::EPSILON {
            0.0
        } else {
            ret
        }
    }
    let mut scale = 10f64.powf(span.log10().floor());
    if 1 + (span / scale).floor() as usize > max_points {
        scale *= 10.0;
    }
    // plotters loops until the tick count exceeds `max_points`; the guard
    // only protects against pathological floating-point input.
    'outer: for _ in 0..64 {
        let old_scale = scale;
        for nxt in [2.0, 5.0, 10.0] {
            let mut new_left = lo - rem_euclid(lo, old_scale / nxt);
            if new_left < lo {
                new_left += old_scale / nxt;
            }
            let new_right = hi - rem_euclid(hi, old_scale / nxt);
            let npoints = 1.0 + ((new_right - new_left) / old_scale * nxt);
            if npoints.round() as usize > max_points {
                break 'outer;
            }
            scale = old_scale / nxt;
        }
        scale = old_scale / 10.0;
    }
    scale
}

/// How the tick labels of one axis are written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TickFormat {
    /// Fixed-point with the same number of decimals on every tick.
    Fixed {
        /// Decimals after the point.
        decimals: usize,
        /// Tick spacing (values closer to zero than a millionth of it are 0).
        step: f64,
    },
    /// Scientific (`1.5e-5`), trailing zeros of the mantissa trimmed.
    Sci {
        /// Largest number of mantissa decimals needed.
        decimals: usize,
        /// Tick spacing.
        step: f64,
    },
    /// Log axis: each tick on its own, up to 4 significant digits, scientific
    /// for very small or large values.
    Log,
    /// Log axis with powers of ten only, spanning very small or large
    /// values: every tick scientific (`1e-6`, `1e-3`, `1e0`).
    LogSci,
}

/// Magnitudes at or above this get scientific tick labels on a log axis.
const SCI_LARGE: f64 = 1e5;
/// Magnitudes at or above this get scientific tick labels on a linear axis, whose ticks share
/// one step: six-digit whole numbers (a speed axis to 100 000 rpm) read better in full.
const SCI_LARGE_LINEAR: f64 = 1e6;
/// Magnitudes below this (and non-zero) get scientific tick labels.
const SCI_SMALL: f64 = 1e-3;

impl TickFormat {
    /// The format for a linear axis `[lo, hi]` with ticks `step` apart:
    /// scientific if the largest magnitude on the axis is very small or
    /// large, else fixed-point, with as many digits as the step needs.
    pub(crate) fn linear(lo: f64, hi: f64, step: f64) -> Self {
        let step_exp = step.log10().floor() as i32;
        let mag = lo.abs().max(hi.abs());
        if mag >= SCI_LARGE_LINEAR || (mag < SCI_SMALL && mag > 0.0) {
            let mag_exp = mag.log10().floor() as i32;
            TickFormat::Sci {
                decimals: (mag_exp - step_exp).clamp(0, 15) as usize,
                step,
            }
        } else {
            TickFormat::Fixed {
                decimals: (-step_exp).clamp(0, 17) as usize,
                step,
            }
        }
    }

    /// Writes one tick value.
    pub(crate) fn format(&self, v: f64) -> String {
        if !v.is_finite() {
            return String::new();
        }
        match *self {
            TickFormat::Fixed { decimals, step } => {
                format!("{:.*}", decimals, snap_zero(v, step))
            }
            TickFormat::Sci { decimals, step } => {
                let v = snap_zero(v, step);
                if v == 0.0 {
                    "0".to_string()
                } else {
                    trim_mantissa(&format!("{:.*e}", decimals, v))
                }
            }
            TickFormat::Log => format_sig4(v),
            TickFormat::LogSci => trim_mantissa(&format!("{:.3e}", v)),
        }
    }

    /// The format for these log-axis ticks.
    pub(crate) fn log(ticks: &[f64]) -> Self {
        let decades_only = ticks.iter().all(|t| {
            let m = t / 10f64.powf(t.log10().round());
            (m - 1.0).abs() < 1e-9
        });
        let extreme = ticks
            .iter()
            .any(|t| !(SCI_SMALL..SCI_LARGE).contains(&t.abs()));
        if decades_only && extreme {
            TickFormat::LogSci
        } else {
            TickFormat::Log
        }
    }
}

/// `v`, or zero if it is a rounding residue next to a zero tick; never `-0`.
fn snap_zero(v: f64, step: f64) -> f64 {
    if v.abs() < step.abs() * 1e-6 {
        0.0
    } else {
        v + 0.0
    }
}

/// `1.500e-5` → `1.5e-5`, `2.000e3` → `2e3`.
fn trim_mantissa(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        _ => s.to_string(),
    }
}

/// Up to 4 significant digits; scientific below 1e-3 and from 1e5 on.
pub(crate) fn format_sig4(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if !(SCI_SMALL..SCI_LARGE).contains(&a) {
        return trim_mantissa(&format!("{:.3e}", v));
    }
    let exp = a.log10().floor() as i32;
    let decimals = (3 - exp).max(0) as usize;
    let s = format!("{:.*}", decimals, v);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_max_skips_non_finite() {
        let v = [f64::NAN, 3.0, f64::INFINITY, -1.0, f64::NEG_INFINITY];
        assert_eq!(finite_min_max(v), Some((-1.0, 3.0)));
        assert_eq!(finite_min_max([f64::NAN]), None);
        assert_eq!(finite_min_max([]), None);
    }

    #[test]
    fn a_spread_of_round_off_is_drawn_flat() {
        // 0.2448 scattering by 1e-9 relative: a ±5 % window around it, not a zoom onto it
        let (lo, hi) = linear_range(0.2448, 0.2448 * (1.0 + 1e-9));
        assert!(lo < 0.2448 * 0.96 && hi > 0.2448 * 1.04, "{lo} {hi}");
        // a spread of a part in a million is data: zoomed onto, padded by 5 % of itself
        let (lo, hi) = linear_range(0.2448, 0.2448 * (1.0 + 1e-6));
        assert!(hi - lo < 2e-6, "{lo} {hi}");
    }

    #[test]
    fn linear_range_pads_and_handles_degenerate() {
        let (lo, hi) = linear_range(0.0, 10.0);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
        assert_eq!(linear_range(0.0, 0.0), (-1.0, 1.0));
        let (lo, hi) = linear_range(2.0, 2.0);
        assert!((lo - 1.9).abs() < 1e-12 && (hi - 2.1).abs() < 1e-12);
        let (lo, hi) = linear_range(-5.0, -5.0);
        assert!(lo < -5.0 && hi > -5.0);
        let (lo, hi) = linear_range(-f64::MAX, f64::MAX);
        assert!(lo.is_finite() && hi.is_finite() && lo < hi);
        let (lo, hi) = linear_range(1.0, 1.0 + f64::EPSILON);
        assert!(lo < 1.0 && hi > 1.0);
        let (lo, hi) = linear_range(f64::MAX, f64::MAX);
        assert!(lo < f64::MAX && hi == f64::MAX);
        let (lo, hi) = linear_range(1e-310, 1e-310);
        assert_eq!((lo, hi), (-1.0, 1.0));
    }

    #[test]
    fn log_range_pads_in_decades() {
        let (lo, hi) = log_range(1.0, 100.0);
        assert!((lo.log10() + 0.1).abs() < 1e-12 && (hi.log10() - 2.1).abs() < 1e-12);
        let (lo, hi) = log_range(3.0, 3.0);
        assert!((hi / lo - 10.0).abs() < 1e-9);
        let (lo, hi) = log_range(5e-324, f64::MAX);
        assert!(lo == 5e-324 && hi == f64::MAX);
    }

    #[test]
    fn log_ticks_cover_every_kind_of_range() {
        let t = |a: f64, b: f64, n| {
            let (lo, hi) = log_range(a, b);
            let v = log_ticks(lo, hi, n);
            assert!(v.len() >= 2 && v.len() <= n, "{a}..{b}: {v:?}");
            assert!(v.iter().all(|x| *x >= lo && *x <= hi), "{a}..{b}: {v:?}");
            v
        };
        assert_eq!(
            t(1e-8, 1.0, 10),
            [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0]
        );
        assert_eq!(t(1e-8, 1.0, 5), [1e-8, 1e-6, 1e-4, 1e-2, 1.0]);
        assert_eq!(t(1e-8, 1.0, 3), [1e-6, 1e-3, 1.0]);
        assert_eq!(t(40.0, 60.0, 10), [40.0, 50.0, 60.0]);
        // 2e5, 3e5, 4e5 would leave 1.1e5–2e5, 43 % of the axis, bare
        assert_eq!(t(1.2e5, 3.9e5, 10), [1.5e5, 2e5, 2.5e5, 3e5, 3.5e5, 4e5]);
        assert_eq!(t(2.0, 80.0, 6), [2.0, 5.0, 10.0, 20.0, 50.0]);
        // across a power of ten within a decade (Tian Fig. 3's bores, 4.7–16.5 mm): evenly
        // spaced, so the part above 10 is labelled too
        let v = t(4.7, 16.5, 10);
        assert!(v.iter().filter(|x| **x > 10.5).count() >= 2, "{v:?}");
        t(50.1, 50.3, 6);
        t(7.0, 7.0, 4);
    }

    #[test]
    fn step_matches_plotters_style() {
        assert_eq!(nice_step(0.0, 10.0, 11), 1.0);
        assert_eq!(nice_step(0.0, 10.0, 6), 2.0);
        assert_eq!(nice_step(0.0, 1.0, 3), 0.5);
        assert!(nice_step(0.0, 1e-5, 10) > 0.0);
        let (ticks, step) = linear_ticks(-0.5, 10.5, 6);
        assert_eq!(step, 2.0);
        assert_eq!(ticks, [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
    }

    #[test]
    fn tick_formats() {
        let f = TickFormat::linear(-0.5, 10.5, 1.0);
        assert_eq!(f.format(2.0), "2");
        let f = TickFormat::linear(0.0, 1.0, 0.1);
        assert_eq!(f.format(0.5), "0.5");
        assert_eq!(f.format(-1e-17), "0.0");
        let f = TickFormat::linear(0.0, 3e-5, 5e-6);
        assert_eq!(f.format(1.5e-5), "1.5e-5");
        assert_eq!(f.format(1e-5), "1e-5");
        assert_eq!(f.format(1e-22), "0");
        let f = TickFormat::linear(0.0, 2e6, 5e5);
        assert_eq!(f.format(1.5e6), "1.5e6");
        // a speed axis to 100 000 rpm (padded past it) keeps whole numbers, not "1e4"
        let f = TickFormat::linear(250.0, 104750.0, 10000.0);
        assert_eq!(f.format(10000.0), "10000");
        assert_eq!(f.format(100000.0), "100000");
        assert_eq!(TickFormat::Log.format(1e-5), "1e-5");
        assert_eq!(TickFormat::Log.format(3.0000000000000004e-6), "3e-6");
        assert_eq!(TickFormat::Log.format(200.0), "200");
        assert_eq!(TickFormat::Log.format(0.0123456), "0.01235");
        assert_eq!(TickFormat::Log.format(12345.678), "12346");
        assert_eq!(format_sig4(1.0e5), "1e5");
        let f = TickFormat::log(&[1e-6, 1e-3, 1.0]);
        assert_eq!(f, TickFormat::LogSci);
        assert_eq!(f.format(1.0), "1e0");
        assert_eq!(f.format(1e-3), "1e-3");
        assert_eq!(TickFormat::log(&[1.0, 10.0, 100.0]), TickFormat::Log);
        assert_eq!(TickFormat::log(&[1e-4, 2e-4]), TickFormat::Log);
    }
}

/// An axis label typeset for print: the ASCII unit notation the tables and scenario files use
/// (`[W/cm^3]`, `[um]`, `[1/s^2]`) with superscripts and the micro sign inside its brackets
/// (`[W/cm³]`, `[µm]`, `[1/s²]`). Text outside brackets is left as it is (a legend's
/// `pV^1.4` is not a unit). The embedded DejaVu Sans has these glyphs.
pub(crate) fn typeset_label(label: &str) -> String {
    let mut out = String::with_capacity(label.len());
    let mut rest = label;
    while let Some(open) = rest.find('[') {
        let Some(close) = rest[open..].find(']').map(|c| open + c) else {
            break;
        };
        out.push_str(&rest[..=open]);
        out.push_str(&typeset_unit(&rest[open + 1..close]));
        out.push(']');
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    out
}

fn typeset_unit(unit: &str) -> String {
    let sup = |c: char| match c {
        '-' => Some('⁻'),
        '0' => Some('⁰'),
        '1' => Some('¹'),
        '2' => Some('²'),
        '3' => Some('³'),
        '4' => Some('⁴'),
        _ => None,
    };
    let mut out = String::new();
    let mut chars = unit.chars().peekable();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        // a micro prefix written as "u" on a unit ("um", "us", "uL")
        match word.as_str() {
            "um" | "us" | "uL" | "ug" | "uJ" | "uW" | "uPa" => {
                out.push('µ');
                out.push_str(&word[1..]);
            }
            _ => out.push_str(word),
        }
        word.clear();
    };
    while let Some(c) = chars.next() {
        if c == '^' {
            flush(&mut word, &mut out);
            let mut exp = String::new();
            while let Some(&d) = chars.peek() {
                match sup(d) {
                    Some(s) if d != '-' || exp.is_empty() => {
                        exp.push(s);
                        chars.next();
                    }
                    _ => break,
                }
            }
            if exp.is_empty() || exp == "⁻" {
                out.push('^');
                out.push_str(&exp.replace('⁻', "-"));
            } else {
                out.push_str(&exp);
            }
        } else if c.is_ascii_alphabetic() {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

#[cfg(test)]
mod typeset_tests {
    use super::typeset_label;

    #[test]
    fn units_in_brackets_get_superscripts_and_the_micro_sign() {
        assert_eq!(
            typeset_label("power density [W/cm^3]"),
            "power density [W/cm³]"
        );
        assert_eq!(typeset_label("gap [um]"), "gap [µm]");
        assert_eq!(typeset_label("time [us]"), "time [µs]");
        assert_eq!(typeset_label("rate [1/s^-1]"), "rate [1/s⁻¹]");
        assert_eq!(
            typeset_label("area [mm^2] and [m^2]"),
            "area [mm²] and [m²]"
        );
        // outside brackets, and words that are not micro units, stay as they are
        assert_eq!(typeset_label("adiabat pV^1.4"), "adiabat pV^1.4");
        assert_eq!(typeset_label("count [-]"), "count [-]");
        assert_eq!(
            typeset_label("pressure [kPa] (log)"),
            "pressure [kPa] (log)"
        );
        assert_eq!(typeset_label("speed [rpm]"), "speed [rpm]");
        assert_eq!(typeset_label("odd [x^]"), "odd [x^]");
        assert_eq!(typeset_label("open [mm"), "open [mm");
    }
}
