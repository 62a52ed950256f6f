//! Newmark average-acceleration integration of the 1D model with the exact branch solve.
//!
//! Each step (β = 1/4, γ = 1/2; THEORY.md §E.1) is written in predictor–corrector form, which is
//! algebraically the effective-stiffness form of §E.1 (K̂ = m·a0 + c·a1, a0 = 4/Δt², a1 = 2/Δt)
//! but never forms m·a0·x (≈ (2/ωΔt)² times the spring force), so roundoff stays at the force
//! scale even at very fine steps:
//!
//! ```text
//! x̃ = xₙ + Δt·vₙ + Δt²/4·aₙ,   ṽ = vₙ + Δt/2·aₙ,   δ̃ = x̃ − e(t₊)       (predictors)
//! x₊ = x̃ + u,   v₊ = ṽ + Δt/2·a₊,   a₊ = 4u/Δt²                            (correctors)
//! EOM at t₊:  u + w·k·h(δ̃ + u) = g,   g = w·(F(t₊) − c·(ṽ − ė(t₊))),   w = 1/K̂
//! ```
//!
//! The left side is strictly increasing and piecewise linear in u, so the root is unique and
//! each branch has a closed form. With s = δ̃ + g (the deflection if the mesh carried no force):
//! drive contact (s > b) u = (g − w·k·(δ̃ − b))/(1 + w·k); free flight (|s| ≤ b) u = g; back
//! contact (s < −b) u = (g − w·k_b·(δ̃ + b))/(1 + w·k_b). A branch's root lies inside its own
//! interval exactly when s does, so the branch is chosen by s: no iteration, and only the
//! stiffness of the active flank is evaluated.
//!
//! A step whose start and end lie on different branches (an impact or a separation) applies the
//! discrete gradient of the mesh potential instead (THEORY.md §E.4, `crate::solve::contact`):
//! the mesh then does exactly the work of its potential change, and the energy audit of the run
//! closes to roundoff. Steps on one branch keep the closed forms above unchanged.
//!
//! The step is fixed: Δt = 1/(steps_per_mesh · f_mesh,max) with f_mesh,max = z1·ω1,max/(2π),
//! rounded down so that the run ends exactly at its duration. Without a given `steps_per_mesh`
//! it is chosen for a 0.1 % period error on the contact mode √(k_max/m_eq), at least 32 per mesh
//! period (THEORY.md §E.5); a given one coarser than that, or coarser than 16, is warned.
//!
//! The state starts at static equilibrium with the phase-0 stiffness at the initial torque
//! (δ = b + F/k, zero relative velocity, zero acceleration), so a constant-stiffness model at
//! constant torque stays exactly at rest; or at a given DTE and velocity.

pub(crate) use super::checks::{
    check_params, coarse_warning, diverged, divergence_limit, dynamic_factor, impact_warning,
    input_warnings, mesh_law, plan, static_deflection, step_warnings,
};
use super::prepare::{Flank, Law, Mesh, Prepared, RowFlank};
use super::results::{Divergence, OnedResults, Rec, Sink};
use super::{OnedError, OnedModel};
use crate::control::Control;
use crate::solve::contact::{self, Prev};
use crate::solve::energy::Ledger;
use crate::solve::run::{poll, EnvelopeRecorder, POLL_MASK};
use crate::sweep::{ClockPiece, SpeedClock, SpeedProfile};
use std::f64::consts::PI;

pub use super::params::{InitialState, OnedParams, DIVERGENCE_FACTOR, MAX_SAMPLES};

/// What progress reports of a run are labelled.
const WHAT: &str = "1D run";

/// Newmark coefficients for one step size.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Coef {
    pub(crate) dt: f64,
    pub(crate) half: f64,
    pub(crate) quarter: f64,
    pub(crate) a0: f64,
    /// 1/K̂ (m/N).
    pub(crate) w: f64,
    pub(crate) c: f64,
}

/// DTE, its velocity and acceleration, and what the next step needs of the mesh.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct State {
    pub x: f64,
    pub v: f64,
    /// The acceleration the recursion carries (m/s²): the physical one plus q/m.
    pub a: f64,
    /// Mesh deflection, physical elastic force and branch at this step.
    pub prev: Prev,
    /// q = f* − f: the force carried in `a` minus the physical elastic force (N; §E.4).
    pub q: f64,
    /// Excitation e (m), its rate ė (m/s) and the static force F (N) at this step.
    pub e: f64,
    pub edot: f64,
    pub force: f64,
    /// With the FDF law: the segment of the deflection (0 free, > 0 drive, < 0 back), and the
    /// mesh potential V (J) (THEORY.md §A.9); unused by the linear laws.
    pub seg: i32,
    pub v_mesh: f64,
    /// True with the FDF law (the elastic energy is then `v_mesh`).
    pub fdf: bool,
    /// Tooth friction's force Λ·f in the DTE equation at this step (N; THEORY.md §A.11).
    pub fl: f64,
}

impl State {
    /// Kinetic plus elastic energy ½mẋ² + V (J) with `b` the dead-zone half-width: V = ½f·h
    /// for the linear laws, the FDF potential otherwise.
    #[inline(always)]
    pub(crate) fn energy(&self, m: f64, b: f64) -> f64 {
        0.5 * m * self.v * self.v + self.mesh_energy(b)
    }

    /// Elastic energy of the mesh (J).
    #[inline(always)]
    pub(crate) fn mesh_energy(&self, b: f64) -> f64 {
        if self.fdf {
            self.v_mesh
        } else {
            self.prev.energy(b)
        }
    }
}

/// What one step produced.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Out {
    pub delta: f64,
    pub elastic: f64,
    pub total: f64,
    pub contact: i8,
    /// The sliding-loss length L(φ) at this step (m; 0 without friction; THEORY.md §A.11).
    pub loss: f64,
}

/// The energy terms a step loop sums, in the form cheapest per step ([`Coef::audit`] scales
/// them): the load's work by parts −Σ x̄·ΔF without the end terms F·x (J), Σ (2(v̄ − ē̇))²
/// for the damping loss (m²/s²), the excitation's work other than the parametric part (J)
/// and twice the parametric work (J). Steps add to it in place rather than returning their
/// terms, so the loop keeps the sums in registers.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sums {
    pub w_in: f64,
    pub(crate) rel2: f64,
    exc: f64,
    pub(crate) par2: f64,
    /// The tooth friction's work on the DTE (J; THEORY.md §A.11).
    pub fric: f64,
}

