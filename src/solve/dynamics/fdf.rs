//! The force–deflection (FDF) mesh law in the 3D step (THEORY.md §A.9, 3D paragraph).
//!
//! The mesh force along the contact normal is the piecewise-linear function F_n(r, φ) of the
//! relative normal deflection r = δ (no STE displacement excitation: the STE is in the law), the
//! transverse law of [`ForceDeflection`] converted to the normal as the linear laws are
//! (THEORY.md §A.6): approaches δ_n = δ_t·cos β_b, forces F_n = F_t / cos β_b, so every segment
//! slope is k_n = k_t / cos² β_b and the potential F·δ is unchanged. The dead zone ±b and the
//! back flank (the drive law mirrored) are the segments of the 1D law (`FdfMesh::seg`).
//!
//! **One mesh.** The scalar equation of the Sherman–Morrison step (`super::laws`, module doc),
//! δ + C·(f(δ) + c·δ̇(δ) − q − κδ) = d0, divided by γ = 1 + C(a1·c − κ) > 0, is
//! r + w·f(r) = S with w = C/γ and S = (d0 − C·(c(δ̇̃ − a1δ̃) − q))/γ: the equation the 1D step
//! solves, by the same code (`crate::solve::contact_pwl::step`): trapezoidal on a segment, the
//! discrete gradient of the potential across segments, the parametric work of the moving
//! breakpoints booked for the audit. Exact, no iteration.
//!
//! **Several meshes** (`solve_many`): each FDF mesh takes the discrete-gradient law of its
//! potential over the whole step, f̃(r) = 2f̄(r) − fₙ with f̄(r) = (V₊(r) − V₊(rₙ))/(r − rₙ)
//! (f̄(rₙ) = f₊(rₙ)), continuous and strictly increasing (the chord slope of a convex function),
//! and so does every linear spring coupled to them, with its potential ½k·h(r)². The system
//! δ + C f̃(δ) = d0 is then the gradient of a strictly convex function (each law is separable
//! and non-decreasing, C⁻¹ − diag κ positive definite), solved by damped Newton from the
//! previous step's deflections; the energy balance still closes (f̄·Δr + P = ΔV, P = V₊(rₙ) −
//! Vₙ(rₙ)).

use super::laws::{KLaw, MeshRt, MeshStep};
use crate::fe::System;
use crate::solve::contact::Prev;
use crate::solve::contact_pwl::{self, PwlPrev, RSeg};
use crate::solve::oned::fdf::FdfMesh;
use crate::stiffness::ForceDeflection;

/// The transverse law `law` (forces F_t = T/r_b1, approaches along the transverse line of
/// action) converted to the contact normal with cos β_b = `cb` (THEORY.md §A.6): approaches ×cb,
/// forces ÷cb, the potential unchanged.
pub(crate) fn to_normal(law: &ForceDeflection, cb: f64) -> ForceDeflection {
    ForceDeflection {
        torques: law.torques.clone(),
        forces: law.forces.iter().map(|f| f / cb).collect(),
        n: law.n,
        approach: law.approach.iter().map(|a| a * cb).collect(),
        potential: law.potential.clone(),
        base_radius: law.base_radius * cb,
    }
}

/// Mean over the table's phases of the tangent stiffness dF/dδ at pinion torque `torque`
/// (N·m), the torque taken into the table's rows (N/m); the run refuses a torque outside them.
pub(crate) fn mean_tangent(law: &ForceDeflection, torque: f64) -> f64 {
    let (lo, hi) = law.torque_range();
    let row = law
        .tangent_row(torque.clamp(lo, hi))
        .expect("a torque inside the rows");
    row.iter().sum::<f64>() / row.len() as f64
}

/// The segment of law `f` at the step's phase (dead-zone half-width `b`, m).
#[inline(always)]
fn seg_at(f: &FdfMesh, c: (usize, usize, f64), b: f64, j: i32) -> RSeg {
    // The back flank mirrors the drive law in 3D (no linear back law): the phase and torque
    // arguments are unused then.
    f.seg(j, c, b, 0.0, 0.0)
}

/// Fill the outputs of FDF mesh `m` from the step's solution `o` (deflection, force,
/// potential, segment, average force, parametric work; when `o.cross` the carried force is
/// 2f̄ − fₙ − q), the end segment's slope `slope` (N/m) and the start's force `pf` (N).
#[inline(always)]
fn finish(m: &MeshRt, s: &mut MeshStep, slope: f64, a1: f64, o: &contact_pwl::PwlStep, pf: f64) {
    let delta = o.r + s.e;
    let rate = s.vt + a1 * (delta - s.dt);
    let damping = m.c * (rate - s.edot);
    let carried = if o.cross {
        2.0 * o.fbar - pf - s.q
    } else {
        o.f - s.q
    };
    s.q = if o.cross { carried - o.f } else { -s.q };
    s.fbar = o.fbar;
    s.param = o.par;
    s.seg = o.s;
    s.pot = o.v;
    s.k = slope;
    let state = o.s.signum() as i8;
    s.prev = Prev {
        r: o.r,
        f: o.f,
        s: state,
    };
    s.delta = delta;
    s.elastic = o.f;
    s.rate = rate;
    s.total = o.f + damping;
    s.corr = carried + damping - m.kappa * delta;
    s.state = state;
}

