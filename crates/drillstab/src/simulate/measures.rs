//! The measures engineers read off a run.
//!
//! The nonlinear measures are taken over the settled window when the run settled on a cycle
//! (the matching cycles of [`super::settle`]), otherwise over the second half of the run.
//! A stick-slip period is reported only for a torsional event: mean spacing of stick starts
//! of at least a tenth of the torsional period 2π; faster switching is counted but called
//! switching (`stick_slip_note`), not a stick-slip cycle.

use super::{EventKind, Regime, Trajectory};
use serde::Serialize;
use std::f64::consts::PI;

/// Shortest stick-slip period reported, as a fraction of the torsional period 2π.
pub const MIN_STICK_SLIP_PERIOD: f64 = 0.1;

/// Measures of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measures {
    /// Exponent of the envelope while the motion is small (max(|u|, Ψ|φ|) < 1e-3); `None` if
    /// it never is or too few peaks were seen.
    pub growth_rate: Option<f64>,
    /// Angular frequency of that motion (π / mean spacing of the envelope peaks).
    pub dominant_frequency: Option<f64>,
    /// Stick-slip severity (max − min)/(2·mean) of the bit speed; `None` when the bit did not
    /// turn forward on average over the window (mean speed ≤ 0, e.g. stuck throughout a
    /// stall), where the ratio is undefined.
    pub ssi: Option<f64>,
    /// The other convention, (max − min)/mean (`None` as `ssi`).
    pub ssi_peak_to_peak: Option<f64>,
    /// Fraction of time with the bit stopped (over the window).
    pub stick_fraction: f64,
    /// Mean time between stick starts over the window, if there were two or more and they
    /// are at least a tenth of the torsional period apart.
    pub stick_slip_period: Option<f64>,
    /// Why `stick_slip_period` is absent although the bit stuck, if it is.
    pub stick_slip_note: Option<String>,
    /// Fraction of time off bottom (over the window).
    pub off_bottom_fraction: f64,
    /// Peak bit speed over mean bit speed (`None` as `ssi`).
    pub peak_speed_ratio: Option<f64>,
    /// Lowest bit speed over Ω (negative: it turned backwards off bottom).
    pub min_bit_speed: Option<f64>,
    /// Peak-to-peak axial motion in units of d₀.
    pub axial_peak_to_peak: Option<f64>,
    /// Mean rate of penetration over the steady one.
    pub mean_rop_ratio: Option<f64>,
    /// Mean torque on bit T/T_c0.
    pub mean_torque: Option<f64>,
    /// Peak-to-peak torque on bit (what a surface sub sees of the severity), T/T_c0.
    pub torque_peak_to_peak: Option<f64>,
    /// Mean weight on bit W/W_c0.
    pub mean_weight: Option<f64>,
    /// Number of stick events (whole run).
    pub stick_events: usize,
    /// Number of lift-off events (whole run).
    pub lift_off_events: usize,
    /// Whether the run settled (on a cycle or to the steady state).
    pub settled: bool,
    /// When it was recognised as settled.
    pub settle_time: Option<f64>,
    /// Period of the settled cycle.
    pub cycle_period: Option<f64>,
    /// Start of the window the nonlinear measures are taken over.
    pub window_start: f64,
}

