//! Tooth friction in the 3D model: the sliding friction of every tooth pair in contact (every
//! face slice of a sliced mesh) as forces off the line of action at the contact points, and the
//! mesh power loss (THEORY.md §A.11, "In the 3D model").
//!
//! A contact at the pinion roll length ℓ (from the pinion's tangent point T1 along the transverse
//! line of action t) and the axial offset ζ (from the face centre) lies at
//! P = O1 + r1 + ℓ·t + ζ·e_z, r1 = T1 + z_c·e_z the mesh's contact point of `crate::fe::mesh`
//! (and P − O2 = r2 + ℓ·t + ζ·e_z). The friction force on the pinion is μ·σ·f_j·u along the
//! profile, u = d·(t × e_z) = T1/r_b1 (d the pinion's driving sense), on the wheel the opposite,
//! with f the normal mesh force (the tooth normal force N_n, along n) and σ = tanh(x/x₀) the
//! smoothed sign of the sliding (`crate::solve::friction`). Its generalised force over the two
//! gear nodes is affine in the contact position:
//!
//! ```text
//! G = μ·f·Σ_i s_i σ_i [u; (r1 + ℓ_i t + ζ_i e_z) × u; −u; −(r2 + ℓ_i t + ζ_i e_z) × u]
//!   = μ·f·(A·v0 + B·vℓ + Z·vζ),    A = Σ s_i σ_i,  B = Σ s_i σ_i ℓ_i,  Z = Σ s_i σ_i ζ_i
//! v0 = [u; r1 × u; −u; −r2 × u],   vℓ = [0; −d e_z; 0; d e_z],   vζ = [0; d t; 0; −d t]
//! ```
//!
//! (t × u = −d e_z, e_z × u = d t; each relieved of its rigid rolling part like the applied
//! torques, F → F − MΦΦᵀF, so the imposed speed supplies the mean loss), s_i the equal load shares of the contacts of one spring
//! (ISO/TR 14179-2's assumption, as in 1D). The three vectors are the mesh's; the phase rows
//! A(φ), B(φ), Z(φ) and the loss length L(φ) = μ·Σ s σ x are each spring's, tabulated over
//! [`PHASE_SAMPLES`] phases before the run.
//!
//! **Explicit at the predictor** (Hughes & Liu 1978's implicit–explicit Newmark): the step adds
//! the friction load −G(φ₊, f̃₊) to the residual before the solve, with f̃₊ = k₊·h(g_jᵀx̃ − e₊)
//! the spring's elastic force at the Newmark predictor x̃ (drive flank only), so every branch
//! solve (one spring, several meshes, slices) runs unchanged; the error of f̃₊ is
//! k·gᵀ(x₊ − x̃) = k·Δt²/4·gᵀa₊, second order. The energy ledger books the friction's work
//! −½(Gₙ + G₊)ᵀ(x₊ − xₙ) with the loads the equations carried, which closes the trapezoidal
//! balance to roundoff. The explicit part is stable while ω_f·Δt < 2 with
//! ω_f² = Σ_j k_j,max·max_φ |g_jᵀM⁻¹p_j(φ)| the friction's non-symmetric stiffness
//! (p_j = μ(A v0 + B vℓ + Z vζ)); a run with ω_f·Δt ≥ 1 (half that limit) is refused.

use super::laws::{MeshRt, MeshStep};
use super::setup::MeshPrep;
use super::space::{apply, Space};
use super::DynamicsError;
use crate::fe::{mesh::cross, System};
use crate::solve::friction::{ToothFriction, FACE_SLICES, PHASE_SAMPLES};
use crate::table::periodic_lerp;

/// Largest accepted ω_f·Δt of the explicit friction coupling (1): half the stability limit 2.
pub const FRICTION_STEP_MAX: f64 = 1.0;

/// The rows of one spring over the phase: A, B, Z with the factor −μ (1, m, m) and the loss
/// length L (m).
#[derive(Clone, Debug)]
struct SpringRows {
    a: Vec<f64>,
    b: Vec<f64>,
    z: Vec<f64>,
    loss: Vec<f64>,
}

