//! Speed and torque profiles over time: constant runs, run-ups, coast-downs and tables.
//!
//! A [`SpeedProfile`] gives the pinion speed ω1(t) (rad/s) over a run of known duration; its
//! rotation angle θ1(t) = ∫₀ᵗ ω1 dt is exact because every profile is piecewise linear in time
//! (a run-up is one linear segment, a table is linearly interpolated). The mesh phase of a pinion
//! with z1 teeth follows the kinematics (THEORY.md §E.2): φ(t) = z1·θ1(t)/(2π) mod 1, never
//! f_mesh(t)·t. See [`mesh_cycles`].
//!
//! Choices made here (DESIGN.md leaves them open):
//! * Every speed must be positive (> 0 rad/s). The mesh phase must advance monotonically so that
//!   mesh cycles (and per-cycle envelopes) are well defined and the time step can be set from
//!   steps per mesh period; a standstill or a reversal is refused. A coast-down is a run-up with
//!   `from > to`.
//! * A speed table starts at t = 0 s and ends at its last time (the run's duration); times must
//!   be strictly ascending.
//! * Outside `[0, duration]` a speed profile holds its end speed (so `angle` extrapolates
//!   linearly); a torque profile holds its first value before its first time and its last value
//!   after its last time.
//! * A torque ramp of zero duration is a step: `from` at t = 0, `to` for every t > 0.
//!
//! Torques may be of either sign (N·m, positive drives the pinion about +z); a negative torque
//! loads the back flanks.

use std::f64::consts::PI;

/// Error in a speed or torque profile.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SweepError {
    /// A speed is zero, negative or not finite.
    #[error("speed profile: {what} speed {value} rad/s is outside the allowed range; it must be positive and finite (> 0 rad/s)")]
    Speed {
        /// Which speed (e.g. "`from`", "point 3").
        what: String,
        /// The value given (rad/s).
        value: f64,
    },
    /// A duration is not positive and finite.
    #[error("{what}: duration {value} s is outside the allowed range; it must be positive and finite (> 0 s)")]
    Duration {
        /// Which profile.
        what: &'static str,
        /// The value given (s).
        value: f64,
    },
    /// A table has too few points.
    #[error("{what} table: {got} points given; it needs at least {need}")]
    TooFewPoints {
        /// Which profile.
        what: &'static str,
        /// Points given.
        got: usize,
        /// Points needed.
        need: usize,
    },
    /// A speed table does not start at t = 0.
    #[error("speed profile table: the first point is at t = {time} s; a speed table must start at t = 0 s")]
    Start {
        /// Time of the first point (s).
        time: f64,
    },
    /// Table times are not strictly ascending (or not finite).
    #[error("{what} table: point {index} is at t = {time} s after t = {prev} s; times must be finite and strictly ascending")]
    TimeOrder {
        /// Which profile.
        what: &'static str,
        /// Index of the offending point.
        index: usize,
        /// Its time (s).
        time: f64,
        /// The time before it (s).
        prev: f64,
    },
    /// A torque is not finite.
    #[error("torque profile: {what} torque {value} N·m must be finite")]
    Torque {
        /// Which torque.
        what: String,
        /// The value given (N·m).
        value: f64,
    },
}

/// Pinion speed over time (rad/s); the contract names are `constant`, `runup`, `profile`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedProfile {
    /// Constant speed for a duration.
    Constant {
        /// Pinion speed (rad/s), > 0.
        speed: f64,
        /// Duration of the run (s), > 0.
        duration: f64,
    },
    /// Constant acceleration from one speed to another (a coast-down when `from > to`).
    Runup {
        /// Speed at t = 0 (rad/s), > 0.
        from: f64,
        /// Speed at t = `duration` (rad/s), > 0.
        to: f64,
        /// Duration of the run (s), > 0.
        duration: f64,
    },
    /// Piecewise-linear speed through `(time (s), speed (rad/s))` points from t = 0.
    Table {
        /// Points `(t, ω)`: t in s strictly ascending from 0, ω in rad/s, > 0.
        points: Vec<(f64, f64)>,
    },
}

fn check_speed(what: impl Into<String>, value: f64) -> Result<(), SweepError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SweepError::Speed {
            what: what.into(),
            value,
        })
    }
}

fn check_duration(what: &'static str, value: f64) -> Result<(), SweepError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SweepError::Duration { what, value })
    }
}