/// The exact step of one FDF mesh with self-coupling `cap` = gᵀA⁻¹g (module doc).
#[inline(always)]
pub(crate) fn solve_one(m: &MeshRt, f: &FdfMesh, s: &mut MeshStep, cap: f64, a1: f64) {
    let damp0 = m.c * (s.vt - a1 * s.dt - s.edot) - s.q;
    let gamma = 1.0 + cap * (m.c * a1 - m.kappa);
    let big_s = (s.d0 - cap * damp0) / gamma - s.e;
    let c = f.law.cell(s.phase);
    let p = PwlPrev {
        r: s.prev.r,
        f: s.prev.f,
        v: s.pot,
        s: s.seg,
    };
    let o = contact_pwl::step(big_s, cap / gamma, &p, |j| seg_at(f, c, m.b, j));
    let slope = seg_at(f, c, m.b, o.s).k;
    finish(m, s, slope, a1, &o, p.f);
}

/// The state of FDF mesh `m` at the deflection `s.delta` and phase `s.phase` (segment, force,
/// potential and the derived outputs) for the initial step.
pub(crate) fn init(m: &MeshRt, s: &mut MeshStep) {
    let KLaw::Fdf(f) = &m.k else { return };
    let r = s.delta - s.e;
    let p = f.state(r, s.phase, 0.0, m.b);
    let c = f.law.cell(s.phase);
    s.seg = p.s;
    s.pot = p.v;
    s.k = seg_at(f, c, m.b, p.s).k;
    s.state = p.s.signum() as i8;
    s.elastic = p.f;
    s.prev = Prev {
        r,
        f: p.f,
        s: s.state,
    };
    s.total = p.f + m.c * (s.vt - s.edot);
    s.corr = s.total - m.kappa * s.delta;
}

/// True when any mesh spring carries the FDF law.
pub(crate) fn any(meshes: &[MeshRt]) -> bool {
    meshes.iter().any(|m| matches!(m.k, KLaw::Fdf(_)))
}

/// Newton rounds at most of the coupled solve (quadratic convergence needs a handful).
const ROUNDS: usize = 100;

/// Segment `j` of spring `m` at this step: the FDF's, or for a linear law the dead zone
/// (j = 0) and the flanks k·(r ∓ b) (j = ±1) at the step's stiffness.
fn seg_of(m: &MeshRt, s: &MeshStep, j: i32) -> RSeg {
    if let KLaw::Fdf(f) = &m.k {
        return seg_at(f, f.law.cell(s.phase), m.b, j);
    }
    match j.signum() {
        0 => RSeg::dead_zone(m.b),
        1 => RSeg {
            lo: m.b,
            hi: f64::INFINITY,
            ra: m.b,
            fa: 0.0,
            va: 0.0,
            k: s.k,
        },
        _ => RSeg {
            lo: f64::NEG_INFINITY,
            hi: -m.b,
            ra: -m.b,
            fa: 0.0,
            va: 0.0,
            k: s.k,
        },
    }
}

/// The segment of the step's start (the FDF's segment or the linear branch).
fn start(m: &MeshRt, s: &MeshStep) -> i32 {
    match m.k {
        KLaw::Fdf(_) => s.seg,
        _ => i32::from(s.prev.s),
    }
}

/// The segment index holding `r` at this step and the segment, walked from the start's.
fn locate(m: &MeshRt, s: &MeshStep, r: f64) -> (i32, RSeg) {
    let mut j = start(m, s);
    let mut g = seg_of(m, s, j);
    while r > g.hi {
        j += 1;
        g = seg_of(m, s, j);
    }
    while r < g.lo {
        j -= 1;
        g = seg_of(m, s, j);
    }
    (j, g)
}

/// The discrete-gradient force f̄(r) (N) and its slope (N/m) of spring `m` (module doc), with
/// V₊(rₙ) = `vn_new` (J).
fn chord(m: &MeshRt, s: &MeshStep, r: f64, vn_new: f64) -> (f64, f64, i32, RSeg) {
    let (j, g) = locate(m, s, r);
    let pr = s.prev.r;
    let dr = r - pr;
    if dr.abs() <= 1e-13 * (r.abs() + pr.abs() + m.b + 1e-15) {
        // f̄ → f₊(rₙ) as r → rₙ, with slope ½k.
        return (g.force(r), 0.5 * g.k, j, g);
    }
    let fbar = (g.potential(r) - vn_new) / dr;
    (fbar, (g.force(r) - fbar) / dr, j, g)
}

