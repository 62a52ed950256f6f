//! Mesh laws prepared for the hot loop and the exact branch solve of THEORY.md §E.1.
//!
//! Inside one Newmark step every mesh force is affine in its own deflection δ on each contact
//! branch s ∈ {drive 1, free 0, back −1}:
//!
//! ```text
//! f(δ) = |s|·k·(δ − e − s·b) + c·(δ̇(δ) − ė),   δ̇(δ) = δ̇̃ + a1·(δ − δ̃)     (a1 = 2/Δt)
//!      = α_s δ + β_s,   α_s = |s|·k + a1·c,   β_s = −|s|·k·(e + s·b) + c·(δ̇̃ − a1·δ̃ − ė)
//! ```
//!
//! with δ̃ = gᵀx̃ and δ̇̃ = gᵀṽ the predictor values and e(φ) the STE displacement excitation
//! (zero unless given); the branch is set by δ − e against ±b. The base matrix A of the step may already
//! carry κ·g gᵀ (κ = 0 in the full model, κ = k̄ in the pseudo-modal model), so the correction
//! force is f̃ = f − κδ. With y = A⁻¹r, W = A⁻¹G and C = GᵀW the deflections solve
//!
//! ```text
//! δ + C·f̃(δ) = d0,   d0 = Gᵀ(x̃ + y)
//! ```
//!
//! **One mesh.** φ(δ) = δ − d0 + C f̃(δ) is strictly increasing (1 − Cκ > 0 because A − κggᵀ is
//! positive definite, and f is non-decreasing), so the branch is read off the signs of φ(±b):
//! φ(e + b) < 0 → drive, φ(e − b) > 0 → back, otherwise free; then δ = (d0 − Cβ)/(1 + C(α − κ)).
//! Exact, no iteration.
//!
//! **Several meshes.** The same system is the stationarity condition of the piecewise-quadratic
//! ½(δ − d0)ᵀC⁻¹(δ − d0) + Σ_m (F_m(δ_m) − ½κ_mδ_m²) with F_m' = f_m convex; it is strictly
//! convex because C⁻¹ − diag(κ) is positive definite (the Schur complement of the positive
//! definite A − Σκ g gᵀ on the mesh coordinates), so its root is unique. It is found by
//! active-set iteration: assume a branch per mesh (the previous step's), solve the m×m linear
//! system (I + C·diag(α − κ))δ = d0 − Cβ, re-classify each δ_m by its interval, and repeat until
//! the classification is consistent — at which point the root is exact. If the iteration does
//! not settle in 4m + 8 rounds (it can cycle in degenerate cases), every branch combination is
//! tried (3^m, m ≤ 8) and the consistent one taken; beyond 8 springs (a mesh cut into slices,
//! THEORY.md §D.6) a damped semismooth Newton on the convex potential, which converges
//! globally, takes over (`convex`).

use crate::solve::contact::{self, Prev};
use crate::table::{periodic_lerp, PhaseTable};

/// Largest number of meshes handled by the exhaustive fallback of the branch solve.
pub(crate) const MAX_EXHAUSTIVE: usize = 8;

/// A normal stiffness law (N/m).
#[derive(Clone, Debug)]
pub(crate) enum KLaw {
    /// Constant.
    Const(f64),
    /// One row over phase (constant torque or a single-torque table).
    Row(Vec<f64>),
    /// Full table, interpolated in torque each step.
    Table(PhaseTable),
    /// The force–deflection law along the normal (THEORY.md §A.9, `super::fdf`): the force is
    /// piecewise linear in the deflection, so "stiffness" is the slope of the current segment.
    Fdf(Box<crate::solve::oned::fdf::FdfMesh>),
}

impl KLaw {
    /// Stiffness at `phase` and pinion torque `torque` (N·m) (N/m).
    #[inline(always)]
    pub(crate) fn eval(&self, phase: f64, torque: f64) -> f64 {
        match self {
            KLaw::Const(k) => *k,
            KLaw::Row(r) => periodic_lerp(r, phase),
            KLaw::Table(t) => t.eval(phase, torque),
            // The FDF step sets the segment's slope itself (`super::fdf`).
            KLaw::Fdf(_) => 0.0,
        }
    }

