//! A mesh across the face (THEORY.md §D.6): the mesh spring of §D.1 cut into `n` slice springs
//! along the contact lines, each tied to both gears by the same rigid links at its own axial
//! position.
//!
//! Slice j (0-based) of a face of width b sits at ζ_j = (j + ½)·b/n − b/2 from the contact point
//! P of §D.1 (the face centre), i.e. at z_j = ζ_j + b/2 from the face end with the lower axial
//! coordinate (the LTCA's `slice_positions`). Moving P along the contact line ℓ (in the plane of
//! action, scaled to a unit z component) by ζ gives r_i → r_i + ζℓ, so
//!
//! ```text
//! g_j = g + ζ_j·h,   h = [0; ℓ × n; 0; −(ℓ × n)]      (δ_j = δ + ζ_j·τ, τ = hᵀq the mesh tilt)
//! ```
//!
//! τ (rad) is the rate at which the compression grows across the face: the relative rotation of
//! the gear bodies about the normal of the plane of action (divided by cos β_b), the quantity
//! whose product with b is the misalignment of `crate::solve::statics`.
//!
//! **Stiffness.** Each slice carries k_j(φ, T) = k(φ, T)/n: the mesh law distributed by the
//! contact-line length in each slice, which is uniform for a spur mesh at every phase and, for a
//! helical mesh, uniform on average over a mesh period (the phase-dependent wander of the
//! contact lines across the face is not modelled; THEORY.md §D.6). With no gaps the slices then
//! give the single spring's translational stiffness Σ k_j = k and the tilt stiffness
//! Σ k_j ζ_j² = k b²/12 · (1 − 1/n²).
//!
//! **Gaps.** Lead crowning C_β and the signed linear separation f (misalignment plus both helix
//! slope deviations) use the LTCA's convention (`crate::stiffness::modify`), along the normal:
//! the crowning C_β (2u − 1)² (u = z_j/b) is removed from both flanks, so it widens that slice's
//! dead zone, b_j = b + C_β(2u − 1)²; the linear part f·u (f ≥ 0) or |f|(1 − u) (f < 0) is a
//! rigid rotation of one flank against the other, so it shifts the dead zone (drive flanks open
//! by it, back flanks close by it): a constant displacement offset on top of the STE
//! excitation. Backlash, damping (c/n each) and the STE excitation are the mesh's own.

use super::setup::MeshPrep;
use super::DynamicsError;
use crate::fe::mesh::cross;
use crate::fe::MeshCoupling;
use crate::table::PhaseTable;

use super::laws::KLaw;

/// Largest slice count (–): the LTCA's face resolution (50 slices, `crate::stiffness::ste`'s
/// default for helical pairs), so a dynamic slice is never narrower than the slices that give
/// the static face-load distribution it is compared with.
pub const MAX_SLICES: usize = 50;

/// The face of one mesh cut into slices, with the lead gaps (m, along the normal).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaceSlices {
    /// Number of slice springs across the face (1–50; 1 is the single spring of §D.1).
    pub count: usize,
    /// Lead crowning C_β of both gears together (m), ≥ 0.
    #[serde(default)]
    pub crowning: f64,
    /// Signed linear flank separation across the face f (m): misalignment plus helix slope
    /// deviations, the LTCA's convention (module doc).
    #[serde(default)]
    pub misalignment: f64,
}

impl Default for FaceSlices {
    /// One slice, no gaps: today's single spring.
    fn default() -> Self {
        FaceSlices {
            count: 1,
            crowning: 0.0,
            misalignment: 0.0,
        }
    }
}

impl FaceSlices {
    /// `n` slices (–) without gaps.
    pub fn new(n: usize) -> Self {
        FaceSlices {
            count: n,
            ..FaceSlices::default()
        }
    }

    /// Refuse a count outside the allowed range or a negative/non-finite crowning or non-finite
    /// misalignment for mesh `mesh`. With the LTCA's split of the stiffness across the face
    /// (`share`, more than one slice) the range is 1 to the LTCA's slices: a slice spring never
    /// narrower than the LTCA's slices that give it its stiffness; otherwise 1–[`MAX_SLICES`].
    pub fn validate(
        &self,
        mesh: &str,
        share: Option<&crate::stiffness::FaceShare>,
    ) -> Result<(), DynamicsError> {
        match share.filter(|s| s.slices > 1) {
            Some(s) if !(1..=s.slices).contains(&self.count) => {
                return Err(DynamicsError::Slices {
                    mesh: mesh.to_string(),
                    message: format!(
                        "`slices` {} is outside the allowed range 1–{} (whole number; the LTCA of the mesh's stiffness has {} slices across the face, and a slice spring takes its stiffness from them)",
                        self.count, s.slices, s.slices
                    ),
                });
            }
            Some(_) => {}
            None if !(1..=MAX_SLICES).contains(&self.count) => {
                return Err(DynamicsError::MeshLaw {
                    mesh: mesh.to_string(),
                    what: "slices",
                    value: self.count as f64,
                    unit: "",
                    range: "1–50 (whole number; the LTCA's default face resolution)",
                });
            }
            None => {}
        }
        if !(self.crowning.is_finite() && self.crowning >= 0.0) {
            return Err(DynamicsError::MeshLaw {
                mesh: mesh.to_string(),
                what: "crowning",
                value: self.crowning,
                unit: "m",
                range: "≥ 0 m",
            });
        }
        if !self.misalignment.is_finite() {
            return Err(DynamicsError::MeshLaw {
                mesh: mesh.to_string(),
                what: "misalignment",
                value: self.misalignment,
                unit: "m",
                range: "finite",
            });
        }
        Ok(())
    }

    /// Axial offset ζ_j (m) of slice j from the face centre, for face width `b` (m).
    pub fn offset(&self, j: usize, b: f64) -> f64 {
        (j as f64 + 0.5) * b / self.count as f64 - 0.5 * b
    }

    /// Crowning gap C_β(2u − 1)² (m) of slice j (widens the dead zone).
    pub fn crowning_gap(&self, j: usize) -> f64 {
        let c = 2.0 * (j as f64 + 0.5) / self.count as f64 - 1.0;
        self.crowning * c * c
    }

