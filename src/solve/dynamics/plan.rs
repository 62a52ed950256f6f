//! The prepare stage of a 3D run ([`super::newmark::simulate`]): the step plan and probes,
//! the integration space, the meshes prepared for the loop, the initial state and the
//! recording buffers, all made before the first step so the loop never allocates.

use super::laws::{classify, MeshRt, MeshStep};
use super::probes::{default_probes, record, resolve, Resolved, Tap};
use super::results::ReductionInfo;
use super::setup::{
    add_modal_damping, full_space, initial_state, prepare, static_parts, Prep, StaticParts,
};
use super::skyline::Skyline;
use super::space::{apply, Space};
use super::{DynamicsError, DynamicsParams, Reduction};
use crate::fe::System;
use crate::solve::contact::Prev;
use crate::solve::run::{EnvelopeRecorder, RunRecord};
use crate::solve::steps::{self, StepChoice};
use crate::sweep::{SpeedClock, SpeedProfile};
use std::f64::consts::PI;
use std::time::Instant;

/// Largest number of recorded values (samples × (probes + 1)), 2 GiB of f64.
const MAX_VALUES: u64 = 1 << 28;
/// A run stops as diverged once |δ| exceeds this multiple of the reference deflection (the
/// 1D model's factor: a dynamic factor of 100 is far beyond any mesh that holds together).
use crate::solve::oned::newmark::DIVERGENCE_FACTOR;

/// A validated run: the prepared laws, the step plan, the probes and the load scaling.
pub(super) struct Plan<'a> {
    /// The assembled gearbox.
    pub sys: &'a System,
    /// The input-shaft speed profile.
    pub sweep: &'a SpeedProfile,
    /// The run parameters.
    pub params: &'a DynamicsParams,
    /// The mesh laws and loads prepared from them.
    pub prep: Prep,
    /// Static responses to the reference load and the backlash offsets (m, rad).
    pub stat: StaticParts,
    /// Step, plan, decimation and the warnings so far.
    pub run: RunRecord,
    /// The probes, resolved on the System.
    pub resolved: Vec<Resolved>,
    /// Samples per probe.
    pub samples: usize,
    /// The largest |torque| of the run over the reference torque (1).
    pub s_ext: f64,
    /// Newmark constant a0 = 4/Δt² (1/s²).
    pub a0: f64,
    /// Newmark constant a1 = 2/Δt (1/s).
    pub a1: f64,
    /// How the step was chosen.
    pub choice: StepChoice,
    /// The springs (start, count) of each System mesh in `prep.meshes` (slices, THEORY.md §D.6).
    pub groups: Vec<(usize, usize)>,
}

impl<'a> Plan<'a> {
    /// Prepare the laws, plan the steps, resolve the probes and check the recording size.
    pub(super) fn new(
        sys: &'a System,
        sweep: &'a SpeedProfile,
        params: &'a DynamicsParams,
    ) -> Result<Self, DynamicsError> {
        let prep = prepare(sys, params)?;
        let mut warnings = prep.warnings.clone();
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
        let choice = choose_step(sys, &prep, params.steps_per_mesh, f_ref, w_max)?;
        let spm = choice.spm;
        warnings.extend(choice.warning.clone());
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
        let groups = super::slices::groups(&prep.meshes);
        for (index, r) in resolved.iter().enumerate() {
            if let Tap::Mesh(j, super::probes::MeshQuantity::SliceLoad(q)) = r.tap {
                let count = groups[j].1;
                if q >= count {
                    return Err(DynamicsError::Probe {
                        index,
                        message: format!(
                            "mesh `{}` has {count} slice(s); `slice` must be 0–{}",
                            sys.meshes[j].name,
                            count - 1
                        ),
                    });
                }
            }
        }
        let samples = (n_steps / params.every) as u64 + 1;
        if samples * (resolved.len() as u64 + 1) > MAX_VALUES {
            return Err(DynamicsError::TooManySamples {
                samples,
                probes: resolved.len(),
                limit: MAX_VALUES,
            });
        }
        // One f64 per sample for each probe and the time axis.
        crate::limits::check(
            &format!("3D run: {samples} samples × {} probes", resolved.len()),
            samples as f64 * (resolved.len() as f64 + 1.0) * 8.0,
            "record every n-th step with a larger `every` or fewer `probes`",
        )
        .map_err(DynamicsError::Budget)?;
        let mut prep = prep;
        let mut stat = static_parts(sys, &prep.meshes, &prep.force)?;
        let s0 = params
            .torque
            .as_ref()
            .map_or(1.0, |tp| tp.torque(0.0) / prep.torque_ref);
        if super::fdf::equilibrium_offsets(&mut prep, &stat, s0) {
            stat = static_parts(sys, &prep.meshes, &prep.force)?;
        }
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
        run.step_note = choice.note.clone();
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
            choice,
            groups,
        })
    }

    /// Load scale s(t) = T(t)/T_ref at time `t` (s) (1).
    #[inline(always)]
    pub(super) fn scale_at(&self, t: f64) -> f64 {
        self.params
            .torque
            .as_ref()
            .map_or(1.0, |tp| tp.torque(t) / self.prep.torque_ref)
    }

    /// Input torque at time `t` (s) (N·m).
    #[inline(always)]
    pub(super) fn input_torque_at(&self, t: f64) -> f64 {
        self.params
            .torque
            .as_ref()
            .map_or(self.prep.input_torque, |tp| tp.torque(t))
    }
}