/// The step law f̃ (N) and its slope (N/m) of spring `m` at deflection `d` (module doc).
fn step_law(m: &MeshRt, s: &MeshStep, d: f64, a1: f64, vn_new: f64) -> (f64, f64) {
    let damp = m.c * (s.vt + a1 * (d - s.dt) - s.edot) - s.q - m.kappa * d;
    let (fbar, dfbar, _, _) = chord(m, s, d - s.e, vn_new);
    (
        2.0 * fbar - s.prev.f + damp,
        2.0 * dfbar + m.c * a1 - m.kappa,
    )
}

/// Coupled step of several springs of which some carry the FDF law (module doc): damped
/// Newton on δ + C f̃(δ) = d0 from the previous deflections; `a` (m×m), `rhs`, `dx`, `delta`,
/// `trial`, `vn` (m each) are scratch. False when a Newton matrix is singular or the rounds
/// run out (not expected: the function is strictly convex).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_many(
    meshes: &[MeshRt],
    steps: &mut [MeshStep],
    cap: &[f64],
    a1: f64,
    a: &mut [f64],
    rhs: &mut [f64],
    dx: &mut [f64],
    delta: &mut [f64],
    trial: &mut [f64],
    vn: &mut [f64],
) -> bool {
    let m = meshes.len();
    for i in 0..m {
        let (mm, s) = (&meshes[i], &steps[i]);
        delta[i] = s.delta;
        vn[i] = locate(mm, s, s.prev.r).1.potential(s.prev.r);
    }
    let scale = steps.iter().map(|s| s.d0.abs()).fold(0.0, f64::max)
        + meshes.iter().map(|m| m.b).fold(0.0, f64::max)
        + 1e-15;
    let steps_ro: &[MeshStep] = steps;
    // rhs = d0 − δ − C f̃(δ) (the negative residual) and, when asked, the Newton matrix.
    let residual = |d: &[f64], out: &mut [f64], mut jac: Option<&mut [f64]>| {
        for i in 0..m {
            out[i] = steps_ro[i].d0 - d[i];
        }
        for j in 0..m {
            let (f, df) = step_law(&meshes[j], &steps_ro[j], d[j], a1, vn[j]);
            for i in 0..m {
                out[i] -= cap[i * m + j] * f;
                if let Some(a) = jac.as_deref_mut() {
                    a[i * m + j] = cap[i * m + j] * df + f64::from(i == j);
                }
            }
        }
    };
    let norm = |r: &[f64]| r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut done = false;
    for _ in 0..ROUNDS {
        residual(delta, rhs, Some(a));
        let r0 = norm(rhs);
        if r0 <= 1e-15 * scale {
            done = true;
            break;
        }
        if !super::crossing::gauss(m, a, rhs, dx) {
            return false;
        }
        // Backtracking on the residual: the full step is taken near the root, where Newton
        // converges quadratically on each smooth piece.
        let mut lam = 1.0;
        for _ in 0..60 {
            for i in 0..m {
                trial[i] = delta[i] + lam * dx[i];
            }
            residual(trial, rhs, None);
            if norm(rhs) < r0 {
                break;
            }
            lam *= 0.5;
        }
        let step = lam * norm(dx);
        delta.copy_from_slice(trial);
        if step <= 1e-15 * scale {
            done = true;
            break;
        }
    }
    if !done {
        return false;
    }
    for i in 0..m {
        let (mm, s) = (&meshes[i], &mut steps[i]);
        let r = delta[i] - s.e;
        let (fbar, _, j, g) = chord(mm, s, r, vn[i]);
        let (f, pf, v_old) = (g.force(r), s.prev.f, s.potential(mm));
        let o = contact_pwl::PwlStep {
            r,
            f,
            v: g.potential(r),
            s: j,
            fbar,
            par: vn[i] - v_old,
            cross: true,
            // The segment holding rₙ at the new phase.
            sn: locate(mm, s, s.prev.r).0,
        };
        if matches!(mm.k, KLaw::Fdf(_)) {
            finish(mm, s, g.k, a1, &o, pf);
        } else {
            let state = j.signum() as i8;
            super::laws::finish(mm, s, delta[i], state, a1, Some(fbar));
            s.param = o.par;
        }
    }
    true
}

