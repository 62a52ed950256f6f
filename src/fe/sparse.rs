//! Small helpers around faer's sparse matrices: triplets, products, dense copies.

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

use super::timoshenko::Matrix12;

/// A (row, column, value) entry.
pub type Entry = Triplet<usize, usize, f64>;

/// A square n×n CSC matrix from triplets (duplicates are summed).
pub fn from_triplets(n: usize, t: &[Entry]) -> SparseColMat<usize, f64> {
    // Indices are produced by the assembly and always lie inside 0..n.
    SparseColMat::try_new_from_triplets(n, n, t)
        .expect("assembly produced an index outside the matrix")
}

/// The stored entries of `a` as triplets.
pub fn triplets_of(a: &SparseColMat<usize, f64>) -> Vec<Entry> {
    let r = a.as_ref();
    let cp = r.col_ptr();
    let ri = r.row_idx();
    let v = r.val();
    let mut t = Vec::with_capacity(v.len());
    for j in 0..r.ncols() {
        for p in cp[j]..cp[j + 1] {
            t.push(Triplet::new(ri[p], j, v[p]));
        }
    }
    t
}

/// Append k·g gᵀ for a sparse vector g given as (index, value) pairs.
pub fn add_rank_one(t: &mut Vec<Entry>, g: &[(usize, f64)], k: f64) {
    for &(i, a) in g {
        for &(j, b) in g {
            t.push(Triplet::new(i, j, k * a * b));
        }
    }
}

/// Append a 12×12 element matrix on two nodes (global DOFs 6·n1.., 6·n2..).
pub fn add_element(t: &mut Vec<Entry>, nodes: [usize; 2], m: &Matrix12, scale: f64) {
    for i in 0..12 {
        let gi = 6 * nodes[i / 6] + i % 6;
        for j in 0..12 {
            let v = m[(i, j)];
            if v != 0.0 {
                let gj = 6 * nodes[j / 6] + j % 6;
                t.push(Triplet::new(gi, gj, scale * v));
            }
        }
    }
}

/// y = A x for a fully stored sparse matrix (no allocation).
pub fn mul_vec(a: &SparseColMat<usize, f64>, x: &[f64], y: &mut [f64]) {
    let r = a.as_ref();
    let cp = r.col_ptr();
    let ri = r.row_idx();
    let v = r.val();
    y.iter_mut().for_each(|e| *e = 0.0);
    for j in 0..r.ncols() {
        let xj = x[j];
        if xj == 0.0 {
            continue;
        }
        for p in cp[j]..cp[j + 1] {
            y[ri[p]] += v[p] * xj;
        }
    }
}

/// xᵀ A y for a fully stored sparse matrix.
pub fn quad_form(a: &SparseColMat<usize, f64>, x: &[f64], y: &[f64]) -> f64 {
    let r = a.as_ref();
    let cp = r.col_ptr();
    let ri = r.row_idx();
    let v = r.val();
    let mut s = 0.0;
    for j in 0..r.ncols() {
        let yj = y[j];
        for p in cp[j]..cp[j + 1] {
            s += x[ri[p]] * v[p] * yj;
        }
    }
    s
}

/// A dense copy of a sparse matrix (for small models).
pub fn to_dense(a: &SparseColMat<usize, f64>) -> Mat<f64> {
    let r = a.as_ref();
    let mut d = Mat::<f64>::zeros(r.nrows(), r.ncols());
    let cp = r.col_ptr();
    let ri = r.row_idx();
    let v = r.val();
    for j in 0..r.ncols() {
        for p in cp[j]..cp[j + 1] {
            d[(ri[p], j)] += v[p];
        }
    }
    d
}