    /// Mean over a mesh period at `torque` (N/m).
    pub(crate) fn mean_at(&self, torque: f64) -> f64 {
        match self {
            KLaw::Const(k) => *k,
            KLaw::Row(r) => r.iter().sum::<f64>() / r.len() as f64,
            KLaw::Table(t) => t.mean_at(torque),
            KLaw::Fdf(f) => super::fdf::mean_tangent(&f.law, torque),
        }
    }

    /// Largest and smallest value (N/m).
    pub(crate) fn range(&self) -> (f64, f64) {
        let vals: &[f64] = match self {
            KLaw::Const(k) => std::slice::from_ref(k),
            KLaw::Row(r) => r,
            KLaw::Table(t) => &t.values,
            KLaw::Fdf(f) => return f.law.slope_range(),
        };
        vals.iter()
            .fold((f64::INFINITY, 0.0), |(lo, hi), v| (lo.min(*v), hi.max(*v)))
    }
}

/// The STE displacement excitation along the normal (m): zero-mean rows over phase, read with the
/// 1D model's node-unbiased slope (`crate::solve::oned`): the averaged slope equals the segment
/// slope at mid-segment and the mean of the two adjacent slopes at a node.
#[derive(Clone, Debug, Default)]
pub(crate) enum ELaw {
    /// No displacement excitation.
    #[default]
    None,
    /// One row (m).
    Row(Vec<f64>),
    /// Rows at ascending torques (N·m), interpolated in torque (clamped).
    Table(Vec<f64>, Vec<Vec<f64>>),
}

impl ELaw {
    /// `(e (m), de/dφ (m per mesh period))` at `phase` and pinion torque `torque` (N·m).
    #[inline(always)]
    pub(crate) fn eval(&self, phase: f64, torque: f64) -> (f64, f64) {
        match self {
            ELaw::None => (0.0, 0.0),
            ELaw::Row(r) => crate::table::periodic_lerp_slope(r, phase),
            ELaw::Table(ts, rows) => {
                let last = ts.len() - 1;
                if torque <= ts[0] {
                    return crate::table::periodic_lerp_slope(&rows[0], phase);
                }
                if torque >= ts[last] {
                    return crate::table::periodic_lerp_slope(&rows[last], phase);
                }
                let j = ts.partition_point(|&x| x <= torque) - 1;
                let f = (torque - ts[j]) / (ts[j + 1] - ts[j]);
                let (a, da) = crate::table::periodic_lerp_slope(&rows[j], phase);
                let (b, db) = crate::table::periodic_lerp_slope(&rows[j + 1], phase);
                (a + f * (b - a), da + f * (db - da))
            }
        }
    }

    /// Largest |e| (m).
    pub(crate) fn max_abs(&self) -> f64 {
        match self {
            ELaw::None => 0.0,
            ELaw::Row(r) => r.iter().fold(0.0, |a, v| a.max(v.abs())),
            ELaw::Table(_, rows) => rows.iter().flatten().fold(0.0, |a, v| a.max(v.abs())),
        }
    }
}

/// One mesh prepared for the loop (all along the normal).
#[derive(Clone, Debug)]
pub(crate) struct MeshRt {
    /// Mesh name.
    pub name: String,
    /// Stiffness law (N/m).
    pub k: KLaw,
    /// Dead-zone half-width (m).
    pub b: f64,
    /// Damping (N·s/m).
    pub c: f64,
    /// Mean stiffness already in the base matrix (N/m): 0 full, k̄ reduced.
    pub kappa: f64,
    /// Mesh cycles per radian of the input shaft: z·|ρ|/(2π).
    pub cycles_per_rad: f64,
    /// Pinion torque per input torque (–): 1/|ρ|.
    pub torque_ratio: f64,
    /// Mesh vector in the integration space.
    pub g: Vec<(usize, f64)>,
    /// A⁻¹g in the integration space.
    pub w: Vec<f64>,
    /// Transverse DTE functional in the integration space (m).
    pub dte: Vec<(usize, f64)>,
    /// Divergence limit on |δ| (m).
    pub limit: f64,
    /// STE displacement excitation along the normal (m).
    pub e: ELaw,
    /// Constant flank separation of a slice, added to e (m; THEORY.md §D.6).
    pub gap: f64,
    /// Axial offset of the slice from the face centre (m); 0 for a single spring.
    pub zeta: f64,
    /// Hub-twist compliance in series with the mesh's slices (m/N; THEORY.md §D.6), carried by
    /// the first slice of a sliced mesh; 0 otherwise.
    pub twist: f64,
    /// M⁻¹g in the integration space: the acceleration a unit carried force difference q
    /// leaves in the recursion (§E.4), to report the physical acceleration.
    pub minv_g: Vec<f64>,
}