/// The FDF law `law` (transverse) of mesh `mesh` as a runtime law along the normal (cos β_b =
/// `cb`), checked against the run: pinion torque `torque_ratio`·|T| of the input torque `t_in`
/// or of the profile `profile` inside the table's rows (the law is not extrapolated at its
/// operating point, as in 1D), no STE excitation (the law holds the STE already), one slice.
pub(crate) fn klaw(
    mesh: &str,
    m: &super::MeshLaw,
    law: &ForceDeflection,
    cb: f64,
    torque_ratio: f64,
    t_in: f64,
    profile: &Option<crate::sweep::TorqueProfile>,
) -> Result<KLaw, super::DynamicsError> {
    let err = |message: String| super::DynamicsError::Fdf {
        mesh: mesh.to_string(),
        message,
    };
    if m.ste.is_some() {
        return Err(err("law \"fdf\" carries the STE in its force law; an STE displacement excitation (`ste`) would count it twice: leave `ste` out".into()));
    }
    if let Some(f) = &m.slices {
        if f.count > 1 {
            return Err(err(format!("law \"fdf\" is one spring per mesh; `slices: {}` is not available with it (allowed: slices 1): use law \"tangent\" (the FDF's stiffness about the operating torque) with slices, or the FDF without slices", f.count)));
        }
    }
    let (lo, hi) = match profile {
        Some(tp) => tp.range(),
        None => (t_in, t_in),
    };
    let (t_lo, t_hi) = law.torque_range();
    let pinion = [lo.abs(), hi.abs()].map(|t| t * torque_ratio);
    let low = if lo * hi <= 0.0 {
        0.0
    } else {
        pinion[0].min(pinion[1])
    };
    for t in [low, pinion[0].max(pinion[1])] {
        if !(t >= t_lo && t <= t_hi) {
            return Err(err(format!("law \"fdf\": the run's pinion torque {t} N·m is outside the STE table's rows [{t_lo}, {t_hi}] N·m; the law is not extrapolated at its operating point: add rows that bracket the run's torques")));
        }
    }
    Ok(KLaw::Fdf(Box::new(FdfMesh::new(&to_normal(law, cb), None))))
}

/// The warning of a run whose mesh `mesh` (law `k`) reached the total force `f_max` (N) above
/// the table's largest row, where its last segment was extrapolated (`None` otherwise).
pub(crate) fn range_warning(mesh: &str, k: &KLaw, f_max: f64) -> Option<String> {
    let KLaw::Fdf(f) = k else { return None };
    let top = f.law.max_force();
    (f_max > top).then(|| {
        let (lo, hi) = f.law.torque_range();
        let rb = f.law.base_radius;
        format!(
            "mesh `{mesh}`, law \"fdf\": the mesh force reached {:.0} N along the normal (≙ {:.1} N·m pinion torque), above the STE table's largest row ({hi} N·m, {:.0} N); the table covers {lo}–{hi} N·m and its last segment's slope was extrapolated there: add rows up to at least {:.0} N·m for the law to hold",
            f_max,
            f_max * rb,
            top,
            (f_max * rb * 1.2).ceil()
        )
    })
}

/// Start every FDF spring in its own static equilibrium (THEORY.md §A.9): the linear statics
/// with the mean tangent stiffness k̄ put the mesh at b + F/k̄ under its static force F at the
/// load scale `s0`; the offset e0 = a(F) − F/k̄ (the FDF's approach at phase 0 less that) moves
/// it to b + a(F). Returns true when an offset was set (the static parts are then re-solved).
pub(crate) fn equilibrium_offsets(
    prep: &mut super::setup::Prep,
    stat: &super::setup::StaticParts,
    s0: f64,
) -> bool {
    use super::space::apply;
    let mut any = false;
    for p in prep.meshes.iter_mut() {
        let KLaw::Fdf(f) = &p.k else { continue };
        let force = s0 * p.k_mean * apply(&p.g, &stat.u1)
            + super::setup::sign(s0) * p.k_mean * (apply(&p.g, &stat.ub) - p.b);
        p.e0 = f.static_deflection(0.0, 0.0, force, 0.0) - force / p.k_mean;
        any = true;
    }
    any
}

/// The System `sys` with each listed mesh `(index, k̄_t)` given the normal stiffness
/// k_n = k̄_t / cos² β_b of its mean transverse tangent stiffness k̄_t (N/m; THEORY.md §A.6, §A.9):
/// the System whose modes and Campbell diagram are those of small motions about the operating
/// load. Returns the System and the normal stiffnesses set (N/m).
pub fn at_tangent_stiffness(sys: &System, tangents: &[(usize, f64)]) -> (System, Vec<f64>) {
    let mut s = sys.clone();
    let mut set = Vec::with_capacity(tangents.len());
    for &(i, kt) in tangents {
        let m = &mut s.meshes[i];
        let cos2 = (1.0 - m.geometry.normal[2].powi(2)).max(1e-12);
        m.mesh_stiffness = kt / cos2;
        set.push(m.mesh_stiffness);
    }
    (s, set)
}