/// Compute the measures of `run` with Ψ (to put φ in depth-of-cut units) and the steady
/// axial advance NΩ/(2π).
pub fn measures(run: &Trajectory, psi: f64, advance: f64) -> Measures {
    let s = &run.samples;
    let small_end = s
        .iter()
        .position(|x| x.u.abs().max(psi * x.phi.abs()) >= 1e-3)
        .unwrap_or(s.len());
    let (growth_rate, dominant_frequency) = envelope_fit(run, psi, (small_end * 2) / 5, small_end);
    let t_end = s.last().map_or(0.0, |x| x.t);
    // on a settled cycle: a whole number of periods from the first matching return
    let (window_start, window_end) = match run.settled {
        Some(st) if !st.steady => {
            let period = st.period.unwrap_or(f64::INFINITY);
            let cycles = ((t_end - st.window_start) / period + 1e-9).floor().max(1.0);
            (st.window_start, st.window_start + cycles * period + 1e-9)
        }
        _ => (s.get(s.len() / 2).map_or(0.0, |x| x.t), t_end),
    };
    let tail: Vec<&super::Sample> = s
        .iter()
        .filter(|x| x.t >= window_start && x.t <= window_end)
        .collect();
    let stat = |f: &dyn Fn(&super::Sample) -> f64| -> Option<(f64, f64, f64)> {
        if tail.is_empty() {
            return None;
        }
        let v: Vec<f64> = tail.iter().map(|x| f(x)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        Some((lo, hi, mean))
    };
    let speed = stat(&|x| x.bit_speed);
    // the ratios to the mean speed, where the bit turned forward on average
    let turning = speed.filter(|&(_, _, m)| m > 0.0);
    let frac = |r: Regime| {
        if tail.is_empty() {
            0.0
        } else {
            tail.iter().filter(|x| x.regime == r).count() as f64 / tail.len() as f64
        }
    };
    let starts: Vec<f64> = run
        .events
        .iter()
        .filter(|e| {
            e.kind == EventKind::StickStart && e.time >= window_start && e.time <= window_end
        })
        .map(|e| e.time)
        .collect();
    let mean_spacing = (starts.len() >= 2)
        .then(|| (starts[starts.len() - 1] - starts[0]) / (starts.len() - 1) as f64);
    let (stick_slip_period, stick_slip_note) = match mean_spacing {
        Some(p) if p >= MIN_STICK_SLIP_PERIOD * 2.0 * PI => (Some(p), None),
        Some(p) => (
            None,
            Some(format!(
                "stick starts {p:.3e} apart on average: switching faster than a tenth of the torsional period, not a stick-slip cycle"
            )),
        ),
        None if !starts.is_empty() => (
            None,
            Some("fewer than two stick starts in the window".to_string()),
        ),
        None => (None, None),
    };
    let settled_cycle = run.settled.filter(|st| !st.steady);
    Measures {
        growth_rate,
        dominant_frequency,
        ssi: turning.map(|(lo, hi, m)| (hi - lo) / (2.0 * m)),
        ssi_peak_to_peak: turning.map(|(lo, hi, m)| (hi - lo) / m),
        stick_fraction: frac(Regime::Stuck),
        stick_slip_period,
        stick_slip_note,
        off_bottom_fraction: frac(Regime::OffBottom),
        peak_speed_ratio: turning.map(|(_, hi, m)| hi / m),
        min_bit_speed: speed.map(|(lo, _, _)| lo),
        axial_peak_to_peak: stat(&|x| x.u).map(|(lo, hi, _)| hi - lo),
        mean_rop_ratio: stat(&|x| 1.0 + x.du / advance).map(|(_, _, m)| m),
        mean_torque: stat(&|x| x.torque).map(|(_, _, m)| m),
        torque_peak_to_peak: stat(&|x| x.torque).map(|(lo, hi, _)| hi - lo),
        mean_weight: stat(&|x| x.weight).map(|(_, _, m)| m),
        stick_events: run
            .events
            .iter()
            .filter(|e| e.kind == EventKind::StickStart)
            .count(),
        lift_off_events: run
            .events
            .iter()
            .filter(|e| e.kind == EventKind::LiftOff)
            .count(),
        settled: run.settled.is_some(),
        settle_time: run.settled.map(|st| st.time),
        cycle_period: settled_cycle.and_then(|st| st.period),
        window_start,
    }
}

/// Least-squares slope of ln|c| at the local maxima of |c| over samples [from, to), c the
/// larger of u and Ψφ there; and π over the mean peak spacing.
fn envelope_fit(run: &Trajectory, psi: f64, from: usize, to: usize) -> (Option<f64>, Option<f64>) {
    let s = &run.samples;
    if to <= from + 3 {
        return (None, None);
    }
    let max_u = s[from..to].iter().map(|x| x.u.abs()).fold(0.0, f64::max);
    let max_p = s[from..to]
        .iter()
        .map(|x| psi * x.phi.abs())
        .fold(0.0, f64::max);
    let c = |k: usize| {
        if max_u >= max_p {
            s[k].u.abs()
        } else {
            psi * s[k].phi.abs()
        }
    };
    // keep the part where the component is within 10⁻³ of its largest value: the dominant
    // mode, neither swamped by the start-up of the others nor by rounding
    let top = (from..to).map(c).fold(0.0, f64::max);
    let (from, to) = match (
        (from..to).position(|k| c(k) >= 1e-3 * top),
        (from..to).rposition(|k| c(k) >= 1e-3 * top),
    ) {
        (Some(a), Some(b)) if b > a + 3 => (from + a, from + b + 1),
        _ => return (None, None),
    };
    let peaks: Vec<(f64, f64)> = (from + 1..to - 1)
        .filter(|&k| c(k) > c(k - 1) && c(k) >= c(k + 1) && c(k) > 0.0)
        .map(|k| {
            // parabolic refinement of the peak
            let (a, b, d) = (c(k - 1), c(k), c(k + 1));
            let denom = a - 2.0 * b + d;
            let off = if denom != 0.0 {
                0.5 * (a - d) / denom
            } else {
                0.0
            };
            let dt = s[k + 1].t - s[k].t;
            (s[k].t + off * dt, (b - 0.25 * (a - d) * off).ln())
        })
        .collect();
    if peaks.len() < 4 {
        return (None, None);
    }
    let n = peaks.len() as f64;
    let (mt, ml) = (
        peaks.iter().map(|p| p.0).sum::<f64>() / n,
        peaks.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = peaks.iter().map(|p| (p.0 - mt) * (p.1 - ml)).sum();
    let var: f64 = peaks.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let spacing = (peaks.last().unwrap().0 - peaks[0].0) / (n - 1.0);
    (Some(cov / var), Some(PI / spacing))
}
