//! Loaded tooth contact analysis (LTCA): static transmission error and mesh stiffness.
//!
//! **Slices and kinematics.** The face (common width b) is cut into N slices of width Δb,
//! slice j at z_j = (j + ½)Δb (z along the shaft axis from the face end with the lower axial
//! coordinate). Each slice is a spur pair of the transverse profile. The pinion drives, turning
//! about +z; for a right-hand pinion (β1 > 0) the transverse section at larger z is ahead, so
//! the contact of slice j lags the leading end (z = b) by d_j = (b − z_j) tan|β_b| along the
//! transverse line of action (for a left-hand pinion the leading end is z = 0, d_j = z_j tan|β_b|).
//! Tooth pair n (n = 0, 1, …) at mesh phase φ has, on slice j, the progress
//! s = φ + n − d_j / p_bt (mesh periods since that slice entered contact), and is in contact
//! for 0 ≤ s < ε_α. A helical slice's contact line covers s ± ½Δb tan|β_b|/p_bt; at the ends of
//! the path only the part inside [0, ε_α) is loaded (its stiffness is scaled by that share and
//! evaluated at the middle of that part), which makes k(φ) continuous and the slice
//! discretisation error second order instead of first.
//!
//! **Mesh phase.** φ ∈ [0, 1) is the fraction of a mesh period 2π/z1 of pinion rotation;
//! φ = 0 is the instant the leading end of the reference pair (n = 0) enters contact at the
//! start of the path of contact A (the wheel tip). For spur gears that is the start of contact
//! of that pair.
//!
//! * [`Convention::Exact`]: ℓ1 = ℓ_A + s p_bt (rolling is linear in the roll length) and
//!   ℓ2 = T1T2 − ℓ1.
//! * [`Convention::Ross`]: as ROSS, the pinion pressure angle runs linearly from its form circle,
//!   α1 = α_F1 + s (α_a1 − α_F1)/ε_α, and the wheel's α2 = α_a2 − (z1/z2) s (α_a1 − α_F1)/ε_α;
//!   ℓ_i = r_bi tan α_i.
//!
//! **Slice stiffness.** k_j = Δb / (c1(ℓ1) + c2(ℓ2) + c_h/cos β_b): c_i the tooth compliances per
//! unit width ([`ToothCompliance`]) and c_h = 2[(1−ν1²)/E1 + (1−ν2²)/E2]/π the Hertz compliance
//! per unit contact length; the contact line of a slice is Δb/cos β_b long and its normal
//! stiffness maps to the transverse line of action by cos² β_b, hence the factor 1/cos β_b.
//! Tooth bending etc. use the transverse profile and the transverse force (the usual slice
//! model, our choice).
//!
//! **Gear bodies** (THEORY §A.10). Under [`Convention::Exact`] the twist of each gear body about
//! its hub, c_hub,i ([`super::tooth::hub_compliance`]), turns all teeth of that gear alike, so it
//! is one compliance in series with the loaded contacts: δ = δ_pairs(F) + (c_hub,1 + c_hub,2) F,
//! exact because a rigid twist moves every contact point by the same approach and leaves the
//! gaps unchanged. [`Convention::Ross`] has no separate hub term.
//!
//! **STE by component.** With slice loads P_j and contact compliances c_j = Σ_c c_j,c (Hertz,
//! bending, shear, axial and foundation of both teeth), δ = g_j + P_j c_j on every loaded slice,
//! and Σ_j P_j = F gives δ = Σ_j P_j g_j / F + Σ_c Σ_j P_j² c_j,c / F + c_hub F exactly: the
//! STE splits into a share per component (twice its strain energy over F) and a share of the
//! gaps ([`SteResult::parts`], [`STE_PARTS`]).
//!
//! **Load sharing.** With initial gaps g_j ≥ 0 ([`super::modify`]), the transverse approach δ
//! solves Σ k_j max(δ − g_j, 0) = F, F = T / r_b1, exactly: sort the gaps, the left side is
//! piecewise linear and increasing in δ.
//!
//! **STE CONVENTION.** The STE is δ in metres along the transverse line of action
//! (= r_b1 × pinion rotation), including the geometric TE of the modifications. The TVMS is the
//! secant k = F/δ = T/(STE·r_b1) (the paper's eq. 4); the tangent stiffness Σ k_j of the active
//! slices is given too (they differ when gaps exist). A 3D mesh spring along the contact normal
//! uses k_n = k / cos² β_b.