/// The closed-form root `(u, k·h(δ̃ + u))` of a step that stays on branch `target` (§E.1).
#[inline(always)]
pub(crate) fn same_branch(
    d: f64,
    g: f64,
    w: f64,
    b: f64,
    target: i8,
    k_drive: impl FnOnce() -> f64,
    k_back: impl FnOnce() -> f64,
) -> (f64, f64) {
    if target == 1 {
        let k = k_drive();
        let wk = w * k;
        let u = (g - wk * (d - b)) / (1.0 + wk);
        (u, k * (d - b + u))
    } else if target == -1 {
        let k = k_back();
        let wk = w * k;
        let u = (g - wk * (d + b)) / (1.0 + wk);
        (u, k * (d + b + u))
    } else {
        (g, 0.0)
    }
}

/// Whether [`contact::branch`] keeps the branch `from` for the free deflection `s` with the
/// dead-zone half-width `b` (m), decided without its far-edge term (THEORY.md §E.4): on the
/// drive flank s > b, on the back flank s < −b, in the dead zone |s| ≤ b (or s NaN, as there).
/// False for s > b from the back flank, where only the far-edge term decides.
#[inline(always)]
// The negated comparisons are meant: a NaN `s` stays in the dead zone, as in `contact::branch`.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn stays(from: i8, s: f64, b: f64) -> bool {
    match from {
        1 => s > b,
        -1 => s < -b,
        _ => !(s > b) && !(s < -b),
    }
}

/// The predictors of a step and the excitation at its end, handed to [`Coef::finish`].
#[derive(Clone, Copy)]
struct Pred {
    xt: f64,
    vt: f64,
    d: f64,
    e: f64,
    edot: f64,
    force: f64,
}

impl Coef {
    /// The load's work by parts, the damping loss and the excitation's work (J) of `sums`.
    #[inline(always)]
    pub(crate) fn audit(&self, sums: &Sums) -> (f64, f64, f64) {
        (
            sums.w_in,
            0.25 * (self.c * self.dt) * sums.rel2,
            sums.exc + 0.5 * sums.par2,
        )
    }

    pub(crate) fn new(mesh: &Mesh, dt: f64) -> Coef {
        Coef {
            dt,
            half: 0.5 * dt,
            quarter: 0.25 * dt * dt,
            a0: 4.0 / (dt * dt),
            w: 1.0 / (mesh.m * 4.0 / (dt * dt) + mesh.c * 2.0 / dt),
            c: mesh.c,
        }
    }