fn check_times(what: &'static str, points: &[(f64, f64)]) -> Result<(), SweepError> {
    for (i, w) in points.windows(2).enumerate() {
        if w[1].0.is_nan() || w[1].0 <= w[0].0 || !w[1].0.is_finite() {
            return Err(SweepError::TimeOrder {
                what,
                index: i + 1,
                time: w[1].0,
                prev: w[0].0,
            });
        }
    }
    Ok(())
}

impl SpeedProfile {
    /// Check every speed (> 0 rad/s), duration (> 0 s) and table time order.
    pub fn validate(&self) -> Result<(), SweepError> {
        match self {
            SpeedProfile::Constant { speed, duration } => {
                check_speed("`speed`", *speed)?;
                check_duration("speed profile", *duration)
            }
            SpeedProfile::Runup { from, to, duration } => {
                check_speed("`from`", *from)?;
                check_speed("`to`", *to)?;
                check_duration("speed profile", *duration)
            }
            SpeedProfile::Table { points } => {
                if points.len() < 2 {
                    return Err(SweepError::TooFewPoints {
                        what: "speed profile",
                        got: points.len(),
                        need: 2,
                    });
                }
                if points[0].0 != 0.0 {
                    return Err(SweepError::Start { time: points[0].0 });
                }
                check_times("speed profile", points)?;
                for (i, p) in points.iter().enumerate() {
                    check_speed(format!("point {i}"), p.1)?;
                }
                Ok(())
            }
        }
    }

    /// The profile as `(time (s), speed (rad/s))` knots of a piecewise-linear function.
    pub fn knots(&self) -> Vec<(f64, f64)> {
        match self {
            SpeedProfile::Constant { speed, duration } => vec![(0.0, *speed), (*duration, *speed)],
            SpeedProfile::Runup { from, to, duration } => vec![(0.0, *from), (*duration, *to)],
            SpeedProfile::Table { points } => points.clone(),
        }
    }

    /// Duration of the run (s).
    pub fn duration(&self) -> f64 {
        match self {
            SpeedProfile::Constant { duration, .. } | SpeedProfile::Runup { duration, .. } => {
                *duration
            }
            SpeedProfile::Table { points } => points.last().map_or(0.0, |p| p.0),
        }
    }

    /// Pinion speed at time `t` (rad/s), held at the end speeds outside the run.
    pub fn speed(&self, t: f64) -> f64 {
        SpeedClock::new(self).at(t).1
    }

    /// Pinion rotation angle θ1(t) = ∫₀ᵗ ω1 dt (rad), exact for the piecewise-linear speed.
    pub fn angle(&self, t: f64) -> f64 {
        SpeedClock::new(self).at(t).0
    }

    /// Largest speed of the run (rad/s).
    pub fn max_speed(&self) -> f64 {
        self.knots().iter().map(|p| p.1).fold(f64::NAN, f64::max)
    }

    /// Smallest speed of the run (rad/s).
    pub fn min_speed(&self) -> f64 {
        self.knots().iter().map(|p| p.1).fold(f64::NAN, f64::min)
    }
}

/// Mesh cycles completed by a pinion with `teeth` teeth after turning `angle` rad: z1·θ1/(2π)
/// (the mesh phase φ is its fractional part).
#[inline]
pub fn mesh_cycles(teeth: u32, angle: f64) -> f64 {
    teeth as f64 * angle / (2.0 * PI)
}

/// Mesh phase φ ∈ [0, 1) (fraction of a mesh period) of a pinion with `teeth` teeth turned by
/// `angle` rad: z1·θ1/(2π) mod 1.
#[inline]
pub fn mesh_phase(teeth: u32, angle: f64) -> f64 {
    let c = mesh_cycles(teeth, angle);
    let f = c - c.floor();
    if f >= 1.0 {
        0.0
    } else {
        f
    }
}

/// A forward-moving evaluator of a piecewise-linear speed: angle, speed and acceleration.
///
/// Evaluation at increasing times is O(1) amortised (a cursor over the segments), which keeps
/// the integrators' hot loops free of searches and allocations.
#[derive(Clone, Debug)]
pub struct SpeedClock {
    t: Vec<f64>,
    w: Vec<f64>,
    theta: Vec<f64>,
    i: usize,
}