use super::modify::Gaps;
use super::tooth::{hertz_compliance, Convention, ToothCompliance};
use super::{Modifications, StiffnessError};
use crate::geometry::Pair;
use crate::table::PhaseTable;
use rayon::prelude::*;

/// Names of the STE shares in [`SteResult::parts`], in order: Hertz, then bending, shear, axial,
/// foundation and hub twist of the pinion and of the wheel, then the gaps (modifications and
/// misalignment).
pub const STE_PARTS: [&str; 12] = [
    "hertz",
    "bending_pinion",
    "shear_pinion",
    "axial_pinion",
    "foundation_pinion",
    "hub_pinion",
    "bending_wheel",
    "shear_wheel",
    "axial_wheel",
    "foundation_wheel",
    "hub_wheel",
    "gaps",
];

/// Options of an STE computation (serde spec).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SteOptions {
    /// Pinion torque T (N·m), > 0 (ignored by [`ste_table`], which takes a list).
    pub torque: f64,
    /// Mesh positions per mesh period (–), default 64.
    pub positions: usize,
    /// Slices across the face (–); `None` = 50 for helical pairs, 1 for spur pairs.
    pub slices: Option<usize>,
    /// Flank modifications of both gears.
    pub modifications: Modifications,
    /// Mesh misalignment f (m), see [`super::modify`] for the convention.
    pub misalignment: f64,
    /// Modelling conventions.
    pub convention: Convention,
}

impl Default for SteOptions {
    fn default() -> Self {
        SteOptions {
            torque: 0.0,
            positions: 64,
            slices: None,
            modifications: Modifications::default(),
            misalignment: 0.0,
            convention: Convention::Exact,
        }
    }
}

/// STE and mesh stiffness over one mesh period at one torque.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SteResult {
    /// Pinion torque T (N·m).
    pub torque: f64,
    /// Transverse base-tangent force F = T / r_b1 (N).
    pub force: f64,
    /// Mesh phase of each position, i/positions (fraction of a mesh period).
    pub phase: Vec<f64>,
    /// Static transmission error δ along the transverse line of action (m).
    pub ste: Vec<f64>,
    /// Secant mesh stiffness k = F/δ (N/m, transverse line of action).
    pub k: Vec<f64>,
    /// Tangent mesh stiffness Σ k_j of the loaded slices (N/m).
    pub k_tangent: Vec<f64>,
    /// Load per slice (N): `slice_load[i][n * slices + j]` for tooth pair n, slice j at position i.
    pub slice_load: Vec<Vec<f64>>,
    /// Stiffness of each loaded contact (N/m, 0 when unloaded), indexed as `slice_load`: the
    /// tangent stiffness split across the face (`super::face`); not serialized.
    #[serde(skip)]
    pub slice_tangent: Vec<Vec<f64>>,
    /// Number of tooth pairs n in `slice_load` (–).
    pub pairs: usize,
    /// Number of slices across the face (–).
    pub slices: usize,
    /// Slice width Δb (m).
    pub slice_width: f64,
    /// The STE split by compliance at each position (m, summing to `ste`): the shares named by
    /// [`STE_PARTS`] (THEORY §A.10).
    pub parts: Vec<[f64; 12]>,
    /// Hub-twist compliance of the pinion and the wheel, in series with the mesh (m/N).
    pub hub_compliance: [f64; 2],
    /// Warnings from the tooth models.
    pub warnings: Vec<String>,
}

/// Amplitudes and phases of harmonics 1..=n of samples over one period:
/// x(φ) ≈ mean + Σ A_h cos(2π h φ + ψ_h); returns (A_h, ψ_h) in the unit of x and rad.
pub fn harmonics_of(x: &[f64], n: usize) -> Vec<(f64, f64)> {
    let len = x.len() as f64;
    (1..=n)
        .map(|h| {
            let (mut re, mut im) = (0.0, 0.0);
            for (i, v) in x.iter().enumerate() {
                let a = -2.0 * std::f64::consts::PI * (h * i) as f64 / len;
                re += v * a.cos();
                im += v * a.sin();
            }
            let (re, im) = (re / len, im / len);
            (2.0 * re.hypot(im), im.atan2(re))
        })
        .collect()
}