/// The per-step quantities of one mesh.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MeshStep {
    /// Predictor deflection δ̃ (m).
    pub dt: f64,
    /// Predictor deflection rate δ̇̃ (m/s).
    pub vt: f64,
    /// gᵀ(x̃ + y) (m).
    pub d0: f64,
    /// Stiffness now (N/m).
    pub k: f64,
    /// Mesh phase (–).
    pub phase: f64,
    /// Completed mesh cycles ⌊z·|ρ|·θ/(2π)⌋ (–).
    pub cycle: f64,
    /// Elastic offset along the normal (m): the excitation e(φ) plus the slice's gap and, in a
    /// sliced mesh with a hub twist, the twist t (THEORY.md §D.6).
    pub e: f64,
    /// Hub twist t of the slice's mesh at this step (m along the normal; 0 without one).
    pub twist: f64,
    /// Its rate ė (m/s).
    pub edot: f64,
    /// Solved deflection (m).
    pub delta: f64,
    /// Elastic force k·h(δ − e) (N).
    pub elastic: f64,
    /// Total force elastic + damping (N).
    pub total: f64,
    /// Correction force f − κδ applied through W (N).
    pub corr: f64,
    /// Contact state 1, 0, −1.
    pub state: i8,
    /// Relative deflection, physical elastic force and branch at this step (§E.4).
    pub prev: Prev,
    /// Force carried in the acceleration minus the physical elastic force (N; §E.4).
    pub q: f64,
    /// The step's mean elastic force: ½(fₙ + f₊) on a branch, the discrete gradient across (N).
    pub fbar: f64,
    /// The step's parametric work of the stiffness change (J).
    pub param: f64,
    /// Deflection rate δ̇ at this step (m/s).
    pub rate: f64,
    /// e (the excitation and gap, without the twist), ė and δ̇ of the step before (m, m/s, m/s).
    pub prev_e: f64,
    pub prev_edot: f64,
    pub prev_rate: f64,
    /// FDF law only (`super::fdf`): the segment of the deflection (0 dead zone, > 0 drive,
    /// < 0 back) and the mesh potential V(r) (J).
    pub seg: i32,
    pub pot: f64,
}

impl MeshStep {
    /// The mesh's elastic potential at this step (J): ½f·h for a linear law, V(r) for the FDF.
    #[inline(always)]
    pub(crate) fn potential(&self, m: &MeshRt) -> f64 {
        match m.k {
            KLaw::Fdf(_) => self.pot,
            _ => self.prev.energy(m.b),
        }
    }
}

/// α, β of the branch `state` (module doc), the carried force difference −q included in β.
#[inline(always)]
pub(super) fn alpha_beta(m: &MeshRt, s: &MeshStep, state: i8, a1: f64) -> (f64, f64) {
    let damp = m.c * (s.vt - a1 * s.dt - s.edot) - s.q;
    match state {
        1 => (s.k + a1 * m.c, -s.k * (s.e + m.b) + damp),
        -1 => (s.k + a1 * m.c, -s.k * (s.e - m.b) + damp),
        _ => (a1 * m.c, damp),
    }
}

/// Contact state of the relative deflection δ − e against the dead zone ±b.
#[inline(always)]
pub(crate) fn classify(rel: f64, b: f64) -> i8 {
    if rel > b {
        1
    } else if rel < -b {
        -1
    } else {
        0
    }
}