impl SpeedClock {
    /// A clock over the profile's knots (the profile should be validated first).
    pub fn new(profile: &SpeedProfile) -> Self {
        let k = profile.knots();
        let t: Vec<f64> = k.iter().map(|p| p.0).collect();
        let w: Vec<f64> = k.iter().map(|p| p.1).collect();
        let mut theta = Vec::with_capacity(t.len());
        let mut acc = 0.0;
        for i in 0..t.len() {
            if i > 0 {
                acc += 0.5 * (w[i - 1] + w[i]) * (t[i] - t[i - 1]);
            }
            theta.push(acc);
        }
        SpeedClock { t, w, theta, i: 0 }
    }

    /// `(θ1 (rad), ω1 (rad/s), α1 (rad/s²))` at time `t` (s).
    #[inline(always)]
    pub fn at(&mut self, t: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        if n == 0 {
            return (0.0, 0.0, 0.0);
        }
        if n == 1 || t <= self.t[0] {
            let w = self.w[0];
            return (self.theta[0] + w * (t - self.t[0]), w, 0.0);
        }
        if t >= self.t[n - 1] {
            let w = self.w[n - 1];
            return (self.theta[n - 1] + w * (t - self.t[n - 1]), w, 0.0);
        }
        while self.i + 2 < n && t >= self.t[self.i + 1] {
            self.i += 1;
        }
        while self.i > 0 && t < self.t[self.i] {
            self.i -= 1;
        }
        let i = self.i;
        let dt = t - self.t[i];
        let alpha = (self.w[i + 1] - self.w[i]) / (self.t[i + 1] - self.t[i]);
        (
            self.theta[i] + self.w[i] * dt + 0.5 * alpha * dt * dt,
            self.w[i] + alpha * dt,
            alpha,
        )
    }
}

/// One piece of a [`SpeedClock`]'s profile with its constants: `(θ, ω)` at any time in
/// `[lo, hi)` by the clock's own formula, so a step loop can keep it in registers and ask the
/// clock again only where the piece ends.
#[derive(Clone, Copy, Debug)]
pub struct ClockPiece {
    /// First time the piece holds (s).
    pub lo: f64,
    /// Time from which it no longer holds (s).
    pub hi: f64,
    t0: f64,
    theta0: f64,
    w0: f64,
    alpha: f64,
}

impl ClockPiece {
    /// True when the piece holds at `t` (s).
    #[inline(always)]
    pub fn holds(&self, t: f64) -> bool {
        self.lo <= t && t < self.hi
    }

    /// `(θ1 (rad), ω1 (rad/s))` at `t` (s): bit for bit [`SpeedClock::at`] where the piece holds.
    #[inline(always)]
    pub fn at(&self, t: f64) -> (f64, f64) {
        let dt = t - self.t0;
        (
            self.theta0 + self.w0 * dt + 0.5 * self.alpha * dt * dt,
            self.w0 + self.alpha * dt,
        )
    }
}

impl SpeedClock {
    /// The piece of the profile that [`SpeedClock::at`] evaluates at `t` (s). Before the first
    /// knot and after the last the speed is constant (α = 0, which adds exact zeros).
    pub fn piece(&self, t: f64) -> ClockPiece {
        let n = self.t.len();
        let constant = |i: usize, lo: f64, hi: f64| ClockPiece {
            lo,
            hi,
            t0: self.t[i],
            theta0: self.theta[i],
            w0: self.w[i],
            alpha: 0.0,
        };
        if n == 0 {
            return ClockPiece {
                lo: f64::NEG_INFINITY,
                hi: f64::INFINITY,
                t0: 0.0,
                theta0: 0.0,
                w0: 0.0,
                alpha: 0.0,
            };
        }
        if n == 1 {
            return constant(0, f64::NEG_INFINITY, f64::INFINITY);
        }
        if t <= self.t[0] {
            return constant(0, f64::NEG_INFINITY, self.t[0]);
        }
        if t >= self.t[n - 1] {
            return constant(n - 1, self.t[n - 1], f64::INFINITY);
        }
        // The segment [t_i, t_{i+1}) holding t (the cursor of `at` lands on the same one).
        let i = (self.t.partition_point(|&x| x <= t) - 1).min(n - 2);
        ClockPiece {
            lo: self.t[i],
            hi: self.t[i + 1],
            t0: self.t[i],
            theta0: self.theta[i],
            w0: self.w[i],
            alpha: (self.w[i + 1] - self.w[i]) / (self.t[i + 1] - self.t[i]),
        }
    }
}

