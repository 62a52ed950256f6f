//! The force–deflection mesh law (FDF; THEORY.md §A.9): the static mesh force F(δ, φ) as a
//! function of the approach δ along the transverse line of action at each mesh phase φ, built
//! from an STE table over torques.
//!
//! # The law
//!
//! The table gives the STE δ_i(φ) = STE(φ, T_i) at ascending torques T_1 < … < T_N (N ≥ 2). Its
//! knots are the origin (δ_0 = 0, F_0 = 0: no approach without load) and the rows
//! (δ_i(φ), F_i = T_i / r_b1). At each phase F is linear in δ between knots (segment i joins
//! knots i−1 and i); above the last row the last segment's slope is extrapolated (segment N+1:
//! the run warns when a step reaches it, see [`ForceDeflection::torque_range`]).
//!
//! **Phase interpolation.** The approaches δ_i(φ) are interpolated linearly in φ between the
//! table's phase samples; the forces F_i do not depend on φ. So at a tabulated torque the static
//! approach is the interpolated STE row at every phase, and between rows it is the linear
//! interpolation in torque of the STE (the same interpolation as [`PhaseTable::eval`]): the law
//! reproduces the table's statics exactly. The potential at the knots,
//! V_i(φ) = Σ_{j<i} ½(F_j + F_{j+1})(δ_{j+1} − δ_j), is linear in the δ's, hence its phase
//! interpolation is exact too; the hot loop reads it from a precomputed table.
//!
//! **Monotone.** Every row must lie above the previous one at every phase (δ_i > δ_{i−1}):
//! F is then strictly increasing in δ, its potential convex, and the branch solve of the
//! integrators (`crate::solve::contact_pwl`) has one root, found without iteration.

use crate::table::PhaseTable;

/// Error building a force–deflection law from an STE table.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FdfError {
    /// The table has a single torque: a law needs at least two rows.
    #[error("law \"fdf\": the STE table has one torque ({torque} N·m); the force–deflection law needs rows at 2 or more torques (> 0 N·m, strictly ascending), e.g. pair.ste_table(#{{ torques: [25*Nm, 50*Nm, 100*Nm, 200*Nm] }})")]
    OneTorque {
        /// The single torque (N·m).
        torque: f64,
    },
    /// A torque is not positive or not above the one before.
    #[error("law \"fdf\": table torque {torque} N·m (row {index}) is outside the allowed range; torques must be positive and strictly ascending (> 0 N·m and above the row before, {prev} N·m)")]
    Torque {
        /// Row index.
        index: usize,
        /// The torque (N·m).
        torque: f64,
        /// The torque of the row before (N·m; 0 for the first row).
        prev: f64,
    },
    /// The approach does not grow with the load at some phase.
    #[error("law \"fdf\": the STE does not grow with the load at mesh phase {phase}: {lo} m at {t_lo} N·m, {hi} m at {t_hi} N·m; the approach must increase with torque at every phase (and be > 0 m at the first row)")]
    NotMonotone {
        /// Mesh phase of the sample (fraction of a period).
        phase: f64,
        /// Lower torque (N·m; 0 for the origin).
        t_lo: f64,
        /// Approach at the lower torque (m).
        lo: f64,
        /// Upper torque (N·m).
        t_hi: f64,
        /// Approach at the upper torque (m).
        hi: f64,
    },
    /// The base radius is not positive.
    #[error("law \"fdf\": base radius {value} m must be positive and finite (> 0 m)")]
    BaseRadius {
        /// The value given (m).
        value: f64,
    },
    /// An operating torque outside the rows (tangent stiffness, static approach).
    #[error("law \"{law}\": torque {torque} N·m is outside the STE table's rows [{lo}, {hi}] N·m; the law is not extrapolated at its operating point: add rows that bracket it")]
    OutOfRange {
        /// The law asking ("fdf", "tangent").
        law: &'static str,
        /// The torque (N·m).
        torque: f64,
        /// Smallest row (N·m).
        lo: f64,
        /// Largest row (N·m).
        hi: f64,
    },
}

