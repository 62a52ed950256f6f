//! Generalized symmetric eigenproblem K φ = λ M φ (M positive definite, K semi-definite).
//!
//! - [`dense_modes`]: shift-invert dense reduction: Cholesky K − σM = L Lᵀ, symmetric
//!   B = L⁻¹ M L⁻ᵀ with eigenvalues θ = 1/(λ − σ), full eigendecomposition (faer),
//!   φ = L⁻ᵀ y/√θ. Reducing with the shifted K rather than M keeps the lowest modes accurate to
//!   round-off relative to themselves even when stiff penalties (rigid brakes) put λ_max near
//!   1e18; O(n³), used up to a few hundred DOFs.
//! - [`krylov_modes`]: shift-invert thick-restart block Lanczos (docs/THEORY.md §G.1). The
//!   operator OP = (K − σM)⁻¹M (σ = −(2π·1 Hz)², so K − σM is positive definite even with rigid
//!   modes) is applied with one sparse Cholesky factorisation; the basis is M-orthonormal (full
//!   reorthogonalisation) and bounded by 2·count + 48 vectors; Rayleigh–Ritz on the
//!   shift-inverted operator, T = Qᵀ M OP Q with Ritz values θ = 1/(λ − σ), and thick restarts
//!   from the best Ritz vectors. (Projecting K itself loses the low end to round-off: stiff
//!   brake penalties put λ_max near 1e20.) The block of 6 start vectors resolves repeated
//!   eigenvalues (the x/y bending pairs of round shafts). T grows with the basis, and
//!   convergence is tested after every block (or every few blocks when the Rayleigh–Ritz step
//!   costs more than a block) from the residual block F = (I − QQᵀM)·OP·Q_last: a Ritz pair
//!   (θ, Qu) has the residual F·u_last, so the solve stops as soon as the wanted pairs meet
//!   ‖OP φ − θ φ‖_M ≤ max(tol·θ, floor), the floor being the round-off of the solves, and the
//!   explicit residuals confirm it. The work therefore grows with the Krylov dimension the
//!   wanted modes need, block by block, instead of by whole restart cycles.
//!
//! Both diagonalise their small dense problem with the implicit QR algorithm, not faer's
//! default divide and conquer (see `symmetric_eigen`).

use super::sparse::mul_vec;
use super::FeError;
use faer::linalg::solvers::Solve;
use faer::sparse::SparseColMat;
use faer::{Mat, Side};

/// Eigenpairs: λ = ω² (rad²/s²), ascending, and M-normalised vectors.
#[derive(Clone, Debug, Default)]
pub struct EigenPairs {
    /// Eigenvalues ω² (rad²/s²), ascending.
    pub values: Vec<f64>,
    /// M-normalised eigenvectors (m, rad).
    pub vectors: Vec<Vec<f64>>,
}

/// The `count` lowest eigenpairs by dense reduction (module doc).
pub fn dense_modes(k: &Mat<f64>, m: &Mat<f64>, count: usize) -> Result<EigenPairs, FeError> {
    let n = k.nrows();
    let sigma = shift();
    let a = Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)] - sigma * m[(i, j)]);
    let llt = a.llt(Side::Lower).map_err(|_| {
        FeError::Numeric(
            "K + |σ|M is not positive definite: every DOF needs mass or inertia".into(),
        )
    })?;
    let l = llt.L();
    let mut x = m.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut b = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(b.as_mut());
    // symmetrise round-off
    let b = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]));
    let (s, u) = symmetric_eigen(b.as_ref())?;
    let c = count.min(n);
    // largest θ = 1/(λ − σ) first
    let mut y = Mat::<f64>::from_fn(n, c, |i, j| u[(i, n - 1 - j)]);
    l.transpose().solve_upper_triangular_in_place(y.as_mut());
    let mut pairs = EigenPairs::default();
    for j in 0..c {
        let theta = s[n - 1 - j];
        if theta <= 0.0 {
            return Err(FeError::Numeric(
                "the mass matrix is not positive definite: every DOF needs mass or inertia".into(),
            ));
        }
        pairs.values.push(sigma + 1.0 / theta);
        // φᵀMφ = yᵀBy = θ: normalise to φᵀMφ = 1
        let sc = 1.0 / theta.sqrt();
        pairs.vectors.push((0..n).map(|i| y[(i, j)] * sc).collect());
    }
    Ok(pairs)
}

