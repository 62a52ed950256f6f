//! The energy audit of a 3D run (THEORY.md §E.4, [`crate::solve::energy`]) without extra
//! matrix products in the step loop.
//!
//! The load's work is ½(sₙ + s₊)·Fᵀ(x₊ − xₙ), one dot product a step. The structural damping
//! loss Δt·v̄ᵀC v̄ uses the products C ṽ the residual forms anyway: with the predictor
//! ṽ⁽ᵏ⁾ = vₖ₋₁ + Δt/2·aₖ₋₁ and vₖ = ṽ⁽ᵏ⁾ + Δt/2·aₖ, the velocity is the mean of two
//! consecutive predictors, vₖ = ½(ṽ⁽ᵏ⁾ + ṽ⁽ᵏ⁺¹⁾), so C vₖ = ½(C ṽ⁽ᵏ⁾ + C ṽ⁽ᵏ⁺¹⁾) is known one
//! step later and the loss of step k is added then (the modal low-rank part likewise from the
//! scalars dᵢ·uᵢᵀṽ). The kinetic and elastic energies (two quadratic forms) are checked every
//! 4096 steps and at the end. The meshes' terms are scalars of each step.

use super::laws::{MeshRt, MeshStep};
use super::space::Space;
use crate::solve::energy::{EnergyAudit, Ledger};

/// Running audit of a 3D run.
pub(super) struct Audit {
    pub ledger: Ledger,
    dt: f64,
    /// C ṽ of the previous step, C v and v of two steps back.
    c_prev: Vec<f64>,
    cv_prev: Vec<f64>,
    v_prev: Vec<f64>,
    /// The same for the modal low-rank damping: dᵢ·uᵢᵀ(·), and 1/dᵢ.
    t_prev: Vec<f64>,
    tv_prev: Vec<f64>,
    inv_d: Vec<f64>,
    /// Fᵀx and the load scale at the previous step, the load's non-zero entries.
    phi: f64,
    s: f64,
    force: Vec<(usize, f64)>,
    /// False without any damping matrix (the loss loop is skipped).
    damped: bool,
    /// False when the only damping is the modal low-rank term: C v ≡ 0 then, and the n-long
    /// part of the loss loop adds exact zeros (skipped).
    matrix: bool,
    /// True when the load scale varies over the run.
    varying: bool,
    /// Fᵀx₀ (for a constant load).
    phi0: f64,
    /// Buffer for C v (n) and the low-rank scalars after a residual.
    pub cv: Vec<f64>,
}