impl SteResult {
    /// Mean STE over the period (m).
    pub fn mean(&self) -> f64 {
        self.ste.iter().sum::<f64>() / self.ste.len() as f64
    }

    /// Peak-to-peak STE (m).
    pub fn ptp(&self) -> f64 {
        let (lo, hi) = self
            .ste
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        hi - lo
    }

    /// Mean of the secant mesh stiffness k over the period (N/m).
    pub fn k_mean(&self) -> f64 {
        self.k.iter().sum::<f64>() / self.k.len() as f64
    }

    /// Mean over the period of the secant stiffness of the tooth pairs alone, F/(δ − c_hub F),
    /// without the hub twist of both bodies (N/m; THEORY §A.10).
    pub fn k_mean_pairs(&self) -> f64 {
        let c = self.hub_compliance[0] + self.hub_compliance[1];
        let n = self.ste.len() as f64;
        self.ste
            .iter()
            .map(|d| self.force / (d - c * self.force))
            .sum::<f64>()
            / n
    }

    /// STE share `part` (an index into [`STE_PARTS`]) over the period (m).
    pub fn part(&self, part: usize) -> Vec<f64> {
        self.parts.iter().map(|p| p[part]).collect()
    }

    /// STE harmonics 1..=n of the mesh frequency as (amplitude m, phase rad), see [`harmonics_of`].
    pub fn harmonics(&self, n: usize) -> Vec<(f64, f64)> {
        harmonics_of(&self.ste, n)
    }

    /// Load across the face at position `i`, summed over the tooth pairs, per slice (N).
    pub fn face_load(&self, i: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.slices];
        for (q, v) in self.slice_load[i].iter().enumerate() {
            out[q % self.slices] += v;
        }
        out
    }

    /// Centre of every slice across the face, measured from the low-z face end (m).
    pub fn slice_positions(&self) -> Vec<f64> {
        (0..self.slices)
            .map(|j| (j as f64 + 0.5) * self.slice_width)
            .collect()
    }

    /// This result as a one-torque [`SteTable`] (base radius r_b1 = T/F, m).
    pub fn to_table(&self) -> Result<SteTable, crate::table::TableError> {
        Ok(SteTable {
            ste: PhaseTable::new(vec![self.torque], self.ste.len(), self.ste.clone())?,
            k: PhaseTable::new(vec![self.torque], self.k.len(), self.k.clone())?,
            base_radius: self.force.recip() * self.torque,
            face: Some(self.face_shares()),
        })
    }
}

/// STE and mesh stiffness tables over mesh phase and torque.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SteTable {
    /// STE δ(φ, T) along the transverse line of action (m).
    pub ste: PhaseTable,
    /// Secant mesh stiffness k(φ, T) = T/(δ r_b1) (N/m).
    pub k: PhaseTable,
    /// Pinion base radius r_b1 (m).
    pub base_radius: f64,
    /// The LTCA's split of the stiffness across the face over phase and torque (THEORY.md
    /// §D.6), for a 3D mesh cut into slices; `None` for an imported table.
    #[serde(skip)]
    pub face: Option<super::face::FaceShares>,
}

impl SteTable {
    /// The tables as CSV text, one row per phase and torque: `phase,torque,ste_m,k`
    /// (phase in mesh cycles, N·m, m, N/m); re-importable with [`super::import_ste`].
    pub fn to_csv(&self) -> String {
        let mut out = String::from("phase,torque,ste_m,k\n");
        for (j, torque) in self.ste.torques.iter().enumerate() {
            let (ste, k) = (self.ste.row(j), self.k.row(j));
            for i in 0..self.ste.n {
                out.push_str(&format!(
                    "{},{},{},{}\n",
                    i as f64 / self.ste.n as f64,
                    torque,
                    ste[i],
                    k[i]
                ));
            }
        }
        out
    }