/// The friction of one System mesh: its springs, vectors and running values.
#[derive(Clone, Debug)]
struct MeshFriction {
    /// First spring in the run's springs.
    start: usize,
    rows: Vec<SpringRows>,
    /// v0, vℓ, vζ as functionals of the integration space.
    v: [Vec<(usize, f64)>; 3],
    /// (ω1 + ω2) per input speed (1).
    speed_sum: f64,
    /// Resultants R = Σ_j f̃_j·(−μA_j, −μB_j, −μZ_j) carried at this step and the step before
    /// (N, N·m, N·m), and vᵀx at the step before.
    r: [f64; 3],
    r_prev: [f64; 3],
    phi: [f64; 3],
    /// A⁻¹v0, A⁻¹vℓ, A⁻¹vζ in the integration space (A the step's constant effective matrix).
    wv: [Vec<f64>; 3],
    /// g_iᵀA⁻¹v_k of every spring i of the run (m): the friction load's share of each d0.
    gw: Vec<[f64; 3]>,
    /// Hub-twist compliance in series with the mesh's slices (m/N; 0 without one, §D.6).
    c_hub: f64,
}

/// The hub twist t (m) of a sliced mesh at the predictor: the root of t = c·Σ_j k_j·(r_j − t)₊
/// over its slices' drive-flank compressions r_j = δ̃_j − e_j − b_j before the twist (`springs`:
/// (r_j, k_j)), from `t0` (THEORY.md §A.11, §D.6). g(t) = t − c·F(t) is increasing and
/// concave (F is convex, piecewise linear), so Newton's iteration — on each active set the
/// closed form t = cΣk_j r_j/(1 + cΣk_j) — reaches the root in at most one round per slice.
pub(crate) fn predictor_twist(
    c: f64,
    springs: impl Fn(usize) -> (f64, f64),
    n: usize,
    t0: f64,
) -> f64 {
    let mut t = t0;
    for _ in 0..n + 2 {
        let (mut kr, mut ks) = (0.0, 0.0);
        for j in 0..n {
            let (r, k) = springs(j);
            if r - t > 0.0 {
                kr += k * r;
                ks += k;
            }
        }
        let next = c * kr / (1.0 + c * ks);
        if next == t {
            break;
        }
        t = next;
    }
    t
}

/// Tooth friction of a 3D run, prepared for the step loop.
#[derive(Clone, Debug)]
pub(crate) struct Friction3d {
    meshes: Vec<MeshFriction>,
    /// Running sums: mesh power loss (W) and input power (W) over the steps.
    loss_sum: f64,
    power_sum: f64,
}

/// The contacts of a spring covering the axial range [`lo`, `hi`] (m from the face centre) at
/// phase `phase`: calls `f(ℓ (m), ζ (m), share (1))`; `slope` is dℓ/dζ along the contact line.
fn contacts(
    fr: &ToothFriction,
    lo: f64,
    hi: f64,
    slope: f64,
    phase: f64,
    mut f: impl FnMut(f64, f64, f64),
) {
    let p = &fr.path;
    let eps = p.contact_ratio();
    let sub = if p.base_helix == 0.0 {
        1
    } else {
        // The 1D model's 64 face slices, shared out over the springs.
        let width = (hi - lo) / p.face_width;
        ((FACE_SLICES as f64 * width).ceil() as usize).max(1)
    };
    let stagger = p.face_width * p.base_helix.tan().abs() / p.base_pitch;
    let visit = |f: &mut dyn FnMut(f64, f64)| {
        for i in 0..sub {
            let zeta = lo + (i as f64 + 0.5) * (hi - lo) / sub as f64;
            // Roll position of the contact line through the face centre at phase 0 of pair k:
            // T1A + (k − stagger/2)·p_bt (the LTCA's φ = 0 at the leading end, friction.rs).
            let s0 = phase.rem_euclid(1.0) - 0.5 * stagger + slope * zeta / p.base_pitch;
            let mut s = s0 + (-s0).ceil().max(0.0);
            while s < eps {
                f(p.start + s * p.base_pitch, zeta);
                s += 1.0;
            }
        }
    };
    let mut active = 0usize;
    visit(&mut |_, _| active += 1);
    if active == 0 {
        return;
    }
    let share = 1.0 / active as f64;
    visit(&mut |l, z| f(l, z, share));
}

