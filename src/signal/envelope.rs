//! Per-cycle envelopes: max, min, mean and RMS of a signal over each mesh cycle or shaft revolution.
//!
//! The shaft angle θ(t) comes from the reference ([`super::shaft_angle`], starting at 0 at the
//! first sample). With c cycles per revolution (1 for revolutions, z for the mesh cycles of a
//! z-tooth gear) sample i belongs to cycle ⌊θᵢ·c/2π⌋ (a sample within 1e-9 of a cycle of a
//! boundary counts for the later cycle, so roundoff in θ does not move samples); a trailing
//! partial cycle is dropped. Statistics are over the samples of a cycle: max and min are sampled
//! peaks (a sine sampled M times per cycle reads its peak within 1 − cos(π/M)), mean and RMS are
//! sample means (exact for an integer number of samples per cycle). Each cycle is placed at the
//! mean speed over it, (2π/c)/duration, and at the time of its mid-angle. Over a whole cycle the
//! statistics do not depend on where the cycle starts, so the start angle is immaterial.

use super::{sample_interval, shaft_angle, Reference, SignalError};
use crate::series::Series;
use crate::solve::run::Stats;
use std::f64::consts::PI;

/// Per-cycle statistics of a signal.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Envelope {
    /// Name of the analysed signal.
    pub name: String,
    /// Unit of the statistics (the signal's unit).
    pub unit: String,
    /// Cycles per shaft revolution (1 = revolutions, z = mesh cycles).
    pub cycles_per_rev: f64,
    /// Time of each cycle's mid-angle (s).
    pub time: Vec<f64>,
    /// Mean shaft speed over each cycle (rad/s).
    pub speed: Vec<f64>,
    /// Largest sample per cycle (unit `unit`).
    pub max: Vec<f64>,
    /// Smallest sample per cycle (unit `unit`).
    pub min: Vec<f64>,
    /// Mean per cycle (unit `unit`).
    pub mean: Vec<f64>,
    /// RMS per cycle (unit `unit`).
    pub rms: Vec<f64>,
}

/// Which per-cycle statistic to take from an [`Envelope`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// Largest sample.
    Max,
    /// Smallest sample.
    Min,
    /// Mean.
    Mean,
    /// Root mean square.
    Rms,
    /// Max − min.
    PeakToPeak,
}

impl Statistic {
    /// Script name, e.g. "rms".
    pub fn name(self) -> &'static str {
        match self {
            Statistic::Max => "max",
            Statistic::Min => "min",
            Statistic::Mean => "mean",
            Statistic::Rms => "rms",
            Statistic::PeakToPeak => "ptp",
        }
    }
}

impl Envelope {
    /// Number of complete cycles.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when no cycle was complete.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Values of one statistic per cycle (unit `unit`).
    pub fn values(&self, stat: Statistic) -> Vec<f64> {
        match stat {
            Statistic::Max => self.max.clone(),
            Statistic::Min => self.min.clone(),
            Statistic::Mean => self.mean.clone(),
            Statistic::Rms => self.rms.clone(),
            Statistic::PeakToPeak => self.max.iter().zip(&self.min).map(|(a, b)| a - b).collect(),
        }
    }

    /// One statistic as a series over shaft speed (rad/s).
    pub fn series(&self, stat: Statistic) -> Series {
        Series {
            name: format!("{} {}", self.name, stat.name()),
            unit: self.unit.clone(),
            x_name: "speed".into(),
            x_unit: "rad/s".into(),
            x: std::sync::Arc::new(self.speed.clone()),
            y: std::sync::Arc::new(self.values(stat)),
        }
    }

    /// Dynamic factor per cycle: the cycle's max over `static_value` (dimensionless; e.g. dynamic over static mesh force).
    pub fn dynamic_factor(&self, static_value: f64) -> Result<Vec<f64>, SignalError> {
        if !(static_value.is_finite() && static_value != 0.0) {
            return Err(SignalError::OutOfRange {
                what: "dynamic factor",
                parameter: "static value",
                value: static_value,
                range: format!("any finite non-zero value ({})", self.unit),
            });
        }
        Ok(self.max.iter().map(|m| m / static_value).collect())
    }
}

