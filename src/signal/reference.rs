//! The shaft angle of a signal from its reference: a speed profile, an angle or a mesh phase.

use super::{sample_interval, SignalError};
use crate::series::Series;

/// What fixes the shaft angle of a signal: a speed profile, an angle series or a mesh phase series.
#[derive(Clone, Copy, Debug)]
pub enum Reference<'a> {
    /// Shaft speed (rad/s) over time (s); integrated (trapezoid) to the shaft angle.
    Speed(&'a Series),
    /// Shaft angle (rad, cumulative) over time (s).
    Angle(&'a Series),
    /// Mesh phase (mesh cycles, wrapped to [0, 1) or cumulative) over time (s) of a gear with `teeth` teeth.
    MeshPhase {
        /// Mesh phase series (cycles).
        phase: &'a Series,
        /// Number of teeth of the gear whose shaft is the reference (1).
        teeth: f64,
    },
}

impl Reference<'_> {
    fn series(&self) -> &Series {
        match self {
            Reference::Speed(s) | Reference::Angle(s) => s,
            Reference::MeshPhase { phase, .. } => phase,
        }
    }
}

/// Linear interpolation of `y(x)` at `t` for increasing `x`, moving the cursor `k` forward (amortised O(1) for increasing `t`).
pub(crate) fn lerp_at(x: &[f64], y: &[f64], t: f64, k: &mut usize) -> f64 {
    let n = x.len();
    if n == 1 {
        return y[0];
    }
    while *k + 2 < n && x[*k + 1] <= t {
        *k += 1;
    }
    let (x0, x1) = (x[*k], x[*k + 1]);
    let u = (t - x0) / (x1 - x0);
    y[*k] + u * (y[*k + 1] - y[*k])
}

/// Shaft angle (rad, increasing from 0) at every sample time of `signal`, from `reference`.
///
/// A speed profile is interpolated linearly to the sample times and integrated with the
/// trapezoid rule (exact for a constant-acceleration run-up); an angle or phase series is
/// interpolated linearly (a wrapped phase is unwrapped first: a drop of more than half a cycle
/// starts a new cycle). A negative rotation is mirrored so the angle increases. The reference
/// must cover the signal's span to within one signal step.
pub fn shaft_angle(signal: &Series, reference: Reference<'_>) -> Result<Vec<f64>, SignalError> {
    let dt = sample_interval(signal, 2)?;
    let r = reference.series();
    if r.len() < 2 {
        return Err(SignalError::TooShort {
            name: r.name.clone(),
            len: r.len(),
            min: 2,
        });
    }
    for (index, &value) in r.y.iter().chain(r.x.iter()).enumerate() {
        if !value.is_finite() {
            return Err(SignalError::NonFinite {
                name: r.name.clone(),
                index: index % r.len(),
                value,
            });
        }
    }
    for i in 1..r.len() {
        if r.x[i] <= r.x[i - 1] {
            return Err(SignalError::NotIncreasing {
                name: r.name.clone(),
                index: i,
                x: r.x[i],
                previous: r.x[i - 1],
            });
        }
    }
    let t = &signal.x;
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let (r0, r1) = (r.x[0], r.x[r.len() - 1]);
    if r0 > t0 + dt || r1 < t1 - dt {
        return Err(SignalError::ReferenceSpan {
            name: r.name.clone(),
            signal: signal.name.clone(),
            from: r0,
            to: r1,
            signal_from: t0,
            signal_to: t1,
        });
    }
    let mut k = 0;
    let mut angle: Vec<f64> = match reference {
        Reference::Speed(s) => {
            let mut prev = lerp_at(&s.x, &s.y, t0, &mut k);
            let mut acc = 0.0;
            let mut out = Vec::with_capacity(t.len());
            out.push(0.0);
            for i in 1..t.len() {
                let w = lerp_at(&s.x, &s.y, t[i], &mut k);
                acc += 0.5 * (prev + w) * (t[i] - t[i - 1]);
                out.push(acc);
                prev = w;
            }
            out
        }
        Reference::Angle(s) => t
            .iter()
            .map(|&ti| lerp_at(&s.x, &s.y, ti, &mut k))
            .collect(),
        Reference::MeshPhase { phase, teeth } => {
            if !(teeth.is_finite() && teeth >= 1.0) {
                return Err(SignalError::OutOfRange {
                    what: "mesh phase reference",
                    parameter: "teeth",
                    value: teeth,
                    range: "1 or more".into(),
                });
            }
            let mut unwrapped = Vec::with_capacity(phase.len());
            let mut offset = 0.0;
            let mut prev = phase.y[0];
            for &p in phase.y.iter() {
                if p - prev < -0.5 {
                    offset += 1.0;
                } else if p - prev > 0.5 {
                    offset -= 1.0;
                }
                prev = p;
                unwrapped.push((p + offset) * 2.0 * std::f64::consts::PI / teeth);
            }
            t.iter()
                .map(|&ti| lerp_at(&phase.x, &unwrapped, ti, &mut k))
                .collect()
        }
    };
    let start = angle[0];
    let sign = if angle[angle.len() - 1] < start {
        -1.0
    } else {
        1.0
    };
    for a in angle.iter_mut() {
        *a = sign * (*a - start);
    }
    for i in 1..angle.len() {
        if angle[i] <= angle[i - 1] {
            return Err(SignalError::NotMonotonic {
                name: r.name.clone(),
                time: t[i],
            });
        }
    }
    Ok(angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shaft_angle_of_a_constant_acceleration_runup_is_exact() {
        // Trapezoid integration of a linear speed is exact; interpolation of it too.
        let t: Vec<f64> = (0..1001).map(|i| i as f64 * 1e-3).collect();
        let (w0, a) = (100.0, 50.0);
        let speed = crate::signal::synth::linear_speed(t.clone(), w0, a);
        let sig = Series::time("x", "m", t.clone(), vec![0.0; t.len()]).unwrap();
        let th = shaft_angle(&sig, Reference::Speed(&speed)).unwrap();
        for (ti, thi) in t.iter().zip(&th) {
            assert!((thi - (w0 * ti + 0.5 * a * ti * ti)).abs() < 1e-9);
        }
        // The same from a wrapped mesh phase of a 20-tooth gear: φ = 20·θ/2π mod 1.
        let phase = Series::time(
            "phase",
            "",
            t.clone(),
            th.iter()
                .map(|th| (20.0 * th / (2.0 * std::f64::consts::PI)).fract())
                .collect(),
        )
        .unwrap();
        let th2 = shaft_angle(
            &sig,
            Reference::MeshPhase {
                phase: &phase,
                teeth: 20.0,
            },
        )
        .unwrap();
        for (a, b) in th.iter().zip(&th2) {
            assert!((a - b).abs() < 1e-9);
        }
    }
}
