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
//! no allocation inside the loop.
//!
//! The step is fixed: Δt = duration / N with N = ⌈duration · f_mesh,max · steps_per_mesh⌉ and
//! f_mesh,max the fastest mesh frequency at the top speed, so the run ends at its duration.
//! Fewer than 16 steps per mesh period, or fewer than 20 per period of the stiffest mesh
//! frequency estimate √(k_max·gᵀM⁻¹g)/(2π) (Newmark period error above 0.8 %), warn.

use super::laws::{classify, solve_many, solve_one, MeshRt, MeshStep, MultiScratch};
use super::probes::{default_probes, record, resolve, Resolved, Tap};
use super::results::{
    Divergence, DynamicsResults, MeshSummary, ProbeSeries, ReductionInfo, Timings,
};
use super::setup::{
    add_modal_damping, check_params, full_space, initial_state, prepare, sign, static_parts, Prep,
    StaticParts,
};
use super::space::{apply, Space};
use super::{DynamicsError, DynamicsParams, Reduction};
use crate::control::Control;
use crate::fe::System;
use crate::solve::run::{poll, EnvelopeRecorder, RunRecord, POLL_MASK};
use crate::sweep::{SpeedClock, SpeedProfile};
use std::f64::consts::PI;
use std::time::Instant;

/// Largest number of recorded values (samples × (probes + 1)), 2 GiB of f64.
const MAX_VALUES: u64 = 1 << 28;
/// What progress reports of a run are labelled.
const WHAT: &str = "3D run";
/// Every 2^10-th recording is timed to estimate the probe cost (reading the clock costs
/// microseconds on some virtual machines, so timing every recording would distort the run).
const PROBE_TIMING_MASK: usize = (1 << 10) - 1;
/// A run stops as diverged once |δ| exceeds this multiple of the reference deflection.
const DIVERGENCE_FACTOR: f64 = 1e4;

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
    let mut plan = Plan::new(system, sweep, params)?;
    let setup_time = t_start.elapsed().as_secs_f64();

    let t_fac = Instant::now();
    let (space, info, t_reduction) = integration_space(&plan)?;
    let (mut meshes, cap) = mesh_runtime(&plan, &space);
    let factor_time = t_fac.elapsed().as_secs_f64() - t_reduction;
    plan.run
        .warnings
        .extend(stiff_mesh_warnings(&meshes, &space, plan.run.step));

    let init = initial(&plan, &space, &mut meshes)?;
    let mut rec = Recording::new(&plan, &space, &meshes, &init);
    control.report(WHAT, 0, plan.run.planned_steps as u64);
    let end = step_loop(&plan, &space, &meshes, &cap, init, &mut rec, control);
    control.finish(WHAT);
    let end = end?;
    let timings = Timings {
        setup: setup_time,
        reduction: t_reduction,
        factorisation: factor_time,
        stepping: end.stepping,
        probes: end.probe_time.min(end.stepping),
    };
    Ok(plan.results(&meshes, end, rec, timings, info))
}

/// A validated run: the prepared laws, the step plan, the probes and the load scaling.
struct Plan<'a> {
    sys: &'a System,
    sweep: &'a SpeedProfile,
    params: &'a DynamicsParams,
    prep: Prep,
    stat: StaticParts,
    /// Step, plan, decimation and the warnings so far.
    run: RunRecord,
    /// The probes, resolved on the System.
    resolved: Vec<Resolved>,
    /// Samples per probe.
    samples: usize,
    /// The largest |torque| of the run over the reference torque (1).
    s_ext: f64,
    /// Newmark constants 4/Δt² (1/s²) and 2/Δt (1/s).
    a0: f64,
    a1: f64,
}