/// A force–deflection law F(δ, φ) over mesh phase, piecewise linear in the approach δ.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceDeflection {
    /// Torques of the rows T_i (N·m), positive, strictly ascending, at least 2.
    pub torques: Vec<f64>,
    /// Mesh forces of the rows F_i = T_i / r_b1 (N).
    pub forces: Vec<f64>,
    /// Phase samples per row (φ_k = k/n).
    pub n: usize,
    /// Approach at the rows δ_i(φ_k) (m), row-major: `approach[i·n + k]` for row i.
    pub approach: Vec<f64>,
    /// Potential at the rows V_i(φ_k) = ∫₀^δ_i F dδ (J), row-major like `approach`.
    pub potential: Vec<f64>,
    /// Pinion base radius r_b1 (m).
    pub base_radius: f64,
}

/// One segment of a law at one phase, in the approach h (m): on [h0, h1] the force is
/// f0 + k·(h − h0) (N) and the potential v0 + (f0 + ½k(h − h0))(h − h0) (J).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Lower end h0 (m).
    pub h0: f64,
    /// Upper end h1 (m; +∞ for the extrapolated segment).
    pub h1: f64,
    /// Force at h0 (N).
    pub f0: f64,
    /// Potential at h0 (J).
    pub v0: f64,
    /// Slope dF/dδ (N/m).
    pub k: f64,
}

/// Slope at `at` of the parabola through three points (x_i, y_i) (dy/dx).
fn parabola_slope(x: [f64; 3], y: [f64; 3], at: f64) -> f64 {
    // Derivative of the Lagrange form: Σ y_i · d/dx Π_{j≠i} (x − x_j)/(x_i − x_j).
    let mut s = 0.0;
    for i in 0..3 {
        let (j, l) = ((i + 1) % 3, (i + 2) % 3);
        s += y[i] * ((at - x[j]) + (at - x[l])) / ((x[i] - x[j]) * (x[i] - x[l]));
    }
    s
}