    /// One Newmark step to a time with mesh phase `phase`, phase rate `rate` (1/s), torque
    /// `torque` (N·m) and static force `force` (N); `EXC` false when the model has no STE
    /// excitation (e ≡ 0: the loop then carries neither e nor ė); `VAR` false when `force`
    /// is the state's force at every step (constant torque: no load-work term); `FRIC` true
    /// when the model has tooth friction (THEORY.md §A.11).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step<const EXC: bool, const VAR: bool, const FRIC: bool>(
        &self,
        mesh: &Mesh,
        st: &mut State,
        sums: &mut Sums,
        phase: f64,
        rate: f64,
        torque: f64,
        force: f64,
    ) -> Out {
        self.step_laws::<EXC, VAR, FRIC, _, _>(
            mesh,
            st,
            sums,
            [phase, rate, torque, force],
            &mesh.kd,
            &mesh.kb,
        )
    }

    /// [`Coef::step`] with the flank stiffnesses k(φ, T) (N/m) given as `kd` (drive) and
    /// `kb` (back), so that a loop over one stiffness row is compiled for that row alone;
    /// `at` is `[phase, rate, torque, force]`.
    #[inline(always)]
    pub(crate) fn step_laws<const EXC: bool, const VAR: bool, const FRIC: bool, KD, KB>(
        &self,
        mesh: &Mesh,
        st: &mut State,
        sums: &mut Sums,
        at: [f64; 4],
        kd: KD,
        kb: KB,
    ) -> Out
    where
        KD: Flank,
        KB: Flank,
    {
        match self.step_try::<EXC, VAR, FRIC, false, KD, KB>(mesh, st, sums, at, kd, kb) {
            Some(o) => o,
            // `step_try` without `SAME` returns `Some` on every path.
            None => unreachable!(),
        }
    }

    /// [`Coef::step_laws`]; with `SAME` only a step that stays on its branch: `None`, with the
    /// state and the sums untouched, for a step that would change branch (or whose free
    /// deflection is NaN), so that a loop of such steps calls no function (see
    /// [`same_run`]). A step that is taken gives the same result in both forms.
    #[inline(always)]
    pub(crate) fn step_try<
        const EXC: bool,
        const VAR: bool,
        const FRIC: bool,
        const SAME: bool,
        KD,
        KB,
    >(
        &self,
        mesh: &Mesh,
        st: &mut State,
        sums: &mut Sums,
        at: [f64; 4],
        kd: KD,
        kb: KB,
    ) -> Option<Out>
    where
        KD: Flank,
        KB: Flank,
    {
        let [phase, rate, torque, force] = at;
        let (e, edot) = if EXC {
            let (e, de) = mesh.exc.eval(phase, torque);
            (e, de * rate)
        } else {
            (0.0, 0.0)
        };
        let xt = st.x + self.dt * st.v + self.quarter * st.a;
        let vt = st.v + self.half * st.a;
        let d = xt - e;
        // The carried force difference q enters as a constant force. It is zero until the first
        // impact: tested, not added, so the common step keeps its dependency chain.
        let mut g = self.w * (force - self.c * (vt - edot));
        if st.q != 0.0 {
            g = self.w * (force - self.c * (vt - edot) + st.q);
        }
        let pr = Pred {
            xt,
            vt,
            d,
            e,
            edot,
            force,
        };
        // Tooth friction (§A.11): on the drive flank the DTE equation carries (1 + Λ)·f, so the
        // step solves with the drive stiffness (1 + Λ₊)·k (implicit: Λ₊ is known at t₊ from the
        // phase) and its start with the force fₙ + Λₙfₙ; `fx` = 1 + Λ₊ folds away without it.
        let (lam, loss) = if FRIC {
            mesh.friction_rows(phase)
        } else {
            (0.0, 0.0)
        };
        let fx = 1.0 + lam;
        let p = if FRIC {
            Prev {
                f: st.prev.f + st.fl,
                ..st.prev
            }
        } else {
            st.prev
        };
        let (s, b) = (d + g, mesh.b);
        // Whether the step stays on its branch: [`contact::branch`] gives `p.s` exactly then
        // (the far-edge term only matters for a step leaving the opposite flank).
        if SAME && !stays(p.s, s, b) {
            return None;
        }
        let target = if SAME {
            p.s
        } else {
            contact::branch(s, self.w, b, &p)
        };
        if target != p.s {
            // Out of line only the root ([`contact::cross`] is cold): the state stays in
            // registers, and the tail is inlined on each path with its branch known.
            let k = match target {
                1 => kd.k(phase, torque) * fx,
                -1 => kb.k(phase, torque),
                _ => 0.0,
            };
            let (r, f, fbar) = contact::cross(s, self.w, b, &p, target, k);
            let o =
                self.finish::<EXC, VAR, true, FRIC>(mesh, st, sums, pr, r - d, f, target, fbar, fx);
            return Some(Out { loss, ..o });
        }
        let target = p.s;
        // The active flank's stiffness, evaluated here rather than in a closure: the closures
        // were left out of line once the loop grew the FDF variant (callgrind: +12 % per step).
        // With tooth friction the drive flank carries (1 + Λ₊)·k (§A.11; fx = 1 without it).
        let k = match target {
            1 => kd.k(phase, torque) * fx,
            -1 => kb.k(phase, torque),
            _ => 0.0,
        };
        let (u, elastic) = same_branch(d, g, self.w, b, target, || k, || k);
        let o =
            self.finish::<EXC, VAR, false, FRIC>(mesh, st, sums, pr, u, elastic, target, 0.0, fx);
        Some(Out { loss, ..o })
    }

    /// The correctors, the carried force difference, the energy terms and the new mesh state of
    /// a step with root `u`, elastic force `elastic` on branch `contact`; `CROSS` when the step
    /// changed branch, with its discrete-gradient force `fbar` (else f̄ = ½(fₙ + f₊)). With
    /// `FRIC` the forces given are those of the DTE equation, (1 + Λ)·f on the drive flank with
    /// `fx` = 1 + Λ₊, and the friction's part is split off here (§A.11).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn finish<const EXC: bool, const VAR: bool, const CROSS: bool, const FRIC: bool>(
        &self,
        mesh: &Mesh,
        st: &mut State,
        sums: &mut Sums,
        pr: Pred,
        u: f64,
        elastic: f64,
        contact: i8,
        fbar: f64,
        fx: f64,
    ) -> Out {
        let (b, p) = (mesh.b, st.prev);
        let (x0, v0) = (st.x, st.v);
        st.a = u * self.a0;
        st.x = pr.xt + u;
        st.v = pr.vt + self.half * st.a;
        let delta = pr.d + u;
        // The DTE equation's force (1 + Λ₊)·f₊ is `elastic` as given; the physical one f₊.
        let (f_eq, elastic) = if FRIC && contact == 1 {
            (elastic, elastic / fx)
        } else {
            (elastic, elastic)
        };
        if CROSS {
            st.q = 2.0 * fbar - (p.f + st.fl) - st.q - f_eq;
        } else if st.q != 0.0 {
            st.q = -st.q;
        }
        // The friction's work on the DTE (§A.11): −½(Λₙfₙ + Λ₊f₊)·Δx on a branch; on a
        // crossing the discrete-gradient force f̄ of the DTE equation less the physical one
        // (V₊ − Vₙ)/Δδ, times Δx. The physical f̄ then enters the excitation's work below.
        let fbar = if FRIC {
            let fl = f_eq - elastic;
            let dx = st.x - x0;
            if CROSS {
                let dd = delta - p.r;
                let v1 = 0.5 * elastic * (delta - contact as f64 * b);
                let phys = if dd != 0.0 {
                    (v1 - p.energy(b)) / dd
                } else {
                    0.5 * (p.f + elastic)
                };
                sums.fric -= (fbar - phys) * dx;
                st.fl = fl;
                phys
            } else {
                sums.fric -= 0.5 * (st.fl + fl) * dx;
                st.fl = fl;
                fbar
            }
        } else {
            fbar
        };
        // Energy terms of the step (THEORY.md §E.4): the load's work F̄·Δx, summed by parts
        // (F·x at the ends minus Σ x̄·ΔF, only while the force changes), the damping loss
        // Δt·c·(v̄ − ē̇)², and the excitation's work P − f̄·Δe − Δt·c·ē̇·(v̄ − ē̇) with the
        // parametric work P = ½(f₊·hₙ − fₙ·h₊) on a branch (zero on a crossing,
        // [`contact::parametric_work`]). The branches are loop-invariant in practice (constant
        // force, no damping, no STE) and predicted.
        // Twice P, halved in [`Coef::audit`].
        if !CROSS {
            if contact == 1 {
                // h₊ as the root formed it (the same rounding: one subtraction less).
                sums.par2 += elastic * (p.r - b) - p.f * (pr.d - b + u);
            } else if contact == -1 {
                sums.par2 += elastic * (p.r + b) - p.f * (pr.d + b + u);
            }
        }
        let force = pr.force;
        if VAR && force != st.force {
            sums.w_in -= 0.5 * (x0 + st.x) * (force - st.force);
            st.force = force;
        }
        if !EXC {
            // ė ≡ 0: the damping loss only (the excitation term is exactly zero).
            if self.c != 0.0 {
                let rel2 = v0 + st.v;
                sums.rel2 += rel2 * rel2;
            }
        } else {
            let mut exc = 0.0;
            if self.c != 0.0 || pr.edot != 0.0 || st.edot != 0.0 {
                let e_rate = 0.5 * (st.edot + pr.edot);
                let rel = 0.5 * (v0 + st.v) - e_rate;
                sums.rel2 += 4.0 * (rel * rel);
                exc -= self.c * self.dt * e_rate * rel;
            }
            if pr.e != st.e {
                let fbar = if CROSS { fbar } else { 0.5 * (p.f + elastic) };
                exc -= fbar * (pr.e - st.e);
            }
            sums.exc += exc;
        }
        st.prev = Prev {
            r: delta,
            f: elastic,
            s: contact,
        };
        if EXC {
            (st.e, st.edot) = (pr.e, pr.edot);
        }
        Out {
            delta,
            elastic,
            total: elastic + self.c * (st.v - pr.edot),
            contact,
            loss: 0.0,
        }
    }

    /// The tooth friction's work on the DTE in `sums` (J; THEORY.md §A.11).
    #[inline(always)]
    pub(crate) fn friction_work(&self, sums: &Sums) -> f64 {
        sums.fric
    }
}