/// Kinetic and elastic energy of the state `x`, `v` with mesh steps `steps` (J).
pub(super) fn energies(
    space: &Space,
    meshes: &[MeshRt],
    steps: &[MeshStep],
    x: &[f64],
    v: &[f64],
) -> (f64, f64) {
    let mut el = 0.5 * space.stiff.quad(x);
    for (m, st) in meshes.iter().zip(steps) {
        el += st.potential(m) - 0.5 * m.kappa * st.delta * st.delta;
        // The hub twist of a sliced mesh, ½t²/c_hub = ½c_hub·F² (THEORY.md §D.6).
        if m.twist > 0.0 {
            el += 0.5 * st.twist * st.twist / m.twist;
        }
    }
    (0.5 * space.mass.quad(v), el)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Audit {
    /// The audit of a run starting at `x`, `v` with load scale `s0` and step `dt` (s);
    /// `varying` when the load changes over the run.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        space: &Space,
        meshes: &[MeshRt],
        steps: &[MeshStep],
        x: &[f64],
        v: &[f64],
        s0: f64,
        dt: f64,
        varying: bool,
    ) -> Audit {
        let n = space.n;
        let (k0, e0) = energies(space, meshes, steps, x, v);
        let m = space.lowrank.as_ref().map_or(0, |l| l.u.len());
        let mut a = Audit {
            ledger: Ledger::new(k0 + e0),
            dt,
            c_prev: vec![0.0; n],
            cv_prev: vec![0.0; n],
            v_prev: v.to_vec(),
            t_prev: vec![0.0; m],
            tv_prev: vec![0.0; m],
            inv_d: space
                .lowrank
                .as_ref()
                .map_or(Vec::new(), |l| l.d.iter().map(|d| 1.0 / d).collect()),
            phi: dot(&space.force, x),
            s: s0,
            force: (0..n)
                .filter(|&i| space.force[i] != 0.0)
                .map(|i| (i, space.force[i]))
                .collect(),
            damped: space.is_damped(),
            matrix: space.has_damping_matrix(),
            varying,
            phi0: dot(&space.force, x),
            cv: vec![0.0; n],
        };
        let (cv, tv) = a.products(space, v);
        a.cv_prev = cv;
        a.tv_prev = tv;
        a
    }

    /// C v (without the modal part) and dᵢ·uᵢᵀv of a velocity `v` (setup and end only).
    fn products(&self, space: &Space, v: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = space.n;
        let mut r = vec![0.0; n];
        let mut cv = vec![0.0; n];
        let mut scr = vec![0.0; space.scratch_len().max(2 * self.t_prev.len())];
        space.residual(0.0, &vec![0.0; n], v, &mut r, &mut scr, &mut cv);
        (cv, scr[..self.t_prev.len()].to_vec())
    }

    /// After the residual of step `k` (`self.cv` and `scratch` hold C ṽ⁽ᵏ⁾ and dᵢuᵢᵀṽ⁽ᵏ⁾) with
    /// `v` = vₖ₋₁: add the damping loss of step k − 1.
    #[inline]
    pub(super) fn after_residual(&mut self, k: usize, v: &[f64], scratch: &[f64]) {
        if !self.damped {
            return;
        }
        let m = self.t_prev.len();
        if k >= 2 {
            let mut d = 0.0;
            // Without a damping matrix C ṽ ≡ 0 and this loop adds exact zeros: skipped (the
            // modal term's n-long pass is the whole cost of the damped step there).
            if self.matrix {
                let rows = self.c_prev.iter_mut().zip(&self.cv).zip(&mut self.cv_prev);
                for (((cp, &c), cvp), (vp, &vi)) in rows.zip(self.v_prev.iter_mut().zip(v)) {
                    let cvk = 0.5 * (*cp + c);
                    d += (*vp + vi) * (*cvp + cvk);
                    (*cvp, *vp, *cp) = (cvk, vi, c);
                }
            }
            let modal = self.t_prev.iter().zip(&scratch[..m]).zip(&mut self.tv_prev);
            for (((&tp, &t), tvp), &inv) in modal.zip(self.inv_d.iter()) {
                let tvk = 0.5 * (tp + t);
                let tb = 0.5 * (*tvp + tvk);
                d += 4.0 * tb * tb * inv;
                *tvp = tvk;
            }
            self.ledger.diss += 0.25 * self.dt * d;
        } else {
            self.c_prev.copy_from_slice(&self.cv);
        }
        self.t_prev.copy_from_slice(&scratch[..m]);
    }

    /// After the update of a step to load scale `s` and state `x`: the load's work and each
    /// mesh's damping loss and excitation work.
    #[inline]
    pub(super) fn after_update(
        &mut self,
        x: &[f64],
        s: f64,
        meshes: &[MeshRt],
        steps: &[MeshStep],
    ) {
        // The load's work ½(sₙ + s₊)·Fᵀ(x₊ − xₙ), summed only when the load varies; a
        // constant load's work s·Fᵀ(x − x₀) is formed when the balance is checked.
        if self.varying {
            let phi = super::space::apply(&self.force, x);
            self.ledger.w_in += 0.5 * (self.s + s) * (phi - self.phi);
            (self.phi, self.s) = (phi, s);
        }
        for (m, st) in meshes.iter().zip(steps) {
            let e_rate = 0.5 * (st.edot + st.prev_edot);
            let rel = 0.5 * (st.rate + st.prev_rate) - e_rate;
            let cdt = m.c * self.dt;
            self.ledger.diss += cdt * rel * rel;
            self.ledger.exc +=
                st.param - st.fbar * (st.e - st.twist - st.prev_e) - cdt * e_rate * rel;
        }
    }

    /// The work s·Fᵀ(x − x₀) of a constant load up to the state `x` (J; zero for a varying one,
    /// which is summed step by step).
    fn constant_load_work(&self, x: &[f64]) -> f64 {
        if self.varying {
            0.0
        } else {
            self.s * (super::space::apply(&self.force, x) - self.phi0)
        }
    }

    /// The damping loss of the last step taken, from C v at the state `v` directly (J).
    fn pending(&self, space: &Space, v: &[f64]) -> f64 {
        if !self.damped {
            return 0.0;
        }
        let (cv, tv) = self.products(space, v);
        let mut d = 0.0;
        for ((vp, vi), (cvp, c)) in self.v_prev.iter().zip(v).zip(self.cv_prev.iter().zip(&cv)) {
            d += (vp + vi) * (cvp + c);
        }
        for ((tvp, t), inv) in self.tv_prev.iter().zip(&tv).zip(&self.inv_d) {
            let tb = 0.5 * (tvp + t);
            d += 4.0 * tb * tb * inv;
        }
        0.25 * self.dt * d
    }

    /// The audit at the end state `x`, `v` after `taken` steps.
    pub(super) fn finish(
        mut self,
        space: &Space,
        meshes: &[MeshRt],
        steps: &[MeshStep],
        x: &[f64],
        v: &[f64],
        taken: usize,
    ) -> EnergyAudit {
        if taken >= 1 {
            self.ledger.diss += self.pending(space, v);
        }
        self.ledger.w_in += self.constant_load_work(x);
        let (kin, el) = energies(space, meshes, steps, x, v);
        self.ledger.finish(kin, el)
    }

    /// Check the balance at the state `x`, `v` (two quadratic forms; every 4096 steps).
    pub(super) fn check(
        &mut self,
        space: &Space,
        meshes: &[MeshRt],
        steps: &[MeshStep],
        x: &[f64],
        v: &[f64],
    ) {
        let (k, e) = energies(space, meshes, steps, x, v);
        let (done, w_in) = (self.ledger.diss, self.ledger.w_in);
        self.ledger.diss += self.pending(space, v);
        self.ledger.w_in += self.constant_load_work(x);
        self.ledger.check(k + e);
        (self.ledger.diss, self.ledger.w_in) = (done, w_in);
    }
}