impl ForceDeflection {
    /// The law of an STE table `ste` (m over phase, rows at torques in N·m) for a pinion of
    /// base radius `base_radius` (m). Refuses one torque, torques not positive and ascending,
    /// and an STE that does not grow with torque at every phase.
    pub fn new(ste: &PhaseTable, base_radius: f64) -> Result<ForceDeflection, FdfError> {
        if !(base_radius.is_finite() && base_radius > 0.0) {
            return Err(FdfError::BaseRadius { value: base_radius });
        }
        let rows = ste.torque_count();
        if rows < 2 {
            return Err(FdfError::OneTorque {
                torque: ste.torques[0],
            });
        }
        let mut prev = 0.0;
        for (index, &torque) in ste.torques.iter().enumerate() {
            if !(torque.is_finite() && torque > prev) {
                return Err(FdfError::Torque {
                    index,
                    torque,
                    prev,
                });
            }
            prev = torque;
        }
        let n = ste.n;
        for k in 0..n {
            let (mut t_lo, mut lo) = (0.0, 0.0);
            for i in 0..rows {
                let hi = ste.row(i)[k];
                if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
                    return Err(FdfError::NotMonotone {
                        phase: k as f64 / n as f64,
                        t_lo,
                        lo,
                        t_hi: ste.torques[i],
                        hi,
                    });
                }
                (t_lo, lo) = (ste.torques[i], hi);
            }
        }
        let forces: Vec<f64> = ste.torques.iter().map(|t| t / base_radius).collect();
        let mut potential = vec![0.0; rows * n];
        for k in 0..n {
            let (mut d0, mut f0, mut v) = (0.0, 0.0, 0.0);
            for i in 0..rows {
                let d1 = ste.row(i)[k];
                v += 0.5 * (f0 + forces[i]) * (d1 - d0);
                potential[i * n + k] = v;
                (d0, f0) = (d1, forces[i]);
            }
        }
        Ok(ForceDeflection {
            torques: ste.torques.clone(),
            forces,
            n,
            approach: ste.values.clone(),
            potential,
            base_radius,
        })
    }

    /// Number of torque rows N.
    pub fn rows(&self) -> usize {
        self.torques.len()
    }

    /// Smallest and largest tabulated torque `(T_1, T_N)` (N·m).
    pub fn torque_range(&self) -> (f64, f64) {
        (self.torques[0], self.torques[self.rows() - 1])
    }

    /// Largest tabulated force F_N (N).
    pub fn max_force(&self) -> f64 {
        self.forces[self.rows() - 1]
    }

    /// Sample index pair and fraction of `phase` (any real) in a row of n samples.
    #[inline(always)]
    pub fn cell(&self, phase: f64) -> (usize, usize, f64) {
        let n = self.n;
        let s = if (0.0..1.0).contains(&phase) {
            phase * n as f64
        } else {
            (phase - phase.floor()) * n as f64
        };
        let i = s as usize;
        let f = s - i as f64;
        let i0 = if i >= n { 0 } else { i };
        let i1 = if i0 + 1 == n { 0 } else { i0 + 1 };
        (i0, i1, f)
    }

    /// Approach and potential of knot `i` (0 the origin, 1..=N the rows) in the phase cell `c`
    /// from [`ForceDeflection::cell`] (m, J).
    #[inline(always)]
    pub fn knot(&self, i: usize, c: (usize, usize, f64)) -> (f64, f64) {
        if i == 0 {
            return (0.0, 0.0);
        }
        let o = (i - 1) * self.n;
        let (a, p) = (
            &self.approach[o..o + self.n],
            &self.potential[o..o + self.n],
        );
        (
            a[c.0] + c.2 * (a[c.1] - a[c.0]),
            p[c.0] + c.2 * (p[c.1] - p[c.0]),
        )
    }

    /// Segment `j` ∈ 1..=N+1 in the phase cell `c` (segment N+1 extrapolates segment N).
    #[inline(always)]
    pub fn segment(&self, j: usize, c: (usize, usize, f64)) -> Segment {
        let n = self.rows();
        let lerp = |v: &[f64], row: usize| {
            let o = row * self.n;
            let a = v[o + c.0];
            a + c.2 * (v[o + c.1] - a)
        };
        // Rows 0-based: knot i ≥ 1 is row i − 1.
        let (lo, hi) = if j > n { (n - 1, n) } else { (j - 1, j) };
        let (h0, f0) = if lo == 0 {
            (0.0, 0.0)
        } else {
            (lerp(&self.approach, lo - 1), self.forces[lo - 1])
        };
        let h1 = lerp(&self.approach, hi - 1);
        let k = (self.forces[hi - 1] - f0) / (h1 - h0);
        if j > n {
            return Segment {
                h0: h1,
                h1: f64::INFINITY,
                f0: self.forces[n - 1],
                v0: lerp(&self.potential, n - 1),
                k,
            };
        }
        let v0 = if lo == 0 {
            0.0
        } else {
            lerp(&self.potential, lo - 1)
        };
        Segment { h0, h1, f0, v0, k }
    }

    /// The segment index (1..=N+1) holding the approach `h` > 0 at phase cell `c`.
    pub fn locate(&self, h: f64, c: (usize, usize, f64)) -> usize {
        (1..=self.rows())
            .find(|&i| h <= self.knot(i, c).0)
            .unwrap_or(self.rows() + 1)
    }

    /// Static mesh force F(h, φ) at approach `h` (m) and mesh phase `phase` (N); 0 for h ≤ 0.
    pub fn force(&self, phase: f64, h: f64) -> f64 {
        if h <= 0.0 {
            return 0.0;
        }
        let c = self.cell(phase);
        let s = self.segment(self.locate(h, c), c);
        s.f0 + s.k * (h - s.h0)
    }

    /// Potential V(h, φ) = ∫₀^h F dδ at approach `h` (m) and phase `phase` (J); 0 for h ≤ 0.
    pub fn potential_at(&self, phase: f64, h: f64) -> f64 {
        if h <= 0.0 {
            return 0.0;
        }
        let c = self.cell(phase);
        let s = self.segment(self.locate(h, c), c);
        let z = h - s.h0;
        s.v0 + (s.f0 + 0.5 * s.k * z) * z
    }

    /// Static approach δ(F, φ) under the mesh force `force` ≥ 0 (N) at phase `phase` (m): the
    /// inverse of [`ForceDeflection::force`] (extrapolated above the last row).
    pub fn approach_at(&self, phase: f64, force: f64) -> f64 {
        if force <= 0.0 {
            return 0.0;
        }
        let c = self.cell(phase);
        let j = self.forces.partition_point(|&f| f < force) + 1;
        let s = self.segment(j, c);
        s.h0 + (force - s.f0) / s.k
    }

    /// Tangent stiffness dF/dδ at mesh phase `phase` and torque `torque` (N/m): the slope at
    /// each row of the parabola through it and its neighbouring rows (one-sided at the first
    /// and last row, the segment slope with two rows), interpolated linearly in torque between
    /// rows. Refuses a torque outside the rows.
    pub fn tangent(&self, phase: f64, torque: f64) -> Result<f64, FdfError> {
        let (lo, hi) = self.torque_range();
        if !(torque >= lo && torque <= hi) {
            return Err(FdfError::OutOfRange {
                law: "tangent",
                torque,
                lo,
                hi,
            });
        }
        let c = self.cell(phase);
        let j = self
            .torques
            .partition_point(|&t| t <= torque)
            .clamp(1, self.rows() - 1);
        let (t0, t1) = (self.torques[j - 1], self.torques[j]);
        let f = (torque - t0) / (t1 - t0);
        let (a, b) = (self.row_tangent(j - 1, c), self.row_tangent(j, c));
        Ok(a + f * (b - a))
    }

    /// The tangent stiffness at row `i` (0-based) in phase cell `c` (N/m).
    fn row_tangent(&self, i: usize, c: (usize, usize, f64)) -> f64 {
        let n = self.rows();
        let d = |r: usize| self.knot(r + 1, c).0;
        if n == 2 {
            return (self.forces[1] - self.forces[0]) / (d(1) - d(0));
        }
        let m = i.clamp(1, n - 2);
        parabola_slope(
            [d(m - 1), d(m), d(m + 1)],
            [self.forces[m - 1], self.forces[m], self.forces[m + 1]],
            d(i),
        )
    }

    /// The tangent stiffness over the table's phases at `torque` (N·m) (N/m).
    pub fn tangent_row(&self, torque: f64) -> Result<Vec<f64>, FdfError> {
        (0..self.n)
            .map(|k| self.tangent(k as f64 / self.n as f64, torque))
            .collect()
    }

    /// Largest and smallest segment slope over the table, extrapolation included (N/m).
    pub fn slope_range(&self) -> (f64, f64) {
        let mut r = (f64::INFINITY, 0.0f64);
        for k in 0..self.n {
            let c = (k, k, 0.0);
            for j in 1..=self.rows() {
                let s = self.segment(j, c).k;
                r = (r.0.min(s), r.1.max(s));
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> PhaseTable {
        // Two phases, rows at 50, 100, 200 N·m: a hardening law (the approach grows slower
        // than the load), as a contact that spreads with load gives.
        PhaseTable::new(
            vec![50.0, 100.0, 200.0],
            2,
            vec![1e-6, 2e-6, 1.6e-6, 3e-6, 2.6e-6, 4.5e-6],
        )
        .unwrap()
    }

    #[test]
    fn the_law_passes_through_every_row_and_its_potential_is_the_integral() {
        // At a row's force the approach is the row's STE (exact by construction, to roundoff
        // 1e-15 relative); the potential of a knot equals the trapezoidal integral of the
        // piecewise-linear force (exact for a linear integrand), checked by a 4000-point
        // midpoint sum (error ∝ 1/4000² of the curvature: < 1e-9 relative).
        let rb = 0.05;
        let l = ForceDeflection::new(&table(), rb).unwrap();
        for (i, t) in [50.0, 100.0, 200.0].iter().enumerate() {
            for (k, phase) in [0.0, 0.5].iter().enumerate() {
                let d = table().row(i)[k];
                assert!((l.approach_at(*phase, t / rb) - d).abs() < 1e-15 * d.max(1e-6) * 10.0);
                assert!((l.force(*phase, d) - t / rb).abs() < 1e-9 * t / rb);
            }
        }
        // Between phases, the approach at a row is the linear interpolation of the STE.
        let mid = l.approach_at(0.25, 100.0 / rb);
        assert!((mid - 0.5 * (1.6e-6 + 3e-6)).abs() < 1e-18);
        let h = 4e-6;
        let m = 4000;
        let sum: f64 = (0..m)
            .map(|j| l.force(0.25, (j as f64 + 0.5) * h / m as f64) * h / m as f64)
            .sum();
        assert!((l.potential_at(0.25, h) - sum).abs() < 1e-9 * sum);
    }

    #[test]
    fn tangent_is_the_parabola_slope_of_the_rows() {
        // Rows on the exact law F = a·δ² (a hardening contact) at δ = 1, 2, 3 µm: the
        // three-point parabola reproduces it, so the tangent equals 2aδ to roundoff at every
        // row and between rows it is the linear interpolation of the row tangents.
        let rb = 0.05;
        let a = 1e20;
        let d = [1e-6, 2e-6, 3e-6];
        let torques: Vec<f64> = d.iter().map(|x| a * x * x * rb).collect();
        let t =
            PhaseTable::new(torques.clone(), 2, vec![d[0], d[0], d[1], d[1], d[2], d[2]]).unwrap();
        let l = ForceDeflection::new(&t, rb).unwrap();
        for (i, tq) in torques.iter().enumerate() {
            let k = l.tangent(0.3, *tq).unwrap();
            assert!((k - 2.0 * a * d[i]).abs() < 1e-9 * k, "{k}");
        }
        let mid = l.tangent(0.3, 0.5 * (torques[0] + torques[1])).unwrap();
        assert!((mid - a * (d[0] + d[1])).abs() < 1e-9 * mid);
        assert!(matches!(
            l.tangent(0.0, 1.1 * torques[2]),
            Err(FdfError::OutOfRange { .. })
        ));
    }

    #[test]
    fn bad_tables_are_refused_with_the_allowed_range() {
        let one = PhaseTable::new(vec![100.0], 2, vec![1e-6, 2e-6]).unwrap();
        let e = ForceDeflection::new(&one, 0.05).unwrap_err();
        assert!(e.to_string().contains("2 or more torques"), "{e}");
        // Torques ascending but the first not positive (a zero-torque row).
        let zero = PhaseTable::new(vec![0.0, 100.0], 2, vec![0.0, 0.0, 1e-6, 1e-6]).unwrap();
        let e = ForceDeflection::new(&zero, 0.05).unwrap_err();
        assert!(matches!(e, FdfError::Torque { index: 0, .. }), "{e}");
        assert!(e.to_string().contains("> 0 N·m"));
        // Torques not increasing: built by hand (PhaseTable::new refuses them too).
        let mut t = table();
        t.torques[2] = 90.0;
        let e = ForceDeflection::new(&t, 0.05).unwrap_err();
        assert!(matches!(e, FdfError::Torque { index: 2, .. }), "{e}");
        // An STE that shrinks with load at phase 0.5.
        let t = PhaseTable::new(vec![50.0, 100.0], 2, vec![1e-6, 2e-6, 1.5e-6, 1.9e-6]).unwrap();
        let e = ForceDeflection::new(&t, 0.05).unwrap_err();
        assert!(
            matches!(e, FdfError::NotMonotone { phase, .. } if phase == 0.5),
            "{e}"
        );
    }
}