/// Fill the outputs of mesh `m` once δ and the branch are known; `dg` is the step's
/// discrete-gradient force when the step solved the crossing equation of §E.4, `None` when it
/// solved the trapezoidal law of its branch.
#[inline(always)]
pub(super) fn finish(
    m: &MeshRt,
    s: &mut MeshStep,
    delta: f64,
    state: i8,
    a1: f64,
    dg: Option<f64>,
) {
    let elastic = match state {
        1 => s.k * (delta - s.e - m.b),
        -1 => s.k * (delta - s.e + m.b),
        _ => 0.0,
    };
    let rate = s.vt + a1 * (delta - s.dt);
    let damping = m.c * (rate - s.edot);
    let p = s.prev;
    let r = delta - s.e;
    let carried = match dg {
        Some(fbar) => {
            s.fbar = fbar;
            2.0 * fbar - p.f - s.q
        }
        None => {
            s.fbar = 0.5 * (p.f + elastic);
            elastic - s.q
        }
    };
    s.q = if dg.is_some() {
        carried - elastic
    } else {
        -s.q
    };
    s.param = contact::parametric_work(&p, r, elastic, state, m.b);
    s.prev = Prev {
        r,
        f: elastic,
        s: state,
    };
    s.delta = delta;
    s.elastic = elastic;
    s.rate = rate;
    s.total = elastic + damping;
    s.corr = carried + damping - m.kappa * delta;
    s.state = state;
}

/// Scalar exact branch solve (module doc) for one mesh with self-coupling `cap` = gᵀA⁻¹g;
/// a step that changes branch takes the discrete-gradient root of §E.4 (closed form).
#[inline(always)]
pub(crate) fn solve_one(m: &MeshRt, s: &mut MeshStep, cap: f64, a1: f64) {
    if let KLaw::Fdf(f) = &m.k {
        return super::fdf::solve_one(m, f, s, cap, a1);
    }
    let damp0 = m.c * (s.vt - a1 * s.dt - s.edot) - s.q;
    let p = s.prev;
    // φ at the dead-zone edges δ = e ± b: the elastic force the step carries there is zero
    // unless it starts on the opposite flank.
    let phi = |d: f64, side: i8| {
        d - s.d0 + cap * (m.c * a1 * d + damp0 - m.kappa * d + p.edge_force(m.b, side))
    };
    let state = if phi(s.e + m.b, 1) < 0.0 {
        1
    } else if phi(s.e - m.b, -1) > 0.0 {
        -1
    } else {
        0
    };
    if state != p.s {
        // r + w·(2f̄(r) − fₙ) = S with r = δ − e (the module doc's equation divided by γ).
        let gamma = 1.0 + cap * (m.c * a1 - m.kappa);
        let big_s = (s.d0 - cap * damp0) / gamma - s.e;
        let (r, _, fbar) = contact::cross(big_s, cap / gamma, m.b, &p, state, s.k);
        finish(m, s, r + s.e, state, a1, Some(fbar));
        return;
    }
    let (al, be) = alpha_beta(m, s, state, a1);
    let delta = (s.d0 - cap * be) / (1.0 + cap * (al - m.kappa));
    finish(m, s, delta, state, a1, None);
}

/// Scratch space of the multi-mesh solve (allocated once).
#[derive(Clone, Debug)]
pub(crate) struct MultiScratch {
    a: Vec<f64>,
    rhs: Vec<f64>,
    delta: Vec<f64>,
    dx: Vec<f64>,
    state: Vec<i8>,
    trial: Vec<i8>,
    /// C⁻¹ for the convex fallback (`convex`); empty if C is singular.
    cinv: Vec<f64>,
    ftrial: Vec<f64>,
    grad: Vec<f64>,
}

impl MultiScratch {
    /// Scratch for `m` meshes with the mesh compliance `cap` (m×m, row-major).
    pub(crate) fn new(m: usize, cap: &[f64]) -> Self {
        MultiScratch {
            a: vec![0.0; m * m],
            rhs: vec![0.0; m],
            delta: vec![0.0; m],
            dx: vec![0.0; m],
            state: vec![1; m],
            trial: vec![1; m],
            cinv: super::convex::inverse(m, cap).unwrap_or_default(),
            ftrial: vec![0.0; m],
            grad: vec![0.0; m],
        }
    }
}

