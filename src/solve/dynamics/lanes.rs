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

/// (Uᵀa, Uᵀb) into `ta`, `tb` (length m) for U stored by rows: `ut` is n×m row-major, row i
/// holding the m values of coordinate i. Element-wise over the m accumulators (no reduction
/// chain: the loop vectoriser uses the widest lanes), four rows per pass over them.
#[inline(always)]
pub(crate) fn rows_t_mul2(
    ut: &[f64],
    m: usize,
    a: &[f64],
    b: &[f64],
    ta: &mut [f64],
    tb: &mut [f64],
) {
    let (ta, tb) = (&mut ta[..m], &mut tb[..m]);
    ta.fill(0.0);
    tb.fill(0.0);
    if m == 0 {
        return;
    }
    let n = a.len().min(b.len()).min(ut.len() / m);
    let blocks = n / 4;
    for (k, rows) in ut[..4 * blocks * m].chunks_exact(4 * m).enumerate() {
        let i = 4 * k;
        let (r0, rest) = rows.split_at(m);
        let (r1, rest) = rest.split_at(m);
        let (r2, r3) = rest.split_at(m);
        let (a0, a1, a2, a3) = (a[i], a[i + 1], a[i + 2], a[i + 3]);
        let (b0, b1, b2, b3) = (b[i], b[i + 1], b[i + 2], b[i + 3]);
        let lanes = ta
            .iter_mut()
            .zip(tb.iter_mut())
            .zip(r0)
            .zip(r1)
            .zip(r2)
            .zip(r3);
        for (((((x, y), &u0), &u1), &u2), &u3) in lanes {
            *x += (u0 * a0 + u1 * a1) + (u2 * a2 + u3 * a3);
            *y += (u0 * b0 + u1 * b1) + (u2 * b2 + u3 * b3);
        }
    }
    for i in 4 * blocks..n {
        let row = &ut[i * m..(i + 1) * m];
        let (ai, bi) = (a[i], b[i]);
        for ((x, y), &u) in ta.iter_mut().zip(tb.iter_mut()).zip(row) {
            *x += u * ai;
            *y += u * bi;
        }
    }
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
            let (a, b) = (values(n, 1), values(n, 2));
            let serial: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let scale: f64 = a.iter().zip(&b).map(|(x, y)| (x * y).abs()).sum::<f64>() + 1e-300;
            assert!((dot(&a, &b) - serial).abs() <= 1e-14 * scale, "n = {n}");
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
        for (n, m) in [(0usize, 3usize), (3, 1), (4, 5), (7, 30), (156, 30), (9, 0)] {
            let cols: Vec<Vec<f64>> = (0..m).map(|j| values(n, 30 + j as u64)).collect();
            let ut: Vec<f64> = (0..n * m).map(|k| cols[k % m][k / m]).collect();
            let (a, b) = (values(n, 40), values(n, 41));
            let (mut ta, mut tb) = (vec![9.0; m], vec![9.0; m]);
            rows_t_mul2(&ut, m, &a, &b, &mut ta, &mut tb);
            for j in 0..m {
                let sa: f64 = cols[j].iter().zip(&a).map(|(x, y)| x * y).sum();
                let sb: f64 = cols[j].iter().zip(&b).map(|(x, y)| x * y).sum();
                // n ≤ 156 terms of size ≤ 0.25: 1e-14 absolute is a few tens of roundings.
                assert!(
                    (ta[j] - sa).abs() < 1e-14 && (tb[j] - sb).abs() < 1e-14,
                    "n = {n}, m = {m}"
                );
            }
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