/// Integrate `model` through the speed profile `speed` (see the module documentation).
///
/// `control`'s stop token is polled and progress ("1D run", steps done of planned) reported
/// every 4096 steps; a stop request or a diverging state ends the run with the partial
/// results and `run.interrupted` or `run.divergence` set.
pub fn simulate(
    model: &OnedModel,
    speed: &SpeedProfile,
    params: &OnedParams,
    control: &Control,
) -> Result<OnedResults, OnedError> {
    let prep = Prepared::new(model, speed, params)?;
    let mut rec = Rec::new(
        &params.record,
        if prep.any_series { prep.samples } else { 0 },
    );
    rec.push(prep.w0, 0.0, &prep.st0, &prep.out0);
    let mut env = EnvelopeRecorder::new(
        "",
        params.record.envelopes,
        true,
        prep.total_cycles as usize + 2,
        [prep.w0, prep.out0.total, prep.out0.delta, prep.st0.x],
    );
    control.report(WHAT, 0, prep.run.planned_steps as u64);
    // Monomorphic loops: with and without an STE displacement excitation.
    // and with a constant or a changing static force (the constant one equal to the state's).
    let var = prep.mesh.const_torque.map(|tq| tq * (1.0 / prep.mesh.r_b1)) != Some(prep.st0.force);
    // The FDF law (§A.9) and tooth friction (§A.11) are switches of their own, so a model with
    // neither runs the loop unchanged; the FDF takes no STE excitation (refused by the model).
    let tally = match (
        prep.mesh.has_excitation(),
        var,
        prep.mesh.fdf.is_some(),
        prep.mesh.fric.is_some(),
    ) {
        (_, true, true, false) => {
            laws::<false, true, true, false>(&prep, &mut rec, &mut env, control)
        }
        (_, false, true, false) => {
            laws::<false, false, true, false>(&prep, &mut rec, &mut env, control)
        }
        (_, true, true, true) => {
            laws::<false, true, true, true>(&prep, &mut rec, &mut env, control)
        }
        (_, false, true, true) => {
            laws::<false, false, true, true>(&prep, &mut rec, &mut env, control)
        }
        (true, true, _, false) => {
            laws::<true, true, false, false>(&prep, &mut rec, &mut env, control)
        }
        (true, false, _, false) => {
            laws::<true, false, false, false>(&prep, &mut rec, &mut env, control)
        }
        (false, true, _, false) => {
            laws::<false, true, false, false>(&prep, &mut rec, &mut env, control)
        }
        (false, false, _, false) => {
            laws::<false, false, false, false>(&prep, &mut rec, &mut env, control)
        }
        (true, true, _, true) => {
            laws::<true, true, false, true>(&prep, &mut rec, &mut env, control)
        }
        (true, false, _, true) => {
            laws::<true, false, false, true>(&prep, &mut rec, &mut env, control)
        }
        (false, true, _, true) => {
            laws::<false, true, false, true>(&prep, &mut rec, &mut env, control)
        }
        (false, false, _, true) => {
            laws::<false, false, false, true>(&prep, &mut rec, &mut env, control)
        }
    };
    control.finish(WHAT);
    Ok(prep.results(tally, rec.finish(), env))
}

/// The step loop with its flank laws: monomorphised for one stiffness row per flank (the
/// constant-torque table, the paper's case), the prepared law's own dispatch otherwise.
fn laws<const EXC: bool, const VAR: bool, const FDF: bool, const FRIC: bool>(
    p: &Prepared,
    rec: &mut Rec,
    env: &mut EnvelopeRecorder,
    control: &Control,
) -> Tally {
    match (&p.mesh.kd, &p.mesh.kb) {
        (Law::Row(d), Law::Row(b)) if !FDF => {
            step_loop::<EXC, VAR, FDF, FRIC, _, _>(p, RowFlank(d), RowFlank(b), rec, env, control)
        }
        _ => step_loop::<EXC, VAR, FDF, FRIC, _, _>(p, &p.mesh.kd, &p.mesh.kb, rec, env, control),
    }
}

/// What the step loop tallied over the steps taken.
struct Tally {
    taken: usize,
    fmax: f64,
    fmin: f64,
    n_free: usize,
    n_back: usize,
    divergence: Option<Divergence>,
    stopped: bool,
    ledger: Ledger,
    last: State,
    /// FDF law: steps whose mesh force was above the table's largest row, and the largest
    /// elastic force (N).
    beyond: usize,
    f_elastic_max: f64,
    /// Σ N·ω1·L(φ) over the steps (W·… before the factor (ω1 + ω2)/ω1; §A.11).
    loss: f64,
    /// Σ T·ω1 over the steps (W).
    input: f64,
}

