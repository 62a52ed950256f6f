//! Newmark constant-average-acceleration integration (β = 1/4, γ = 1/2) with the mesh as a
//! low-rank correction and the exact branch solve (THEORY.md §E.1).
//!
//! Each step is written in predictor–corrector form, algebraically the effective-stiffness form
//! of §E.1 (A = K + a0 M + a1 C, a0 = 4/Δt², a1 = 2/Δt) but without forming M·a0·x, which is
//! (2/ωΔt)² times the elastic forces of the slow modes; roundoff stays at the force scale:
//!
//! ```text
//! x̃ = xₙ + Δt vₙ + Δt²/4 aₙ,   ṽ = vₙ + Δt/2 aₙ                    (predictors)
//! A u = r − Σ_m g_m f̃_m,   r = s(t₊)F − K x̃ − C ṽ                 (equation of motion at t₊)
//! x₊ = x̃ + u,   a₊ = a0 u,   v₊ = ṽ + Δt/2 a₊                      (correctors)
//! ```
//!
//! A is factored once (skyline Cholesky, `skyline`); W = A⁻¹G and C = GᵀW are precomputed.
//! Each step: one forward/back substitution y = A⁻¹r, the branch solve for the mesh
//! deflections (`laws`: scalar and exact for one mesh — Sherman–Morrison; the m×m coupled
//! system for several — Woodbury), then u = y − W f̃. No Newton iteration, no refactorisation,
//! no allocation inside the loop. Modal damping of the full model enters the same solve as one
//! fused low-rank correction (`Space::step_solve`, THEORY.md §E.1 "Modal damping in the step").
//!
//! A step of one mesh that changes contact branch applies the discrete gradient of the mesh
//! potential (THEORY.md §E.4, `laws::solve_one`), so impacts neither create nor destroy
//! energy; the run's energy audit (`audit`) checks it. Several coupled meshes solve their
//! m×m crossing system by Newton from the trapezoidal root (`crossing`).
//!
//! The step is fixed: Δt = duration / N with N = ⌈duration · f_mesh,max · steps_per_mesh⌉ and
//! f_mesh,max the fastest mesh frequency at the top speed, so the run ends at its duration.
//! Without a given `steps_per_mesh` it is chosen for a 0.1 % period error on the stiffest contact
//! mode √(k_max·gᵀM⁻¹g) (THEORY.md §E.5); a given one coarser than that, or than 16, is warned.

use super::audit::Audit;
use super::friction::Friction3d;
use super::laws::{solve_many, solve_one, MeshRt, MultiScratch};
use super::plan::{
    group_force, group_state, initial, integration_space, mesh_runtime, Initial, Plan, Recording,
};
use super::probes::record;
use super::results::{
    Divergence, DynamicsResults, MeshSummary, ProbeSeries, ReductionInfo, Timings,
};
use super::setup::{check_params, sign};
use super::space::{apply, Space};
use super::{DynamicsError, DynamicsParams};
use crate::control::Control;
use crate::fe::System;
use crate::solve::run::{poll, POLL_MASK};
use crate::sweep::{SpeedClock, SpeedProfile};
use std::time::Instant;

