//! The LTCA's split of the mesh stiffness across the face (THEORY.md §D.6): for each face slice
//! of the LTCA, its share of the mesh stiffness at every mesh phase and torque, so that a mesh
//! cut into slice springs in 3D gives each slice its own phase-dependent stiffness.
//!
//! **Load share (secant).** At phase φ and pinion torque T the LTCA's slice loads P_i (summed
//! over the tooth pairs) add up to F = T/r_b1. The secant stiffness of the tooth pairs is
//! k_p = F/δ_p (δ_p the approach without the hub twist), and slice i carries P_i = k_p,i·δ_p with
//! k_p,i = k_p·P_i/F: the share s_i = P_i/F distributes the pairs' secant stiffness over the
//! face, Σ_i s_i = 1 exactly. Without gaps (no lead modification, no misalignment in the LTCA)
//! P_i = δ_p·Σ k_q over the contacts q of slice i, so s_i is also the share of the contact
//! stiffness: the contact line sweeping across the face.
//!
//! **Tangent share.** The share of the tangent stiffness Σ k_q of the loaded contacts of slice i
//! in the loaded total: the small-motion stiffness split, the same as the load share without
//! gaps (for `law: "tangent"`).

use super::ltca::SteResult;

/// Which stiffness the share splits across the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaceBasis {
    /// The slice loads P_i/F: the split of the secant stiffness F/δ.
    Load,
    /// The loaded contacts' stiffness Σ k_q of each slice over the loaded total: the split of
    /// the tangent stiffness.
    Tangent,
}

/// The share (–) of each LTCA face slice in the mesh stiffness over mesh phase and torque.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaceShare {
    /// Pinion torques of the rows (N·m), ascending.
    pub torques: Vec<f64>,
    /// Mesh positions per period (–); position i at phase i/positions.
    pub positions: usize,
    /// LTCA slices across the face (–); slice i centred at (i + ½)·b/slices from the low-z end.
    pub slices: usize,
    /// Shares (–): `values[(r·positions + i)·slices + j]` for torque row r, position i, slice j;
    /// they sum to 1 over j.
    pub values: Vec<f64>,
}

/// The load and tangent shares of one LTCA (an STE or an STE table).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaceShares {
    /// The split of the secant stiffness ([`FaceBasis::Load`]).
    pub load: FaceShare,
    /// The split of the tangent stiffness ([`FaceBasis::Tangent`]).
    pub tangent: FaceShare,
}

impl FaceShares {
    /// The share of `basis`.
    pub fn get(&self, basis: FaceBasis) -> &FaceShare {
        match basis {
            FaceBasis::Load => &self.load,
            FaceBasis::Tangent => &self.tangent,
        }
    }

    /// The shares of LTCA results at ascending torques (one row each; all with the same
    /// positions and slices, as [`super::ste_table`]'s rows).
    pub fn from_rows(rows: &[SteResult]) -> FaceShares {
        let mut load = rows[0].face_share_row(FaceBasis::Load);
        let mut tangent = rows[0].face_share_row(FaceBasis::Tangent);
        for r in &rows[1..] {
            load.push_row(r.torque, &r.face_share_row(FaceBasis::Load).values);
            tangent.push_row(r.torque, &r.face_share_row(FaceBasis::Tangent).values);
        }
        FaceShares { load, tangent }
    }
}

impl FaceShare {
    fn push_row(&mut self, torque: f64, values: &[f64]) {
        self.torques.push(torque);
        self.values.extend_from_slice(values);
    }

    /// Position-major shares of torque row `r`: `positions × slices` values.
    pub fn row(&self, r: usize) -> &[f64] {
        let len = self.positions * self.slices;
        &self.values[r * len..(r + 1) * len]
    }

    /// The shares at `torque` (N·m), linear between rows; outside the rows the nearest row
    /// (the share changes slowly with the load; the stiffness law itself is what the run
    /// checks against its table's range).
    pub fn at_torque(&self, torque: f64) -> Vec<f64> {
        let t = &self.torques;
        let last = t.len() - 1;
        if t.len() == 1 || torque <= t[0] {
            return self.row(0).to_vec();
        }
        if torque >= t[last] {
            return self.row(last).to_vec();
        }
        let r = t.partition_point(|&x| x <= torque) - 1;
        let f = (torque - t[r]) / (t[r + 1] - t[r]);
        self.row(r)
            .iter()
            .zip(self.row(r + 1))
            .map(|(a, b)| a + f * (b - a))
            .collect()
    }