impl Prepared<'_> {
    /// The results from the tallies and the recordings.
    fn results(self, t: Tally, rec: Rec, env: EnvelopeRecorder) -> OnedResults {
        let mut run = self.run;
        let inv_rb1 = 1.0 / self.mesh.r_b1;
        run.steps = t.taken;
        run.interrupted = t.stopped;
        if let Some(d) = t.divergence {
            run.diverged(d);
        }
        let m = self.mesh.m;
        let mut ledger = t.ledger;
        ledger.w_in += t.last.force * t.last.x;
        run.set_energy(ledger.finish(
            0.5 * m * t.last.v * t.last.v,
            t.last.mesh_energy(self.mesh.b),
        ));
        if let (Some(fdf), true) = (&self.mesh.fdf, t.beyond > 0) {
            run.warnings.push(super::fdf::range_warning(
                fdf,
                t.beyond,
                t.taken,
                t.f_elastic_max,
            ));
        }
        let static_force = {
            let (lo, hi) = self.model.torque.range();
            if hi.abs() >= lo.abs() {
                hi * inv_rb1
            } else {
                lo * inv_rb1
            }
        };
        let steps_done = t.taken.max(1) as f64;
        if t.n_free + t.n_back > 0 && self.choice.warning.is_some() {
            run.warnings.push(format!(
                "the mesh lost contact in {} steps at this coarse step: impact forces are resolved to about 1 % only at the automatic step",
                t.n_free + t.n_back
            ));
        }
        OnedResults {
            run,
            speed: rec.speed,
            phase: rec.phase,
            dte: rec.dte,
            dte_velocity: rec.dte_velocity,
            deflection: rec.deflection,
            elastic_force: rec.elastic,
            mesh_force: rec.total,
            contact: rec.contact,
            envelopes: env.finish(),
            static_force,
            max_force: t.fmax,
            min_force: t.fmin,
            dynamic_factor: dynamic_factor(t.fmax, t.fmin, static_force),
            contact_loss_share: t.n_free as f64 / steps_done,
            back_contact_share: t.n_back as f64 / steps_done,
            natural_frequency: self.model.natural_frequency(),
            mesh_power_loss: self
                .mesh
                .fric
                .as_ref()
                .map_or(0.0, |f| f.speed_sum * t.loss / steps_done),
            input_power: t.input / steps_done,
        }
    }
}

/// Steps per block of the step loop (THEORY.md §E.1 is unchanged by it): the stepping pass
/// of a block keeps only the recursion in registers; the checks and the stop poll fall on
/// block ends. Without envelopes, the FDF law and tooth friction the stepping pass also books
/// every step itself ([`Book`], recording into [`Sink`]); otherwise it writes each step's
/// outputs into a block buffer and a second pass over it does the bookkeeping (force
/// extremes, branch counts, energy swing, envelopes, recording). It divides
/// `POLL_MASK + 1`, so the checks and the stop poll fall on block ends at the same steps as
/// before.
const BLOCK: usize = 128;
const _: () = assert!((POLL_MASK + 1).is_multiple_of(BLOCK));

/// What the bookkeeping pass needs of one step.
#[derive(Clone, Copy, Default)]
struct StepRow {
    /// Whole mesh cycles at the step (as a float: the envelope index).
    cycle: f64,
    w: f64,
    phase: f64,
    x: f64,
    v: f64,
    delta: f64,
    elastic: f64,
    total: f64,
    /// The FDF potential (J), unused by the linear laws.
    v_mesh: f64,
    contact: i8,
}

/// What the step loop keeps of every step taken: the largest and least total mesh force
/// (N), the range of the energy ½mẋ² + V sampled at the first step of each mesh cycle (J),
/// the steps in free flight and on the back flank, and the recording countdown. Its loops
/// copy it into locals (registers) and write it back once.
#[derive(Clone, Copy)]
struct Book {
    fmax: f64,
    fmin: f64,
    e_max: f64,
    e_min: f64,
    /// Whole mesh cycles at the last energy sample (NaN before the first).
    last_cycle: f64,
    n_free: usize,
    n_back: usize,
    /// Steps to the next recorded one; `usize::MAX` (never reached) without recording.
    countdown: usize,
    /// Record every `every`-th step.
    every: usize,
    /// True with the FDF law (the mesh energy is then the potential `v_mesh`).
    fdf: bool,
}

impl Book {
    /// Count `steps` steps on branch `contact` (1 drive, 0 free, −1 back).
    #[inline(always)]
    fn count(&mut self, contact: i8, steps: usize) {
        match contact {
            0 => self.n_free += steps,
            -1 => self.n_back += steps,
            _ => {}
        }
    }

    /// Book the step in mesh cycle `cycle` (whole cycles) at speed `w` (rad/s) and phase
    /// `phase` with DTE `x` (m), velocity `v` (m/s), FDF potential `v_mesh` (J) and output
    /// `o`, with mass `m` (kg) and dead-zone half-width `b` (m), recording into `sink` when
    /// the countdown ends. The same arithmetic as the bookkeeping pass of before (so the
    /// same extremes, energy range and counts); no call, no branch on the recursion.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        cycle: f64,
        [w, phase, x, v, v_mesh]: [f64; 5],
        o: &Out,
        m: f64,
        b: f64,
        sink: &mut Sink,
    ) {
        if cycle != self.last_cycle {
            self.last_cycle = cycle;
            let e = State {
                v,
                prev: Prev {
                    r: o.delta,
                    f: o.elastic,
                    s: o.contact,
                },
                v_mesh,
                fdf: self.fdf,
                ..State::default()
            }
            .energy(m, b);
            self.e_max = self.e_max.max(e);
            self.e_min = self.e_min.min(e);
        }
        // `max`/`min` without their NaN handling: the force of a step that passed the
        // divergence test is finite (finite δ and stiffness), and so is the initial one.
        if o.total > self.fmax {
            self.fmax = o.total;
        }
        if o.total < self.fmin {
            self.fmin = o.total;
        }
        self.countdown -= 1;
        if self.countdown == 0 {
            self.countdown = self.every;
            sink.write(w, phase, x, v, o);
        }
    }
}

