//! Skyline (profile) Cholesky factorisation A = L Lᵀ of a symmetric positive definite matrix,
//! and allocation-free solves for the time-stepping loop.
//!
//! Row i of L is stored contiguously from its first structural non-zero column `first[i]` to the
//! diagonal, so the fill stays inside the profile. With the DOFs numbered node by node along
//! each shaft (the assembly's order) and the meshes kept out of the matrix (they are low-rank
//! corrections), the effective Newmark matrix is block-diagonal per shaft with a half-bandwidth
//! of 11, and the profile is the band: the factor costs O(n·11²) and a solve O(2·n·11).
//! Solves use the unit form A = U D Uᵀ (U = L·diag(L)⁻¹) stored twice, by columns for the
//! forward and by rows for the backward substitution: contiguous axpys, two columns (rows) at a
//! time, so the dependency between consecutive unknowns is a single multiply-add and each
//! stored-then-reloaded value serves two updates (a dot-product form would put a reduction
//! tree on that critical path).

use faer::sparse::SparseColMat;

/// A profile Cholesky factor.
#[derive(Clone, Debug)]
pub struct Skyline {
    n: usize,
    /// First column of each row's profile.
    first: Vec<usize>,
    /// Start of each row's strictly-lower part in `low`.
    start: Vec<usize>,
    /// Strictly lower entries of L, row by row.
    low: Vec<f64>,
    /// 1 / L_ii.
    inv_diag: Vec<f64>,
    /// Unit factor U = L·diag(L)⁻¹ by rows (strictly lower, same layout as `low`).
    unit_rows: Vec<f64>,
    /// Unit factor by columns: column j holds rows j+1..=last[j] (zeros padded).
    unit_cols: Vec<f64>,
    /// Start of each column in `unit_cols`.
    col_start: Vec<usize>,
    /// 1 / D_i = 1 / L_ii².
    inv_d: Vec<f64>,
}