impl<'a> Plan<'a> {
    /// Prepare the laws, plan the steps, resolve the probes and check the recording size.
    fn new(
        sys: &'a System,
        sweep: &'a SpeedProfile,
        params: &'a DynamicsParams,
    ) -> Result<Self, DynamicsError> {
        let prep = prepare(sys, params)?;
        let mut warnings = prep.warnings.clone();
        let spm = params.steps_per_mesh;
        let duration = sweep.duration();
        let w_max = sweep.max_speed();
        let f_mesh = prep
            .meshes
            .iter()
            .map(|m| m.cycles_per_rad * w_max)
            .fold(0.0, f64::max);
        let f_ref = if f_mesh > 0.0 {
            f_mesh
        } else {
            w_max / (2.0 * PI)
        };
        let n_f = (duration * f_ref * spm).ceil().max(1.0);
        if n_f > 1e12 {
            return Err(DynamicsError::Param {
                what: "steps",
                value: n_f,
                range: "≤ 1e12 steps (shorten the run or lower steps_per_mesh)",
            });
        }
        let n_steps = n_f as usize;
        let dt = duration / n_steps as f64;
        let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
        if spm < 16.0 {
            warnings.push(format!(
                "{spm} steps per mesh period at the top speed {:.1} rpm is coarser than 16; the mesh stiffness variation is poorly resolved",
                w_max / crate::units::RPM
            ));
        }
        let list = if params.probes.is_empty() {
            default_probes(sys)
        } else {
            params.probes.clone()
        };
        let resolved = resolve(sys, &list)?;
        let samples = (n_steps / params.every) as u64 + 1;
        if samples * (resolved.len() as u64 + 1) > MAX_VALUES {
            return Err(DynamicsError::TooManySamples {
                samples,
                probes: resolved.len(),
                limit: MAX_VALUES,
            });
        }
        let stat = static_parts(sys, &prep.meshes, &prep.force)?;
        let s_ext = params.torque.as_ref().map_or(1.0, |tp| {
            let (lo, hi) = tp.range();
            if hi.abs() >= lo.abs() {
                hi / prep.torque_ref
            } else {
                lo / prep.torque_ref
            }
        });
        let mut run = RunRecord::new(dt, n_steps, spm, params.every);
        run.warnings = warnings;
        Ok(Plan {
            sys,
            sweep,
            params,
            prep,
            stat,
            run,
            resolved,
            samples: samples as usize,
            s_ext,
            a0,
            a1,
        })
    }

    /// Load scale s(t) = T(t)/T_ref at time `t` (s) (1).
    #[inline(always)]
    fn scale_at(&self, t: f64) -> f64 {
        self.params
            .torque
            .as_ref()
            .map_or(1.0, |tp| tp.torque(t) / self.prep.torque_ref)
    }