/// Input torque over time (N·m), positive about +z on the pinion.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueProfile {
    /// The same torque at every time (N·m).
    Constant(f64),
    /// Linear change from `from` to `to` over `duration`, then held (a step when duration = 0).
    Ramp {
        /// Torque at t = 0 (N·m).
        from: f64,
        /// Torque from t = `duration` on (N·m).
        to: f64,
        /// Ramp time (s), ≥ 0.
        duration: f64,
    },
    /// Piecewise-linear torque through `(time (s), torque (N·m))` points, held outside them.
    Table {
        /// Points `(t, T)`: t in s strictly ascending, T in N·m.
        points: Vec<(f64, f64)>,
    },
}

fn check_torque(what: impl Into<String>, value: f64) -> Result<(), SweepError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SweepError::Torque {
            what: what.into(),
            value,
        })
    }
}

impl TorqueProfile {
    /// Check every torque (finite), the ramp time (≥ 0 s) and table time order.
    pub fn validate(&self) -> Result<(), SweepError> {
        match self {
            TorqueProfile::Constant(t) => check_torque("constant", *t),
            TorqueProfile::Ramp { from, to, duration } => {
                check_torque("`from`", *from)?;
                check_torque("`to`", *to)?;
                if duration.is_finite() && *duration >= 0.0 {
                    Ok(())
                } else {
                    Err(SweepError::Duration {
                        what: "torque ramp",
                        value: *duration,
                    })
                }
            }
            TorqueProfile::Table { points } => {
                if points.is_empty() {
                    return Err(SweepError::TooFewPoints {
                        what: "torque profile",
                        got: 0,
                        need: 1,
                    });
                }
                if !points[0].0.is_finite() {
                    return Err(SweepError::TimeOrder {
                        what: "torque profile",
                        index: 0,
                        time: points[0].0,
                        prev: f64::NEG_INFINITY,
                    });
                }
                check_times("torque profile", points)?;
                for (i, p) in points.iter().enumerate() {
                    check_torque(format!("point {i}"), p.1)?;
                }
                Ok(())
            }
        }
    }

    /// Torque at time `t` (N·m).
    pub fn torque(&self, t: f64) -> f64 {
        match self {
            TorqueProfile::Constant(v) => *v,
            TorqueProfile::Ramp { from, to, duration } => {
                if t <= 0.0 {
                    *from
                } else if t >= *duration {
                    *to
                } else {
                    from + (to - from) * t / duration
                }
            }
            TorqueProfile::Table { points } => {
                let n = points.len();
                if n == 0 {
                    return 0.0;
                }
                if t <= points[0].0 {
                    return points[0].1;
                }
                if t >= points[n - 1].0 {
                    return points[n - 1].1;
                }
                let j = points.partition_point(|p| p.0 <= t) - 1;
                let (a, b) = (points[j], points[j + 1]);
                a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
            }
        }
    }