/// The integration space (full or reduced), what it kept, and the time spent on modes (s).
pub(super) fn integration_space(plan: &Plan) -> Result<(Space, ReductionInfo, f64), DynamicsError> {
    let (sys, prep, dt, a0, a1) = (plan.sys, &plan.prep, plan.run.step, plan.a0, plan.a1);
    match plan.params.reduction {
        Reduction::Full => {
            let mut space = full_space(sys, prep.force.clone(), a0, a1, prep.meshes.len())?;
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
pub(super) fn mesh_runtime(plan: &Plan, space: &Space) -> (Vec<MeshRt>, Vec<f64>) {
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
            limit: mp.b + f_max / k_min + mp.e.max_abs() + mp.gap.abs(),
            e: mp.e.clone(),
            gap: mp.gap,
            zeta: mp.zeta,
            twist: mp.twist,
            minv_g: Vec::new(),
        });
        let last = meshes.len() - 1;
        meshes[last].minv_g = mass_inverse_g(space, &meshes[last].g);
    }
    let nm = meshes.len();
    let cap: Vec<f64> = (0..nm * nm)
        .map(|ij| apply(&meshes[ij / nm.max(1)].g, &meshes[ij % nm.max(1)].w))
        .collect();
    (meshes, cap)
}

/// The step for `given` steps per mesh period (None: automatic) from the stiffest contact
/// mode estimate √(k_max·gᵀM⁻¹g) of the meshes on the full model (THEORY.md §E.5), with the
/// top mesh frequency `f_mesh` (Hz) at the top input speed `w_max` (rad/s).
fn choose_step(
    sys: &System,
    prep: &Prep,
    given: Option<f64>,
    f_mesh: f64,
    w_max: f64,
) -> Result<StepChoice, DynamicsError> {
    let ms = Skyline::factor(&sys.mass)
        .ok_or_else(|| DynamicsError::Numeric("the mass matrix is not positive definite".into()))?;
    let mut best = (0.0, String::from("the mesh"));
    // A mesh cut into slices (THEORY.md §D.6): the trace Σ_j k_j g_jᵀM⁻¹g_j bounds the largest
    // eigenvalue of M⁻¹Σ k_j g_j g_jᵀ from above (its translational and tilt modes); one spring
    // gives k gᵀM⁻¹g as before.
    for (start, len) in super::slices::groups(&prep.meshes) {
        let mut omega2 = 0.0;
        for mp in &prep.meshes[start..start + len] {
            let mut x = vec![0.0; sys.n_dof];
            for &(i, v) in &mp.g {
                x[i] += v;
            }
            ms.solve_in_place(&mut x);
            omega2 += mp.k.range().1 * apply(&mp.g, &x);
        }
        let omega = omega2.sqrt();
        if omega > best.0 {
            best = (
                omega,
                format!("mesh `{}`", sys.meshes[prep.meshes[start].parent].name),
            );
        }
    }
    Ok(steps::choose(given, best.0, f_mesh, w_max, &best.1))
}

/// M⁻¹g in the space for the mesh vector `g` (M = I in a reduced basis).
pub(super) fn mass_inverse_g(space: &Space, g: &[(usize, f64)]) -> Vec<f64> {
    let mut x = vec![0.0; space.n];
    for &(i, v) in g {
        x[i] += v;
    }
    if let Some(ms) = &space.mass_solver {
        ms.solve_in_place(&mut x);
    }
    x
}