/// Per-cycle envelope of `signal` with `cycles_per_rev` cycles per revolution of the reference shaft.
pub fn envelope(
    signal: &Series,
    reference: Reference<'_>,
    cycles_per_rev: f64,
) -> Result<Envelope, SignalError> {
    if !(cycles_per_rev.is_finite() && cycles_per_rev > 0.0) {
        return Err(SignalError::OutOfRange {
            what: "envelope",
            parameter: "cycles per revolution",
            value: cycles_per_rev,
            range: "above 0 (1 for revolutions, the tooth count for mesh cycles)".into(),
        });
    }
    let dt = sample_interval(signal, 2)?;
    let theta = shaft_angle(signal, reference)?;
    let period = 2.0 * PI / cycles_per_rev;
    let cycle_of = |th: f64| (th / period + 1e-9).floor() as usize;
    let x = &signal.y;
    let t = &signal.x;
    let n = x.len();
    let last_complete = cycle_of(theta[n - 1]); // cycles below this index are complete
    let mut env = Envelope {
        name: signal.name.clone(),
        unit: signal.unit.clone(),
        cycles_per_rev,
        time: Vec::new(),
        speed: Vec::new(),
        max: Vec::new(),
        min: Vec::new(),
        mean: Vec::new(),
        rms: Vec::new(),
    };
    // Time where θ crosses `target`, interpolating between samples i−1 and i.
    let crossing = |i: usize, target: f64| -> f64 {
        if i == 0 {
            return t[0];
        }
        let u = (target - theta[i - 1]) / (theta[i] - theta[i - 1]);
        t[i - 1] + u.clamp(0.0, 1.0) * dt
    };
    let mut i = 0;
    while i < n {
        let k = cycle_of(theta[i]);
        if k >= last_complete {
            break;
        }
        let start = i;
        let mut stats = Stats::EMPTY;
        let mut mid_time = f64::NAN;
        let mid = (k as f64 + 0.5) * period;
        while i < n && cycle_of(theta[i]) == k {
            stats.add(x[i]);
            if mid_time.is_nan() && theta[i] >= mid {
                mid_time = crossing(i, mid);
            }
            i += 1;
        }
        let m = (i - start) as f64;
        if m < 2.0 {
            return Err(SignalError::Insufficient {
                what: "envelope",
                detail: format!(
                    "cycle {k} of `{}` at {} s holds {} sample; at least 2 per cycle are needed (sample faster or use fewer cycles per revolution)",
                    signal.name, t[start], m
                ),
            });
        }
        let t_start = crossing(start, k as f64 * period);
        let t_end = crossing(i, (k + 1) as f64 * period);
        env.time.push(if mid_time.is_nan() {
            0.5 * (t_start + t_end)
        } else {
            mid_time
        });
        env.speed.push(period / (t_end - t_start));
        env.max.push(stats.max);
        env.min.push(stats.min);
        env.mean.push(stats.mean(m));
        env.rms.push(stats.rms(m));
    }
    Ok(env)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::RPM;

    #[test]
    fn constant_speed_with_whole_samples_per_cycle_is_exact() {
        // 50 samples per mesh cycle exactly: discrete orthogonality makes mean = 2 and
        // RMS = √(2² + 3²/2) exact to roundoff (1e-12); the sampled peak reads within
        // 3·(1 − cos(π/50)) = 5.9e-3 of 5 and −1.
        let (z, rev_per_s, per_cycle) = (20.0, 10.0, 50.0);
        let fs = z * rev_per_s * per_cycle;
        let n = 5000;
        let w = 2.0 * PI * rev_per_s;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let y = t
            .iter()
            .map(|&t| 2.0 + 3.0 * (z * w * t + 0.2).sin())
            .collect();
        let s = Series::time("force", "N", t.clone(), y).unwrap();
        let speed = Series::time("speed", "rad/s", t.clone(), vec![w; n]).unwrap();
        let env = envelope(&s, Reference::Speed(&speed), z).unwrap();
        assert_eq!(env.len(), 99); // 100 cycles, the last ends after the last sample
        let peak_tol = 3.0 * (1.0 - (PI / per_cycle).cos()) + 1e-12;
        for c in 0..env.len() {
            assert!((env.mean[c] - 2.0).abs() < 1e-12, "{}", env.mean[c]);
            assert!((env.rms[c] - (4.0f64 + 4.5).sqrt()).abs() < 1e-12);
            assert!(env.max[c] <= 5.0 && env.max[c] > 5.0 - peak_tol);
            assert!(env.min[c] >= -1.0 && env.min[c] < -1.0 + peak_tol);
            assert!((env.speed[c] - w).abs() < 1e-9 * w);
        }
        let df = env.dynamic_factor(2.0).unwrap();
        assert!((df[0] - env.max[0] / 2.0).abs() < 1e-15);
        assert!(env.dynamic_factor(0.0).is_err());
    }

    #[test]
    fn runup_envelope_follows_the_amplitude() {
        // Run-up 600 → 3000 rpm, 20 teeth, 50 kHz: M ≥ 50 samples per mesh cycle. Signal
        // 2 + A(ω)·sin(mesh phase), A = 1 + ω/ω₁. With M samples spanning a cycle to within one
        // sample, |Σcos(2xᵢ)| ≤ 1 and |Σsin xᵢ| ≤ 1/sin(π/M)·sin(π/M) ≈ 1, so
        // |rms² − (4 + A²/2)| ≤ (A²/2 + 4A)/M; the peak reads within A·(1 − cos(π/M)); A varies
        // by < 0.2 % within a cycle, added to both bounds.
        let fs = 50_000.0;
        let n = 100_000;
        let (w0, w1) = (600.0 * RPM, 3000.0 * RPM);
        let acc = (w1 - w0) / 2.0;
        let z = 20.0;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let th: Vec<f64> = t.iter().map(|&t| w0 * t + 0.5 * acc * t * t).collect();
        let amp = |w: f64| 1.0 + w / w1;
        let y = t
            .iter()
            .zip(&th)
            .map(|(&t, &th)| 2.0 + amp(w0 + acc * t) * (z * th).sin())
            .collect();
        let s = Series::time("force", "N", t.clone(), y).unwrap();
        let phase = Series::time(
            "mesh phase",
            "",
            t.clone(),
            th.iter().map(|th| (z * th / (2.0 * PI)).fract()).collect(),
        )
        .unwrap();
        let env = envelope(
            &s,
            Reference::MeshPhase {
                phase: &phase,
                teeth: z,
            },
            z,
        )
        .unwrap();
        let m_min = fs / (z * w1 / (2.0 * PI));
        assert!(m_min >= 49.9);
        let mut worst_rms: f64 = 0.0;
        for c in 0..env.len() {
            let a = amp(env.speed[c]);
            let drift = 0.002 * a;
            let rms_tol = (a * a / 2.0 + 4.0 * a) / m_min + 4.0 * drift;
            let rms2 = env.rms[c] * env.rms[c];
            worst_rms = worst_rms.max((rms2 - (4.0 + a * a / 2.0)).abs());
            assert!(
                (rms2 - (4.0 + a * a / 2.0)).abs() < rms_tol,
                "cycle {c}: rms² {rms2}"
            );
            assert!((env.max[c] - (2.0 + a)).abs() < a * (1.0 - (PI / m_min).cos()) + drift);
        }
        println!("worst |rms² − ref| = {worst_rms:.2e}");
        // The cycles cover the run: first cycle speed near 600 rpm, last near 3000 rpm.
        assert!((env.speed[0] / RPM - 600.0).abs() < 5.0);
        assert!((env.speed[env.len() - 1] / RPM - 3000.0).abs() < 5.0);
        let total_cycles = z * th[n - 1] / (2.0 * PI);
        assert_eq!(env.len(), total_cycles.floor() as usize);
    }
}