/// Step from the initial state to the end of the run, a stop request or a divergence,
/// recording into `rec` and `env` (no allocation: their buffers are preallocated).
fn step_loop<const EXC: bool, const VAR: bool, const FDF: bool, const FRIC: bool, KD, KB>(
    p: &Prepared,
    kd: KD,
    kb: KB,
    rec: &mut Rec,
    env: &mut EnvelopeRecorder,
    control: &Control,
) -> Tally
where
    KD: Flank,
    KB: Flank,
{
    let (mesh, coef) = (&p.mesh, &p.coef);
    let (n_steps, dt, every) = (p.run.planned_steps, p.run.step, p.run.every);
    let clock = SpeedClock::new(p.speed);
    let mut piece = clock.piece(dt);
    let mut st = p.st0;
    let mut taken = 0usize;
    let mut divergence = None;
    let mut stopped = false;
    let (m, b) = (mesh.m, mesh.b);
    let mut ledger = Ledger::new(st.energy(m, b));
    // Running sums in locals (registers, not the ledger's memory): the load's work by parts
    // (F·x at the ends added to −Σ x̄·ΔF), the damping loss, the excitation's work; the energy
    // range sampled once per mesh cycle.
    let mut sums = Sums {
        w_in: -st.force * st.x,
        ..Sums::default()
    };
    let e0 = st.energy(m, b);
    let rec_on = p.any_series;
    let mut book = Book {
        fmax: p.out0.total,
        fmin: p.out0.total,
        e_max: e0,
        e_min: e0,
        last_cycle: f64::NAN,
        n_free: 0,
        n_back: 0,
        countdown: if rec_on { every } else { usize::MAX },
        every: if rec_on { every } else { usize::MAX },
        fdf: st.fdf,
    };
    // The stepping pass books the steps itself unless a step needs what only the
    // bookkeeping pass does (envelopes) or the loop is the single one (FDF, friction).
    let fused = !FDF && !FRIC && !env.is_on();
    let mut sink = rec.sink();
    let mut acc = Acc::default();
    let mut block = [StepRow::default(); BLOCK];
    let mut n0 = 1usize;
    while n0 <= n_steps {
        let n1 = (n0 + BLOCK - 1).min(n_steps);
        // The stepping pass: the recursion and what must see every step's state.
        let (last, div) = step_block::<EXC, VAR, FDF, FRIC, KD, KB>(
            p,
            (kd, kb),
            &clock,
            &mut piece,
            (&mut st, &mut sums, &mut acc),
            (fused, &mut book, &mut sink),
            [n0, n1],
            &mut block,
        );
        if div.is_some() {
            divergence = div;
        }
        if !fused {
            // The bookkeeping pass over the steps n0..=last.
            for (n, r) in (n0..=last).zip(block.iter()) {
                let o = Out {
                    delta: r.delta,
                    elastic: r.elastic,
                    total: r.total,
                    contact: r.contact,
                    loss: 0.0,
                };
                book.add(
                    r.cycle,
                    [r.w, r.phase, r.x, r.v, r.v_mesh],
                    &o,
                    m,
                    b,
                    &mut sink,
                );
                book.count(r.contact, 1);
                env.add(r.cycle, n as f64 * dt, r.w, r.total, r.delta, r.x);
            }
        }
        taken = last;
        if divergence.is_some() {
            break;
        }
        if n1 & POLL_MASK == 0 {
            let (w_in, diss, exc) = coef.audit(&sums);
            (ledger.w_in, ledger.diss, ledger.exc) = (w_in + st.force * st.x, diss, exc);
            ledger.fric = coef.friction_work(&sums);
            ledger.track(book.e_max);
            ledger.track(book.e_min);
            ledger.check(st.energy(m, b));
            if poll(control, WHAT, n1, n_steps) {
                stopped = true;
                break;
            }
        }
        n0 = n1 + 1;
    }
    let written = sink.len;
    rec.resume(written);
    (ledger.w_in, ledger.diss, ledger.exc) = coef.audit(&sums);
    ledger.fric = coef.friction_work(&sums);
    ledger.track(book.e_max);
    ledger.track(book.e_min);
    if taken == n_steps && n_steps & POLL_MASK != 0 {
        control.report(WHAT, n_steps as u64, n_steps as u64);
    }
    Tally {
        taken,
        fmax: book.fmax,
        fmin: book.fmin,
        n_free: book.n_free,
        n_back: book.n_back,
        divergence,
        stopped,
        ledger,
        last: st,
        beyond: acc.beyond,
        f_elastic_max: acc.f_elastic_max,
        loss: acc.loss,
        input: acc.input,
    }
}

/// What the stepping pass sums besides the energy terms: FDF steps beyond the table and the
/// largest elastic force there (N), Σ N·ω1·L(φ) and Σ T·ω1 with friction (W).
#[derive(Clone, Copy, Default)]
struct Acc {
    beyond: usize,
    f_elastic_max: f64,
    loss: f64,
    input: f64,
}

/// 2⁶³ as a float: the leaf loop's signed conversions of the mesh cycles hold below it.
const I64_EDGE: f64 = 9_223_372_036_854_775_808.0;

/// The last step n of `from..=to` such that the clock piece holds every step of `from..=n`
/// at its time n·Δt (`from − 1` when it does not hold `from`): t rises with n, so only the
/// piece's end `hi` bounds it. Computed once per run of steps, so the leaf loop tests no time.
fn piece_end(piece: &ClockPiece, dt: f64, from: usize, to: usize) -> usize {
    if from > to || !piece.holds(from as f64 * dt) {
        return from - 1;
    }
    // An estimate from hi/Δt (infinite or NaN cases land on `to` or `from`), then corrected
    // with the loop's own time expression n as f64 * Δt, so the test is exactly `holds`.
    let est = piece.hi / dt;
    let mut n = if est >= to as f64 {
        to
    } else {
        (est as usize).clamp(from, to)
    };
    while n < to && ((n + 1) as f64 * dt) < piece.hi {
        n += 1;
    }
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    while n > from && !((n as f64 * dt) < piece.hi) {
        n -= 1;
    }
    n
}