    /// Input torque at time `t` (s) (N·m).
    #[inline(always)]
    fn input_torque_at(&self, t: f64) -> f64 {
        self.params
            .torque
            .as_ref()
            .map_or(self.prep.input_torque, |tp| tp.torque(t))
    }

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
        let done = end.taken.max(1) as f64;
        for (m, sm) in meshes.iter().zip(&end.summ) {
            if sm.2 > 0 && spm < 128.0 {
                run.warnings.push(format!(
                    "mesh `{}` lost contact in {:.2} % of the steps: impacts need ≥ 128 steps per mesh period for 1e-3 accuracy (THEORY.md §E.1), this run has {spm}",
                    m.name,
                    100.0 * sm.2 as f64 / done
                ));
            }
        }
        let theta_end = SpeedClock::new(self.sweep).at(end.taken as f64 * dt).0;
        let (u1, ub, s_ext) = (&self.stat.u1, &self.stat.ub, self.s_ext);
        let summaries = meshes
            .iter()
            .zip(&self.prep.meshes)
            .zip(&end.summ)
            .map(|((m, mp), sm)| {
                let fs = s_ext * mp.k_mean * apply(&mp.g, u1)
                    + sign(s_ext) * mp.k_mean * (apply(&mp.g, ub) - mp.b);
                MeshSummary {
                    name: m.name.clone(),
                    teeth: mp.teeth,
                    speed_ratio: mp.ratio,
                    mean_stiffness: mp.k_mean,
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
        }
    }
}

/// The integration space (full or reduced), what it kept, and the time spent on modes (s).
fn integration_space(plan: &Plan) -> Result<(Space, ReductionInfo, f64), DynamicsError> {
    let (sys, prep, dt, a0, a1) = (plan.sys, &plan.prep, plan.run.step, plan.a0, plan.a1);
    match plan.params.reduction {
        Reduction::Full => {
            let mut space = full_space(sys, prep.force.clone(), a0, a1)?;
            let mut description = format!("full model, {} DOFs", sys.n_dof);
            let mut t_modes = 0.0;
            if let Some(zeta) = prep.modal_ratio {
                let tm = Instant::now();
                let f_cut = 1.0 / (10.0 * dt);
                let count = add_modal_damping(sys, prep, &mut space, zeta, f_cut, a1)?;
                t_modes = tm.elapsed().as_secs_f64();
                description += &format!(
                    "; modal damping ζ = {zeta} on its {count} modes below {f_cut:.0} Hz (≥ 10 steps per period)"
                );
            }
            let info = ReductionInfo {
                method: "full".into(),
                full_dofs: sys.n_dof,
                kept: sys.n_dof,
                description,
                ..ReductionInfo::default()
            };
            Ok((space, info, t_modes))
        }
        red => super::reduction::reduced_space(sys, prep, red, a0, a1),
    }
}

/// The meshes prepared for the loop in `space` (W = A⁻¹g, mesh functionals, reference limits)
/// and the mesh compliance matrix C = GᵀW (row-major, meshes × meshes).
fn mesh_runtime(plan: &Plan, space: &Space) -> (Vec<MeshRt>, Vec<f64>) {
    let (u1, ub) = (&plan.stat.u1, &plan.stat.ub);
    let n = space.n;
    let mut scr = vec![0.0; space.scratch_len()];
    let mut meshes: Vec<MeshRt> = Vec::with_capacity(plan.prep.meshes.len());
    for (j, mp) in plan.prep.meshes.iter().enumerate() {
        let g = space.functional(&mp.g);
        let mut w = vec![0.0; n];
        for &(i, v) in &g {
            w[i] += v;
        }
        space.solve(&mut w, &mut scr);
        let ref_force = mp.k_mean * apply(&mp.g, u1);
        let off_force = mp.k_mean * (apply(&mp.g, ub) - mp.b);
        let f_max = (plan.s_ext * ref_force).abs() + off_force.abs();
        let k_min = mp.k.range().0;
        meshes.push(MeshRt {
            name: mp.name.clone(),
            k: mp.k.clone(),
            b: mp.b,
            c: mp.c,
            kappa: space.kappa[j],
            cycles_per_rad: mp.cycles_per_rad,
            torque_ratio: mp.torque_ratio,
            dte: space.functional(&mp.dte),
            g,
            w,
            limit: mp.b + f_max / k_min + mp.e.max_abs(),
            e: mp.e.clone(),
        });
    }
    let nm = meshes.len();
    let cap: Vec<f64> = (0..nm * nm)
        .map(|ij| apply(&meshes[ij / nm.max(1)].g, &meshes[ij % nm.max(1)].w))
        .collect();
    (meshes, cap)
}

/// Warnings for meshes whose stiffest frequency estimate √(k_max gᵀM⁻¹g) (M = I in a reduced
/// basis) gets fewer than 20 steps of `dt` (s) per period.
fn stiff_mesh_warnings(meshes: &[MeshRt], space: &Space, dt: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    for m in meshes {
        let mut x = vec![0.0; space.n];
        for &(i, v) in &m.g {
            x[i] += v;
        }
        if let Some(ms) = &space.mass_solver {
            ms.solve_in_place(&mut x);
        }
        let omega = (m.k.range().1 * apply(&m.g, &x)).sqrt();
        let per = 2.0 * PI / (omega * dt);
        if per < 20.0 {
            warnings.push(format!(
                "mesh `{}`: the step {dt:.3e} s gives {per:.1} steps per period of its stiffest mesh frequency {:.1} Hz (fewer than 20: Newmark period error above 0.8 %)",
                m.name,
                omega / (2.0 * PI)
            ));
        }
    }
    warnings
}

/// The state at t = 0: displacement, velocity, acceleration and each mesh's step values.
struct Initial {
    x: Vec<f64>,
    v: Vec<f64>,
    acc: Vec<f64>,
    steps: Vec<MeshStep>,
}

/// The initial state in `space`, and the divergence limits of `meshes` from it.
fn initial(plan: &Plan, space: &Space, meshes: &mut [MeshRt]) -> Result<Initial, DynamicsError> {
    let n = space.n;
    let s0 = plan.scale_at(0.0);
    let e0: Vec<f64> = plan.prep.meshes.iter().map(|m| m.e0).collect();
    let (x, v) = initial_state(
        plan.sys,
        space,
        &plan.params.initial,
        meshes,
        &e0,
        s0,
        &plan.stat,
    )?;
    let mut acc = vec![0.0; n];
    let mut steps: Vec<MeshStep> = vec![MeshStep::default(); meshes.len()];
    let tq0 = plan.input_torque_at(0.0);
    let w_start = plan.sweep.speed(0.0);
    for (m, st) in meshes.iter().zip(steps.iter_mut()) {
        st.k = m.k.eval(0.0, tq0.abs() * m.torque_ratio);
        let (e, de) = m.e.eval(0.0, tq0.abs() * m.torque_ratio);
        st.e = e;
        st.edot = de * m.cycles_per_rad * w_start;
        st.dt = apply(&m.g, &x);
        st.vt = apply(&m.g, &v);
        let d = st.dt;
        st.state = classify(d - e, m.b);
        st.elastic = match st.state {
            1 => st.k * (d - e - m.b),
            -1 => st.k * (d - e + m.b),
            _ => 0.0,
        };
        st.delta = d;
        st.total = st.elastic + m.c * (st.vt - st.edot);
        st.corr = st.total - m.kappa * d;
    }
    // Divergence limits: a large multiple of backlash + static deflection + initial deflection.
    for (m, st) in meshes.iter_mut().zip(&steps) {
        m.limit = DIVERGENCE_FACTOR * (m.limit + st.delta.abs()).max(1e-12);
    }
    let mut scr = vec![0.0; space.scratch_len()];
    space.residual(s0, &x, &v, &mut acc, &mut scr);
    for (m, st) in meshes.iter().zip(&steps) {
        for &(i, gv) in &m.g {
            acc[i] -= gv * st.corr;
        }
    }
    if let Some(ms) = &space.mass_solver {
        ms.solve_in_place(&mut acc);
    }
    Ok(Initial { x, v, acc, steps })
}

/// Recording buffers, sized for the whole run before the loop, holding step 0 already.
struct Recording {
    /// Probe taps in the integration space.
    taps: Vec<Tap>,
    /// One series per probe.
    values: Vec<Vec<f64>>,
    /// Input speed at the samples (rad/s).
    speed: Vec<f64>,
    /// Per-mesh-cycle envelopes, one recorder per mesh.
    envelopes: Vec<EnvelopeRecorder>,
}

impl Recording {
    fn new(plan: &Plan, space: &Space, meshes: &[MeshRt], init: &Initial) -> Self {
        let cap_samples = plan.samples;
        let mut values: Vec<Vec<f64>> = (0..plan.resolved.len())
            .map(|_| Vec::with_capacity(cap_samples))
            .collect();
        let mut speed = Vec::with_capacity(cap_samples);
        let taps: Vec<Tap> = plan
            .resolved
            .iter()
            .map(|r| match &r.tap {
                Tap::Linear { x, v, a } => Tap::Linear {
                    x: space.functional(x),
                    v: space.functional(v),
                    a: space.functional(a),
                },
                t => t.clone(),
            })
            .collect();
        let (_, w0, _) = SpeedClock::new(plan.sweep).at(0.0);
        let (x, v, acc) = (&init.x, &init.v, &init.acc);
        record(&taps, meshes, &init.steps, space, x, v, acc, &mut values);
        speed.push(w0);
        // Envelopes: capacity for every cycle of the run, so the loop never reallocates.
        let theta_total = SpeedClock::new(plan.sweep).at(plan.sweep.duration()).0;
        let envelopes = meshes
            .iter()
            .zip(&init.steps)
            .map(|(m, st)| {
                let cycles = (m.cycles_per_rad * theta_total) as usize + 2;
                EnvelopeRecorder::new(
                    &m.name,
                    plan.params.envelopes,
                    false,
                    cycles,
                    [w0, st.total, st.delta, 0.0],
                )
            })
            .collect();
        Recording {
            taps,
            values,
            speed,
            envelopes,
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
}

/// Step from the initial state to the end of the run, a stop request or a divergence,
/// recording into `rec` (no allocation inside the loop: every buffer is made before it).
fn step_loop(
    plan: &Plan,
    space: &Space,
    meshes: &[MeshRt],
    cap: &[f64],
    init: Initial,
    rec: &mut Recording,
    control: &Control,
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
    let mut summ: Vec<(f64, f64, usize, usize)> =
        steps.iter().map(|s| (s.total, s.total, 0, 0)).collect();
    let mut xt = vec![0.0; n];
    let mut vt = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut scratch = MultiScratch::new(nm);
    let (half, quarter) = (0.5 * dt, 0.25 * dt * dt);
    let mut countdown = every;
    let mut recordings = 0usize;
    let mut probe_time = 0.0;
    let mut taken = 0usize;
    let mut divergence = None;
    let mut stopped = false;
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
        space.residual(s, &xt, &vt, &mut y, &mut scr);
        space.solve(&mut y, &mut scr);
        for (m, st) in meshes.iter().zip(steps.iter_mut()) {
            let c = m.cycles_per_rad * theta;
            st.cycle = c.floor();
            st.phase = c - st.cycle;
            let tm = tq.abs() * m.torque_ratio;
            st.k = m.k.eval(st.phase, tm);
            let (e, de) = m.e.eval(st.phase, tm);
            st.e = e;
            st.edot = de * m.cycles_per_rad * w;
            st.dt = apply(&m.g, &xt);
            st.vt = apply(&m.g, &vt);
            st.d0 = st.dt + apply(&m.g, &y);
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
        } else {
            if nm > 1 && !solve_many(meshes, &mut steps, cap, a1, &mut scratch) {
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
        for (sm, st) in summ.iter_mut().zip(&steps) {
            sm.0 = sm.0.max(st.total);
            sm.1 = sm.1.min(st.total);
            sm.2 += usize::from(st.state == 0);
            sm.3 += usize::from(st.state == -1);
        }
        if plan.params.envelopes {
            for (env, st) in rec.envelopes.iter_mut().zip(&steps) {
                env.add(st.cycle, t, w, st.total, st.delta, 0.0);
            }
        }
        countdown -= 1;
        if countdown == 0 {
            countdown = every;
            recordings += 1;
            let vals = &mut rec.values;
            if recordings & PROBE_TIMING_MASK == 0 {
                let tp = Instant::now();
                record(&rec.taps, meshes, &steps, space, &x, &v, &acc, vals);
                probe_time += (PROBE_TIMING_MASK + 1) as f64 * tp.elapsed().as_secs_f64();
            } else {
                record(&rec.taps, meshes, &steps, space, &x, &v, &acc, vals);
            }
            rec.speed.push(w);
        }
        if step & POLL_MASK == 0 && poll(control, WHAT, step, n_steps) {
            stopped = true;
            break;
        }
    }
    let stepping = t_loop.elapsed().as_secs_f64();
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
    })
}