    /// All torques the profile passes through, as its extreme values `(min, max)` (N·m).
    pub fn range(&self) -> (f64, f64) {
        let vals: Vec<f64> = match self {
            TorqueProfile::Constant(v) => vec![*v],
            TorqueProfile::Ramp { from, to, .. } => vec![*from, *to],
            TorqueProfile::Table { points } => points.iter().map(|p| p.1).collect(),
        };
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// Largest torque of the profile (N·m).
    pub fn max_torque(&self) -> f64 {
        self.range().1
    }

    /// Smallest torque of the profile (N·m).
    pub fn min_torque(&self) -> f64 {
        self.range().0
    }

    /// True when the torque is the same at every time.
    pub fn is_constant(&self) -> bool {
        let (lo, hi) = self.range();
        lo == hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::RPM;

    #[test]
    fn runup_angle_is_the_exact_integral_of_a_linear_speed() {
        // ω = a + (b − a) t / D integrates to a t + (b − a) t² / (2D); exact up to roundoff.
        let p = SpeedProfile::Runup {
            from: 1000.0 * RPM,
            to: 15000.0 * RPM,
            duration: 10.0,
        };
        p.validate().unwrap();
        let (a, b, d) = (1000.0 * RPM, 15000.0 * RPM, 10.0);
        for &t in &[0.0, 0.3, 5.0, 9.99, 10.0] {
            let exact = a * t + (b - a) * t * t / (2.0 * d);
            assert!((p.angle(t) - exact).abs() <= 1e-12 * exact.max(1.0));
            assert!((p.speed(t) - (a + (b - a) * t / d)).abs() < 1e-9);
        }
        // Past the end the speed is held: the angle grows at the final speed.
        assert!((p.angle(11.0) - p.angle(10.0) - b).abs() < 1e-9);
        assert_eq!(p.max_speed(), b);
        assert_eq!(p.min_speed(), a);
        // Coast-down: same mean speed, same angle at the end.
        let c = SpeedProfile::Runup {
            from: b,
            to: a,
            duration: d,
        };
        assert!((c.angle(d) - p.angle(d)).abs() < 1e-9);
    }

    #[test]
    fn table_angle_is_the_trapezoid_sum_of_its_segments() {
        // Segments 0–1 s at 10→20 rad/s (15 rad) and 1–3 s at 20→0.5 rad/s (20.5 rad).
        let p = SpeedProfile::Table {
            points: vec![(0.0, 10.0), (1.0, 20.0), (3.0, 0.5)],
        };
        p.validate().unwrap();
        assert!((p.angle(1.0) - 15.0).abs() < 1e-12);
        assert!((p.angle(3.0) - 35.5).abs() < 1e-12);
        // Inside the second segment, ω = 20 − 9.75 (t − 1): ∫ from 1 to 2 = 20 − 4.875.
        assert!((p.angle(2.0) - (15.0 + 15.125)).abs() < 1e-12);
        assert_eq!(p.duration(), 3.0);
        // A cursor moving forward and back gives the same values as fresh evaluation.
        let mut c = SpeedClock::new(&p);
        let fwd: Vec<f64> = (0..31).map(|i| c.at(i as f64 * 0.1).0).collect();
        let back: Vec<f64> = (0..31).rev().map(|i| c.at(i as f64 * 0.1).0).collect();
        for (i, v) in fwd.iter().enumerate() {
            assert!((v - p.angle(i as f64 * 0.1)).abs() < 1e-12);
            assert!((v - back[30 - i]).abs() < 1e-12);
        }
    }

    #[test]
    fn mesh_phase_counts_teeth_passing() {
        // After one pinion revolution with 28 teeth, 28 mesh cycles have passed: phase 0 again.
        assert!((mesh_cycles(28, 2.0 * PI) - 28.0).abs() < 1e-12);
        assert!(mesh_phase(28, 2.0 * PI).min(1.0 - mesh_phase(28, 2.0 * PI)) < 1e-9);
        assert!((mesh_phase(28, 2.0 * PI * 1.25 / 28.0) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn bad_profiles_are_refused_with_their_values() {
        let e = SpeedProfile::Runup {
            from: 0.0,
            to: 10.0,
            duration: 1.0,
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("`from` speed 0 rad/s"), "{e}");
        assert!(SpeedProfile::Constant {
            speed: 1.0,
            duration: -1.0
        }
        .validate()
        .is_err());
        assert!(SpeedProfile::Table {
            points: vec![(0.0, 1.0), (0.0, 2.0)]
        }
        .validate()
        .is_err());
        assert!(SpeedProfile::Table {
            points: vec![(0.5, 1.0), (1.0, 2.0)]
        }
        .validate()
        .is_err());
        assert!(SpeedProfile::Table {
            points: vec![(0.0, 1.0), (1.0, -2.0)]
        }
        .validate()
        .is_err());
        assert!(TorqueProfile::Constant(f64::NAN).validate().is_err());
        assert!(TorqueProfile::Ramp {
            from: 0.0,
            to: 1.0,
            duration: -1.0
        }
        .validate()
        .is_err());
    }

    #[test]
    fn torque_profiles_interpolate_and_hold() {
        let r = TorqueProfile::Ramp {
            from: 10.0,
            to: 30.0,
            duration: 2.0,
        };
        assert_eq!(r.torque(1.0), 20.0);
        assert_eq!(r.torque(5.0), 30.0);
        assert_eq!(r.range(), (10.0, 30.0));
        let step = TorqueProfile::Ramp {
            from: 10.0,
            to: 30.0,
            duration: 0.0,
        };
        step.validate().unwrap();
        assert_eq!(step.torque(0.0), 10.0);
        assert_eq!(step.torque(1e-12), 30.0);
        let t = TorqueProfile::Table {
            points: vec![(1.0, 0.0), (2.0, 100.0), (4.0, 50.0)],
        };
        t.validate().unwrap();
        assert_eq!(t.torque(0.0), 0.0);
        assert_eq!(t.torque(1.5), 50.0);
        assert_eq!(t.torque(3.0), 75.0);
        assert_eq!(t.torque(9.0), 50.0);
        assert!(!t.is_constant());
        assert!(TorqueProfile::Constant(5.0).is_constant());
    }
}