/// What progress reports of a run are labelled.
const WHAT: &str = "3D run";
/// Every 2^10-th recording is timed to estimate the probe cost (reading the clock costs
/// microseconds on some virtual machines, so timing every recording would distort the run).
const PROBE_TIMING_MASK: usize = (1 << 10) - 1;
/// Integrate `system` through the speed sweep `sweep` (input-shaft speed) with `params`
/// (module docs of [`super`] and this module).
///
/// `control`'s stop token is polled and progress ("3D run", steps done of planned) reported
/// every 4096 steps; a stop request or a diverging state ends the run with the partial
/// results and `run.interrupted` or `run.divergence` set.
pub fn simulate(
    system: &System,
    sweep: &SpeedProfile,
    params: &DynamicsParams,
    control: &Control,
) -> Result<DynamicsResults, DynamicsError> {
    let t_start = Instant::now();
    sweep.validate()?;
    check_params(params)?;
    let plan = Plan::new(system, sweep, params)?;
    let setup_time = t_start.elapsed().as_secs_f64();

    let t_fac = Instant::now();
    let (space, info, t_reduction) = integration_space(&plan)?;
    let (mut meshes, cap) = mesh_runtime(&plan, &space);
    let factor_time = t_fac.elapsed().as_secs_f64() - t_reduction;

    let mut init = initial(&plan, &space, &mut meshes)?;
    // Tooth friction (THEORY.md §A.11): its load enters the initial acceleration.
    let frictions: Vec<_> = params.meshes.iter().map(|m| m.friction.clone()).collect();
    let mut fric = Friction3d::new(
        plan.sys,
        &plan.prep.meshes,
        &frictions,
        &space,
        &meshes,
        plan.run.step,
    )?;
    if let Some(f) = fric.as_mut() {
        f.start(&space, &init.steps, &init.x, &mut init.acc);
    }
    let mut rec = Recording::new(&plan, &space, &meshes, &init);
    control.report(WHAT, 0, plan.run.planned_steps as u64);
    let end = step_loop(
        &plan,
        &space,
        &meshes,
        &cap,
        init,
        &mut rec,
        control,
        fric.as_mut(),
    );
    let (loss, power) = fric
        .as_ref()
        .map_or((0.0, 0.0), |f| f.means(end.as_ref().map_or(0, |e| e.taken)));
    control.finish(WHAT);
    let end = end?;
    let timings = Timings {
        setup: setup_time,
        reduction: t_reduction,
        factorisation: factor_time,
        stepping: end.stepping,
        probes: end.probe_time.min(end.stepping),
    };
    let mut res = plan.results(&meshes, end, rec, timings, info);
    (res.mesh_power_loss, res.input_power) = (loss, power);
    res.run
        .warnings
        .extend(frictions.iter().flatten().filter_map(|f| f.warning()));
    Ok(res)
}

impl Plan<'_> {
    /// The results from the loop's tallies and the recordings.
    fn results(
        self,
        meshes: &[MeshRt],
        end: LoopEnd,
        rec: Recording,
        timings: Timings,
        reduction: ReductionInfo,
    ) -> DynamicsResults {
        let mut run = self.run;
        let spm = run.steps_per_mesh;
        let dt = run.step;
        run.steps = end.taken;
        run.interrupted = end.stopped;
        if let Some(d) = end.divergence {
            run.diverged(d);
        }
        run.set_energy(end.energy);
        let done = end.taken.max(1) as f64;
        for (m, sm) in self.sys.meshes.iter().zip(&end.summ) {
            if sm.2 > 0 && self.choice.warning.is_some() {
                run.warnings.push(format!(
                    "mesh `{}` lost contact in {:.2} % of the steps at {spm} steps per mesh period, coarser than the automatic step: impact forces are resolved to about 1 % only there (THEORY.md §E.5)",
                    m.name,
                    100.0 * sm.2 as f64 / done
                ));
            }
        }
        for (&(start, _), sm) in self.groups.iter().zip(&end.summ) {
            let (name, k) = (
                &self.sys.meshes[self.prep.meshes[start].parent].name,
                &meshes[start].k,
            );
            run.warnings
                .extend(super::fdf::range_warning(name, k, sm.0));
        }
        let theta_end = SpeedClock::new(self.sweep).at(end.taken as f64 * dt).0;
        let (u1, ub, s_ext) = (&self.stat.u1, &self.stat.ub, self.s_ext);
        let ue = &self.stat.ue;
        let summaries = self
            .groups
            .iter()
            .zip(&end.summ)
            .enumerate()
            .map(|(j, (&(start, len), sm))| {
                let (m, mp) = (&meshes[start], &self.prep.meshes[start]);
                let springs = &self.prep.meshes[start..start + len];
                // A sliced mesh's static force is the sum over its slices, the gaps included
                // (THEORY.md §D.6); one spring keeps the formula of the single mesh.
                let fs = if len == 1 {
                    s_ext * mp.k_mean * apply(&mp.g, u1)
                        + sign(s_ext) * mp.k_mean * (apply(&mp.g, ub) - mp.b)
                } else {
                    springs
                        .iter()
                        .enumerate()
                        .map(|(i, p)| {
                            s_ext * p.k_mean * apply(&p.g, u1)
                                + sign(s_ext) * p.k_mean * (apply(&p.g, ub) - p.b)
                                + p.k_mean * (apply(&p.g, ue) - p.e0 - p.gap)
                                - p.k_mean * self.stat.twist_at(start + i, s_ext)
                        })
                        .sum()
                };
                MeshSummary {
                    name: self.sys.meshes[j].name.clone(),
                    teeth: mp.teeth,
                    speed_ratio: mp.ratio,
                    mean_stiffness: springs.iter().map(|p| p.k_mean).sum(),
                    static_force: fs,
                    max_force: sm.0,
                    min_force: sm.1,
                    dynamic_factor: if fs > 0.0 {
                        sm.0 / fs
                    } else if fs < 0.0 {
                        sm.1 / fs
                    } else {
                        f64::NAN
                    },
                    contact_loss_share: sm.2 as f64 / done,
                    back_contact_share: sm.3 as f64 / done,
                    cycles: m.cycles_per_rad * theta_end,
                }
            })
            .collect();
        let probes = self
            .resolved
            .into_iter()
            .zip(rec.values)
            .map(|(r, values)| ProbeSeries {
                name: r.name,
                unit: r.unit,
                values,
            })
            .collect();
        DynamicsResults {
            run,
            speed: rec.speed,
            probes,
            meshes: summaries,
            envelopes: rec.envelopes.into_iter().map(|e| e.finish()).collect(),
            timings,
            reduction,
            mesh_power_loss: 0.0,
            input_power: 0.0,
        }
    }
}