    /// The share of `n` equal slices of the same face (n ≤ `slices`): slice j of n covers
    /// [j/n, (j+1)/n) of the face and takes each LTCA slice in the part of its width inside
    /// it (the load uniform within an LTCA slice), so the n shares still sum to 1. Returns, per
    /// slice j, the row over the positions of `shares` (position-major, as [`FaceShare::row`]).
    pub fn coarsen(&self, shares: &[f64], n: usize) -> Vec<Vec<f64>> {
        let big = self.slices;
        let mut out = vec![vec![0.0; self.positions]; n];
        for (j, row) in out.iter_mut().enumerate() {
            let (lo, hi) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
            let weights: Vec<(usize, f64)> = (0..big)
                .filter_map(|i| {
                    let (a, b) = (i as f64 / big as f64, (i + 1) as f64 / big as f64);
                    let w = (hi.min(b) - lo.max(a)) * big as f64;
                    (w > 1e-12).then_some((i, w.min(1.0)))
                })
                .collect();
            for (p, v) in row.iter_mut().enumerate() {
                *v = weights.iter().map(|&(i, w)| w * shares[p * big + i]).sum();
            }
        }
        out
    }
}

impl SteResult {
    /// The share of each face slice in the mesh stiffness at this torque (THEORY.md §D.6):
    /// `basis` Load splits the secant stiffness by the slice loads P_i/F, Tangent the tangent
    /// stiffness by the slices' loaded contact stiffness.
    pub fn face_share_row(&self, basis: FaceBasis) -> FaceShare {
        let (np, ns) = (self.phase.len(), self.slices);
        let mut values = vec![0.0; np * ns];
        for i in 0..np {
            let row = &mut values[i * ns..(i + 1) * ns];
            match basis {
                FaceBasis::Load => {
                    for (q, p) in self.slice_load[i].iter().enumerate() {
                        row[q % ns] += p / self.force;
                    }
                }
                FaceBasis::Tangent => {
                    for (q, k) in self.slice_tangent[i].iter().enumerate() {
                        row[q % ns] += k;
                    }
                    let total: f64 = row.iter().sum();
                    row.iter_mut().for_each(|v| *v /= total);
                }
            }
        }
        FaceShare {
            torques: vec![self.torque],
            positions: np,
            slices: ns,
            values,
        }
    }

    /// The load and tangent shares of this result (one torque row).
    pub fn face_shares(&self) -> FaceShares {
        FaceShares::from_rows(std::slice::from_ref(self))
    }
}

#[cfg(test)]
mod tests {
    use crate::stiffness::{paper_pair, ste, SteOptions};

    /// Σ_j of the shares is 1 at every position for both bases; without gaps the load and
    /// tangent shares agree (module doc). Tolerances: roundoff of a sum of ≤ 100 terms.
    #[test]
    fn shares_sum_to_one_and_agree_without_gaps() {
        let r = ste(
            &paper_pair(),
            &SteOptions {
                torque: 100.0,
                ..SteOptions::default()
            },
        )
        .unwrap();
        let s = r.face_shares();
        for i in 0..s.load.positions {
            let (l, t) = (
                &s.load.values[i * s.load.slices..(i + 1) * s.load.slices],
                &s.tangent.values[i * s.load.slices..(i + 1) * s.load.slices],
            );
            assert!((l.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!((t.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            for (a, b) in l.iter().zip(t) {
                assert!((a - b).abs() < 1e-12, "{a} vs {b}");
            }
        }
        // Coarsened to 7 slices (not a divisor of 50) the shares still sum to 1.
        let c = s.load.coarsen(s.load.row(0), 7);
        for p in 0..s.load.positions {
            let sum: f64 = c.iter().map(|row| row[p]).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{sum}");
        }
    }
}
