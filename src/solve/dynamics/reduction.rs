//! Pseudo-modal reduction with static correction (THEORY.md §E.3).
//!
//! * Free modes Φ of K̄ = K0 + Σ k̄_m g_m g_mᵀ (every mesh at its mean stiffness) and M: the
//!   `n` lowest, or every mode below a cutoff frequency.
//! * Static correction: truncated modes miss the local static flexibility, which sets the mean
//!   mesh force. The basis is therefore augmented with the static responses K̄⁻¹F (to the
//!   reference force) and K̄⁻¹g_m (one attachment vector per mesh), M-orthogonalised against Φ
//!   (dropped when already in its span). A Rayleigh–Ritz step on the augmented basis B gives
//!   coordinates with ΦᵀMΦ = I and ΦᵀK̄Φ = Λ diagonal. With the mesh attachment vectors in the
//!   basis, gᵀK̄⁻¹g — the mesh's static compliance — is reproduced exactly. (When the model has
//!   free rolling, K̄ + σM with σ = (2π·1 Hz)² replaces K̄ in the static solves.)
//! * The mesh stays rank 1 in the reduced space: g_r = Φᵀg, and only (k(t) − k̄)·g_r g_rᵀ plus the
//!   backlash branches enter through the correction force f − k̄δ (κ = k̄ in `laws`).
//! * Damping: C_r = ΦᵀC0Φ (dense r×r, from the bearings, brakes and Rayleigh terms), plus
//!   2ζ√λ_i on the diagonal for modal damping ζ, applied to every coordinate of the basis.
//!
//! The reduced effective matrix (r×r) is factored once like the full one. Up to 96 coordinates
//! the loop uses dense operators instead of the sparse ones (K = Λ, C_r dense or zero, and
//! 1/A_ii when A is diagonal or the explicit A⁻¹ when damping couples the coordinates): at this
//! size the sparse loops cost more than the arithmetic.

use super::results::ReductionInfo;
use super::setup::Prep;
use super::skyline::Skyline;
use super::space::{Csr, PairOp, ReducedOps, Space};
use super::{DynamicsError, Reduction};
use crate::fe::eigen::{dense_modes, krylov_modes, EigenPairs};
use crate::fe::sparse::{add_rank_one, from_triplets, mul_vec, to_dense, triplets_of};
use crate::fe::System;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use std::f64::consts::PI;
use std::time::Instant;

/// Models up to this many DOFs use the dense eigensolver.
const DENSE_LIMIT: usize = 400;
/// Reduced spaces up to this size solve with an explicit inverse of the effective matrix (it is
/// dominated by 4/Δt²·I, so its condition number is close to 1 and the inverse is exact to
/// roundoff).
const DENSE_INVERSE_LIMIT: usize = 96;
/// Relative residual of the Krylov eigensolver.
const KRYLOV_TOL: f64 = 1e-8;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Free modes wanted by `red` (ascending, M-normalised).
pub(crate) fn free_modes(
    k: &faer::sparse::SparseColMat<usize, f64>,
    sys: &System,
    red: Reduction,
) -> Result<EigenPairs, DynamicsError> {
    let n = sys.n_dof;
    let two_pi2 = (2.0 * PI).powi(2);
    if n <= DENSE_LIMIT {
        let mut all = dense_modes(&to_dense(k), &to_dense(&sys.mass), n)?;
        let keep = match red {
            Reduction::Modes(r) => r.min(n),
            Reduction::Cutoff(f) => all.values.iter().filter(|&&l| l < two_pi2 * f * f).count(),
            Reduction::Full => n,
        };
        all.values.truncate(keep);
        all.vectors.truncate(keep);
        return Ok(all);
    }
    // The Krylov solver works on K with the allowed rigid modes lifted off zero, as
    // `crate::solve::modal::modes` (THEORY.md §G.1); they come back exact, at λ = 0, first.
    let nr = sys.rigid_modes.len();
    let lifted = crate::solve::modal::lift_rigid(sys, k.clone());
    let solve = |count: usize| -> Result<EigenPairs, DynamicsError> {
        let p = krylov_modes(&lifted, &sys.mass, (count + nr).min(n), KRYLOV_TOL)?;
        Ok(crate::solve::modal::with_exact_rigid(sys, p, count))
    };
    match red {
        Reduction::Modes(r) => solve(r.min(n)),
        Reduction::Cutoff(f) => {
            let mut count = 20usize.min(n);
            loop {
                let mut p = solve(count)?;
                let below = p.values.iter().filter(|&&l| l < two_pi2 * f * f).count();
                if below < count || count == n {
                    p.values.truncate(below);
                    p.vectors.truncate(below);
                    return Ok(p);
                }
                // Grow in small steps: each count is a new solve, and the cost grows with it.
                count = (count + 8).min(n);
            }
        }
        Reduction::Full => Ok(EigenPairs::default()),
    }
}