    /// Linear separation (m) of slice j: f·u for f ≥ 0, |f|(1 − u) for f < 0 (shifts the dead zone).
    pub fn linear_gap(&self, j: usize) -> f64 {
        let u = (j as f64 + 0.5) / self.count as f64;
        if self.misalignment >= 0.0 {
            self.misalignment * u
        } else {
            -self.misalignment * (1.0 - u)
        }
    }
}

/// The tilt functional h = [0; ℓ × n; 0; −(ℓ × n)] of mesh `m` (rad per m of compression per
/// m across the face: δ_j = δ + ζ_j·hᵀq).
pub fn tilt_vector(m: &MeshCoupling) -> Vec<(usize, f64)> {
    let lxn = cross(m.geometry.contact_line, m.geometry.normal);
    let [n1, n2] = m.nodes;
    let mut h = Vec::with_capacity(6);
    for (k, v) in lxn.iter().enumerate() {
        h.push((6 * n1 + 3 + k, *v));
    }
    for (k, v) in lxn.iter().enumerate() {
        h.push((6 * n2 + 3 + k, -*v));
    }
    h
}

/// The discrete tilt stiffness Σ k_j ζ_j² = k b²/12 · (1 − 1/n²) (N·m/rad per (m/m)…, i.e.
/// N·m) of `n` uniform slices of total stiffness `k` (N/m) over a face of width `b` (m).
pub fn tilt_stiffness(k: f64, b: f64, n: usize) -> f64 {
    let n2 = (n * n) as f64;
    k * b * b / 12.0 * (1.0 - 1.0 / n2)
}

fn mapped_law(k: &KLaw, f: impl Fn(f64) -> f64) -> KLaw {
    match k {
        KLaw::Const(v) => KLaw::Const(f(*v)),
        KLaw::Row(r) => KLaw::Row(r.iter().map(|v| f(*v)).collect()),
        KLaw::Table(t) => KLaw::Table(PhaseTable {
            torques: t.torques.clone(),
            n: t.n,
            values: t.values.iter().map(|v| f(*v)).collect(),
        }),
        // The FDF is refused with slices > 1 (`super::fdf::check_slices`).
        KLaw::Fdf(_) => k.clone(),
    }
}

/// The tooth pairs' stiffness k_p = k/(1 − c_hub·k) (N/m) of a whole-mesh stiffness `k` (N/m)
/// whose compliance holds the hub twist `c_hub` (m/N) in series (THEORY.md §D.6): exact for a
/// secant law, 1/k = 1/k_p + c_hub at every phase and torque.
pub fn pair_stiffness(k: f64, c_hub: f64) -> f64 {
    k / (1.0 - c_hub * k)
}

/// The stiffness law of each of `n` slices of a mesh whose whole law (the tooth pairs', normal)
/// is `pairs`: with the LTCA's split `share` (more than one LTCA slice) slice j takes
/// k_j(φ, T) = k(φ, T)·w_j(φ, T), w_j the LTCA slices' shares in its width ([`FaceShare::coarsen`])
/// read at the law's own phases and torques (linear in phase, so Σ_j k_j = k at every phase to
/// roundoff); without it, k/n (THEORY.md §D.6). `torque` (N·m, pinion) reads the share of a law
/// at one torque.
pub(crate) fn slice_laws(
    pairs: &KLaw,
    n: usize,
    share: Option<&crate::stiffness::FaceShare>,
    torque: f64,
) -> Vec<KLaw> {
    let Some(s) = share.filter(|s| s.slices > 1 && n > 1) else {
        let share = 1.0 / n as f64;
        return vec![mapped_law(pairs, |v| v * share); n];
    };
    // Per slice, the share row over the LTCA positions at `t`, read at `m` phases.
    let rows_at = |t: f64, m: usize| -> Vec<Vec<f64>> {
        s.coarsen(&s.at_torque(t), n)
            .into_iter()
            .map(|w| {
                (0..m)
                    .map(|i| crate::table::periodic_lerp(&w, i as f64 / m as f64))
                    .collect()
            })
            .collect()
    };
    let times =
        |k: &[f64], w: &[f64]| -> Vec<f64> { k.iter().zip(w).map(|(a, b)| a * b).collect() };
    match pairs {
        KLaw::Const(k) => rows_at(torque, s.positions)
            .into_iter()
            .map(|w| KLaw::Row(w.iter().map(|v| k * v).collect()))
            .collect(),
        KLaw::Row(r) => rows_at(torque, r.len())
            .into_iter()
            .map(|w| KLaw::Row(times(r, &w)))
            .collect(),
        KLaw::Table(t) => {
            let mut values = vec![Vec::with_capacity(t.values.len()); n];
            for (r, &tq) in t.torques.iter().enumerate() {
                for (v, w) in values.iter_mut().zip(rows_at(tq, t.n)) {
                    v.extend(times(t.row(r), &w));
                }
            }
            values
                .into_iter()
                .map(|v| {
                    KLaw::Table(PhaseTable {
                        torques: t.torques.clone(),
                        n: t.n,
                        values: v,
                    })
                })
                .collect()
        }
        // The FDF is refused with slices > 1 (`super::fdf::check_slices`).
        KLaw::Fdf(_) => vec![pairs.clone(); n],
    }
}