    /// Mean mesh stiffness of each torque row over the mesh period (N/m).
    pub fn k_means(&self) -> Vec<f64> {
        (0..self.k.torque_count())
            .map(|j| self.k.row(j).iter().sum::<f64>() / self.k.n as f64)
            .collect()
    }
}

/// Contacts of every position, sorted by gap: the torque-independent part of the LTCA.
struct MeshModel {
    positions: usize,
    slices: usize,
    pairs: usize,
    slice_width: f64,
    /// Per position, the range into the flat arrays.
    offsets: Vec<usize>,
    gap: Vec<f64>,
    stiff: Vec<f64>,
    index: Vec<usize>,
    /// Compliance of each contact by component (m/N): Hertz, pinion bending, shear, axial,
    /// foundation, wheel bending, shear, axial, foundation.
    comp: Vec<[f64; 9]>,
    /// Hub-twist compliances of the pinion and the wheel (m/N).
    hub: [f64; 2],
    warnings: Vec<String>,
}

fn check_counts(opts: &SteOptions, pair: &Pair) -> Result<(usize, usize), StiffnessError> {
    if !(4..=100_000).contains(&opts.positions) {
        return Err(StiffnessError::Positions {
            value: opts.positions,
        });
    }
    let spur = pair.base_helix_angle.abs() < 1e-12;
    let slices = opts.slices.unwrap_or(if spur { 1 } else { 50 });
    if !(1..=10_000).contains(&slices) {
        return Err(StiffnessError::Slices { value: slices });
    }
    Ok((opts.positions, slices))
}

impl MeshModel {
    fn new(pair: &Pair, opts: &SteOptions) -> Result<MeshModel, StiffnessError> {
        let (positions, slices) = check_counts(opts, pair)?;
        let gaps = Gaps::new(pair, &opts.modifications, opts.misalignment)?;
        let conv = opts.convention;
        let (p1, p2) = (&pair.pinion, &pair.wheel);
        let c1 = ToothCompliance::new(p1, conv)?;
        let c2 = ToothCompliance::new(p2, conv)?;
        let mut warnings: Vec<String> = pair.warnings.clone();
        warnings.extend(c1.warnings.iter().cloned());
        warnings.extend(c2.warnings.iter().cloned());
        let cbb = pair.base_helix_angle.cos();
        let ch = 2.0 * hertz_compliance(&p1.spec.material, &p2.spec.material)
            / std::f64::consts::PI
            / cbb;
        let b = pair.face_width;
        let db = b / slices as f64;
        let pbt = pair.base_pitch;
        let tb = pair.base_helix_angle.abs().tan();
        let right = pair.base_helix_angle >= 0.0;
        let eps = pair.contact_ratio;
        let pairs = (pair.total_contact_ratio.ceil() as usize) + 1;
        // Lags d_j / p_bt in mesh periods.
        let lag: Vec<f64> = (0..slices)
            .map(|j| {
                let z = (j as f64 + 0.5) * db;
                (if right { b - z } else { z }) * tb / pbt
            })
            .collect();
        // Half extent of a slice's contact line in mesh periods.
        let hs = 0.5 * db * tb / pbt;
        // ROSS angle map constants.
        let (rb1, rb2) = (p1.base_radius, p2.base_radius);
        let af1 = (rb1 / p1.form_radius).acos();
        let aa1 = (rb1 / p1.tip_radius).acos();
        let aa2 = (rb2 / p2.tip_radius).acos();
        let dmesh = (aa1 - af1) / eps;
        let u = p1.teeth as f64 / p2.teeth as f64;
        let mut offsets = Vec::with_capacity(positions + 1);
        let (mut gap, mut stiff, mut index, mut comp) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut order: Vec<(f64, f64, usize, [f64; 9])> = Vec::new();
        offsets.push(0);
        for i in 0..positions {
            let phi = i as f64 / positions as f64;
            order.clear();
            for n in 0..pairs {
                for (j, lj) in lag.iter().enumerate() {
                    // The slice's contact line spans progress [s − hs, s + hs]; only the part
                    // inside the path of contact [0, ε_α) carries load, evaluated at its middle.
                    let s = phi + n as f64 - lj;
                    let (lo, hi) = ((s - hs).max(0.0), (s + hs).min(eps));
                    let share = if hs > 0.0 {
                        (hi - lo) / (2.0 * hs)
                    } else if (0.0..eps).contains(&s) {
                        1.0
                    } else {
                        0.0
                    };
                    if share <= 0.0 {
                        continue;
                    }
                    let s = if hs > 0.0 { 0.5 * (lo + hi) } else { s };
                    let (l1, l2) = match conv {
                        Convention::Exact => {
                            let l1 = pair.contact_start + s * pbt;
                            (l1, pair.line_of_action - l1)
                        }
                        Convention::Ross => (
                            rb1 * (af1 + s * dmesh).tan(),
                            rb2 * (aa2 - u * s * dmesh).tan(),
                        ),
                    };
                    let (a1, a2) = (c1.components_at(l1), c2.components_at(l2));
                    let w = share * db;
                    let parts = [
                        ch / w,
                        a1[0] / w,
                        a1[1] / w,
                        a1[2] / w,
                        a1[3] / w,
                        a2[0] / w,
                        a2[1] / w,
                        a2[2] / w,
                        a2[3] / w,
                    ];
                    let k = w / (a1.iter().sum::<f64>() + a2.iter().sum::<f64>() + ch);
                    let z = (j as f64 + 0.5) * db;
                    order.push((gaps.gap(l1, l2, z), k, n * slices + j, parts));
                }
            }
            order.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(g, k, q, c) in &order {
                gap.push(g);
                stiff.push(k);
                index.push(q);
                comp.push(c);
            }
            offsets.push(gap.len());
        }
        Ok(MeshModel {
            positions,
            slices,
            pairs,
            slice_width: db,
            offsets,
            gap,
            stiff,
            index,
            comp,
            hub: [c1.hub, c2.hub],
            warnings,
        })
    }

