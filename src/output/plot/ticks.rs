//! Axis ticks at round values and their labels.
//!
//! A linear axis ticks at multiples of 1, 2 or 5 × 10ⁿ. A logarithmic axis is
//! drawn in `log10` of the data: it ticks at powers of ten (every decade, or
//! every second or fifth one on a wide axis), at 1, 2 and 5 × 10ⁿ when it spans
//! about a decade, and at round linear values when it spans less. The caller
//! asks for at most `max` ticks and retries with fewer when labels collide.

/// Tick positions in axis coordinates (`log10` of the value on a log axis)
/// between `lo` and `hi`, at most about `max` of them, with their labels.
pub fn ticks(lo: f64, hi: f64, log: bool, max: usize) -> Vec<(f64, String)> {
    let max = max.max(2);
    if !log {
        return linear(lo, hi, max)
            .into_iter()
            .map(|(v, step)| (v, decimal(v, step)))
            .collect();
    }
    let decades = hi - lo;
    if decades >= 2.0 || (decades >= 1.0 && max < 4) {
        let every = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
            .into_iter()
            .find(|e| decades / e <= max as f64)
            .unwrap_or(100.0);
        let first = (lo / every).ceil() as i64;
        let last = (hi / every).floor() as i64;
        return (first..=last)
            .map(|i| {
                let p = i as f64 * every;
                (p, power(p.round() as i32, 1))
            })
            .collect();
    }
    let within = |v: f64| v >= lo - 1e-9 && v <= hi + 1e-9;
    let mut out = Vec::new();
    for n in (lo.floor() as i32 - 1)..=(hi.ceil() as i32) {
        for m in [1, 2, 5] {
            let v = (m as f64).log10() + n as f64;
            if within(v) {
                out.push((v, power(n, m)));
            }
        }
    }
    if out.len() >= 3 && out.len() <= max {
        return out;
    }
    if out.len() > max {
        return out
            .into_iter()
            .filter(|(v, _)| (v - v.round()).abs() < 1e-9)
            .collect();
    }
    // Less than about a decade: round values of the data, placed on the log axis.
    let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
    linear(a, b, max.min(6))
        .into_iter()
        .filter(|(v, _)| *v > 0.0)
        .map(|(v, step)| (v.log10(), decimal_or_power(v, step)))
        .collect()
}

/// Multiples of a 1-2-5 step in `[lo, hi]`, at most `max`, each with the step.
fn linear(lo: f64, hi: f64, max: usize) -> Vec<(f64, f64)> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater)
        || !lo.is_finite()
        || !hi.is_finite()
    {
        return vec![(lo, 1.0)];
    }
    let raw = (hi - lo) / max as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| (hi - lo) / s <= max as f64)
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            (if v.abs() < step * 1e-9 { 0.0 } else { v }, step)
        })
        .collect()
}

/// `v` with as many decimals as `step` needs; an exponent form outside
/// `[1e-3, 1e5)`.
pub fn decimal(v: f64, step: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        return format!("{v:.1e}");
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

fn decimal_or_power(v: f64, step: f64) -> String {
    if v.abs() < 1e-3 || v.abs() >= 1e5 {
        let n = v.log10().floor() as i32;
        let m = (v / 10f64.powi(n)).round() as i32;
        power(n, m)
    } else {
        decimal(v, step)
    }
}

/// `m × 10ⁿ`: a plain decimal between 0.001 and 10⁴, else with a superscript
/// exponent.
pub fn power(n: i32, m: i32) -> String {
    if (-3..=4).contains(&n) {
        let v = m as f64 * 10f64.powi(n);
        return decimal(v, 10f64.powi(n));
    }
    let exp: String = n
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    if m == 1 {
        format!("10{exp}")
    } else {
        format!("{m}×10{exp}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(t: &[(f64, String)]) -> Vec<&str> {
        t.iter().map(|(_, l)| l.as_str()).collect()
    }

    #[test]
    fn log_axes_tick_at_round_values() {
        // The axis of the issue: 3.98e-3 and 6.31e-3 are no longer ticks.
        let t = ticks((2.5e-3f64).log10(), (1.2e-2f64).log10(), true, 8);
        assert_eq!(labels(&t), ["0.004", "0.006", "0.008", "0.010", "0.012"]);
        let t = ticks(-7.2, 0.3, true, 8);
        assert_eq!(
            labels(&t),
            ["10⁻⁷", "10⁻⁶", "10⁻⁵", "10⁻⁴", "0.001", "0.01", "0.1", "1"]
        );
        let t = ticks(-1.1, 0.4, true, 8);
        assert_eq!(labels(&t), ["0.1", "0.2", "0.5", "1", "2"]);
        let t = ticks(-1.1, 0.4, true, 3);
        assert_eq!(labels(&t), ["0.1", "1"]);
        let t = ticks(-12.0, 0.0, true, 5);
        assert_eq!(labels(&t), ["10⁻¹⁰", "10⁻⁵", "1"]);
        assert_eq!(power(-5, 2), "2×10⁻⁵");
    }

    #[test]
    fn linear_axes_tick_at_one_two_five() {
        assert_eq!(
            labels(&ticks(0.0, 1.0, false, 6)),
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        );
        assert_eq!(
            labels(&ticks(1.0, 11.0, false, 8)),
            ["2", "4", "6", "8", "10"]
        );
        assert_eq!(decimal(0.25, 0.05), "0.25");
    }
}