/// The state at t = 0: displacement, velocity, acceleration and each mesh's step values.
pub(super) struct Initial {
    /// Displacement (m, rad; coordinates of the space).
    pub x: Vec<f64>,
    /// Velocity (m/s, rad/s).
    pub v: Vec<f64>,
    /// Acceleration (m/s², rad/s²).
    pub acc: Vec<f64>,
    /// Each mesh's step values at t = 0.
    pub steps: Vec<MeshStep>,
}

/// The initial state in `space`, and the divergence limits of `meshes` from it.
pub(super) fn initial(
    plan: &Plan,
    space: &Space,
    meshes: &mut [MeshRt],
) -> Result<Initial, DynamicsError> {
    let n = space.n;
    let s0 = plan.scale_at(0.0);
    let e0: Vec<f64> = plan.prep.meshes.iter().map(|m| m.e0 + m.gap).collect();
    let (x, v) = initial_state(
        plan.sys,
        space,
        &plan.params.initial,
        meshes,
        &plan.groups,
        &e0,
        s0,
        &plan.stat,
    )?;
    let mut acc = vec![0.0; n];
    let mut steps: Vec<MeshStep> = vec![MeshStep::default(); meshes.len()];
    let tq0 = plan.input_torque_at(0.0);
    let w_start = plan.sweep.speed(0.0);
    let twist = initial_twist(plan, meshes, &x, tq0)?;
    for ((m, st), tw) in meshes.iter().zip(steps.iter_mut()).zip(twist) {
        st.k = m.k.eval(0.0, tq0.abs() * m.torque_ratio);
        let (e, de) = m.e.eval(0.0, tq0.abs() * m.torque_ratio);
        let e = e + m.gap + tw;
        st.e = e;
        st.twist = tw;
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
        st.prev = Prev {
            r: d - e,
            f: st.elastic,
            s: st.state,
        };
        st.rate = st.vt;
        super::fdf::init(m, st);
    }
    // Divergence limits: a large multiple of backlash + static deflection + initial deflection.
    for (m, st) in meshes.iter_mut().zip(&steps) {
        m.limit = DIVERGENCE_FACTOR * (m.limit + st.delta.abs()).max(1e-12);
    }
    let mut scr = vec![0.0; space.scratch_len()];
    let mut cv = vec![0.0; n];
    space.residual(s0, &x, &v, &mut acc, &mut scr, &mut cv);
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

/// The hub twist (m) of each spring's mesh in the state `x` at input torque `tq0` (N·m): the
/// root of t = c_hub·Σ_j f_el,j(δ_j − t) over the slices of each twisted mesh (THEORY.md §D.6).
fn initial_twist(
    plan: &Plan,
    meshes: &[MeshRt],
    x: &[f64],
    tq0: f64,
) -> Result<Vec<f64>, DynamicsError> {
    let mut out = vec![0.0; meshes.len()];
    for &(start, len) in &plan.groups {
        let c = meshes[start].twist;
        if len < 2 || c <= 0.0 {
            continue;
        }
        let springs: Vec<(f64, f64, f64)> = meshes[start..start + len]
            .iter()
            .map(|m| {
                let tm = tq0.abs() * m.torque_ratio;
                let k = m.k.eval(0.0, tm);
                (k, apply(&m.g, x) - m.e.eval(0.0, tm).0 - m.gap, m.b)
            })
            .collect();
        let force = |t: f64| -> f64 {
            springs
                .iter()
                .map(|&(k, r, b)| match classify(r - t, b) {
                    1 => k * (r - t - b),
                    -1 => k * (r - t + b),
                    _ => 0.0,
                })
                .sum()
        };
        let scale: f64 = springs.iter().map(|s| c * s.0 * s.1.abs()).sum();
        let t =
            super::slices::increasing_root(0.0, 1e-13 * scale + 1e-20, |t| Some(t - c * force(t)))
                .ok_or_else(|| {
                    DynamicsError::Numeric(format!(
                        "the hub twist of mesh `{}` at t = 0 did not settle",
                        plan.sys.meshes[plan.prep.meshes[start].parent].name
                    ))
                })?;
        out[start..start + len].iter_mut().for_each(|v| *v = t);
    }
    Ok(out)
}

/// Recording buffers, sized for the whole run before the loop, holding step 0 already.
pub(super) struct Recording {
    /// Probe taps in the integration space.
    pub taps: Vec<Tap>,
    /// One series per probe.
    pub values: Vec<Vec<f64>>,
    /// Input speed at the samples (rad/s).
    pub speed: Vec<f64>,
    /// Per-mesh-cycle envelopes, one recorder per mesh.
    pub envelopes: Vec<EnvelopeRecorder>,
    /// Record with the serial sums (test builds' cross-check; false otherwise).
    pub plain: bool,
}

impl Recording {
    /// Buffers for the whole run of `plan`, with the initial state `init` recorded.
    pub(super) fn new(plan: &Plan, space: &Space, meshes: &[MeshRt], init: &Initial) -> Self {
        let cap_samples = plan.samples;
        let mut values: Vec<Vec<f64>> = (0..plan.resolved.len())
            .map(|_| Vec::with_capacity(cap_samples))
            .collect();
        let mut speed = Vec::with_capacity(cap_samples);
        #[cfg(test)]
        let plain = super::probes::PLAIN_PROBES.with(|p| p.get());
        #[cfg(not(test))]
        let plain = false;
        // A reduced basis gives the functionals an entry for nearly every coordinate: stored
        // densely they are contiguous dot products (`lanes`), the cheapest probe there is.
        let densify = space.basis.is_some() && !plain;
        let n = space.n;
        let taps: Vec<Tap> = plan
            .resolved
            .iter()
            .map(|r| match &r.tap {
                Tap::Linear { x, v, a } => {
                    let (x, v, a) = (
                        space.functional(x),
                        space.functional(v),
                        space.functional(a),
                    );
                    if densify {
                        Tap::Dense {
                            x: super::probes::dense(&x, n),
                            v: super::probes::dense(&v, n),
                            a: super::probes::dense(&a, n),
                        }
                    } else {
                        Tap::Linear { x, v, a }
                    }
                }
                Tap::Mesh(j, q) => {
                    let (start, len) = plan.groups[*j];
                    let single = len == 1 && !q.is_face();
                    if single && densify && *q == super::MeshQuantity::Dte {
                        Tap::Dense {
                            x: super::probes::dense(&meshes[start].dte, n),
                            v: Vec::new(),
                            a: Vec::new(),
                        }
                    } else if single {
                        Tap::Mesh(start, *q)
                    } else {
                        Tap::Group {
                            start,
                            len,
                            q: *q,
                            half: 0.5 * plan.sys.meshes[*j].face_width,
                        }
                    }
                }
                t => t.clone(),
            })
            .collect();
        let (_, w0, _) = SpeedClock::new(plan.sweep).at(0.0);
        let (x, v, acc) = (&init.x, &init.v, &init.acc);
        #[cfg(test)]
        let plain = super::probes::PLAIN_PROBES.with(|p| p.get());
        #[cfg(not(test))]
        let plain = false;
        record(
            &taps,
            meshes,
            &init.steps,
            space,
            x,
            v,
            acc,
            &mut values,
            plain,
        );
        speed.push(w0);
        // Envelopes: capacity for every cycle of the run, so the loop never reallocates.
        let theta_total = SpeedClock::new(plan.sweep).at(plan.sweep.duration()).0;
        let envelopes = plan
            .groups
            .iter()
            .enumerate()
            .map(|(j, &(start, len))| {
                let m = &meshes[start];
                let (total, delta) = group_force(&init.steps, start, len);
                let cycles = (m.cycles_per_rad * theta_total) as usize + 2;
                EnvelopeRecorder::new(
                    &plan.sys.meshes[j].name,
                    plan.params.envelopes,
                    false,
                    cycles,
                    [w0, total, delta, 0.0],
                )
            })
            .collect();
        Recording {
            taps,
            values,
            speed,
            envelopes,
            plain,
        }
    }
}

/// Total force (N) and face-centre deflection (m) of the `len` springs from `start` (a mesh's
/// slices, THEORY.md §D.6): the sum of the slice forces and the mean of their deflections (the
/// slices sit symmetrically about the centre, δ_j = δ + ζ_j τ); one spring's own values.
#[inline(always)]
pub(super) fn group_force(steps: &[MeshStep], start: usize, len: usize) -> (f64, f64) {
    if len == 1 {
        return (steps[start].total, steps[start].delta);
    }
    let s = &steps[start..start + len];
    let total = s.iter().map(|x| x.total).sum();
    let delta = s.iter().map(|x| x.delta).sum::<f64>() / len as f64;
    (total, delta)
}

/// Contact state of the `len` springs from `start`: 1 when any is in drive contact, −1 when
/// none is and any is on the back flanks, 0 when all are free.
#[inline(always)]
pub(super) fn group_state(steps: &[MeshStep], start: usize, len: usize) -> i8 {
    if len == 1 {
        return steps[start].state;
    }
    let s = &steps[start..start + len];
    if s.iter().any(|x| x.state == 1) {
        1
    } else if s.iter().any(|x| x.state == -1) {
        -1
    } else {
        0
    }
}