    /// Approach of the contacts δ_pairs and their tangent stiffness Σk_j at position `i` under
    /// force `f` (N), without the hub twist; the loaded prefix length of the sorted contacts is
    /// returned too.
    #[inline]
    fn solve_pairs(&self, i: usize, f: f64) -> (f64, f64, usize) {
        let (a, b) = (self.offsets[i], self.offsets[i + 1]);
        let (g, k) = (&self.gap[a..b], &self.stiff[a..b]);
        let (mut ks, mut kg) = (0.0, 0.0);
        for q in 0..g.len() {
            ks += k[q];
            kg += k[q] * g[q];
            let d = (f + kg) / ks;
            if q + 1 == g.len() || d <= g[q + 1] {
                return (d, ks, q + 1);
            }
        }
        (f64::INFINITY, 0.0, 0)
    }

    /// The load share P_j/F and the tangent share of each face slice (summed over the tooth
    /// pairs) at position `i` under force `f` (N), into `load` and `tangent` (`super::face`).
    fn face_row(&self, i: usize, f: f64, load: &mut [f64], tangent: &mut [f64]) {
        let (dp, ks, active) = self.solve_pairs(i, f);
        let a = self.offsets[i];
        for q in a..a + active {
            let j = self.index[q] % self.slices;
            load[j] += self.stiff[q] * (dp - self.gap[q]) / f;
            tangent[j] += self.stiff[q] / ks;
        }
    }

    /// Approach δ (m) and tangent stiffness (N/m) at position `i` under force `f` (N), the hub
    /// twist in series with the contacts; the loaded prefix length too.
    #[inline]
    fn solve(&self, i: usize, f: f64) -> (f64, f64, usize) {
        let (d, ks, active) = self.solve_pairs(i, f);
        let c = self.hub[0] + self.hub[1];
        (d + c * f, 1.0 / (1.0 / ks + c), active)
    }
}

fn check_torque(t: f64) -> Result<(), StiffnessError> {
    if t.is_finite() && t > 0.0 {
        Ok(())
    } else {
        Err(StiffnessError::Torque { value: t })
    }
}