fn axpy(out: &mut [f64; 12], s: f64, a: [f64; 3], at: usize) {
    for k in 0..3 {
        out[at + k] += s * a[k];
    }
}

/// The vectors v0, vℓ, vζ of System mesh `m` over its 12 gear-node DOFs (global, –/m).
fn mesh_vectors(sys: &System, mi: usize) -> [Vec<(usize, f64)>; 3] {
    let m = &sys.meshes[mi];
    let (o1, o2) = (sys.nodes[m.nodes[0]].point, sys.nodes[m.nodes[1]].point);
    let p = m.geometry.contact_point;
    let r1 = [p[0] - o1[0], p[1] - o1[1], p[2] - o1[2]];
    let r2 = [p[0] - o2[0], p[1] - o2[1], p[2] - o2[2]];
    let n = m.geometry.normal;
    let h = n[0].hypot(n[1]);
    let t = [n[0] / h, n[1] / h, 0.0];
    let d = m.driving.signum();
    let ez = [0.0, 0.0, 1.0];
    let tz = cross(t, ez);
    let u = [d * tz[0], d * tz[1], 0.0];
    let mut v0 = [0.0; 12];
    axpy(&mut v0, 1.0, u, 0);
    axpy(&mut v0, 1.0, cross(r1, u), 3);
    axpy(&mut v0, -1.0, u, 6);
    axpy(&mut v0, -1.0, cross(r2, u), 9);
    let mut vl = [0.0; 12];
    axpy(&mut vl, -d, ez, 3);
    axpy(&mut vl, d, ez, 9);
    let mut vz = [0.0; 12];
    axpy(&mut vz, d, t, 3);
    axpy(&mut vz, -d, t, 9);
    let dofs: Vec<usize> = (0..12).map(|k| sys.dof(m.nodes[k / 6], k % 6)).collect();
    // Relieved of the rigid rolling part like the applied torques (F → F − MΦΦᵀF, module doc
    // of `super`): the imposed speed supplies the mean loss, and a free-rolling train's
    // vibration stays bounded instead of slowing down in q (THEORY.md §A.11).
    let sparse = |v: [f64; 12]| {
        let mut full = vec![0.0; sys.n_dof];
        for (&i, x) in dofs.iter().zip(v) {
            full[i] += x;
        }
        super::setup::relieve(sys, &mut full);
        full.iter()
            .enumerate()
            .filter(|(_, x)| **x != 0.0)
            .map(|(i, &x)| (i, x))
            .collect::<Vec<_>>()
    };
    [sparse(v0), sparse(vl), sparse(vz)]
}