/// The stepping pass of the steps `n0..=n1` (`span`): the recursion, the per-step sums and
/// the divergence test; with `fused` (the first of `book_io`) also the bookkeeping of every
/// step into the [`Book`] and the [`Sink`], else each step's outputs into `block`. Out of
/// line, with the state, the sums and the clock piece copied into locals and written back at
/// the end, so the register allocator sees the recursion alone (inlined into the whole loop
/// it spilled the state to the stack: the loop ran at 55 % of the floor loop's speed).
/// Returns the last step that passed the divergence test and the divergence, if any.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn step_block<const EXC: bool, const VAR: bool, const FDF: bool, const FRIC: bool, KD, KB>(
    p: &Prepared,
    (kd, kb): (KD, KB),
    clock: &SpeedClock,
    piece_io: &mut ClockPiece,
    (st_io, sums_io, acc_io): (&mut State, &mut Sums, &mut Acc),
    (fused, book_io, sink): (bool, &mut Book, &mut Sink),
    span: [usize; 2],
    block: &mut [StepRow; BLOCK],
) -> (usize, Option<Divergence>)
where
    KD: Flank,
    KB: Flank,
{
    let (mesh, coef, model, limit) = (&p.mesh, &p.coef, p.model, p.limit);
    let [n0, n1] = span;
    let dt = p.run.step;
    let zf = mesh.teeth as f64 / (2.0 * PI);
    let inv_rb1 = 1.0 / mesh.r_b1;
    let (m, b) = (mesh.m, mesh.b);
    let torque_at = |t: f64| mesh.const_torque.unwrap_or_else(|| model.torque.torque(t));
    let tq_c = mesh.const_torque.unwrap_or(0.0); // read only when !VAR: the constant torque
    let (mut st, mut sums, mut piece, mut acc) = (*st_io, *sums_io, *piece_io, *acc_io);
    let mut book = *book_io;
    let mut last = n1;
    let mut divergence = None;
    // Runs of steps on one branch within one clock piece go through `same_run`, which calls
    // no function; the step it stops at is taken below in full (the same arithmetic, so
    // the same result), and a step that fails its divergence test there is reported here.
    // The FDF law and tooth friction keep the one loop below (through `same_run` the
    // friction run-up measured 1.19× slower: its loop is not a leaf).
    let mut from = n0;
    while !FDF && !FRIC && from <= n1 {
        // Without a carried force difference (no impact yet, the common case) the run is
        // compiled with q ≡ 0, which keeps its test off the recursion's dependency chain.
        let span = [from, n1];
        let no_q = st.q == 0.0;
        let state = (&mut st, &mut sums, &mut book);
        let (next, failed) = match (no_q, fused) {
            (true, true) => same_run::<EXC, VAR, true, true, KD, KB>(
                p,
                (kd, kb),
                &piece,
                state,
                sink,
                span,
                &mut [],
            ),
            (false, true) => same_run::<EXC, VAR, false, true, KD, KB>(
                p,
                (kd, kb),
                &piece,
                state,
                sink,
                span,
                &mut [],
            ),
            (true, false) => same_run::<EXC, VAR, true, false, KD, KB>(
                p,
                (kd, kb),
                &piece,
                state,
                sink,
                span,
                &mut block[from - n0..],
            ),
            (false, false) => same_run::<EXC, VAR, false, false, KD, KB>(
                p,
                (kd, kb),
                &piece,
                state,
                sink,
                span,
                &mut block[from - n0..],
            ),
        };
        if failed {
            let t = next as f64 * dt;
            divergence = Some(diverged(t, piece.at(t).1, st.prev.r, limit));
            last = next - 1;
            break;
        }
        if next > n1 {
            break;
        }
        // The step `next`: a new clock piece or a change of branch.
        let n = next;
        let t = n as f64 * dt;
        if !piece.holds(t) {
            piece = clock.piece(t);
        }
        let (theta, w) = piece.at(t);
        let cycles = zf * theta;
        let whole = cycles as u64;
        let phase = cycles - whole as f64;
        let (tq, force) = if VAR {
            let tq = torque_at(t);
            (tq, tq * inv_rb1)
        } else {
            (tq_c, st.force)
        };
        let o = coef.step_laws::<EXC, VAR, FRIC, KD, KB>(
            mesh,
            &mut st,
            &mut sums,
            [phase, zf * w, tq, force],
            kd,
            kb,
        );
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(o.delta.abs() <= limit) {
            divergence = Some(diverged(t, w, o.delta, limit));
            last = n - 1;
            break;
        }
        if fused {
            book.add(
                whole as f64,
                [w, phase, st.x, st.v, st.v_mesh],
                &o,
                m,
                b,
                sink,
            );
            book.count(o.contact, 1);
        } else {
            block[n - n0] = StepRow {
                cycle: whole as f64,
                w,
                phase,
                x: st.x,
                v: st.v,
                delta: o.delta,
                elastic: o.elastic,
                total: o.total,
                v_mesh: st.v_mesh,
                contact: o.contact,
            };
        }
        from = n + 1;
    }
    if FDF || FRIC {
        for (n, row) in (n0..=n1).zip(block.iter_mut()) {
            let t = n as f64 * dt;
            if !piece.holds(t) {
                piece = clock.piece(t);
            }
            let (theta, w) = piece.at(t);
            let cycles = zf * theta;
            let whole = cycles as u64; // cycles ≥ 0: truncation is floor, without a libm call
            let phase = cycles - whole as f64;
            let (tq, force) = if VAR {
                let tq = torque_at(t);
                (tq, tq * inv_rb1)
            } else {
                (tq_c, st.force)
            };
            let o = match (FDF, &mesh.fdf) {
                (true, Some(fdf)) => {
                    let o =
                        coef.step_fdf::<VAR, FRIC>(mesh, fdf, &mut st, &mut sums, phase, tq, force);
                    if st.seg.abs() == fdf.top {
                        acc.beyond += 1;
                        acc.f_elastic_max = acc.f_elastic_max.max(o.elastic.abs());
                    }
                    o
                }
                _ => coef.step_laws::<EXC, VAR, FRIC, KD, KB>(
                    mesh,
                    &mut st,
                    &mut sums,
                    [phase, zf * w, tq, force],
                    kd,
                    kb,
                ),
            };
            if FRIC {
                // The mesh power loss N·(ω1 + ω2)·L(φ) (§A.11; the factor applied at the end), on
                // the drive flank only (N ≤ 0 elsewhere), and the input power T·ω1.
                acc.loss += o.elastic.max(0.0) * w * o.loss;
                acc.input += tq * w;
            }
            // One comparison: false for NaN as for |δ| beyond the limit.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(o.delta.abs() <= limit) {
                divergence = Some(diverged(t, w, o.delta, limit));
                last = n - 1;
                break;
            }
            *row = StepRow {
                cycle: whole as f64,
                w,
                phase,
                x: st.x,
                v: st.v,
                delta: o.delta,
                elastic: o.elastic,
                total: o.total,
                v_mesh: st.v_mesh,
                contact: o.contact,
            };
        }
    }
    (*st_io, *sums_io, *piece_io, *acc_io) = (st, sums, piece, acc);
    *book_io = book;
    (last, divergence)
}

