//! Multi-accumulator vector kernels of the modal-damping (low-rank) part of the 3D step
//! (THEORY.md §E.1, "Modal damping in the step").
//!
//! A dot product written as one `.sum()` chain waits for each addition before the next (4 cycles
//! of latency on this machine): n additions in a row. Eight independent partial sums, combined
//! pairwise at the end, let the adder start a new one every cycle and map onto SIMD lanes. The
//! result differs from the serial sum by roundoff only (another order of the same additions).

/// Lanes of the partial sums.
const LANES: usize = 8;

/// Σ aᵢbᵢ with eight partial sums (the shorter length of `a` and `b`).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0f64; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..LANES {
            s[l] += x[l] * y[l];
        }
    }
    for (l, (x, y)) in ra.iter().zip(rb).enumerate() {
        s[l] += x * y;
    }
    fold(s)
}

/// (Σ uᵢaᵢ, Σ uᵢbᵢ) in one pass over `u` (eight partial sums each).
#[inline(always)]
pub(crate) fn dot2(u: &[f64], a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = u.len().min(a.len()).min(b.len());
    let (u, a, b) = (&u[..n], &a[..n], &b[..n]);
    let (mut s, mut t) = ([0.0f64; LANES], [0.0f64; LANES]);
    let (cu, ca, cb) = (
        u.chunks_exact(LANES),
        a.chunks_exact(LANES),
        b.chunks_exact(LANES),
    );
    let (ru, ra, rb) = (cu.remainder(), ca.remainder(), cb.remainder());
    for ((x, y), z) in cu.zip(ca).zip(cb) {
        for l in 0..LANES {
            s[l] += x[l] * y[l];
            t[l] += x[l] * z[l];
        }
    }
    for (l, ((x, y), z)) in ru.iter().zip(ra).zip(rb).enumerate() {
        s[l] += x * y;
        t[l] += x * z;
    }
    (fold(s), fold(t))
}

/// y ← y − Σⱼ wⱼ zⱼ, four vectors per pass over y (each yᵢ loaded and stored once per four).
#[inline(always)]
pub(crate) fn sub_combination(y: &mut [f64], z: &[Vec<f64>], w: &[f64]) {
    let mut zs = z.chunks_exact(4);
    let mut ws = w.chunks_exact(4);
    for (zc, wc) in (&mut zs).zip(&mut ws) {
        let (z0, z1, z2, z3) = (
            &zc[0][..y.len()],
            &zc[1][..y.len()],
            &zc[2][..y.len()],
            &zc[3][..y.len()],
        );
        for i in 0..y.len() {
            y[i] -= (wc[0] * z0[i] + wc[1] * z1[i]) + (wc[2] * z2[i] + wc[3] * z3[i]);
        }
    }
    for (zj, &wj) in zs.remainder().iter().zip(ws.remainder()) {
        y.iter_mut().zip(zj).for_each(|(yi, zi)| *yi -= wj * zi);
    }
}

/// x ← x + Σⱼ cⱼ·colⱼ for the columns of a column-major m×m matrix `a` (x and c of length m).
#[inline(always)]
pub(crate) fn add_columns(x: &mut [f64], a: &[f64], c: &[f64]) {
    let m = x.len();
    for (col, &cj) in a.chunks_exact(m).zip(c) {
        x.iter_mut().zip(col).for_each(|(xi, aij)| *xi += aij * cj);
    }
}

/// Σ v·x[i] over a sparse functional (index, value) with four partial sums (a probe's
/// functional in a reduced basis has an entry for nearly every coordinate).
#[inline(always)]
pub(crate) fn apply(l: &[(usize, f64)], x: &[f64]) -> f64 {
    let mut s = [0.0f64; 4];
    let c = l.chunks_exact(4);
    let r = c.remainder();
    for e in c {
        for k in 0..4 {
            s[k] += e[k].1 * x[e[k].0];
        }
    }
    for (k, &(i, v)) in r.iter().enumerate() {
        s[k] += v * x[i];
    }
    (s[0] + s[2]) + (s[1] + s[3])
}

/// The eight partial sums added pairwise.
#[inline(always)]
fn fold(s: [f64; LANES]) -> f64 {
    ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic values in (−0.5, 0.5).
    fn values(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    /// The kernels against the serial sums they replace, for lengths around the lane count and
    /// a model's size: the same additions in another order, so they agree to roundoff — 1e-14
    /// relative to Σ|aᵢbᵢ| (n ≤ 1164 terms of unit size, each rounding ≤ 1.1e-16).
    #[test]
    fn kernels_equal_the_serial_sums_to_roundoff() {
        for n in [0usize, 1, 7, 8, 9, 15, 17, 156, 1164] {
            let (a, b, u) = (values(n, 1), values(n, 2), values(n, 3));
            let serial: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let scale: f64 = a.iter().zip(&b).map(|(x, y)| (x * y).abs()).sum::<f64>() + 1e-300;
            assert!((dot(&a, &b) - serial).abs() <= 1e-14 * scale, "n = {n}");
            let (p, q) = dot2(&u, &a, &b);
            let sp: f64 = u.iter().zip(&a).map(|(x, y)| x * y).sum();
            let sq: f64 = u.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!(
                (p - sp).abs() <= 1e-14 * (scale + 1.0) && (q - sq).abs() <= 1e-14 * (scale + 1.0)
            );
            for m in [1usize, 3, 4, 5, 9] {
                let z: Vec<Vec<f64>> = (0..m).map(|j| values(n, 10 + j as u64)).collect();
                let w = values(m, 99);
                let mut y = values(n, 4);
                let mut r = y.clone();
                sub_combination(&mut y, &z, &w);
                for (zj, wj) in z.iter().zip(&w) {
                    r.iter_mut().zip(zj).for_each(|(ri, zi)| *ri -= wj * zi);
                }
                // m ≤ 9 terms of size ≤ 0.25 each: 1e-15 absolute is a few roundings.
                assert!(
                    y.iter().zip(&r).all(|(a, b)| (a - b).abs() < 1e-15),
                    "n = {n}, m = {m}"
                );
            }
        }
        for n in [0usize, 3, 4, 5, 32, 157] {
            let x = values(2 * n + 1, 20);
            let l: Vec<(usize, f64)> = values(n, 21)
                .into_iter()
                .enumerate()
                .map(|(k, v)| (2 * k + 1, v))
                .collect();
            let serial: f64 = l.iter().map(|&(i, v)| v * x[i]).sum();
            // n ≤ 157 terms of size ≤ 0.25: 1e-15 absolute is a few roundings.
            assert!((apply(&l, &x) - serial).abs() < 1e-15, "n = {n}");
        }
        let a = values(9, 5);
        let mut x = values(3, 6);
        let c = values(3, 7);
        let mut r = x.clone();
        add_columns(&mut x, &a, &c);
        for i in 0..3 {
            r[i] += (0..3).map(|j| a[j * 3 + i] * c[j]).sum::<f64>();
        }
        assert!(x.iter().zip(&r).all(|(a, b)| (a - b).abs() < 1e-15));
    }
}