/// The reduced space for `red`: (space, what it kept, time spent on modes and basis (s)).
pub(crate) fn reduced_space(
    sys: &System,
    prep: &Prep,
    red: Reduction,
    a0: f64,
    a1: f64,
) -> Result<(Space, ReductionInfo, f64), DynamicsError> {
    let t0 = Instant::now();
    let n = sys.n_dof;
    let mut t = triplets_of(&sys.stiffness);
    for m in &prep.meshes {
        add_rank_one(&mut t, &m.g, m.k_mean);
    }
    let kbar = from_triplets(n, &t);
    let modes = free_modes(&kbar, sys, red)?;
    let n_modes = modes.vectors.len();
    let highest = modes
        .values
        .last()
        .map_or(0.0, |l| l.max(0.0).sqrt() / (2.0 * PI));

    // Static correction vectors.
    let sigma = if sys.rigid_modes.is_empty() {
        0.0
    } else {
        (2.0 * PI).powi(2)
    };
    let mut ts = t.clone();
    if sigma > 0.0 {
        ts.extend(
            triplets_of(&sys.mass)
                .into_iter()
                .map(|e| faer::sparse::Triplet::new(e.row, e.col, sigma * e.val)),
        );
    }
    let ks = from_triplets(n, &ts);
    let llt = ks.sp_cholesky(Side::Lower).map_err(|_| {
        DynamicsError::Numeric(
            "the stiffness with mean mesh stiffness is not positive definite".into(),
        )
    })?;
    let mut rhs: Vec<Vec<f64>> = vec![prep.force.clone()];
    for m in &prep.meshes {
        let mut g = vec![0.0; n];
        for &(i, v) in &m.g {
            g[i] += v;
        }
        rhs.push(g);
    }
    let mut basis: Vec<Vec<f64>> = modes.vectors;
    let mut mb: Vec<Vec<f64>> = basis
        .iter()
        .map(|b| {
            let mut y = vec![0.0; n];
            mul_vec(&sys.mass, b, &mut y);
            y
        })
        .collect();
    let mut statics = 0usize;
    let mut tmp = vec![0.0; n];
    for r in rhs {
        if r.iter().all(|&v| v == 0.0) {
            continue;
        }
        let mut x = Mat::<f64>::from_fn(n, 1, |i, _| r[i]);
        llt.solve_in_place(x.as_mut());
        let mut z: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
        mul_vec(&sys.mass, &z, &mut tmp);
        let n0 = dot(&z, &tmp).sqrt();
        for _ in 0..2 {
            for (b, m) in basis.iter().zip(&mb) {
                let c = dot(&z, m);
                z.iter_mut().zip(b).for_each(|(a, bb)| *a -= c * bb);
            }
        }
        mul_vec(&sys.mass, &z, &mut tmp);
        let nz = dot(&z, &tmp).sqrt();
        if nz.is_nan() || nz <= 1e-8 * n0 {
            continue;
        }
        z.iter_mut().for_each(|a| *a /= nz);
        mb.push(tmp.iter().map(|a| a / nz).collect());
        basis.push(z);
        statics += 1;
    }
    // Rayleigh–Ritz on the M-orthonormal basis: BᵀK̄B = Y Λ Yᵀ.
    let p = basis.len();
    let kb: Vec<Vec<f64>> = basis
        .iter()
        .map(|b| {
            let mut y = vec![0.0; n];
            mul_vec(&kbar, b, &mut y);
            y
        })
        .collect();
    let h = Mat::<f64>::from_fn(p, p, |i, j| {
        0.5 * (dot(&basis[i], &kb[j]) + dot(&basis[j], &kb[i]))
    });
    let evd = h
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| DynamicsError::Numeric("the reduced eigenproblem did not converge".into()))?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let lam: Vec<f64> = (0..p).map(|j| s[j].max(0.0)).collect();
    let phi: Vec<Vec<f64>> = (0..p)
        .map(|j| {
            let mut v = vec![0.0; n];
            for (i, b) in basis.iter().enumerate() {
                let c = u[(i, j)];
                v.iter_mut().zip(b).for_each(|(a, bb)| *a += c * bb);
            }
            v
        })
        .collect();
    // Reduced damping C_r = ΦᵀC0Φ (+ modal).
    let cphi: Vec<Vec<f64>> = phi
        .iter()
        .map(|b| {
            let mut y = vec![0.0; n];
            mul_vec(&sys.damping, b, &mut y);
            y
        })
        .collect();
    let mut cr = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..p {
            cr[i * p + j] = 0.5 * (dot(&phi[i], &cphi[j]) + dot(&phi[j], &cphi[i]));
        }
        if let Some(z) = prep.modal_ratio {
            cr[i * p + i] += 2.0 * z * lam[i].sqrt();
        }
    }
    let force: Vec<f64> = phi.iter().map(|b| dot(b, &prep.force)).collect();
    let mut kd = vec![0.0; p * p];
    let mut md = vec![0.0; p * p];
    let mut ad = Vec::with_capacity(p * p);
    for i in 0..p {
        kd[i * p + i] = lam[i];
        md[i * p + i] = 1.0;
    }
    for i in 0..p {
        for j in 0..p {
            let v = a1 * cr[i * p + j] + if i == j { lam[i] + a0 } else { 0.0 };
            if v != 0.0 {
                ad.push(faer::sparse::Triplet::new(i, j, v));
            }
        }
    }
    let a = from_triplets(p, &ad);
    let solver = Skyline::factor(&a).ok_or_else(|| {
        DynamicsError::Numeric("the reduced effective matrix is not positive definite".into())
    })?;
    let stiff = Csr::from_dense(p, &kd);
    let op = PairOp::new(&stiff, &Csr::from_dense(p, &cr));
    let info = ReductionInfo {
        method: "pseudo-modal".into(),
        full_dofs: n,
        kept: p,
        modes: n_modes,
        static_vectors: statics,
        highest_mode: highest,
        description: format!(
            "pseudo-modal: {n_modes} free modes up to {highest:.1} Hz (mean mesh stiffness) + {statics} static-correction vector(s) = {p} coordinates of {n} DOFs"
        ),
    };
    let space = Space {
        n: p,
        mass: Csr::from_dense(p, &md),
        stiff,
        op,
        solver,
        mass_solver: None,
        force,
        basis: Some(phi),
        full_mass: Some(Csr::from_symmetric(&sys.mass)),
        kappa: prep.meshes.iter().map(|m| m.k_mean).collect(),
        static_diag: Some(lam.clone()),
        lowrank: None,
        dense_inverse: None,
        reduced: None,
    };
    let mut space = space;
    // Without coupling damping the reduced effective matrix is diagonal and its skyline solve
    // is already p multiplications; otherwise keep the explicit inverse of the small matrix.
    let coupled = cr
        .iter()
        .enumerate()
        .any(|(k, v)| k / p != k % p && *v != 0.0);
    if coupled && p <= DENSE_INVERSE_LIMIT {
        space.use_dense_inverse();
    }
    if p <= DENSE_INVERSE_LIMIT {
        space.reduced = Some(ReducedOps {
            inv_diag: (!coupled).then(|| {
                (0..p)
                    .map(|i| 1.0 / (lam[i] + a0 + a1 * cr[i * p + i]))
                    .collect()
            }),
            lam,
            c: cr.iter().any(|&v| v != 0.0).then_some(cr),
        });
    }
    Ok((space, info, t0.elapsed().as_secs_f64()))
}