impl Friction3d {
    /// The friction of the run's springs `prep` (System meshes `sys`, laws' frictions
    /// `frictions` per System mesh) in `space`, with the runtime meshes `meshes` (for M⁻¹g) and
    /// the step `dt` (s); `None` when no mesh has friction. Refused when the explicit coupling
    /// ω_f·Δt reaches [`FRICTION_STEP_MAX`].
    pub(crate) fn new(
        sys: &System,
        prep: &[MeshPrep],
        frictions: &[Option<ToothFriction>],
        space: &Space,
        meshes: &[MeshRt],
        dt: f64,
    ) -> Result<Option<Friction3d>, DynamicsError> {
        let mut out = Vec::new();
        let mut omega2 = 0.0f64;
        for (start, len) in super::slices::groups(prep) {
            let parent = prep[start].parent;
            let Some(fr) = frictions.get(parent).and_then(|f| f.as_ref()) else {
                continue;
            };
            let m = &sys.meshes[parent];
            let geo = &m.geometry;
            // dℓ/dζ along the contact line (`crate::fe::mesh`: ℓ = (slope·t, 1)).
            let cb = (1.0 - geo.normal[2] * geo.normal[2]).sqrt();
            let slope = -geo.normal[2] / cb;
            let width = m.face_width / len as f64;
            let p = &fr.path;
            let rows: Vec<SpringRows> = prep[start..start + len]
                .iter()
                .map(|mp| {
                    let (lo, hi) = if len == 1 {
                        (-0.5 * m.face_width, 0.5 * m.face_width)
                    } else {
                        (mp.zeta - 0.5 * width, mp.zeta + 0.5 * width)
                    };
                    let mut r = SpringRows {
                        a: Vec::with_capacity(PHASE_SAMPLES),
                        b: Vec::with_capacity(PHASE_SAMPLES),
                        z: Vec::with_capacity(PHASE_SAMPLES),
                        loss: Vec::with_capacity(PHASE_SAMPLES),
                    };
                    for i in 0..PHASE_SAMPLES {
                        let ph = i as f64 / PHASE_SAMPLES as f64;
                        let (mut a, mut b, mut z, mut l) = (0.0, 0.0, 0.0, 0.0);
                        contacts(fr, lo, hi, slope, ph, |ell, zeta, s| {
                            let sg = s * p.sliding_sign(ell, fr.band);
                            a += sg;
                            b += sg * ell;
                            z += sg * zeta;
                            l += sg * (ell - p.pitch_point);
                        });
                        r.a.push(-fr.mu * a);
                        r.b.push(-fr.mu * b);
                        r.z.push(-fr.mu * z);
                        r.loss.push(fr.mu * l);
                    }
                    r
                })
                .collect();
            let full = mesh_vectors(sys, parent);
            let v = [
                space.functional(&full[0]),
                space.functional(&full[1]),
                space.functional(&full[2]),
            ];
            // ω_f² = Σ_j k_j,max·max_φ |(M⁻¹g_j)ᵀp_j(φ)| (module doc).
            for (j, r) in rows.iter().enumerate() {
                let mr = &meshes[start + j];
                let c = [
                    apply(&v[0], &mr.minv_g),
                    apply(&v[1], &mr.minv_g),
                    apply(&v[2], &mr.minv_g),
                ];
                let worst = (0..PHASE_SAMPLES)
                    .map(|i| (r.a[i] * c[0] + r.b[i] * c[1] + r.z[i] * c[2]).abs())
                    .fold(0.0, f64::max);
                omega2 += mr.k.range().1 * worst;
            }
            let ratio = prep[start].ratio.abs();
            // The load's response A⁻¹v_k, once: the step's effective matrix is constant.
            let mut scr = vec![0.0; space.scratch_len()];
            let wv = v.clone().map(|vk| {
                let mut w = vec![0.0; space.n];
                for &(i, x) in &vk {
                    w[i] += x;
                }
                space.solve(&mut w, &mut scr);
                w
            });
            let gw = meshes
                .iter()
                .map(|mr| [0, 1, 2].map(|k| apply(&mr.g, &wv[k])))
                .collect();
            out.push(MeshFriction {
                start,
                rows,
                v,
                speed_sum: ratio * (1.0 + p.base_radius1 / p.base_radius2),
                r: [0.0; 3],
                r_prev: [0.0; 3],
                phi: [0.0; 3],
                wv,
                gw,
                c_hub: if len > 1 { meshes[start].twist } else { 0.0 },
            });
        }
        if out.is_empty() {
            return Ok(None);
        }
        let coupling = omega2.sqrt() * dt;
        if coupling >= FRICTION_STEP_MAX {
            return Err(DynamicsError::Numeric(format!(
                "tooth friction: the explicit friction coupling ω_f·Δt = {coupling:.3} is outside the allowed range below {FRICTION_STEP_MAX} (THEORY.md §A.11); lower μ or refine the step (steps_per_mesh)"
            )));
        }
        Ok(Some(Friction3d {
            meshes: out,
            loss_sum: 0.0,
            power_sum: 0.0,
        }))
    }

    /// The resultants R (N, N·m, N·m) of mesh `mf` for the spring forces `force(j)` (N) at the
    /// springs' phases.
    fn resultants(mf: &MeshFriction, steps: &[MeshStep], force: impl Fn(usize) -> f64) -> [f64; 3] {
        let mut r = [0.0; 3];
        for (j, rows) in mf.rows.iter().enumerate() {
            let f = force(mf.start + j);
            if f == 0.0 {
                continue;
            }
            let ph = steps[mf.start + j].phase;
            r[0] += f * periodic_lerp(&rows.a, ph);
            r[1] += f * periodic_lerp(&rows.b, ph);
            r[2] += f * periodic_lerp(&rows.z, ph);
        }
        r
    }