/// The slice springs of mesh `m` (prepared as `whole`, System mesh index `parent`) for `faces`;
/// `torque` is the mesh's pinion torque at t = 0 (N·m), for the slices' mean stiffness; `share`
/// the LTCA's split of the stiffness across the face ([`slice_laws`]). With a hub twist
/// (`m.hub_compliance` > 0) and more than one slice the slices carry the tooth pairs' law
/// [`pair_stiffness`] and the first slice the twist, in series with all of them.
pub(crate) fn expand(
    m: &MeshCoupling,
    parent: usize,
    whole: MeshPrep,
    faces: &FaceSlices,
    torque: f64,
    share: Option<&crate::stiffness::FaceShare>,
) -> Result<Vec<MeshPrep>, DynamicsError> {
    let n = faces.count;
    if n == 1 {
        let mut one = whole;
        one.parent = parent;
        one.gap = faces.linear_gap(0);
        one.b += faces.crowning_gap(0);
        return Ok(vec![one]);
    }
    let h = tilt_vector(m);
    let share_c = 1.0 / n as f64;
    let c_hub = m.hub_compliance.max(0.0);
    let (_, k_max) = whole.k.range();
    if c_hub * k_max >= 1.0 {
        return Err(DynamicsError::Slices {
            mesh: whole.name.clone(),
            message: format!(
                "the mesh stiffness reaches {k_max:.4e} N/m (normal), not below the gear bodies' hub-twist stiffness 1/c_hub = {:.4e} N/m that is in series with it (THEORY.md §A.10, §D.6); the allowed range of the stiffness law is 0 < k < {:.4e} N/m",
                1.0 / c_hub,
                1.0 / c_hub
            ),
        });
    }
    let pairs = mapped_law(&whole.k, |v| pair_stiffness(v, c_hub));
    let laws = slice_laws(&pairs, n, share, torque);
    Ok(laws
        .into_iter()
        .enumerate()
        .map(|(j, k)| {
            let zeta = faces.offset(j, m.face_width);
            let g = whole
                .g
                .iter()
                .map(|&(i, v)| {
                    let t = h.iter().find(|e| e.0 == i).map_or(0.0, |e| e.1);
                    (i, v + zeta * t)
                })
                .collect();
            MeshPrep {
                name: format!("{} slice {}", whole.name, j + 1),
                k_mean: k.mean_at(torque),
                k,
                b: whole.b + faces.crowning_gap(j),
                c: whole.c * share_c,
                g,
                gap: faces.linear_gap(j),
                zeta,
                parent,
                twist: if j == 0 { c_hub } else { 0.0 },
                ..whole.clone()
            }
        })
        .collect())
}

/// The contiguous range of prepared meshes (slices) of each System mesh, in order.
pub(crate) fn groups(meshes: &[MeshPrep]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (i, m) in meshes.iter().enumerate() {
        match out.last_mut() {
            Some(last) if meshes[last.0].parent == m.parent => last.1 += 1,
            _ => out.push((i, 1)),
        }
    }
    out
}

/// The static face-load distribution of one mesh across its slices.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FaceLoad {
    /// Mesh name.
    pub mesh: String,
    /// Slice centres from the low-z face end (m).
    pub positions: Vec<f64>,
    /// Normal load of each slice (N).
    pub loads: Vec<f64>,
    /// Load centroid from the low-z face end (m).
    pub centroid: f64,
    /// Mesh moment Σ f_j ζ_j about the face centre (N·m).
    pub moment: f64,
    /// Mesh tilt τ = hᵀu (rad; compression growth per m across the face, m/m).
    pub tilt: f64,
    /// Deflection at the face centre δ = gᵀu (m), the hub twist included.
    pub deflection: f64,
    /// Slices in contact (–).
    pub in_contact: usize,
}

/// Centroid (m from the low-z end), moment about the face centre (N·m) and total (N) of the
/// slice loads `f` at offsets `zeta` (m) on a face of width `b` (m).
pub fn centroid(f: &[f64], zeta: &[f64], b: f64) -> (f64, f64, f64) {
    let total: f64 = f.iter().sum();
    let moment: f64 = f.iter().zip(zeta).map(|(a, z)| a * z).sum();
    let c = if total != 0.0 {
        moment / total + 0.5 * b
    } else {
        0.5 * b
    };
    (c, moment, total)
}

/// The static solution with sliced meshes (THEORY.md §D.6): each slice at its mean stiffness in
/// drive contact when δ_j − g_j > b_j, free otherwise, found by active-set iteration on the
/// linear statics (every iterate solves K0 + Σ_active k̄_j g_j g_jᵀ exactly). The load is the
/// System's own force vector scaled by `scale` (–). Returns one [`FaceLoad`] per System mesh.
pub fn face_statics(
    sys: &crate::fe::System,
    params: &super::DynamicsParams,
    scale: f64,
) -> Result<Vec<FaceLoad>, DynamicsError> {
    let prep = super::setup::prepare(sys, params)?;
    let tw = twist_groups(&prep.meshes);
    let mut active = vec![true; prep.meshes.len()];
    let force: Vec<f64> = sys.force.iter().map(|f| f * scale).collect();
    for _ in 0..4 * prep.meshes.len() + 8 {
        let mut s2 = sys.clone();
        s2.meshes = super::setup::expanded_couplings(sys, &prep.meshes);
        let mut f = force.clone();
        let mut springs = Vec::with_capacity(prep.meshes.len());
        for ((c, p), a) in s2.meshes.iter_mut().zip(&prep.meshes).zip(&active) {
            let k = if *a { p.k_mean } else { 0.0 };
            c.mesh_stiffness = k;
            let o = p.b + p.gap + p.e0;
            for &(i, v) in &p.g {
                f[i] += k * o * v;
            }
            springs.push((k, p.g.as_slice(), o));
        }
        let (u, twist) = twisted_statics(&springs, &tw, &f, |rhs| {
            Ok(crate::solve::statics::statics_with_force(&s2, rhs)?.displacement)
        })?;
        // The pair compression of each slice: its deflection less its mesh's hub twist.
        let d: Vec<f64> = prep
            .meshes
            .iter()
            .zip(&twist)
            .map(|(p, t)| super::space::apply(&p.g, &u) - t)
            .collect();
        let next: Vec<bool> = prep
            .meshes
            .iter()
            .zip(&d)
            .map(|(p, d)| d - p.gap - p.e0 > p.b)
            .collect();
        if next == active {
            return Ok(super::slices::collect_faces(sys, &prep.meshes, &d, &u));
        }
        if next.iter().all(|a| !a) {
            return Err(DynamicsError::Numeric(
                "face statics: no slice is in contact (the load or the gaps open every slice)"
                    .into(),
            ));
        }
        active = next;
    }
    Err(DynamicsError::Numeric(
        "face statics: the contact set of the slices did not settle".into(),
    ))
}

