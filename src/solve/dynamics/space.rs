//! The space the Newmark loop works in: the full DOF set, or a reduced basis q = Φη.
//!
//! Either way it is M ẍ + C ẋ + K x + Σ g (f − κδ) = s(t)·F with constant M, C, K, the factored
//! effective matrix A = K + a0 M + a1 C, and linear functionals (sparse index/value lists) for
//! every mesh deflection and probe.

use super::lanes;
use super::skyline::Skyline;
use faer::sparse::SparseColMat;

/// A square sparse matrix in compressed rows.
#[derive(Clone, Debug, Default)]
pub(crate) struct Csr {
    pub ptr: Vec<usize>,
    pub col: Vec<usize>,
    pub val: Vec<f64>,
}

impl Csr {
    /// From a fully stored symmetric CSC matrix (CSC of a symmetric matrix is its CSR).
    pub(crate) fn from_symmetric(a: &SparseColMat<usize, f64>) -> Csr {
        let r = a.as_ref();
        Csr {
            ptr: r.col_ptr().to_vec(),
            col: r.row_idx().to_vec(),
            val: r.val().to_vec(),
        }
    }

    /// From a dense row-major n×n matrix (entries that are exactly zero are skipped).
    pub(crate) fn from_dense(n: usize, d: &[f64]) -> Csr {
        let mut c = Csr {
            ptr: vec![0],
            ..Csr::default()
        };
        for i in 0..n {
            for j in 0..n {
                if d[i * n + j] != 0.0 {
                    c.col.push(j);
                    c.val.push(d[i * n + j]);
                }
            }
            c.ptr.push(c.col.len());
        }
        c
    }

    /// xᵀ A x.
    pub(crate) fn quad(&self, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for (i, xi) in x.iter().enumerate() {
            let mut r = 0.0;
            for p in self.ptr[i]..self.ptr[i + 1] {
                r += self.val[p] * x[self.col[p]];
            }
            s += xi * r;
        }
        s
    }
}

/// K and C on the union of their patterns, for the fused residual r = s·F − K x̃ − C ṽ.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairOp {
    ptr: Vec<usize>,
    col: Vec<usize>,
    k: Vec<f64>,
    c: Vec<f64>,
    /// False when C is zero (the residual skips it).
    pub damped: bool,
}

impl PairOp {
    /// Merge two row-compressed matrices of the same order.
    pub(crate) fn new(k: &Csr, c: &Csr) -> PairOp {
        let n = k.ptr.len() - 1;
        let mut op = PairOp {
            ptr: vec![0],
            ..PairOp::default()
        };
        let mut row: Vec<(usize, f64, f64)> = Vec::new();
        for i in 0..n {
            row.clear();
            for p in k.ptr[i]..k.ptr[i + 1] {
                row.push((k.col[p], k.val[p], 0.0));
            }
            for p in c.ptr[i]..c.ptr[i + 1] {
                row.push((c.col[p], 0.0, c.val[p]));
            }
            row.sort_by_key(|e| e.0);
            let mut j = 0;
            while j < row.len() {
                let (cj, mut kv, mut cv) = row[j];
                let mut l = j + 1;
                while l < row.len() && row[l].0 == cj {
                    kv += row[l].1;
                    cv += row[l].2;
                    l += 1;
                }
                if kv != 0.0 || cv != 0.0 {
                    op.col.push(cj);
                    op.k.push(kv);
                    op.c.push(cv);
                }
                j = l;
            }
            op.ptr.push(op.col.len());
        }
        op.damped = op.c.iter().any(|&v| v != 0.0);
        op
    }

    /// r = s·f − K x − C v, and C v into `cv` when damped (no allocation).
    #[inline]
    pub(crate) fn residual(
        &self,
        s: f64,
        f: &[f64],
        x: &[f64],
        v: &[f64],
        r: &mut [f64],
        cv: &mut [f64],
    ) {
        if !self.damped {
            for (i, ri) in r.iter_mut().enumerate() {
                let (a, b) = (self.ptr[i], self.ptr[i + 1]);
                let mut acc = s * f[i];
                for (&j, &k) in self.col[a..b].iter().zip(&self.k[a..b]) {
                    acc -= k * x[j];
                }
                *ri = acc;
            }
            return;
        }
        for (i, (ri, ci)) in r.iter_mut().zip(cv.iter_mut()).enumerate() {
            let (mut kx, mut c) = (0.0, 0.0);
            for p in self.ptr[i]..self.ptr[i + 1] {
                let j = self.col[p];
                kx += self.k[p] * x[j];
                c += self.c[p] * v[j];
            }
            *ri = s * f[i] - kx - c;
            *ci = c;
        }
    }
}