/// Solve (I + C diag(α − κ)) δ = d0 − Cβ for the branches in `state`; false if singular.
#[allow(clippy::too_many_arguments)]
fn linear_solve(
    meshes: &[MeshRt],
    steps: &[MeshStep],
    cap: &[f64],
    state: &[i8],
    a1: f64,
    a: &mut [f64],
    rhs: &mut [f64],
    delta: &mut [f64],
) -> bool {
    let m = meshes.len();
    for i in 0..m {
        let mut r = steps[i].d0;
        for j in 0..m {
            let (al, be) = alpha_beta(&meshes[j], &steps[j], state[j], a1);
            let cij = cap[i * m + j];
            r -= cij * be;
            a[i * m + j] = cij * (al - meshes[j].kappa) + if i == j { 1.0 } else { 0.0 };
        }
        rhs[i] = r;
    }
    super::crossing::gauss(m, a, rhs, delta)
}

fn consistent(meshes: &[MeshRt], steps: &[MeshStep], delta: &[f64], state: &[i8]) -> bool {
    (0..meshes.len()).all(|i| classify(delta[i] - steps[i].e, meshes[i].b) == state[i])
}

/// Coupled branch solve for several meshes (module doc); `cap` is C = GᵀA⁻¹G row-major.
/// Returns false when no consistent branch set exists (not expected: the root is unique).
pub(crate) fn solve_many(
    meshes: &[MeshRt],
    steps: &mut [MeshStep],
    cap: &[f64],
    a1: f64,
    sc: &mut MultiScratch,
) -> bool {
    let m = meshes.len();
    let MultiScratch {
        a,
        rhs,
        delta,
        dx,
        state,
        trial,
        cinv,
        ftrial,
        grad,
    } = sc;
    if super::fdf::any(meshes) {
        return super::fdf::solve_many(meshes, steps, cap, a1, a, rhs, dx, delta, ftrial, grad);
    }
    for i in 0..m {
        state[i] = steps[i].state;
    }
    let rounds = 4 * m + 8;
    let mut found = false;
    for _ in 0..rounds {
        if !linear_solve(meshes, steps, cap, state, a1, a, rhs, delta) {
            break;
        }
        if consistent(meshes, steps, delta, state) {
            found = true;
            break;
        }
        for i in 0..m {
            state[i] = classify(delta[i] - steps[i].e, meshes[i].b);
        }
    }
    if !found && m <= MAX_EXHAUSTIVE {
        for code in 0..3usize.pow(m as u32) {
            let mut c = code;
            for t in trial.iter_mut() {
                *t = (c % 3) as i8 - 1;
                c /= 3;
            }
            if linear_solve(meshes, steps, cap, trial, a1, a, rhs, delta)
                && consistent(meshes, steps, delta, trial)
            {
                state.copy_from_slice(trial);
                found = true;
                break;
            }
        }
    }
    if !found && cinv.len() == m * m {
        // Damped Newton on the convex potential (`convex`), from the previous step's root.
        for i in 0..m {
            delta[i] = steps[i].delta;
        }
        let work = super::convex::Work {
            a,
            rhs,
            dx,
            trial: ftrial,
            grad,
        };
        found = super::convex::solve(meshes, steps, cap, cinv, a1, state, delta, work);
    }
    if !found {
        return false;
    }
    // Meshes that changed branch take the discrete gradient (§E.4): Newton on the m×m system
    // from the trapezoidal root, the branches kept; the trapezoidal root if it fails.
    let crossing = (0..m).any(|i| state[i] != steps[i].prev.s);
    let dg = crossing && super::crossing::refine(meshes, steps, cap, state, a1, delta, a, rhs, dx);
    for i in 0..m {
        let f = (dg && state[i] != steps[i].prev.s)
            .then(|| super::crossing::fbar(&meshes[i], &steps[i], state[i], delta[i]));
        finish(&meshes[i], &mut steps[i], delta[i], state[i], a1, f);
    }
    true
}