impl Skyline {
    /// Factor the symmetric matrix given by its fully stored CSC form (both triangles; only
    /// the lower one is read). `None` when it is not positive definite.
    pub fn factor(a: &SparseColMat<usize, f64>) -> Option<Skyline> {
        let r = a.as_ref();
        let n = r.nrows();
        let cp = r.col_ptr();
        let ri = r.row_idx();
        let v = r.val();
        let mut first: Vec<usize> = (0..n).collect();
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                if i > j && v[p] != 0.0 && j < first[i] {
                    first[i] = j;
                }
            }
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut acc = 0usize;
        for (i, f) in first.iter().enumerate() {
            start.push(acc);
            acc += i - f;
        }
        start.push(acc);
        let mut low = vec![0.0; acc];
        let mut diag = vec![0.0; n];
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                if i > j {
                    low[start[i] + (j - first[i])] += v[p];
                } else if i == j {
                    diag[i] += v[p];
                }
            }
        }
        let mut sky = Skyline {
            n,
            first,
            start,
            low,
            inv_diag: vec![0.0; n],
            unit_rows: Vec::new(),
            unit_cols: Vec::new(),
            col_start: Vec::new(),
            inv_d: Vec::new(),
        };
        for (i, di) in diag.iter().enumerate() {
            let fi = sky.first[i];
            let si = sky.start[i];
            for j in fi..i {
                let fj = sky.first[j];
                let k0 = fi.max(fj);
                let sj = sky.start[j];
                let mut s = sky.low[si + (j - fi)];
                for k in k0..j {
                    s -= sky.low[si + (k - fi)] * sky.low[sj + (k - fj)];
                }
                sky.low[si + (j - fi)] = s * sky.inv_diag[j];
            }
            let row = &sky.low[si..si + (i - fi)];
            let d = di - row.iter().map(|x| x * x).sum::<f64>();
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            sky.inv_diag[i] = 1.0 / d.sqrt();
        }
        sky.unit_forms();
        Some(sky)
    }

    /// Build the unit-triangular row and column copies used by [`Skyline::solve_in_place`].
    fn unit_forms(&mut self) {
        let n = self.n;
        let mut rows = self.low.clone();
        for i in 0..n {
            let fi = self.first[i];
            for j in fi..i {
                rows[self.start[i] + (j - fi)] *= self.inv_diag[j];
            }
        }
        let mut last: Vec<usize> = (0..n).collect();
        for i in 0..n {
            for l in last.iter_mut().take(i).skip(self.first[i]) {
                *l = (*l).max(i);
            }
        }
        let mut col_start = Vec::with_capacity(n + 1);
        let mut acc = 0;
        for (j, l) in last.iter().enumerate() {
            col_start.push(acc);
            acc += l - j;
        }
        col_start.push(acc);
        let mut cols = vec![0.0; acc];
        for i in 0..n {
            let fi = self.first[i];
            for j in fi..i {
                cols[col_start[j] + (i - j - 1)] = rows[self.start[i] + (j - fi)];
            }
        }
        self.inv_d = self.inv_diag.iter().map(|v| v * v).collect();
        self.unit_rows = rows;
        self.unit_cols = cols;
        self.col_start = col_start;
    }

    /// Solve A x = b in place (`b` becomes x), without allocating: A = U D Uᵀ with U unit
    /// lower triangular; both substitutions are column/row axpys, so the dependency chain
    /// between consecutive unknowns is one multiply-add.
    // Out of line: inlined into the 3D step loop it made the loop 10–20 % slower.
    #[inline(never)]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        // Forward, two columns at a time: y_{j+1} is finished by one multiply-add from y_j, then
        // both columns update the rows below together (half the store-to-load chain).
        let mut j = 0;
        while j + 1 < n {
            let cj = &self.unit_cols[self.col_start[j]..self.col_start[j + 1]];
            let ck = &self.unit_cols[self.col_start[j + 1]..self.col_start[j + 2]];
            let yj = b[j];
            let (yk, rest) = match cj.split_first() {
                Some((l, rest)) => (b[j + 1] - l * yj, rest),
                None => (b[j + 1], cj),
            };
            b[j + 1] = yk;
            let m = rest.len().min(ck.len());
            let tail = &mut b[j + 2..];
            for ((y, a), c) in tail[..m].iter_mut().zip(&rest[..m]).zip(&ck[..m]) {
                *y -= a * yj + c * yk;
            }
            for (y, a) in tail[m..rest.len()].iter_mut().zip(&rest[m..]) {
                *y -= a * yj;
            }
            for (y, c) in tail[m..ck.len()].iter_mut().zip(&ck[m..]) {
                *y -= c * yk;
            }
            j += 2;
        }
        if j < n {
            let yj = b[j];
            let col = &self.unit_cols[self.col_start[j]..self.col_start[j + 1]];
            for (y, l) in b[j + 1..j + 1 + col.len()].iter_mut().zip(col) {
                *y -= l * yj;
            }
        }
        for (y, d) in b.iter_mut().zip(&self.inv_d) {
            *y *= d;
        }
        // Backward, two rows at a time (the same pairing on the rows of the unit factor).
        let mut i = n;
        while i >= 2 {
            let (r1, r0) = (i - 1, i - 2);
            let row1 = &self.unit_rows[self.start[r1]..self.start[r1 + 1]];
            let row0 = &self.unit_rows[self.start[r0]..self.start[r0 + 1]];
            let (f1, f0) = (self.first[r1], self.first[r0]);
            let x1 = b[r1];
            // Row r1 reaches column r0 when its profile starts at or before r0.
            let (x0, row1) = if f1 <= r0 {
                let (last, head) = row1.split_last().map_or((0.0, row1), |(l, h)| (*l, h));
                (b[r0] - last * x1, head)
            } else {
                (b[r0], row1)
            };
            b[r0] = x0;
            // The head of row r1 covers columns s1..r0, row r0 covers f0..r0.
            let s1 = f1.min(r0);
            let lo = s1.max(f0);
            let (h1, t1) = row1.split_at(lo - s1);
            let (h0, t0) = row0.split_at(lo - f0);
            for ((y, p), q) in b[lo..r0].iter_mut().zip(t1).zip(t0) {
                *y -= p * x1 + q * x0;
            }
            for (y, p) in b[s1..lo].iter_mut().zip(h1) {
                *y -= p * x1;
            }
            for (y, q) in b[f0..lo].iter_mut().zip(h0) {
                *y -= q * x0;
            }
            i -= 2;
        }
    }
}