/// The integration space.
#[derive(Clone, Debug)]
pub(crate) struct Space {
    /// Dimension.
    pub n: usize,
    /// Mass matrix in the space (for energies).
    pub mass: Csr,
    /// Stiffness matrix in the space (for energies).
    pub stiff: Csr,
    /// K and C for the residual.
    pub op: PairOp,
    /// Factored effective matrix A = K + a0 M + a1 C.
    pub solver: Skyline,
    /// Factored mass matrix (None: the identity).
    pub mass_solver: Option<Skyline>,
    /// Reference force (relieved of the rigid rolling part) in the space.
    pub force: Vec<f64>,
    /// Reduced basis Φ (n_full × n, column j = `basis[j]`); None in the full model.
    pub basis: Option<Vec<Vec<f64>>>,
    /// Full-model mass (to project states on the basis).
    pub full_mass: Option<Csr>,
    /// Mean mesh stiffness included in K (N/m), per mesh.
    pub kappa: Vec<f64>,
    /// Diagonal of K when it is diagonal (a reduced basis: the eigenvalues ω², rad²/s²).
    pub static_diag: Option<Vec<f64>>,
    /// Modal damping of the full model as a low-rank term C_m = U D Uᵀ.
    pub lowrank: Option<LowRank>,
    /// Explicit A⁻¹ (column-major) for small reduced spaces; `solver` otherwise.
    pub dense_inverse: Option<Vec<f64>>,
    /// Reduced spaces: K = diag(λ) and C dense (row-major, `None` when zero), and 1/A_ii when A
    /// is diagonal — dense loops instead of the sparse ones, which cost more than the
    /// arithmetic at this size.
    pub reduced: Option<ReducedOps>,
}

/// Dense operators of a reduced space.
#[derive(Clone, Debug)]
pub(crate) struct ReducedOps {
    /// Diagonal of K (rad²/s²).
    pub lam: Vec<f64>,
    /// C, row-major (symmetric), if non-zero (1/s).
    pub c: Option<Vec<f64>>,
    /// 1/A_ii when A is diagonal.
    pub inv_diag: Option<Vec<f64>>,
}

/// Modal damping C_m = U D Uᵀ (U = MΦ) of the full model, and its Woodbury solve data:
/// A = A_b + a1·U D Uᵀ, A⁻¹r = y_b − Z P (Uᵀy_b) with y_b = A_b⁻¹r, Z = A_b⁻¹U and
/// P = ((a1 D)⁻¹ + UᵀZ)⁻¹.
#[derive(Clone, Debug)]
pub(crate) struct LowRank {
    /// U = MΦ, one vector per damped mode.
    pub u: Vec<Vec<f64>>,
    /// D = 2ζω per mode (1/s).
    pub d: Vec<f64>,
    /// Z = A_b⁻¹U.
    pub z: Vec<Vec<f64>>,
    /// P, r×r row-major.
    pub p: Vec<f64>,
    /// U by rows (n×r row-major: row i holds the r values of DOF i), for the step's products.
    pub u_rows: Vec<f64>,
    /// P column-major, for the step's column sweeps.
    pub p_cols: Vec<f64>,
    /// −S = −UᵀZ, column-major (r×r): the Woodbury data of the damping force's own solve.
    pub s_cols: Vec<f64>,
    /// 0: the fused step with the lane kernels; 1: the plain two-pass form ([`Space::residual`]
    /// then [`Space::solve`], serial sums); 2: the fused algebra with serial sums (test builds
    /// set 1 and 2 to cross-check the kernels and the algebra).
    pub plain: u8,
}

