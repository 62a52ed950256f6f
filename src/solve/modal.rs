//! Natural modes of an assembled gearbox: K̄ φ = ω² M φ with every mesh at its mean stiffness.
//!
//! Small models (≤ 400 DOFs, or when asked) use the dense Cholesky reduction, larger ones the
//! shift-invert thick-restart block Lanczos solver (`crate::fe::eigen`, docs/THEORY.md §G.1). Shapes are mass-normalised
//! (φᵀMφ = 1). Each mode's strain energy ½φᵀK̄φ is split into the meshes, each shaft's bending,
//! torsion and axial parts (element DOF groups, which the Timoshenko element does not couple),
//! each bearing and each brake; the shares sum to 1 and name the mode. Allowed rigid rolling
//! motions (trains with a load inertia) appear first, exactly, at 0 Hz, flagged `rigid`; while
//! solving they are lifted to (2π·100 Hz)² by K + κ Σ (Mφ_r)(Mφ_r)ᵀ, which leaves the elastic
//! modes unchanged and keeps the shift-inverted solvers accurate.
//! Gyroscopic terms are not included (see `crate::solve::campbell`).

use crate::fe::eigen::{dense_modes, krylov_modes, EigenPairs};
use crate::fe::sparse::{add_rank_one, from_triplets, mul_vec, to_dense, triplets_of};
use crate::fe::timoshenko::{self, part_of, Part};
use crate::fe::{FeError, System};
use faer::Mat;

/// Which eigensolver to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EigenMethod {
    /// Dense up to 400 DOFs, Krylov above.
    Auto,
    /// Dense Cholesky reduction.
    Dense,
    /// Shift-invert thick-restart block Lanczos.
    Krylov,
}

/// Settings of [`modes`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModalParams {
    /// Number of lowest modes wanted (–).
    pub count: usize,
    /// Eigensolver.
    pub method: EigenMethod,
    /// Residual tolerance of the Krylov solver, ‖OPφ − θφ‖_M/θ of each mode (–).
    pub tolerance: f64,
}

impl ModalParams {
    /// The `count` lowest modes, automatic solver, tolerance 1e-8.
    pub fn lowest(count: usize) -> Self {
        ModalParams {
            count,
            method: EigenMethod::Auto,
            tolerance: 1e-8,
        }
    }
}

/// λ (rad²/s²) the allowed rigid modes are lifted to while solving: (2π·100 Hz)².
const RIGID_LIFT: f64 = 4.0 * std::f64::consts::PI * std::f64::consts::PI * 1e4;

/// Strain-energy shares of one mode (–, each in 0..1, summing to 1).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyShares {
    /// Per mesh.
    pub meshes: Vec<f64>,
    /// Per shaft, bending (both planes, with shear).
    pub shaft_bending: Vec<f64>,
    /// Per shaft, torsion.
    pub shaft_torsion: Vec<f64>,
    /// Per shaft, axial.
    pub shaft_axial: Vec<f64>,
    /// Per bearing.
    pub bearings: Vec<f64>,
    /// Per brake.
    pub brakes: Vec<f64>,
}

/// One natural mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    /// Natural frequency (Hz).
    pub frequency: f64,
    /// Circular frequency ω (rad/s).
    pub omega: f64,
    /// Mass-normalised shape (m/√kg, rad/√(kg·m²)), length n_dof.
    pub shape: Vec<f64>,
    /// Strain-energy shares (empty vectors for a rigid mode).
    pub energy: EnergyShares,
    /// Name of the dominant share, e.g. "shaft `output` bending (62 %)".
    pub label: String,
    /// True for an allowed rigid rolling motion (0 Hz).
    pub rigid: bool,
}

/// Result of [`modes`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModalResults {
    /// Modes, ascending in frequency.
    pub modes: Vec<Mode>,
}

impl ModalResults {
    /// Natural frequencies (Hz).
    pub fn frequencies(&self) -> Vec<f64> {
        self.modes.iter().map(|m| m.frequency).collect()
    }
}