/// Eigenvalues (ascending) and orthonormal eigenvectors of the symmetric matrix `a` (lower
/// triangle read), by Householder tridiagonalisation and the implicit QR algorithm.
///
/// faer's default switches to divide and conquer above 128 rows, whose eigenvectors lose
/// orthogonality in tight clusters here (the paper gearbox's x/y bending pairs: φᵀMφ off by
/// 9e-6, one of two modes 4e-6 apart returned twice); the QR algorithm keeps them orthonormal to
/// round-off (THEORY.md §G).
fn symmetric_eigen(a: faer::MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>), FeError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors, SelfAdjointEvdParams};
    let n = a.nrows();
    let mut params: faer::Spec<SelfAdjointEvdParams, f64> = Default::default();
    params.recursion_threshold = usize::MAX;
    let par = faer::Par::Seq;
    let mut mem = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        par,
        params,
    ));
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    evd::self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut mem),
        params,
    )
    .map_err(|_| FeError::Numeric("the eigensolver did not converge".into()))?;
    Ok(((0..n).map(|i| s[i]).collect(), u))
}

/// The spectral shift σ = −(2π·1 Hz)² (rad²/s²) used by both solvers.
fn shift() -> f64 {
    -(2.0 * std::f64::consts::PI).powi(2)
}

fn start_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
        .collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Columns `0..p` of `a` as a view.
fn cols(a: &Mat<f64>, p: usize) -> faer::MatRef<'_, f64> {
    a.as_ref().subcols(0, p)
}

/// `a · b` on one thread. faer's products switch to its thread pool above a size threshold;
/// on the shared 2-core machine that doubled the CPU time of the Krylov solver from a basis of
/// about 200 vectors on and made a 3.75× step between 75 and 76 modes (THEORY.md §G.1).
fn mm(a: faer::MatRef<'_, f64>, b: faer::MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::<f64>::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(c.as_mut(), faer::Accum::Replace, a, b, 1.0, faer::Par::Seq);
    c
}

/// `v −= Q[lo..hi] (MQ[lo..hi])ᵀ v`: one classical Gram–Schmidt pass in the M inner product.
fn orth_pass(v: &mut [f64], q: &Mat<f64>, mq: &Mat<f64>, lo: usize, hi: usize) {
    if hi <= lo {
        return;
    }
    let vc = faer::ColRef::from_slice(v);
    let c = mm(mq.as_ref().subcols(lo, hi - lo).transpose(), vc.as_mat());
    let corr = mm(q.as_ref().subcols(lo, hi - lo), c.as_ref());
    v.iter_mut()
        .zip(corr.col_as_slice(0))
        .for_each(|(a, b)| *a -= b);
}

/// A vector waiting to enter the basis: the vector, the basis columns `0..orth_to` it is already
/// M-orthogonal to, and its M-norm before that orthogonalisation (the deflation reference).
struct Pending {
    v: Vec<f64>,
    orth_to: usize,
    n0: f64,
}

/// The `count` lowest eigenpairs by shift-invert thick-restart block Lanczos (module doc and
/// docs/THEORY.md §G); `tol` bounds each wanted Ritz residual ‖OPφ − θφ‖_M relative to θ_j,
/// with a floor at the round-off of the solves (e.g. 1e-8).
pub fn krylov_modes(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    count: usize,
    tol: f64,
) -> Result<EigenPairs, FeError> {
    krylov_modes_with_stats(k, m, count, tol).map(|(pairs, _)| pairs)
}

/// The work a [`krylov_modes_with_stats`] solve did (counts, –).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct KrylovStats {
    /// Applications of OP = (K − σM)⁻¹M, one per basis vector (–).
    pub solves: usize,
    /// Thick restarts (–).
    pub restarts: usize,
    /// Rayleigh–Ritz convergence checks (–).
    pub checks: usize,
}