    /// The friction load of the initial state (`steps` at t = 0, displacement `x`) taken out of
    /// the initial acceleration `acc` (the space's M⁻¹ applied), so the first step starts from
    /// the equation of motion with friction.
    pub(crate) fn start(&mut self, space: &Space, steps: &[MeshStep], x: &[f64], acc: &mut [f64]) {
        let mut load = vec![0.0; space.n];
        for mf in &mut self.meshes {
            mf.r = Self::resultants(mf, steps, |j| {
                if steps[j].state == 1 {
                    steps[j].elastic
                } else {
                    0.0
                }
            });
            for k in 0..3 {
                mf.phi[k] = apply(&mf.v[k], x);
                for &(i, val) in &mf.v[k] {
                    load[i] += mf.r[k] * val;
                }
            }
        }
        if let Some(ms) = &space.mass_solver {
            ms.solve_in_place(&mut load);
        }
        acc.iter_mut().zip(&load).for_each(|(a, l)| *a -= l);
    }

    /// The friction load at the predictor taken out of the step (after the predictor values
    /// of `steps` are formed, with this step's stiffness, offsets and phases): its response
    /// −Σ_k R_k·A⁻¹v_k joins y = A⁻¹r, and each spring's d0 = gᵀ(x̃ + y) by −Σ_k R_k·gᵀA⁻¹v_k,
    /// so every branch solve runs unchanged. The normal force of slice j is its elastic force
    /// at the predictor k_j·(δ̃_j − e_j − t̃ − b_j)₊, t̃ the hub twist of a sliced mesh at the
    /// predictor ([`predictor_twist`], from the last step's twist).
    #[inline]
    pub(crate) fn load(&mut self, meshes: &[MeshRt], steps: &mut [MeshStep], y: &mut [f64]) {
        for mf in &mut self.meshes {
            mf.r_prev = mf.r;
            let start = mf.start;
            let len = mf.rows.len();
            let t = if mf.c_hub > 0.0 {
                let rel = |j: usize| {
                    let (m, st) = (&meshes[start + j], &steps[start + j]);
                    (st.dt - st.e - m.b, st.k)
                };
                predictor_twist(mf.c_hub, rel, len, steps[start].twist)
            } else {
                0.0
            };
            mf.r = Self::resultants(mf, steps, |j| {
                let (m, st) = (&meshes[j], &steps[j]);
                let rel = st.dt - st.e - t;
                if rel > m.b {
                    st.k * (rel - m.b)
                } else {
                    0.0
                }
            });
            let r = mf.r;
            if r == [0.0; 3] {
                continue;
            }
            for (k, w) in mf.wv.iter().enumerate() {
                y.iter_mut().zip(w).for_each(|(yi, wi)| *yi -= r[k] * wi);
            }
            for (st, gw) in steps.iter_mut().zip(&mf.gw) {
                st.d0 -= r[0] * gw[0] + r[1] * gw[1] + r[2] * gw[2];
            }
        }
    }

    /// After the update to the state `x` at input speed `w` (rad/s) and input torque `torque`
    /// (N·m): the friction's work of the step −½(Gₙ + G₊)ᵀ(x₊ − xₙ) (J), and the step's mesh
    /// power loss Σ_j f_j·(ω1 + ω2)·L_j(φ) (drive flanks, physical elastic forces) and input
    /// power T·ω summed.
    #[inline]
    pub(crate) fn after_step(&mut self, steps: &[MeshStep], x: &[f64], w: f64, torque: f64) -> f64 {
        let mut work = 0.0;
        for mf in &mut self.meshes {
            for k in 0..3 {
                let phi = apply(&mf.v[k], x);
                work -= 0.5 * (mf.r_prev[k] + mf.r[k]) * (phi - mf.phi[k]);
                mf.phi[k] = phi;
            }
            let mut loss = 0.0;
            for (j, rows) in mf.rows.iter().enumerate() {
                let st = &steps[mf.start + j];
                if st.state == 1 {
                    loss += st.elastic * periodic_lerp(&rows.loss, st.phase);
                }
            }
            self.loss_sum += loss * mf.speed_sum * w;
        }
        self.power_sum += torque * w;
        work
    }

    /// Mean mesh power loss and mean input power over `steps` steps (W, W).
    pub(crate) fn means(&self, steps: usize) -> (f64, f64) {
        let n = steps.max(1) as f64;
        (self.loss_sum / n, self.power_sum / n)
    }
}