/// STE and mesh stiffness of `pair` over one mesh period at `opts.torque`.
pub fn ste(pair: &Pair, opts: &SteOptions) -> Result<SteResult, StiffnessError> {
    check_torque(opts.torque)?;
    let model = MeshModel::new(pair, opts)?;
    let f = opts.torque / pair.pinion.base_radius;
    let n = model.positions;
    let mut tangents = Vec::with_capacity(n);
    let (mut ste, mut k, mut kt, mut loads) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut parts = Vec::with_capacity(n);
    for i in 0..n {
        let (d, ks, active) = model.solve(i, f);
        let dp = d - (model.hub[0] + model.hub[1]) * f;
        let mut load = vec![0.0; model.pairs * model.slices];
        let mut tangent = vec![0.0; model.pairs * model.slices];
        let mut part = [0.0; 12];
        let a = model.offsets[i];
        for q in a..a + active {
            let p = model.stiff[q] * (dp - model.gap[q]);
            load[model.index[q]] = p;
            tangent[model.index[q]] = model.stiff[q];
            // δ = Σ P_j g_j / F + Σ_c Σ_j P_j² c_j,c / F + c_hub F (module doc).
            let c = &model.comp[q];
            let w = p * p / f;
            part[0] += w * c[0];
            for m in 0..4 {
                part[1 + m] += w * c[1 + m];
                part[6 + m] += w * c[5 + m];
            }
            part[11] += p * model.gap[q] / f;
        }
        part[5] = model.hub[0] * f;
        part[10] = model.hub[1] * f;
        ste.push(d);
        k.push(f / d);
        kt.push(ks);
        loads.push(load);
        tangents.push(tangent);
        parts.push(part);
    }
    Ok(SteResult {
        torque: opts.torque,
        force: f,
        phase: (0..n).map(|i| i as f64 / n as f64).collect(),
        ste,
        k,
        k_tangent: kt,
        slice_load: loads,
        slice_tangent: tangents,
        pairs: model.pairs,
        slices: model.slices,
        slice_width: model.slice_width,
        parts,
        hub_compliance: model.hub,
        warnings: model.warnings,
    })
}

/// STE and secant stiffness tables of `pair` at ascending positive `torques` (N·m), with the
/// other settings from `opts` (its `torque` is ignored). Torques are solved in parallel.
pub fn ste_table(
    pair: &Pair,
    torques: &[f64],
    opts: &SteOptions,
) -> Result<SteTable, StiffnessError> {
    let bad = torques.is_empty()
        || torques.iter().any(|t| !(t.is_finite() && *t > 0.0))
        || torques.windows(2).any(|w| w[1] <= w[0]);
    if bad {
        return Err(StiffnessError::Torques {
            given: torques.to_vec(),
        });
    }
    let model = MeshModel::new(pair, opts)?;
    let rb = pair.pinion.base_radius;
    let n = model.positions;
    let ns = model.slices;
    // Per torque: STE, k, load share, tangent share.
    type Row = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);
    let rows: Vec<Row> = torques
        .par_iter()
        .map(|&t| {
            let f = t / rb;
            let (mut ste, mut k) = (Vec::with_capacity(n), Vec::with_capacity(n));
            let (mut load, mut tangent) = (vec![0.0; n * ns], vec![0.0; n * ns]);
            for i in 0..n {
                let d = model.solve(i, f).0;
                ste.push(d);
                k.push(f / d);
                model.face_row(
                    i,
                    f,
                    &mut load[i * ns..(i + 1) * ns],
                    &mut tangent[i * ns..(i + 1) * ns],
                );
            }
            (ste, k, load, tangent)
        })
        .collect();
    let mut ste_v = Vec::with_capacity(n * torques.len());
    let mut k_v = Vec::with_capacity(n * torques.len());
    let share = || super::face::FaceShare {
        torques: torques.to_vec(),
        positions: n,
        slices: ns,
        values: Vec::with_capacity(n * ns * torques.len()),
    };
    let mut face = super::face::FaceShares {
        load: share(),
        tangent: share(),
    };
    for (s, k, l, t) in rows {
        ste_v.extend(s);
        k_v.extend(k);
        face.load.values.extend(l);
        face.tangent.values.extend(t);
    }
    Ok(SteTable {
        ste: PhaseTable::new(torques.to_vec(), n, ste_v)?,
        k: PhaseTable::new(torques.to_vec(), n, k_v)?,
        base_radius: rb,
        face: Some(face),
    })
}

#[cfg(test)]
#[path = "ltca_tests.rs"]
mod tests;