/// `k` with the allowed rigid modes φ_r of `sys` lifted to λ = (2π·100 Hz)² (rad²/s²):
/// K' = K + κ Σ (Mφ_r)(Mφ_r)ᵀ leaves every elastic mode (M-orthogonal to φ_r) unchanged. Without
/// it the shift-inverted operator's norm would be 1/|σ| and modes far above 1 Hz would lose
/// accuracy (THEORY.md §G.1). `k` itself when there is no rigid mode.
pub(crate) fn lift_rigid(
    sys: &System,
    k: faer::sparse::SparseColMat<usize, f64>,
) -> faer::sparse::SparseColMat<usize, f64> {
    if sys.rigid_modes.is_empty() {
        return k;
    }
    let mut mphi = vec![0.0; sys.n_dof];
    let mut t = triplets_of(&k);
    for r in &sys.rigid_modes {
        mul_vec(&sys.mass, r, &mut mphi);
        let g: Vec<(usize, f64)> = mphi
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(i, v)| (i, *v))
            .collect();
        add_rank_one(&mut t, &g, RIGID_LIFT);
    }
    from_triplets(sys.n_dof, &t)
}

/// The eigenpairs of a [`lift_rigid`] stiffness as those of the unlifted one: the exact rigid
/// modes first (λ = 0), then the `solved` modes that are not lifted rigid ones (M-projection on
/// the rigid span ≤ 1/2), at most `count` in all.
pub(crate) fn with_exact_rigid(sys: &System, solved: EigenPairs, count: usize) -> EigenPairs {
    let mut mphi = vec![0.0; sys.n_dof];
    let mut pairs = EigenPairs::default();
    for r in &sys.rigid_modes {
        pairs.values.push(0.0);
        pairs.vectors.push(r.clone());
    }
    for (lam, v) in solved.values.into_iter().zip(solved.vectors) {
        mul_vec(&sys.mass, &v, &mut mphi);
        let proj: f64 = sys
            .rigid_modes
            .iter()
            .map(|r| r.iter().zip(&mphi).map(|(a, b)| a * b).sum::<f64>().powi(2))
            .sum();
        if proj <= 0.5 && pairs.values.len() < count.min(sys.n_dof) {
            pairs.values.push(lam);
            pairs.vectors.push(v);
        }
    }
    pairs
}

/// The lowest natural modes of `sys` with mean mesh stiffness.
pub fn modes(sys: &System, params: &ModalParams) -> Result<ModalResults, FeError> {
    let k = lift_rigid(sys, sys.stiffness_with_mean_mesh());
    let nr = sys.rigid_modes.len();
    let use_dense = match params.method {
        EigenMethod::Dense => true,
        EigenMethod::Krylov => false,
        EigenMethod::Auto => sys.n_dof <= 400,
    };
    let want = (params.count + nr).min(sys.n_dof);
    let solved = if use_dense {
        dense_modes(&to_dense(&k), &to_dense(&sys.mass), want)?
    } else {
        krylov_modes(&k, &sys.mass, want, params.tolerance)?
    };
    let pairs = with_exact_rigid(sys, solved, params.count);
    let mut mphi = vec![0.0; sys.n_dof];
    let modes = pairs
        .values
        .iter()
        .zip(pairs.vectors)
        .map(|(&lam, shape)| {
            // rigid if the shape lies in the span of the allowed rigid motions (M-projection)
            mul_vec(&sys.mass, &shape, &mut mphi);
            let proj: f64 = sys
                .rigid_modes
                .iter()
                .map(|r| r.iter().zip(&mphi).map(|(a, b)| a * b).sum::<f64>().powi(2))
                .sum();
            let rigid = proj > 0.5;
            let omega = if rigid { 0.0 } else { lam.max(0.0).sqrt() };
            // a rigid motion has no strain energy to share
            let energy = if rigid {
                EnergyShares::default()
            } else {
                strain_energy_shares(sys, &shape)
            };
            let label = if rigid {
                "rigid rolling".to_string()
            } else {
                label_of(sys, &energy)
            };
            Mode {
                frequency: omega / (2.0 * std::f64::consts::PI),
                omega,
                shape,
                energy,
                label,
                rigid,
            }
        })
        .collect();
    Ok(ModalResults { modes })
}