fn collect_faces(
    sys: &crate::fe::System,
    meshes: &[MeshPrep],
    d: &[f64],
    u: &[f64],
) -> Vec<FaceLoad> {
    groups(meshes)
        .into_iter()
        .map(|(start, len)| {
            let m = &sys.meshes[meshes[start].parent];
            let b = m.face_width;
            let slice = start..start + len;
            let loads: Vec<f64> = slice
                .clone()
                .map(|i| {
                    let p = &meshes[i];
                    (p.k_mean * (d[i] - p.gap - p.e0 - p.b)).max(0.0)
                })
                .collect();
            let zeta: Vec<f64> = slice.clone().map(|i| meshes[i].zeta).collect();
            let (c, moment, _) = centroid(&loads, &zeta, b);
            FaceLoad {
                mesh: m.name.clone(),
                positions: zeta.iter().map(|z| z + 0.5 * b).collect(),
                in_contact: loads.iter().filter(|f| **f > 0.0).count(),
                loads,
                centroid: c,
                moment,
                tilt: super::space::apply(&tilt_vector(m), u),
                deflection: super::space::apply(&m.g, u),
            }
        })
        .collect()
}

/// The structured per-step solve of a run whose only mesh is cut into slices (THEORY.md
/// §D.6): every slice vector is g + ζ_j h, so the slice compliance is C = V S Vᵀ with
/// V = [1, ζ] (m×2) and S the 2×2 compliance of (g, h). The predictor deflections need six
/// functionals instead of 3m, the branch solve's linear system (I + C D) δ = d0 − Cβ is solved
/// by Woodbury in O(m), and the update is two vectors: u = y − A⁻¹g Σf̃_j − A⁻¹h Σζ_j f̃_j.
/// With a hub twist c in series the twist t = w(aᵀδ + B) (a_j the elastic slopes, B = Σ b_el,j,
/// w = c/(1 + cΣa)) is eliminated on the branch set: D → D − w a aᵀ and β → β − wB a, still
/// rank 2 + diagonal, so the same O(m) solve (THEORY.md §D.6). Exact, as the m×m solve; a step
/// where a slice changes branch, or whose active set does not settle, is handed to the general
/// solve ([`TwistedBranch`] when there is a twist, `laws::solve_many` otherwise).
#[derive(Clone, Debug)]
pub(crate) struct FaceSolve {
    g: Vec<(usize, f64)>,
    h: Vec<(usize, f64)>,
    /// A⁻¹g and A⁻¹h in the integration space.
    pub wg: Vec<f64>,
    pub wh: Vec<f64>,
    s: [f64; 3],
    zeta: Vec<f64>,
    state: Vec<i8>,
    r: Vec<f64>,
    delta: Vec<f64>,
    /// Hub-twist compliance in series with the slices (m/N; 0 without one).
    twist: f64,
}

impl FaceSolve {
    /// For a plan with one System mesh cut into more than one slice; `None` otherwise.
    pub(crate) fn new(
        sys: &crate::fe::System,
        groups: &[(usize, usize)],
        space: &super::space::Space,
        meshes: &[super::laws::MeshRt],
    ) -> Option<FaceSolve> {
        if groups.len() != 1 || groups[0].1 < 2 {
            return None;
        }
        let m = &sys.meshes[0];
        let g = space.functional(&m.g);
        let h = space.functional(&tilt_vector(m));
        let mut scr = vec![0.0; space.scratch_len()];
        let solve = |f: &[(usize, f64)], scr: &mut [f64]| {
            let mut w = vec![0.0; space.n];
            for &(i, v) in f {
                w[i] += v;
            }
            space.solve(&mut w, scr);
            w
        };
        let wg = solve(&g, &mut scr);
        let wh = solve(&h, &mut scr);
        let s = [
            super::space::apply(&g, &wg),
            0.5 * (super::space::apply(&g, &wh) + super::space::apply(&h, &wg)),
            super::space::apply(&h, &wh),
        ];
        let n = meshes.len();
        Some(FaceSolve {
            g,
            h,
            wg,
            wh,
            s,
            zeta: meshes.iter().map(|x| x.zeta).collect(),
            state: vec![1; n],
            r: vec![0.0; n],
            delta: vec![0.0; n],
            twist: meshes[0].twist,
        })
    }

    /// The predictor deflection, rate and d0 of every slice from (x̃, ṽ, y).
    #[inline]
    pub(crate) fn predict(
        &self,
        steps: &mut [super::laws::MeshStep],
        xt: &[f64],
        vt: &[f64],
        y: &[f64],
    ) {
        use super::space::apply;
        let (xg, vg, yg) = (apply(&self.g, xt), apply(&self.g, vt), apply(&self.g, y));
        let (xh, vh, yh) = (apply(&self.h, xt), apply(&self.h, vt), apply(&self.h, y));
        for (st, z) in steps.iter_mut().zip(&self.zeta) {
            st.dt = xg + z * xh;
            st.vt = vg + z * vh;
            st.d0 = st.dt + yg + z * yh;
        }
    }