/// What the step loop tallied over the steps taken.
struct LoopEnd {
    taken: usize,
    stopped: bool,
    divergence: Option<Divergence>,
    /// Per mesh: largest and smallest total force (N), free and back-contact steps.
    summ: Vec<(f64, f64, usize, usize)>,
    /// Wall time of the loop and estimated share of the probes (s).
    stepping: f64,
    probe_time: f64,
    /// The energy balance over the steps taken.
    energy: crate::solve::EnergyAudit,
}

/// Step from the initial state to the end of the run, a stop request or a divergence,
/// recording into `rec` (no allocation inside the loop: every buffer is made before it), with
/// the tooth friction `fric` when a mesh has it (THEORY.md §A.11).
#[allow(clippy::too_many_arguments)]
fn step_loop(
    plan: &Plan,
    space: &Space,
    meshes: &[MeshRt],
    cap: &[f64],
    init: Initial,
    rec: &mut Recording,
    control: &Control,
    mut fric: Option<&mut Friction3d>,
) -> Result<LoopEnd, DynamicsError> {
    let Initial {
        mut x,
        mut v,
        mut acc,
        mut steps,
    } = init;
    let (n, nm) = (space.n, meshes.len());
    let (n_steps, dt, every) = (plan.run.planned_steps, plan.run.step, plan.run.every);
    let (a0, a1) = (plan.a0, plan.a1);
    let mut scr = vec![0.0; space.scratch_len()];
    let mut clock = SpeedClock::new(plan.sweep);
    let groups = &plan.groups;
    let mut summ: Vec<(f64, f64, usize, usize)> = groups
        .iter()
        .map(|&(start, len)| {
            let total = group_force(&steps, start, len).0;
            (total, total, 0, 0)
        })
        .collect();
    let mut xt = vec![0.0; n];
    let mut vt = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut scratch = MultiScratch::new(nm, cap);
    let mut face = super::slices::FaceSolve::new(plan.sys, &plan.groups, space, meshes);
    let sliced = face.is_some();
    let mut twist = super::slices::TwistSolve::new(meshes, &plan.groups);
    let mut twisted = super::slices::TwistedBranch::new(meshes, &plan.groups);
    let (half, quarter) = (0.5 * dt, 0.25 * dt * dt);
    let mut countdown = every;
    let mut recordings = 0usize;
    let mut probe_time = 0.0;
    let mut taken = 0usize;
    let mut divergence = None;
    let mut stopped = false;
    let varying = plan
        .params
        .torque
        .as_ref()
        .is_some_and(|t| !t.is_constant());
    let mut audit = Audit::new(
        space,
        meshes,
        &steps,
        &x,
        &v,
        plan.scale_at(0.0),
        dt,
        varying,
    );
    for i in 0..n {
        xt[i] = x[i] + dt * v[i] + quarter * acc[i];
        vt[i] = v[i] + half * acc[i];
    }
    let t_loop = Instant::now();
    for step in 1..=n_steps {
        let t = step as f64 * dt;
        let (theta, w, _) = clock.at(t);
        let s = plan.scale_at(t);
        let tq = plan.input_torque_at(t);
        // (x̃, ṽ) were formed at the end of the previous step.
        space.step_solve(s, &xt, &vt, &mut y, &mut scr, &mut audit.cv);
        audit.after_residual(step, &v, &scr);
        // The slices of one mesh share its phase, law and excitation (THEORY.md §D.6): evaluate
        // them once, on the first slice.
        let laws = if sliced { 1 } else { nm };
        for (m, st) in meshes.iter().zip(steps.iter_mut()).take(laws) {
            (st.prev_e, st.prev_edot, st.prev_rate) = (st.e - st.twist, st.edot, st.rate);
            let c = m.cycles_per_rad * theta;
            st.cycle = c.floor();
            st.phase = c - st.cycle;
            let tm = tq.abs() * m.torque_ratio;
            st.k = m.k.eval(st.phase, tm);
            let (e, de) = m.e.eval(st.phase, tm);
            st.e = e + m.gap;
            st.edot = de * m.cycles_per_rad * w;
        }
        if face.is_some() {
            let (first, rest) = steps.split_at_mut(1);
            let s0 = &first[0];
            let e0 = s0.e - meshes[0].gap;
            for (m, st) in meshes[1..].iter().zip(rest.iter_mut()) {
                (st.prev_e, st.prev_edot, st.prev_rate) = (st.e - st.twist, st.edot, st.rate);
                (st.cycle, st.phase, st.k, st.edot) = (s0.cycle, s0.phase, s0.k, s0.edot);
                st.e = e0 + m.gap;
            }
        }
        if let Some(f) = &face {
            f.predict(&mut steps, &xt, &vt, &y);
        } else {
            for (m, st) in meshes.iter().zip(steps.iter_mut()) {
                st.dt = apply(&m.g, &xt);
                st.vt = apply(&m.g, &vt);
                st.d0 = st.dt + apply(&m.g, &y);
            }
        }
        // Tooth friction (§A.11): its load at the predictor x̃ joins the right-hand side of the
        // step, so every branch solve below runs unchanged. The fused step solve above has
        // already turned the residual into y = A⁻¹r; the solve is linear, so the load's share
        // A⁻¹f is added to y and to each d0 = gᵀ(x̃ + y) (precomputed responses, `friction`).
        if let Some(fr) = fric.as_deref_mut() {
            fr.load(meshes, &mut steps, &mut y);
        }
        if nm == 1 {
            solve_one(&meshes[0], &mut steps[0], cap[0], a1);
            let (wv, f) = (&meshes[0].w, steps[0].corr);
            for i in 0..n {
                let u = y[i] - wv[i] * f;
                x[i] = xt[i] + u;
                acc[i] = a0 * u;
                v[i] = vt[i] + half * acc[i];
                xt[i] = x[i] + dt * v[i] + quarter * acc[i];
                vt[i] = v[i] + half * acc[i];
            }
        } else if let Some(f) = face.as_mut() {
            // One mesh cut into slices: the structured solve, the general one for the steps
            // it hands on; the update needs only A⁻¹g and A⁻¹h (THEORY.md §D.6).
            // The structured solve holds the hub twist itself (rank one on its branch set); a
            // step it hands on takes the general solve with the twist as an unknown
            // (`TwistedBranch`), and only if that does not settle the twist's root search.
            let ok = f.solve(meshes, &mut steps, a1)
                || twisted
                    .as_mut()
                    .is_some_and(|tb| tb.solve(meshes, &mut steps, cap, a1))
                || {
                    let mut branch = |st: &mut [super::laws::MeshStep]| {
                        solve_many(meshes, st, cap, a1, &mut scratch)
                    };
                    match twist.as_mut() {
                        Some(tw) => tw.solve(&mut steps, branch),
                        None => branch(&mut steps),
                    }
                };
            if !ok {
                return Err(DynamicsError::Numeric(format!("the coupled branch solve of {nm} slices found no consistent contact state at t = {t} s")));
            }
            let (fs, ms) = f.resultants(&steps);
            for i in 0..n {
                let u = y[i] - f.wg[i] * fs - f.wh[i] * ms;
                x[i] = xt[i] + u;
                acc[i] = a0 * u;
                v[i] = vt[i] + half * acc[i];
                xt[i] = x[i] + dt * v[i] + quarter * acc[i];
                vt[i] = v[i] + half * acc[i];
            }
        } else {
            let mut branch = |st: &mut [super::laws::MeshStep]| {
                nm == 1 || solve_many(meshes, st, cap, a1, &mut scratch)
            };
            let ok = twisted
                .as_mut()
                .is_some_and(|tb| tb.solve(meshes, &mut steps, cap, a1))
                || match twist.as_mut() {
                    Some(tw) => tw.solve(&mut steps, branch),
                    None => branch(&mut steps),
                };
            if !ok {
                return Err(DynamicsError::Numeric(format!("the coupled branch solve of {nm} meshes found no consistent contact state at t = {t} s")));
            }
            for i in 0..n {
                let mut u = y[i];
                for (m, st) in meshes.iter().zip(&steps) {
                    u -= m.w[i] * st.corr;
                }
                x[i] = xt[i] + u;
                acc[i] = a0 * u;
                v[i] = vt[i] + half * acc[i];
                xt[i] = x[i] + dt * v[i] + quarter * acc[i];
                vt[i] = v[i] + half * acc[i];
            }
        }
        let mut bad = None;
        for (j, (m, st)) in meshes.iter().zip(&steps).enumerate() {
            if st.delta.is_nan() || st.delta.abs() > m.limit {
                bad = Some(j);
                break;
            }
        }
        if let Some(j) = bad {
            divergence = Some(Divergence {
                time: t,
                speed: w,
                quantity: format!("deflection of mesh `{}`", meshes[j].name),
                value: steps[j].delta,
                limit: meshes[j].limit,
            });
            break;
        }
        taken = step;
        audit.after_update(&x, s, meshes, &steps);
        if let Some(fr) = fric.as_deref_mut() {
            audit.ledger.fric += fr.after_step(&steps, &x, w, tq);
        }
        for (sm, &(start, len)) in summ.iter_mut().zip(groups) {
            let total = group_force(&steps, start, len).0;
            let state = group_state(&steps, start, len);
            sm.0 = sm.0.max(total);
            sm.1 = sm.1.min(total);
            sm.2 += usize::from(state == 0);
            sm.3 += usize::from(state == -1);
        }
        if plan.params.envelopes {
            for (env, &(start, len)) in rec.envelopes.iter_mut().zip(groups) {
                let (total, delta) = group_force(&steps, start, len);
                env.add(steps[start].cycle, t, w, total, delta, 0.0);
            }
        }
        countdown -= 1;
        if countdown == 0 {
            countdown = every;
            recordings += 1;
            let vals = &mut rec.values;
            if recordings & PROBE_TIMING_MASK == 0 {
                let tp = Instant::now();
                record(
                    &rec.taps, meshes, &steps, space, &x, &v, &acc, vals, rec.plain,
                );
                probe_time += (PROBE_TIMING_MASK + 1) as f64 * tp.elapsed().as_secs_f64();
            } else {
                record(
                    &rec.taps, meshes, &steps, space, &x, &v, &acc, vals, rec.plain,
                );
            }
        }
        if step & POLL_MASK == 0 {
            audit.check(space, meshes, &steps, &x, &v);
            if poll(control, WHAT, step, n_steps) {
                stopped = true;
                break;
            }
        }
    }
    let stepping = t_loop.elapsed().as_secs_f64();
    // The input speed at the samples is a function of time alone (`SpeedClock::at` does not
    // depend on the times asked before): evaluated after the run, the same values as in it.
    let mut clock = SpeedClock::new(plan.sweep);
    rec.speed
        .extend((1..=recordings).map(|k| clock.at((k * every) as f64 * dt).1));
    let energy = audit.finish(space, meshes, &steps, &x, &v, taken);
    if taken == n_steps && n_steps & POLL_MASK != 0 {
        control.report(WHAT, n_steps as u64, n_steps as u64);
    }
    Ok(LoopEnd {
        taken,
        stopped,
        divergence,
        summ,
        stepping,
        probe_time,
        energy,
    })
}