impl LowRank {
    /// The fused step's correction (see [`Space::step_solve`]): from y = y_b and ṽ, leaves
    /// y = y_b − Z (t + P (Uᵀy_b − S t)) and t = D Uᵀṽ in `scratch[..m]`.
    fn correct(&self, v: &[f64], y: &mut [f64], scratch: &mut [f64]) {
        if self.plain == 2 {
            self.correct_serial(v, y, scratch);
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: `correct_avx` only needs AVX, which the CPU has (checked just above).
            unsafe { self.correct_avx(v, y, scratch) };
            return;
        }
        self.correct_lanes(v, y, scratch);
    }

    /// [`LowRank::correct`] compiled for AVX: the same operations in the same order (no fused
    /// multiply-add), so the same numbers, four lanes per instruction instead of two.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn correct_avx(&self, v: &[f64], y: &mut [f64], scratch: &mut [f64]) {
        self.correct_lanes(v, y, scratch);
    }

    /// [`LowRank::correct`] with one serial sum per product (the reference of the kernels).
    fn correct_serial(&self, v: &[f64], y: &mut [f64], scratch: &mut [f64]) {
        let m = self.u.len();
        let (t, rest) = scratch.split_at_mut(m);
        let (c, rest) = rest.split_at_mut(m);
        let w = &mut rest[..m];
        for j in 0..m {
            t[j] = self.d[j] * self.u[j].iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
            c[j] = self.u[j]
                .iter()
                .zip(y.iter())
                .map(|(a, b)| a * b)
                .sum::<f64>();
        }
        for (i, ci) in c.iter_mut().enumerate() {
            *ci += (0..m).map(|j| self.s_cols[j * m + i] * t[j]).sum::<f64>();
        }
        for (i, (wi, ti)) in w.iter_mut().zip(t.iter()).enumerate() {
            *wi = ti + (0..m).map(|j| self.p_cols[j * m + i] * c[j]).sum::<f64>();
        }
        for (z, wj) in self.z.iter().zip(w.iter()) {
            y.iter_mut().zip(z).for_each(|(yi, zi)| *yi -= wj * zi);
        }
    }

    /// The body of [`LowRank::correct`].
    #[inline(always)]
    fn correct_lanes(&self, v: &[f64], y: &mut [f64], scratch: &mut [f64]) {
        let m = self.u.len();
        let (t, rest) = scratch.split_at_mut(m);
        let (c, rest) = rest.split_at_mut(m);
        let w = &mut rest[..m];
        lanes::rows_t_mul2(&self.u_rows, m, v, y, t, c);
        t.iter_mut().zip(&self.d).for_each(|(tj, d)| *tj *= d);
        lanes::add_columns(c, &self.s_cols, t);
        w.copy_from_slice(t);
        lanes::add_columns(w, &self.p_cols, c);
        lanes::sub_combination(y, &self.z, w);
    }
}

#[cfg(test)]
thread_local! {
    /// Test builds: low-rank damping set up on this thread steps in the plain form.
    pub(crate) static PLAIN_LOWRANK: std::cell::Cell<u8> = const { std::cell::Cell::new(0) };
}

impl Space {
    /// r = s·F − K x − C v, modal damping included (scratch: one value per damped mode, left
    /// holding dᵢ·uᵢᵀv); `cv` receives C v without the modal part (for the energy audit).
    // Out of line: inlined into the 3D step loop it made the loop 10–20 % slower.
    #[inline(never)]
    pub(crate) fn residual(
        &self,
        s: f64,
        x: &[f64],
        v: &[f64],
        r: &mut [f64],
        scratch: &mut [f64],
        cv: &mut [f64],
    ) {
        if let Some(red) = &self.reduced {
            for (((ri, f), l), xi) in r.iter_mut().zip(&self.force).zip(&red.lam).zip(x) {
                *ri = s * f - l * xi;
            }
            if let Some(c) = &red.c {
                let n = r.len();
                cv.iter_mut().for_each(|ci| *ci = 0.0);
                for (col, &vj) in c.chunks_exact(n).zip(v) {
                    for (ci, cij) in cv.iter_mut().zip(col) {
                        *ci += cij * vj;
                    }
                }
                r.iter_mut().zip(cv.iter()).for_each(|(ri, ci)| *ri -= ci);
            }
            return;
        }
        self.op.residual(s, &self.force, x, v, r, cv);
        if let Some(lr) = &self.lowrank {
            for (t, (u, d)) in scratch.iter_mut().zip(lr.u.iter().zip(&lr.d)) {
                *t = d * u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
            }
            for (u, t) in lr.u.iter().zip(scratch.iter()) {
                r.iter_mut().zip(u).for_each(|(ri, ui)| *ri -= t * ui);
            }
        }
    }