    /// The branch solve of the slices (type doc); false when the step must take the general
    /// solve (a branch change, an unsettled active set or a singular 2×2 system).
    #[inline]
    pub(crate) fn solve(
        &mut self,
        meshes: &[super::laws::MeshRt],
        steps: &mut [super::laws::MeshStep],
        a1: f64,
    ) -> bool {
        use super::laws::{alpha_beta, classify};
        let n = meshes.len();
        let [s0, s1, s2] = self.s;
        for (st, s) in self.state.iter_mut().zip(steps.iter()) {
            *st = s.state;
        }
        let c = self.twist;
        let mut found = false;
        let mut tw = 0.0;
        for _ in 0..8 {
            // Vᵀβ, Vᵀ D V and, for the hub twist, Vᵀa (a_j the elastic slopes), B = Σ b_el,j and
            // w = c/(1 + cΣa): the twist t = w(aᵀδ + B) turns D into M = D − w a aᵀ and β into
            // β − w B a (THEORY.md §D.6).
            let (mut b0, mut b1) = (0.0, 0.0);
            let (mut d00, mut d01, mut d11) = (0.0, 0.0, 0.0);
            let (mut a0, mut a1v, mut bel) = (0.0, 0.0, 0.0);
            for j in 0..n {
                let st = self.state[j];
                let (al, be) = alpha_beta(&meshes[j], &steps[j], st, a1);
                let z = self.zeta[j];
                let d = al - meshes[j].kappa;
                b0 += be;
                b1 += z * be;
                d00 += d;
                d01 += d * z;
                d11 += d * z * z;
                if c > 0.0 && st != 0 {
                    let k = steps[j].k;
                    a0 += k;
                    a1v += z * k;
                    bel -= k * (steps[j].e + f64::from(st) * meshes[j].b);
                }
            }
            let w = if c > 0.0 { c / (1.0 + c * a0) } else { 0.0 };
            let (b0, b1) = (b0 - w * bel * a0, b1 - w * bel * a1v);
            let (d00, d01, d11) = (d00 - w * a0 * a0, d01 - w * a0 * a1v, d11 - w * a1v * a1v);
            // r = d0 − V S Vᵀβ', and Vᵀ M r.
            let (p0, p1) = (s0 * b0 + s1 * b1, s1 * b0 + s2 * b1);
            let (mut q0, mut q1, mut ar) = (0.0, 0.0, 0.0);
            for j in 0..n {
                let z = self.zeta[j];
                let r = steps[j].d0 - p0 - z * p1;
                let st = self.state[j];
                let (al, _) = alpha_beta(&meshes[j], &steps[j], st, a1);
                let d = al - meshes[j].kappa;
                self.r[j] = r;
                q0 += d * r;
                q1 += d * z * r;
                if c > 0.0 && st != 0 {
                    ar += steps[j].k * r;
                }
            }
            let (q0, q1) = (q0 - w * a0 * ar, q1 - w * a1v * ar);
            // (I + VᵀMV S) c = VᵀM r; δ = r − V S c.
            let m00 = 1.0 + d00 * s0 + d01 * s1;
            let m01 = d00 * s1 + d01 * s2;
            let m10 = d01 * s0 + d11 * s1;
            let m11 = 1.0 + d01 * s1 + d11 * s2;
            let det = m00 * m11 - m01 * m10;
            if det.abs() < 1e-300 || !det.is_finite() {
                return false;
            }
            let c0 = (q0 * m11 - m01 * q1) / det;
            let c1 = (m00 * q1 - m10 * q0) / det;
            let (t0, t1) = (s0 * c0 + s1 * c1, s1 * c0 + s2 * c1);
            let mut ad = 0.0;
            let rows = self.delta.iter_mut().zip(&self.r).zip(&self.zeta);
            for (((dj, r), z), (st, s)) in rows.zip(self.state.iter().zip(steps.iter())) {
                *dj = r - t0 - z * t1;
                if c > 0.0 && *st != 0 {
                    ad += s.k * *dj;
                }
            }
            tw = w * (ad + bel);
            let mut consistent = true;
            for j in 0..n {
                let cl = classify(self.delta[j] - steps[j].e - tw, meshes[j].b);
                if cl != self.state[j] {
                    consistent = false;
                    self.state[j] = cl;
                }
            }
            if consistent {
                found = true;
                break;
            }
        }
        if !found {
            return false;
        }
        if (0..n).any(|j| self.state[j] != steps[j].prev.s) {
            // A contact change: the general solve takes the step from this branch set (the
            // root is unique, so the seed only saves its rounds).
            for (s, st) in steps.iter_mut().zip(&self.state) {
                s.state = *st;
            }
            return false;
        }
        for j in 0..n {
            steps[j].e += tw;
            steps[j].twist = if c > 0.0 { tw } else { 0.0 };
            super::laws::finish(
                &meshes[j],
                &mut steps[j],
                self.delta[j],
                self.state[j],
                a1,
                None,
            );
        }
        true
    }

    /// Σ f̃_j and Σ ζ_j f̃_j of the solved slices (N, N·m): the coefficients of A⁻¹g and A⁻¹h in
    /// the update.
    #[inline]
    pub(crate) fn resultants(&self, steps: &[super::laws::MeshStep]) -> (f64, f64) {
        let (mut f, mut m) = (0.0, 0.0);
        for (st, z) in steps.iter().zip(&self.zeta) {
            f += st.corr;
            m += z * st.corr;
        }
        (f, m)
    }
}

/// The sliced meshes whose slices share a hub twist (THEORY.md §D.6): (first spring, slice
/// count, c_hub in m/N along the normal) of each.
pub(crate) fn twist_groups(meshes: &[MeshPrep]) -> Vec<(usize, usize, f64)> {
    groups(meshes)
        .into_iter()
        .filter(|&(start, len)| len > 1 && meshes[start].twist > 0.0)
        .map(|(start, len)| (start, len, meshes[start].twist))
        .collect()
}

/// One spring of [`twisted_statics`]: stiffness k_j (N/m), vector g_j, offset o_j (m).
pub(crate) type StaticSpring<'a> = (f64, &'a [(usize, f64)], f64);

/// A linear statics with the hub twists in series with the slices (THEORY.md §D.6). Spring j
/// carries k_j (N/m; 0 when out of contact) along g_j with the offset o_j (m; its force k_j·o_j·g_j
/// is already in `f`); the slices of twisted group G feel the common twist t_G:
/// u = S(f + Σ_G t_G d_G) with d_G = Σ_{j∈G} k_j g_j, and t_G = c_G Σ_{j∈G} k_j (g_jᵀu − t_G − o_j).
/// Linear in t, so one solve per group and a small dense system. `solve` is u = S·rhs. Returns
/// u and the twist (m) of each spring's group (0 outside them).
pub(crate) fn twisted_statics(
    springs: &[StaticSpring],
    tw: &[(usize, usize, f64)],
    f: &[f64],
    mut solve: impl FnMut(&[f64]) -> Result<Vec<f64>, DynamicsError>,
) -> Result<(Vec<f64>, Vec<f64>), DynamicsError> {
    let mut u = solve(f)?;
    let mut twist = vec![0.0; springs.len()];
    if tw.is_empty() {
        return Ok((u, twist));
    }
    let ng = tw.len();
    let gdot = |start: usize, len: usize, x: &[f64]| -> f64 {
        springs[start..start + len]
            .iter()
            .map(|(k, g, _)| k * super::space::apply(g, x))
            .sum()
    };
    let mut unit = Vec::with_capacity(ng);
    for &(start, len, _) in tw {
        let mut d = vec![0.0; f.len()];
        for (k, g, _) in &springs[start..start + len] {
            for &(i, v) in *g {
                d[i] += k * v;
            }
        }
        unit.push(solve(&d)?);
    }
    let mut a = vec![0.0; ng * ng];
    let mut rhs = vec![0.0; ng];
    for (gi, &(start, len, c)) in tw.iter().enumerate() {
        let kg: f64 = springs[start..start + len].iter().map(|s| s.0).sum();
        let ko: f64 = springs[start..start + len].iter().map(|s| s.0 * s.2).sum();
        for (hi, uh) in unit.iter().enumerate() {
            a[gi * ng + hi] = -c * gdot(start, len, uh) + if gi == hi { 1.0 + c * kg } else { 0.0 };
        }
        rhs[gi] = c * (gdot(start, len, &u) - ko);
    }
    let mut t = vec![0.0; ng];
    if !super::crossing::gauss(ng, &mut a, &mut rhs, &mut t) {
        return Err(DynamicsError::Numeric(
            "the hub twists of the sliced meshes gave a singular static system".into(),
        ));
    }
    for ((&(start, len, _), tg), ug) in tw.iter().zip(&t).zip(&unit) {
        for (x, y) in u.iter_mut().zip(ug) {
            *x += tg * y;
        }
        twist[start..start + len].iter_mut().for_each(|v| *v = *tg);
    }
    Ok((u, twist))
}