/// Strain-energy shares of a shape `q` (module doc); all zero if q has no strain energy.
pub fn strain_energy_shares(sys: &System, q: &[f64]) -> EnergyShares {
    let ns = sys.shafts.len();
    let mut e = EnergyShares {
        meshes: vec![0.0; sys.meshes.len()],
        shaft_bending: vec![0.0; ns],
        shaft_torsion: vec![0.0; ns],
        shaft_axial: vec![0.0; ns],
        bearings: vec![0.0; sys.bearings.len()],
        brakes: vec![0.0; sys.brakes.len()],
    };
    for el in &sys.elements {
        let ke = timoshenko::stiffness(&el.section, &el.material, el.length);
        let u: Vec<f64> = (0..12).map(|i| q[6 * el.nodes[i / 6] + i % 6]).collect();
        for i in 0..12 {
            for j in 0..12 {
                if ke[(i, j)] == 0.0 {
                    continue;
                }
                let v = 0.5 * u[i] * ke[(i, j)] * u[j];
                match part_of(i) {
                    Part::Bending => e.shaft_bending[el.shaft] += v,
                    Part::Torsion => e.shaft_torsion[el.shaft] += v,
                    Part::Axial => e.shaft_axial[el.shaft] += v,
                }
            }
        }
    }
    for (i, m) in sys.meshes.iter().enumerate() {
        let d: f64 = m.g.iter().map(|&(j, v)| v * q[j]).sum();
        e.meshes[i] = 0.5 * m.mesh_stiffness * d * d;
        // A sliced mesh's tilt and coupling terms (THEORY.md §D.6).
        if let Some(f) = &m.face {
            let tau: f64 = f.h.iter().map(|&(j, v)| v * q[j]).sum();
            e.meshes[i] += 0.5 * f.energy2(d, tau);
        }
    }
    for (i, b) in sys.bearings.iter().enumerate() {
        e.bearings[i] = (0..6)
            .map(|d| 0.5 * b.stiffness[d] * q[6 * b.node + d].powi(2))
            .sum();
    }
    for (i, b) in sys.brakes.iter().enumerate() {
        e.brakes[i] = 0.5 * b.stiffness * q[b.dof].powi(2);
    }
    let total: f64 = [
        &e.meshes,
        &e.shaft_bending,
        &e.shaft_torsion,
        &e.shaft_axial,
        &e.bearings,
        &e.brakes,
    ]
    .iter()
    .map(|v| v.iter().sum::<f64>())
    .sum();
    if total > 0.0 {
        for v in [
            &mut e.meshes,
            &mut e.shaft_bending,
            &mut e.shaft_torsion,
            &mut e.shaft_axial,
            &mut e.bearings,
            &mut e.brakes,
        ] {
            v.iter_mut().for_each(|x| *x /= total);
        }
    }
    e
}

fn label_of(sys: &System, e: &EnergyShares) -> String {
    let mut best = (String::from("none"), -1.0);
    let mut consider = |name: String, v: f64| {
        if v > best.1 {
            best = (name, v);
        }
    };
    for (i, &v) in e.meshes.iter().enumerate() {
        consider(format!("mesh `{}`", sys.meshes[i].name), v);
    }
    for (i, s) in sys.shafts.iter().enumerate() {
        consider(format!("shaft `{}` bending", s.name), e.shaft_bending[i]);
        consider(format!("shaft `{}` torsion", s.name), e.shaft_torsion[i]);
        consider(format!("shaft `{}` axial", s.name), e.shaft_axial[i]);
    }
    for (i, &v) in e.bearings.iter().enumerate() {
        consider(format!("bearing `{}`", sys.bearings[i].name), v);
    }
    for &v in &e.brakes {
        consider("brake".to_string(), v);
    }
    format!("{} ({:.0} %)", best.0, 100.0 * best.1)
}

/// Modal damping matrix C = M Φ diag(2ζω) Φᵀ M (N·s/m, …) from the computed modes, dense
/// n×n; it damps each computed mode with ratio `ratio` (–) and leaves the others undamped.
pub fn modal_damping(sys: &System, modal: &ModalResults, ratio: f64) -> Mat<f64> {
    let n = sys.n_dof;
    let mut c = Mat::<f64>::zeros(n, n);
    let mut mphi = vec![0.0; n];
    for md in &modal.modes {
        mul_vec(&sys.mass, &md.shape, &mut mphi);
        let w = 2.0 * ratio * md.omega;
        if w == 0.0 {
            continue;
        }
        for j in 0..n {
            let bj = w * mphi[j];
            if bj != 0.0 {
                for i in 0..n {
                    c[(i, j)] += mphi[i] * bj;
                }
            }
        }
    }
    c
}