    /// The step's solve y = A⁻¹(s·F − K x̃ − C ṽ), modal damping included; `scratch` is left
    /// holding dᵢ·uᵢᵀṽ in its first values and `cv` C ṽ without the modal part, as after
    /// [`Space::residual`] (for the energy audit).
    ///
    /// With modal damping C_m = U D Uᵀ the fused form (THEORY.md §E.1, "Modal damping in the
    /// step") solves without the modal term on the right and corrects once:
    /// y_b = A_b⁻¹ r_b, t = D Uᵀṽ, y = y_b − Z (t + P (Uᵀy_b − S t)) with S = UᵀZ — one pass over
    /// U (two products at once) and one over Z, where the plain form makes three over U.
    #[inline(never)]
    pub(crate) fn step_solve(
        &self,
        s: f64,
        x: &[f64],
        v: &[f64],
        y: &mut [f64],
        scratch: &mut [f64],
        cv: &mut [f64],
    ) {
        let Some(lr) = &self.lowrank else {
            self.residual(s, x, v, y, scratch, cv);
            self.solve(y, scratch);
            return;
        };
        let m = lr.u.len();
        if lr.plain == 1 {
            self.residual(s, x, v, y, scratch, cv);
            scratch.copy_within(..m, 2 * m);
            self.solve(y, scratch);
            scratch.copy_within(2 * m..3 * m, 0);
            return;
        }
        self.op.residual(s, &self.force, x, v, y, cv);
        self.solver.solve_in_place(y);
        lr.correct(v, y, scratch);
    }

    /// y ← A⁻¹y with the modal-damping Woodbury correction (scratch: 2 values per damped mode).
    #[inline]
    pub(crate) fn solve(&self, y: &mut [f64], scratch: &mut [f64]) {
        if let Some(d) = self.reduced.as_ref().and_then(|r| r.inv_diag.as_ref()) {
            y.iter_mut().zip(d).for_each(|(yi, di)| *yi *= di);
            return;
        }
        if let Some(inv) = &self.dense_inverse {
            // y ← A⁻¹y as column axpys: no dependency chain, vectorisable.
            let n = y.len();
            let tmp = &mut scratch[..n];
            tmp.copy_from_slice(y);
            y.iter_mut().for_each(|v| *v = 0.0);
            for (col, &t) in inv.chunks_exact(n).zip(tmp.iter()) {
                for (yi, c) in y.iter_mut().zip(col) {
                    *yi += c * t;
                }
            }
            return;
        }
        self.solver.solve_in_place(y);
        if let Some(lr) = &self.lowrank {
            let m = lr.u.len();
            let (t, w) = scratch.split_at_mut(m);
            for (ti, u) in t.iter_mut().zip(&lr.u) {
                *ti = u.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
            }
            for (i, wi) in w.iter_mut().take(m).enumerate() {
                *wi = (0..m).map(|j| lr.p[i * m + j] * t[j]).sum();
            }
            for (z, wi) in lr.z.iter().zip(w.iter()) {
                y.iter_mut().zip(z).for_each(|(yi, zi)| *yi -= wi * zi);
            }
        }
    }

    /// True when the space has a damping matrix (sparse, dense reduced or modal low-rank).
    pub(crate) fn is_damped(&self) -> bool {
        self.lowrank.is_some()
            || match &self.reduced {
                Some(r) => r.c.is_some(),
                None => self.op.damped,
            }
    }

    /// True when the space has a damping matrix C (sparse or dense reduced), besides the modal
    /// low-rank term: C v is then not identically zero.
    pub(crate) fn has_damping_matrix(&self) -> bool {
        match &self.reduced {
            Some(r) => r.c.is_some(),
            None => self.op.damped,
        }
    }

    /// Scratch length needed by [`Space::residual`] and [`Space::solve`].
    pub(crate) fn scratch_len(&self) -> usize {
        let dense = if self.dense_inverse.is_some() {
            self.n
        } else {
            0
        };
        dense.max(self.lowrank.as_ref().map_or(0, |l| 3 * l.u.len()))
    }