/// The root of a continuous, increasing g with slope ≥ 1 (the twist equation
/// g(t) = t − c·F(t), F non-increasing; THEORY.md §D.6) from `t0`: t1 = t0 − g(t0) brackets the
/// root with t0, then Illinois regula falsi, exact in one step where g is affine. `None` when
/// `g` fails or 80 rounds do not reach |g| ≤ `tol`.
pub(crate) fn increasing_root(
    t0: f64,
    tol: f64,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> Option<f64> {
    let g0 = g(t0)?;
    if g0.abs() <= tol {
        return Some(t0);
    }
    let t1 = t0 - g0;
    let g1 = g(t1)?;
    if g1.abs() <= tol {
        return Some(t1);
    }
    let (mut a, mut ga, mut b, mut gb) = (t0, g0, t1, g1);
    for _ in 0..80 {
        let mut t = b - gb * (b - a) / (gb - ga);
        let (lo, hi) = (a.min(b), a.max(b));
        if !(t.is_finite() && t > lo && t < hi) || (ga > 0.0) == (gb > 0.0) {
            t = 0.5 * (a + b);
        }
        let gt = g(t)?;
        if gt.abs() <= tol {
            return Some(t);
        }
        if (gt > 0.0) == (gb > 0.0) {
            ga *= 0.5;
        } else {
            (a, ga) = (b, gb);
        }
        (b, gb) = (t, gt);
    }
    None
}

/// The per-step solve of the hub twists in series with sliced meshes (THEORY.md §D.6) around a
/// branch solve: the twist t_G of mesh G is an elastic offset common to its slices (added to
/// each slice's e, not to the excitation its damper sees), with t_G = c_G·Σ_{j∈G} f_el,j. For a
/// given t the step is the branch solve of the slices (exact); t − c·F(t) is increasing with
/// slope ≥ 1 (F is the derivative of a convex function of t), and affine while no slice changes
/// branch, so [`increasing_root`] takes three branch solves in a step without a contact change.
/// The step's state is restored before each try; several twisted meshes are solved in turn
/// until all hold.
#[derive(Clone, Debug)]
pub(crate) struct TwistSolve {
    groups: Vec<(usize, usize, f64)>,
    snap: Vec<super::laws::MeshStep>,
    base: Vec<f64>,
    t: Vec<f64>,
}

impl TwistSolve {
    /// For the `groups` of a run's springs `meshes`; `None` when no sliced mesh has a twist.
    pub(crate) fn new(
        meshes: &[super::laws::MeshRt],
        groups: &[(usize, usize)],
    ) -> Option<TwistSolve> {
        let tw: Vec<(usize, usize, f64)> = groups
            .iter()
            .filter(|&&(start, len)| len > 1 && meshes[start].twist > 0.0)
            .map(|&(start, len)| (start, len, meshes[start].twist))
            .collect();
        (!tw.is_empty()).then(|| TwistSolve {
            t: vec![0.0; tw.len()],
            groups: tw,
            snap: vec![super::laws::MeshStep::default(); meshes.len()],
            base: vec![0.0; meshes.len()],
        })
    }

    /// Solve the step `steps` (predictor values and offsets without the twist set) with
    /// `inner`, the branch solve for given offsets; false when `inner` fails or the twist does
    /// not settle. On success each slice of a twisted mesh holds its twist in `twist` and `e`.
    pub(crate) fn solve(
        &mut self,
        steps: &mut [super::laws::MeshStep],
        mut inner: impl FnMut(&mut [super::laws::MeshStep]) -> bool,
    ) -> bool {
        let TwistSolve {
            groups,
            snap,
            base,
            t,
        } = self;
        #[cfg(test)]
        count_twist_step(0);
        snap.copy_from_slice(steps);
        for (b, s) in base.iter_mut().zip(steps.iter()) {
            *b = s.e;
        }
        for (tg, &(start, _, _)) in t.iter_mut().zip(groups.iter()) {
            *tg = steps[start].twist;
        }
        let ng = groups.len();
        let sweeps = if ng == 1 { 1 } else { 40 };
        let force = |steps: &[super::laws::MeshStep], start: usize, len: usize| -> f64 {
            steps[start..start + len].iter().map(|s| s.elastic).sum()
        };
        let tols: Vec<f64> = groups
            .iter()
            .zip(t.iter())
            .map(|(&(start, len, c), tg)| {
                let f: f64 = snap[start..start + len]
                    .iter()
                    .map(|s| s.elastic.abs())
                    .sum();
                1e-12 * (tg.abs() + c * f) + 1e-20
            })
            .collect();
        for _ in 0..sweeps {
            for gi in 0..ng {
                let (start, len, c) = groups[gi];
                let root = increasing_root(t[gi], tols[gi], |tv| {
                    t[gi] = tv;
                    steps.copy_from_slice(snap);
                    for (&(s0, l0, _), th) in groups.iter().zip(t.iter()) {
                        for i in s0..s0 + l0 {
                            steps[i].e = base[i] + th;
                        }
                    }
                    inner(steps).then(|| tv - c * force(steps, start, len))
                });
                match root {
                    Some(r) => t[gi] = r,
                    None => return false,
                }
            }
            let held =
                groups
                    .iter()
                    .zip(t.iter())
                    .zip(&tols)
                    .all(|((&(start, len, c), tg), tol)| {
                        (tg - c * force(steps, start, len)).abs() <= *tol
                    });
            if held {
                for (&(start, len, _), tg) in groups.iter().zip(t.iter()) {
                    steps[start..start + len]
                        .iter_mut()
                        .for_each(|s| s.twist = *tg);
                }
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
thread_local! {
    /// Test switch: runs on this thread take the nested root search of [`TwistSolve`] for
    /// every step the structured solve hands on (the solve before [`TwistedBranch`]), to
    /// compare the two.
    pub(crate) static NESTED_TWIST: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Test counter: steps this thread solved by [`TwistSolve`] and by [`TwistedBranch`].
    pub(crate) static TWIST_STEPS: std::cell::Cell<[usize; 2]> = const { std::cell::Cell::new([0; 2]) };
}

#[cfg(test)]
fn count_twist_step(which: usize) {
    TWIST_STEPS.with(|c| {
        let mut v = c.get();
        v[which] += 1;
        c.set(v);
    });
}

/// The m slice rows of a [`TwistedBranch`] system (row i: the step equation of slice i, its
/// residual `r0(i)` less Σ_j c_ij·b_j, the slopes d_j on the diagonal block and −c_ij·k_j in the
/// column of slice j's twist), shared by the linear solve and the Newton refinement; `dims` is
/// (m, the row length m + twists, the m×m compliance).
fn slice_rows(
    (a, rhs): (&mut [f64], &mut [f64]),
    (m, nn, cap): (usize, usize, &[f64]),
    r0: impl Fn(usize) -> f64,
    (b, d, k): (&[f64], &[f64], &[f64]),
    of: &[usize],
) {
    for i in 0..m {
        let row = &mut a[i * nn..(i + 1) * nn];
        row[m..].iter_mut().for_each(|v| *v = 0.0);
        let mut r = r0(i);
        for j in 0..m {
            let cij = cap[i * m + j];
            r -= cij * b[j];
            row[j] = cij * d[j] + if i == j { 1.0 } else { 0.0 };
            if of[j] != usize::MAX {
                row[m + of[j]] -= cij * k[j];
            }
        }
        rhs[i] = r;
    }
}

/// The exact branch solve of a step's springs with the hub twists of the sliced meshes as
/// extra unknowns (THEORY.md §D.6, "The hub twist in the step"): with the branch set fixed the
/// slices' laws are affine in (δ, t) and the twist equation t_G = c_G·Σ_{j∈G} k_j(δ_j − e_j −
/// t_G − s_j b) is linear, so the (m + n_G)-square system
///
/// ```text
/// δ + C (diag(α − κ) δ + β − K t) = d0,    (1 + c_G Σ_G k_j) t_G − c_G Σ_G k_j δ_j = c_G Σ_G b_el,j
/// ```
///
/// (K_jG = k_j for the active slices of mesh G; b_el,j = −k_j(e_j + s_j b)) is the branch solve
/// of §E.1 with the twist's row and column, the Sherman–Morrison term c_G·11ᵀ of the slice
/// compliance kept as one unknown. It is the stationarity condition of the potential Ψ(δ, t) of
/// §D.6, jointly strictly convex, so the active-set rounds find its unique root as before. A
/// step where a slice changes branch takes the discrete gradient of §E.4 on the same
/// unknowns: Newton on the (m + n_G) system from the trapezoidal root, branches kept, as
/// `crossing::refine` does without the twist. One solve per step, no search over t: the nested
/// root search of [`TwistSolve`] is left as the fallback for a step whose rounds do not settle
/// (it has the enumeration and the convex Newton behind it) and for runs with an FDF law.
#[derive(Clone, Debug)]
pub(crate) struct TwistedBranch {
    groups: Vec<(usize, usize, f64)>,
    /// Index into `groups` of each spring's mesh (`usize::MAX` outside the twisted meshes).
    of: Vec<usize>,
    a: Vec<f64>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    dx: Vec<f64>,
    state: Vec<i8>,
    /// Per spring: α − κ (or df̃/dδ), β (or f̃), the elastic slope k·|s|, and −∂f̃/∂t.
    d: Vec<f64>,
    b: Vec<f64>,
    k: Vec<f64>,
    kt: Vec<f64>,
}

impl TwistedBranch {
    /// For the run's springs `meshes` in their `groups`; `None` when no sliced mesh has a twist
    /// or a mesh has the FDF law (its own solve, `super::fdf`).
    pub(crate) fn new(
        meshes: &[super::laws::MeshRt],
        groups: &[(usize, usize)],
    ) -> Option<TwistedBranch> {
        #[cfg(test)]
        if NESTED_TWIST.with(|c| c.get()) {
            return None;
        }
        if super::fdf::any(meshes) {
            return None;
        }
        let tw: Vec<(usize, usize, f64)> = groups
            .iter()
            .filter(|&&(start, len)| len > 1 && meshes[start].twist > 0.0)
            .map(|&(start, len)| (start, len, meshes[start].twist))
            .collect();
        if tw.is_empty() {
            return None;
        }
        let m = meshes.len();
        let nn = m + tw.len();
        let mut of = vec![usize::MAX; m];
        for (gi, &(start, len, _)) in tw.iter().enumerate() {
            of[start..start + len].iter_mut().for_each(|g| *g = gi);
        }
        Some(TwistedBranch {
            groups: tw,
            of,
            a: vec![0.0; nn * nn],
            rhs: vec![0.0; nn],
            x: vec![0.0; nn],
            dx: vec![0.0; nn],
            state: vec![1; m],
            d: vec![0.0; m],
            b: vec![0.0; m],
            k: vec![0.0; m],
            kt: vec![0.0; m],
        })
    }

    /// The twist (m) of spring `j` in the unknowns `x`.
    #[inline(always)]
    fn twist_of(of: &[usize], x: &[f64], m: usize, j: usize) -> f64 {
        match of[j] {
            usize::MAX => 0.0,
            g => x[m + g],
        }
    }

    /// The linear solve of the branch set `self.state` (type doc) into `self.x`.
    fn linear(
        &mut self,
        meshes: &[super::laws::MeshRt],
        steps: &[super::laws::MeshStep],
        cap: &[f64],
        a1: f64,
    ) -> bool {
        let m = meshes.len();
        let nn = m + self.groups.len();
        for j in 0..m {
            let st = self.state[j];
            let (al, be) = super::laws::alpha_beta(&meshes[j], &steps[j], st, a1);
            self.d[j] = al - meshes[j].kappa;
            self.b[j] = be;
            self.k[j] = if st != 0 { steps[j].k } else { 0.0 };
        }
        slice_rows(
            (&mut self.a, &mut self.rhs),
            (m, nn, cap),
            |i| steps[i].d0,
            (&self.b, &self.d, &self.k),
            &self.of,
        );
        for (gi, &(start, len, c)) in self.groups.iter().enumerate() {
            let row = &mut self.a[(m + gi) * nn..(m + gi + 1) * nn];
            row.iter_mut().for_each(|v| *v = 0.0);
            let (mut ks, mut bel) = (0.0, 0.0);
            for j in start..start + len {
                let kj = self.k[j];
                row[j] = -c * kj;
                ks += kj;
                bel -= kj * (steps[j].e + f64::from(self.state[j]) * meshes[j].b);
            }
            row[m + gi] = 1.0 + c * ks;
            self.rhs[m + gi] = c * bel;
        }
        super::crossing::gauss(nn, &mut self.a, &mut self.rhs, &mut self.x)
    }

    /// Newton on the discrete-gradient system of a step with contact changes (type doc) from
    /// the trapezoidal root in `self.x`, the branches `self.state` kept; false when a Newton
    /// matrix is singular.
    fn refine(
        &mut self,
        meshes: &[super::laws::MeshRt],
        steps: &[super::laws::MeshStep],
        cap: &[f64],
        a1: f64,
    ) -> bool {
        let m = meshes.len();
        let nn = m + self.groups.len();
        // The stopping rule of `crossing::refine` (quadratic convergence: 3–5 rounds).
        let scale = steps.iter().map(|s| s.d0.abs()).fold(0.0, f64::max)
            + meshes.iter().map(|m| m.b).fold(0.0, f64::max);
        for _ in 0..30 {
            for j in 0..m {
                let t = Self::twist_of(&self.of, &self.x, m, j);
                let (f, df) = super::crossing::law_at(
                    &meshes[j],
                    &steps[j],
                    self.state[j],
                    self.x[j],
                    steps[j].e + t,
                    a1,
                );
                self.b[j] = f;
                self.d[j] = df;
                self.kt[j] = df - (meshes[j].c * a1 - meshes[j].kappa);
            }
            let x = &self.x;
            slice_rows(
                (&mut self.a, &mut self.rhs),
                (m, nn, cap),
                |i| steps[i].d0 - x[i],
                (&self.b, &self.d, &self.kt),
                &self.of,
            );
            for (gi, &(start, len, c)) in self.groups.iter().enumerate() {
                let row = &mut self.a[(m + gi) * nn..(m + gi + 1) * nn];
                row.iter_mut().for_each(|v| *v = 0.0);
                let t = self.x[m + gi];
                let (mut ks, mut fel) = (0.0, 0.0);
                for j in start..start + len {
                    let kj = self.k[j];
                    row[j] = -c * kj;
                    ks += kj;
                    let s = f64::from(self.state[j]);
                    fel += kj * (self.x[j] - steps[j].e - t - s * meshes[j].b);
                }
                row[m + gi] = 1.0 + c * ks;
                self.rhs[m + gi] = c * fel - t;
            }
            if !super::crossing::gauss(nn, &mut self.a, &mut self.rhs, &mut self.dx) {
                return false;
            }
            let mut step = 0.0f64;
            for (x, d) in self.x.iter_mut().zip(&self.dx) {
                *x += d;
                step = step.max(d.abs());
            }
            if step <= 1e-15 * scale {
                break;
            }
        }
        true
    }

    /// Solve the step `steps` (predictor values, offsets e without the twist; `state` the
    /// starting branch set) with the mesh compliance `cap` (m×m); false, with `steps`
    /// untouched, when the active-set rounds do not settle or a matrix is singular (the caller
    /// then takes [`TwistSolve`]). On success each slice of a twisted mesh holds its twist in
    /// `twist` and `e`.
    pub(crate) fn solve(
        &mut self,
        meshes: &[super::laws::MeshRt],
        steps: &mut [super::laws::MeshStep],
        cap: &[f64],
        a1: f64,
    ) -> bool {
        use super::laws::classify;
        let m = meshes.len();
        for (st, s) in self.state.iter_mut().zip(steps.iter()) {
            *st = s.state;
        }
        let mut found = false;
        for _ in 0..4 * m + 8 {
            if !self.linear(meshes, steps, cap, a1) {
                return false;
            }
            let mut consistent = true;
            for j in 0..m {
                let t = Self::twist_of(&self.of, &self.x, m, j);
                let cl = classify(self.x[j] - steps[j].e - t, meshes[j].b);
                if cl != self.state[j] {
                    consistent = false;
                    self.state[j] = cl;
                }
            }
            if consistent {
                found = true;
                break;
            }
        }
        if !found {
            return false;
        }
        let crossing = (0..m).any(|j| self.state[j] != steps[j].prev.s);
        if crossing && !self.refine(meshes, steps, cap, a1) {
            return false;
        }
        #[cfg(test)]
        count_twist_step(1);
        for j in 0..m {
            if self.of[j] != usize::MAX {
                let t = self.x[m + self.of[j]];
                steps[j].e += t;
                steps[j].twist = t;
            }
            let (d, s) = (self.x[j], self.state[j]);
            let f = (crossing && s != steps[j].prev.s)
                .then(|| super::crossing::fbar(&meshes[j], &steps[j], s, d));
            super::laws::finish(&meshes[j], &mut steps[j], d, s, a1, f);
        }
        true
    }
}