/// The steps `from..=to` (`span`) while each stays on its branch and within `piece`: the
/// same steps as [`Coef::step_laws`] (THEORY.md §E.1), in a loop that calls no function, so
/// that no call clobbers the registers holding the recursion (with the crossing and the
/// clock's next piece in the same loop, the predictors went through the stack). With `FUSED`
/// each step is booked into the [`Book`] (the third of `state`) and recorded into `sink`
/// in the same loop: that work is off the recursion's dependency chain, so it runs in the
/// chain's latency (the divisions) instead of in a second pass after it; without, each
/// step's outputs go into `rows`. The end of the clock piece is found before the loop
/// ([`piece_end`]), so the loop tests no time. Returns the first step not taken (`to + 1`
/// when all were) and whether that step was taken and failed its divergence test (its state
/// is then in `st`). `NO_Q` when the carried force difference q is zero at the start: it
/// then stays zero over the run (only a crossing sets it, §E.4), and the loop is compiled
/// with q ≡ 0.
#[inline(never)]
fn same_run<const EXC: bool, const VAR: bool, const NO_Q: bool, const FUSED: bool, KD, KB>(
    p: &Prepared,
    (kd, kb): (KD, KB),
    piece: &ClockPiece,
    (st_io, sums_io, book_io): (&mut State, &mut Sums, &mut Book),
    sink_io: &mut Sink,
    span: [usize; 2],
    rows: &mut [StepRow],
) -> (usize, bool)
where
    KD: Flank,
    KB: Flank,
{
    let (mesh, coef, model, limit) = (&p.mesh, &p.coef, p.model, p.limit);
    let [from, to] = span;
    let dt = p.run.step;
    let zf = mesh.teeth as f64 / (2.0 * PI);
    let inv_rb1 = 1.0 / mesh.r_b1;
    let (m, b) = (mesh.m, mesh.b);
    let torque_at = |t: f64| mesh.const_torque.unwrap_or_else(|| model.torque.torque(t));
    let tq_c = mesh.const_torque.unwrap_or(0.0); // read only when !VAR: the constant torque
    let (mut st, mut sums, piece, mut book) = (*st_io, *sums_io, *piece, *book_io);
    // The sink as a local (its cursor in a register: no store through the slices can
    // reach it).
    let mut sink = sink_io.reborrow();
    if NO_Q {
        // Exactly the value it has (the caller tested it): a constant for the compiler.
        st.q = 0.0;
    }
    let end = piece_end(&piece, dt, from, to);
    let mut next = end + 1;
    let mut failed = false;
    // Every step of the run stays on the branch it starts on.
    let branch = st.prev.s;
    for n in from..=end {
        // n < 2⁶³: the signed conversion gives the same float as `n as f64` in one instruction
        // (the unsigned one takes five on x86-64 without AVX-512).
        let t = (n as i64) as f64 * dt;
        let (theta, w) = piece.at(t);
        let cycles = zf * theta;
        if !(0.0..I64_EDGE).contains(&cycles) {
            // Before the start angle (never in a run from θ = 0), where the full step's
            // phase is negative (the stiffness row's libm `floor` path, a call), or beyond
            // 2⁶³ cycles: taken by the full step instead.
            next = n;
            break;
        }
        // 0 ≤ cycles < 2⁶³: truncation is floor (no libm call), and the signed conversions
        // give exactly the full step's `cycles as u64` and `whole as f64`, in one instruction
        // each instead of about ten and five.
        let whole = (cycles as i64) as f64;
        let phase = cycles - whole;
        let (tq, force) = if VAR {
            let tq = torque_at(t);
            (tq, tq * inv_rb1)
        } else {
            (tq_c, st.force)
        };
        let Some(o) = coef.step_try::<EXC, VAR, false, true, KD, KB>(
            mesh,
            &mut st,
            &mut sums,
            [phase, zf * w, tq, force],
            kd,
            kb,
        ) else {
            next = n;
            break;
        };
        // One comparison: false for NaN as for |δ| beyond the limit.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(o.delta.abs() <= limit) {
            (next, failed) = (n, true);
            break;
        }
        if FUSED {
            book.add(
                whole,
                [w, phase, st.x, st.v, st.v_mesh],
                &o,
                m,
                b,
                &mut sink,
            );
        } else if let Some(row) = rows.get_mut(n - from) {
            *row = StepRow {
                cycle: whole,
                w,
                phase,
                x: st.x,
                v: st.v,
                delta: o.delta,
                elastic: o.elastic,
                total: o.total,
                v_mesh: st.v_mesh,
                contact: o.contact,
            };
        }
    }
    if FUSED {
        // The steps taken and booked: from..next, one branch (a failed step is not booked).
        book.count(branch, next - from);
    }
    let written = sink.len;
    sink_io.len = written;
    (*st_io, *sums_io, *book_io) = (st, sums, book);
    (next, failed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piece_end_is_the_last_step_the_piece_holds() {
        // Against the definition: step by step, the longest run from `from` that `holds`
        // (exact: the same time expression n·Δt in both). A run-up has three pieces (before
        // t = 0, the ramp, the constant speed after it); steps that land exactly on the
        // ramp's end (Δt dividing it) and steps that do not are both tried.
        for (duration, dt) in [(1.0, 1.0 / 64.0), (1.0, 0.013), (0.3, 0.1)] {
            let speed = SpeedProfile::Runup {
                from: 10.0,
                to: 100.0,
                duration,
            };
            let clock = SpeedClock::new(&speed);
            let to = (3.0 * duration / dt) as usize;
            for from in 1..=to {
                let piece = clock.piece(from as f64 * dt);
                for end in [from, from + 1, (from + 5).min(to), to] {
                    let mut want = from - 1;
                    while want < end && piece.holds((want + 1) as f64 * dt) {
                        want += 1;
                    }
                    assert_eq!(piece_end(&piece, dt, from, end), want, "{from}..={end}");
                }
                // A piece that does not hold `from` (the one before it) gives no step.
                let before = clock.piece(-1.0);
                if !before.holds(from as f64 * dt) {
                    assert_eq!(piece_end(&before, dt, from, to), from - 1);
                }
            }
        }
    }
}