/// [`krylov_modes`] with the work it did: OP applications, restarts and convergence checks.
pub fn krylov_modes_with_stats(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    count: usize,
    tol: f64,
) -> Result<(EigenPairs, KrylovStats), FeError> {
    let n = k.nrows();
    let count = count.min(n);
    let mut stats = KrylovStats::default();
    if count == 0 {
        return Ok((EigenPairs::default(), stats));
    }
    let sigma = shift();
    let mut trip = super::sparse::triplets_of(k);
    trip.extend(
        super::sparse::triplets_of(m)
            .into_iter()
            .map(|t| faer::sparse::Triplet::new(t.row, t.col, -sigma * t.val)),
    );
    let shifted = super::sparse::from_triplets(n, &trip);
    let llt = shifted.sp_cholesky(Side::Lower).map_err(|_| {
        FeError::Numeric("K + |σ|M is not positive definite: check masses and stiffnesses".into())
    })?;
    let block = BLOCK.min(n);
    // basis size bounds (THEORY.md §G.1): grow to `p_max`, restart keeping `keep` Ritz vectors
    let p_max = (2 * count + 8 * block).min(n);
    let keep = (count + block.max((p_max - count) / 2))
        .min(p_max.saturating_sub(block))
        .max(count);
    let cap = p_max + block;
    let mut q = Mat::<f64>::zeros(n, cap);
    let mut mq = Mat::<f64>::zeros(n, cap);
    let mut opq = Mat::<f64>::zeros(n, cap);
    // T = Qᵀ M OP Q as computed (not symmetrised), grown with the basis
    let mut t = Mat::<f64>::zeros(cap, cap);
    let mut p = 0usize;
    let mut tmp = vec![0.0; n];
    let mut fresh = 0u64;
    let new_fresh = |fresh: &mut u64, tmp: &mut Vec<f64>| {
        *fresh += 1;
        let v = start_vector(n, *fresh);
        mul_vec(m, &v, tmp);
        let n0 = dot(&v, tmp).sqrt();
        Pending { v, orth_to: 0, n0 }
    };
    let mut pending: Vec<Pending> = (0..block)
        .map(|_| new_fresh(&mut fresh, &mut tmp))
        .collect();
    let mut since_check = 0usize;
    loop {
        // (1) The pending block enters the basis: M-orthonormalised against the columns it is
        // not yet orthogonal to, by classical Gram–Schmidt passes until a pass no longer
        // shrinks the M-norm by more than 1/√2 (Kahan–Parlett); after such a drop the next pass
        // runs against the whole basis. A vector keeping < 1e-12 of its norm lies in the basis
        // already and is replaced by a fresh random one (it would bring ghost copies).
        let first = p;
        let mut queue: std::collections::VecDeque<Pending> = std::mem::take(&mut pending).into();
        while let Some(Pending { mut v, orth_to, n0 }) = queue.pop_front() {
            if p >= cap {
                break;
            }
            mul_vec(m, &v, &mut tmp);
            let mut prev = dot(&v, &tmp).sqrt();
            let mut nv = prev;
            let mut lo = orth_to.min(first);
            for _ in 0..4 {
                orth_pass(&mut v, &q, &mq, lo, p);
                mul_vec(m, &v, &mut tmp);
                nv = dot(&v, &tmp).sqrt();
                if nv.is_nan() || nv >= std::f64::consts::FRAC_1_SQRT_2 * prev || nv <= 1e-12 * n0 {
                    break;
                }
                prev = nv;
                lo = 0;
            }
            if !nv.is_finite() || nv <= 1e-12 * n0 {
                queue.push_back(new_fresh(&mut fresh, &mut tmp));
                continue;
            }
            let qc = q.col_as_slice_mut(p);
            qc.iter_mut().zip(&v).for_each(|(a, b)| *a = b / nv);
            let mc = mq.col_as_slice_mut(p);
            mc.iter_mut().zip(&tmp).for_each(|(a, b)| *a = b / nv);
            p += 1;
        }
        if p == first {
            return Err(FeError::Numeric("the Krylov basis could not grow".into()));
        }
        // (2) OP = (K − σM)⁻¹M on the new block, and the new rows and columns of T.
        let mut rhs = mq.as_ref().subcols(first, p - first).to_owned();
        llt.solve_in_place(rhs.as_mut());
        stats.solves += p - first;
        opq.as_mut().subcols_mut(first, p - first).copy_from(&rhs);
        {
            let tc = mm(
                cols(&mq, p).transpose(),
                opq.as_ref().subcols(first, p - first),
            );
            t.as_mut()
                .submatrix_mut(0, first, p, p - first)
                .copy_from(&tc);
            if first > 0 {
                let tr = mm(
                    mq.as_ref().subcols(first, p - first).transpose(),
                    cols(&opq, first),
                );
                t.as_mut()
                    .submatrix_mut(first, 0, p - first, first)
                    .copy_from(&tr);
            }
        }
        // (3) The residual block F = (I − QQᵀM) OP Q_last (two block Gram–Schmidt passes):
        // OP Q = Q T + F E_lastᵀ, so a Ritz pair (θ, Qu) has the residual F u_last (THEORY.md §G.1).
        let nb = p - first;
        let mut f = rhs;
        let mut n0s = Vec::with_capacity(nb);
        for j in 0..nb {
            mul_vec(m, f.col_as_slice(j), &mut tmp);
            n0s.push(dot(f.col_as_slice(j), &tmp).sqrt());
        }
        for _ in 0..2 {
            let c = mm(cols(&mq, p).transpose(), f.as_ref());
            f -= mm(cols(&q, p), c.as_ref());
        }
        let mut mf = Mat::<f64>::zeros(n, nb);
        for j in 0..nb {
            mul_vec(m, f.col_as_slice(j), mf.col_as_slice_mut(j));
        }
        pending = (0..nb)
            .map(|j| Pending {
                v: f.col_as_slice(j).to_vec(),
                orth_to: p,
                n0: n0s[j],
            })
            .collect();
        since_check += 1;
        let full = p >= n;
        let restart = p + block > p_max && !full;
        // Rayleigh–Ritz costs O(p³), a block O(n·p·block): check every block while that is
        // cheaper, else about as often as the growth pays for it (THEORY.md §G.1)
        let check_every = (p * p).div_ceil(n * block).max(1);
        if !(p >= count + block || full) || (since_check < check_every && !restart && !full) {
            continue;
        }
        since_check = 0;
        stats.checks += 1;
        // (4) Rayleigh–Ritz on the shift-inverted operator: T (symmetrised), θ = 1/(λ − σ).
        let h = Mat::<f64>::from_fn(p, p, |i, j| 0.5 * (t[(i, j)] + t[(j, i)]));
        let (s, u) = symmetric_eigen(h.as_ref())?;
        let theta1 = s[p - 1];
        if theta1 <= 0.0 {
            return Err(FeError::Numeric(
                "the mass matrix is not positive definite: every DOF needs mass or inertia".into(),
            ));
        }
        let asym = (0..p)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| (0.5 * (t[(i, j)] - t[(j, i)])).powi(2))
            .sum::<f64>()
            .sqrt();
        let floor = (FLOOR_FACTOR * asym).max(FLOOR_REL * theta1);
        let g = mm(mf.transpose(), f.as_ref());
        let want = count.min(p);
        let estimate_ok = full
            || (0..want).all(|j| {
                let col = p - 1 - j;
                let th = s[col];
                let ul = Mat::<f64>::from_fn(nb, 1, |i, _| u[(first + i, col)]);
                let r2 = (ul.transpose() * &g * &ul)[(0, 0)];
                th > 0.0 && r2.max(0.0).sqrt() <= (tol * th).max(floor)
            });
        if estimate_ok {
            // the explicit residuals confirm the estimate
            let uw = Mat::<f64>::from_fn(p, want, |i, j| u[(i, p - 1 - j)]);
            let x = mm(cols(&q, p), uw.as_ref());
            let opx = mm(cols(&opq, p), uw.as_ref());
            let mut ok = true;
            for j in 0..want {
                let th = s[p - 1 - j];
                let r: Vec<f64> = opx
                    .col_as_slice(j)
                    .iter()
                    .zip(x.col_as_slice(j))
                    .map(|(a, b)| a - th * b)
                    .collect();
                mul_vec(m, &r, &mut tmp);
                let res = dot(&r, &tmp).max(0.0).sqrt();
                if th <= 0.0 || res > (tol * th).max(floor) {
                    ok = false;
                    break;
                }
            }
            if ok || full {
                let mut pairs = EigenPairs::default();
                for j in 0..want {
                    pairs.values.push(sigma + 1.0 / s[p - 1 - j]);
                    pairs.vectors.push(x.col_as_slice(j).to_vec());
                }
                return Ok((pairs, stats));
            }
        }
        if !restart {
            continue;
        }
        // (5) Thick restart: the basis shrinks to the `keep` best Ritz vectors; their OP images
        // are the same combinations of the stored ones (no solve), T becomes UᵀTU, and the
        // residual block F, M-orthogonal to the whole old basis, is the next block.
        stats.restarts += 1;
        if stats.restarts > MAX_RESTARTS {
            return Err(FeError::Numeric(format!(
                "the Krylov eigensolver did not reach the residual tolerance {tol:e} in \
                 {MAX_RESTARTS} restarts for {count} modes: raise the tolerance or use the dense solver"
            )));
        }
        let nk = keep.min(p);
        let uk = Mat::<f64>::from_fn(p, nk, |i, j| u[(i, p - 1 - j)]);
        let x = mm(cols(&q, p), uk.as_ref());
        let opx = mm(cols(&opq, p), uk.as_ref());
        let mx = mm(cols(&mq, p), uk.as_ref());
        let tk = mm(
            mm(uk.transpose(), t.as_ref().submatrix(0, 0, p, p)).as_ref(),
            uk.as_ref(),
        );
        q.as_mut().subcols_mut(0, nk).copy_from(&x);
        mq.as_mut().subcols_mut(0, nk).copy_from(&mx);
        opq.as_mut().subcols_mut(0, nk).copy_from(&opx);
        t.as_mut().submatrix_mut(0, 0, nk, nk).copy_from(&tk);
        p = nk;
        for pd in pending.iter_mut() {
            pd.orth_to = p;
        }
    }
}

/// Block size of the Krylov solver (start vectors): resolves repeated eigenvalues up to this
/// multiplicity (the x/y bending pairs of round shafts).
const BLOCK: usize = 6;
/// The residual floor as a multiple of the antisymmetric part of T (THEORY.md §G).
const FLOOR_FACTOR: f64 = 10.0;
/// The residual floor relative to θ₁ = ‖OP‖_M, about 5000 ε (THEORY.md §G.1).
const FLOOR_REL: f64 = 1e-12;
/// Restart cycles before the Krylov solver gives up (THEORY.md §G).
const MAX_RESTARTS: usize = 200;
