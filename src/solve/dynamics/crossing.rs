//! Contact changes of several coupled meshes in one step (THEORY.md §E.4).
//!
//! The coupled branch solve of `laws` finds each mesh's branch with the trapezoidal law. When
//! a mesh's branch differs from its branch at the start of the step, its force over the step is
//! the discrete gradient f̄ of its potential instead, a rational function of its own deflection;
//! the system δ + C f̃(δ) = d0 then stays the gradient of a strictly convex function (each f̃ is
//! non-decreasing), and Newton's method on the m×m system, started from the trapezoidal root,
//! converges quadratically. The branches are kept from the trapezoidal solve; the effective
//! matrix is not touched.

use super::laws::{MeshRt, MeshStep};

/// Newton rounds at most (quadratic convergence from the trapezoidal root needs 3–5).
const ROUNDS: usize = 30;

/// f̃ and df̃/dδ of mesh `m` at deflection `d` on branch `state` from step state `s`.
#[inline]
fn law(m: &MeshRt, s: &MeshStep, state: i8, d: f64, a1: f64) -> (f64, f64) {
    law_at(m, s, state, d, s.e, a1)
}

/// [`law`] with the elastic offset `e` (m) in place of `s.e`: a sliced mesh's slice with its
/// hub twist t added, e = e_j + t (THEORY.md §D.6). ∂f̃/∂e = −(df̃/dδ − (c·a1 − κ)).
#[inline]
pub(super) fn law_at(m: &MeshRt, s: &MeshStep, state: i8, d: f64, e: f64, a1: f64) -> (f64, f64) {
    let damp = m.c * (s.vt + a1 * (d - s.dt) - s.edot) - s.q - m.kappa * d;
    let slope0 = m.c * a1 - m.kappa;
    let p = s.prev;
    let r = d - e;
    let (k, eps) = match state {
        0 => (0.0, 0.0),
        st => (s.k, st as f64 * m.b),
    };
    if state == p.s {
        let el = if state == 0 { 0.0 } else { k * (r - eps) };
        return (el + damp, k + slope0);
    }
    let z = r - eps;
    let dr = r - p.r;
    let fbar = (0.5 * k * z * z - p.energy(m.b)) / dr;
    let dfbar = (k * z - fbar) / dr;
    (2.0 * fbar - p.f + damp, 2.0 * dfbar + slope0)
}

/// The discrete-gradient force f̄ of mesh `m` at deflection `d` on branch `state` (N).
pub(super) fn fbar(m: &MeshRt, s: &MeshStep, state: i8, d: f64) -> f64 {
    let k = if state == 0 { 0.0 } else { s.k };
    let z = d - s.e - state as f64 * m.b;
    (0.5 * k * z * z - s.prev.energy(m.b)) / (d - s.e - s.prev.r)
}

/// Newton on δ + C f̃(δ) = d0 from `delta` (the trapezoidal root) with the branches `state`,
/// the crossing meshes on their discrete-gradient law; `a`, `rhs`, `dx` are m×m, m, m scratch.
/// Returns false when a Newton matrix is singular (then `delta` is left as it was).
#[allow(clippy::too_many_arguments)]
pub(super) fn refine(
    meshes: &[MeshRt],
    steps: &[MeshStep],
    cap: &[f64],
    state: &[i8],
    a1: f64,
    delta: &mut [f64],
    a: &mut [f64],
    rhs: &mut [f64],
    dx: &mut [f64],
) -> bool {
    let m = meshes.len();
    let scale = steps.iter().map(|s| s.d0.abs()).fold(0.0, f64::max)
        + meshes.iter().map(|m| m.b).fold(0.0, f64::max);
    for _ in 0..ROUNDS {
        for i in 0..m {
            rhs[i] = steps[i].d0 - delta[i];
        }
        for j in 0..m {
            let (f, df) = law(&meshes[j], &steps[j], state[j], delta[j], a1);
            for i in 0..m {
                rhs[i] -= cap[i * m + j] * f;
                a[i * m + j] = cap[i * m + j] * df + if i == j { 1.0 } else { 0.0 };
            }
        }
        if !gauss(m, a, rhs, dx) {
            return false;
        }
        let mut step = 0.0f64;
        for i in 0..m {
            delta[i] += dx[i];
            step = step.max(dx[i].abs());
        }
        if step <= 1e-15 * scale {
            break;
        }
    }
    true
}

/// Solve the m×m system `a` x = `rhs` by Gaussian elimination with partial pivoting (both
/// overwritten); false if singular.
pub(super) fn gauss(m: usize, a: &mut [f64], rhs: &mut [f64], x: &mut [f64]) -> bool {
    for col in 0..m {
        let mut piv = col;
        for r in col + 1..m {
            if a[r * m + col].abs() > a[piv * m + col].abs() {
                piv = r;
            }
        }
        if a[piv * m + col].abs() < 1e-300 {
            return false;
        }
        if piv != col {
            for c in 0..m {
                a.swap(col * m + c, piv * m + c);
            }
            rhs.swap(col, piv);
        }
        let d = a[col * m + col];
        for r in col + 1..m {
            let f = a[r * m + col] / d;
            if f != 0.0 {
                for c in col..m {
                    a[r * m + c] -= f * a[col * m + c];
                }
                rhs[r] -= f * rhs[col];
            }
        }
    }
    for r in (0..m).rev() {
        let mut s = rhs[r];
        for c in r + 1..m {
            s -= a[r * m + c] * x[c];
        }
        x[r] = s / a[r * m + r];
    }
    true
}