    /// Keep the explicit inverse of A for small dense spaces (a reduced basis): the solve becomes
    /// one matrix-vector product instead of two dependent triangular sweeps.
    pub(crate) fn use_dense_inverse(&mut self) {
        let n = self.n;
        let mut inv = vec![0.0; n * n];
        for (j, col) in inv.chunks_exact_mut(n).enumerate() {
            col[j] = 1.0;
            self.solver.solve_in_place(col);
        }
        self.dense_inverse = Some(inv);
    }
}

impl Space {
    /// Add modal damping U D Uᵀ to a full space (module doc of `super::setup`).
    pub(crate) fn add_modal_damping(
        &mut self,
        u: Vec<Vec<f64>>,
        d: Vec<f64>,
        a1: f64,
    ) -> Result<(), String> {
        let m = u.len();
        let z: Vec<Vec<f64>> = u
            .iter()
            .map(|ui| {
                let mut zi = ui.clone();
                self.solver.solve_in_place(&mut zi);
                zi
            })
            .collect();
        // P = ((a1 D)⁻¹ + UᵀZ)⁻¹ by a dense solve.
        let cap = faer::Mat::<f64>::from_fn(m, m, |i, j| {
            let uz: f64 = u[i].iter().zip(&z[j]).map(|(a, b)| a * b).sum();
            let uz2: f64 = u[j].iter().zip(&z[i]).map(|(a, b)| a * b).sum();
            0.5 * (uz + uz2) + if i == j { 1.0 / (a1 * d[i]) } else { 0.0 }
        });
        let llt = cap.llt(faer::Side::Lower).map_err(|_| {
            "the modal damping capacitance matrix is not positive definite".to_string()
        })?;
        let mut inv = faer::Mat::<f64>::identity(m, m);
        faer::linalg::solvers::Solve::solve_in_place(&llt, inv.as_mut());
        let p = (0..m * m).map(|k| inv[(k / m, k % m)]).collect();
        let p_cols = (0..m * m).map(|k| inv[(k % m, k / m)]).collect();
        let s_cols = (0..m * m)
            .map(|k| -lanes::dot(&u[k % m], &z[k / m]))
            .collect();
        #[cfg(test)]
        let plain = PLAIN_LOWRANK.with(|p| p.get());
        #[cfg(not(test))]
        let plain = 0;
        let n = self.n;
        let u_rows = (0..n * m).map(|k| u[k % m][k / m]).collect();
        self.lowrank = Some(LowRank {
            u_rows,
            u,
            d,
            z,
            p,
            p_cols,
            s_cols,
            plain,
        });
        Ok(())
    }
}

impl Space {
    /// A full-model functional (global DOF, value) as a functional of the space.
    pub(crate) fn functional(&self, l: &[(usize, f64)]) -> Vec<(usize, f64)> {
        match &self.basis {
            None => l.to_vec(),
            Some(b) => b
                .iter()
                .enumerate()
                .map(|(j, phi)| (j, l.iter().map(|&(i, v)| v * phi[i]).sum::<f64>()))
                .filter(|e| e.1 != 0.0)
                .collect(),
        }
    }

    /// A full state as a state of the space (the M-orthogonal projection in a reduced basis).
    pub(crate) fn project(&self, q: &[f64]) -> Vec<f64> {
        match (&self.basis, &self.full_mass) {
            (Some(b), Some(m)) => {
                let mq = csr_mul(m, q);
                b.iter()
                    .map(|phi| phi.iter().zip(&mq).map(|(a, c)| a * c).sum())
                    .collect()
            }
            _ => q.to_vec(),
        }
    }
}

/// y = A x (allocating; setup only).
pub(crate) fn csr_mul(a: &Csr, x: &[f64]) -> Vec<f64> {
    let n = a.ptr.len() - 1;
    (0..n)
        .map(|i| {
            (a.ptr[i]..a.ptr[i + 1])
                .map(|p| a.val[p] * x[a.col[p]])
                .sum()
        })
        .collect()
}

/// Apply a sparse functional: Σ v·x[i].
#[inline(always)]
pub(crate) fn apply(l: &[(usize, f64)], x: &[f64]) -> f64 {
    let mut s = 0.0;
    for &(i, v) in l {
        s += v * x[i];
    }
    s
}
