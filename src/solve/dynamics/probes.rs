//! Probes: the only quantities a 3D run stores (DESIGN.md §6: memory O(steps × probes)).
//!
//! * **Mesh** quantities by mesh name: total force (elastic + damping, N, along the normal),
//!   elastic force k·h(δ − e) (N), deflection δ = gᵀq (m), DTE (m), stiffness k_n(t) (N/m),
//!   phase φ (–), contact state (1, 0, −1) and the STE displacement excitation e (m). The DTE
//!   is the rotational part of the deflection along the *transverse* line of action,
//!   (g_θz1·θz1 + g_θz2·θz2)/cos β_b = ±r_b1θz1 ± r_b2θz2, the 1D model's coordinate; δ also
//!   holds the translations and tilts of the gear bodies.
//! * **Node** motion by shaft name and axial position: the *nearest* node is used (the
//!   assembly puts a node at every gear, bearing, torque, brake and mass position); the probe's
//!   name states the node's actual position. Displacement, velocity or acceleration in any DOF.
//! * **Section** resultants by shaft name and axial position (the paper's "dynamic torque"):
//!   from the element end forces K_e·u_e of the element containing the position, in the
//!   positive-face convention of `crate::solve::statics` (force of the higher-z part on the
//!   lower-z part), linearly interpolated between the element's two ends (exact for the torque,
//!   axial and shear forces, which are constant along an unloaded element, and for the
//!   bending moment, which is linear). At a node shared by two elements the lower-z element is
//!   used (the higher-z one at the shaft's start). Elastic forces only: Rayleigh damping forces
//!   inside the element are not included.
//! * **Bearing** reaction by bearing name: the force of the bearing on the shaft, −k·u − c·u̇.
//! * **Energy**: ½q̇ᵀMq̇ + ½qᵀK0q + Σ ½k·h(δ)² (J), the discrete energy of the model.
//!
//! Every probe except the mesh ones and the energy is a linear functional of (q, q̇, q̈), so in a
//! reduced basis it is projected once (ℓ_r = Φᵀℓ) and costs r multiply-adds per sample.

use super::lanes;
use super::laws::{MeshRt, MeshStep};
use super::space::{apply, Space};
use super::DynamicsError;
use crate::fe::timoshenko;
use crate::fe::System;

/// A node DOF.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    /// Translation x (m).
    Ux,
    /// Translation y (m).
    Uy,
    /// Translation z, axial (m).
    Uz,
    /// Rotation about x (rad).
    ThetaX,
    /// Rotation about y (rad).
    ThetaY,
    /// Rotation about z, torsion (rad).
    ThetaZ,
}

impl Dof {
    /// Local index 0..6 in the node's DOFs.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Script name, e.g. "theta_z".
    pub fn name(self) -> &'static str {
        ["ux", "uy", "uz", "theta_x", "theta_y", "theta_z"][self as usize]
    }

    /// Symbol for labels, e.g. "θz" or "x".
    pub fn symbol(self) -> &'static str {
        ["x", "y", "z", "θx", "θy", "θz"][self as usize]
    }

    /// The DOF with script name `name`.
    pub fn from_name(name: &str) -> Option<Dof> {
        [
            Dof::Ux,
            Dof::Uy,
            Dof::Uz,
            Dof::ThetaX,
            Dof::ThetaY,
            Dof::ThetaZ,
        ]
        .into_iter()
        .find(|d| d.name() == name)
    }

    fn is_rotation(self) -> bool {
        self.index() >= 3
    }
}

/// Displacement, velocity or acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Displacement (m, rad).
    Displacement,
    /// Velocity (m/s, rad/s).
    Velocity,
    /// Acceleration (m/s², rad/s²).
    Acceleration,
}

/// A mesh quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshQuantity {
    /// Total force, elastic + damping (N).
    Force,
    /// Elastic force k·h(δ) (N).
    ElasticForce,
    /// Deflection δ = gᵀq (m).
    Deflection,
    /// Transverse DTE (m).
    Dte,
    /// Normal stiffness k_n(φ, T) (N/m).
    Stiffness,
    /// Mesh phase φ (–).
    Phase,
    /// Contact state: 1 drive, 0 none, −1 back.
    Contact,
    /// STE displacement excitation e(φ) along the normal (m); 0 without an STE.
    Excitation,
    /// Elastic load of slice j (0-based from the low-z face end) of a sliced mesh (N;
    /// THEORY.md §D.6); slice 0 of a single spring is its elastic force.
    SliceLoad(usize),
    /// Axial position of the elastic-load centroid from the low-z face end (m); the face centre
    /// for a single spring or an unloaded mesh.
    LoadCentroid,
    /// Mesh moment Σ f_j ζ_j of the slice elastic loads about the face centre (N·m); 0 for a
    /// single spring.
    Moment,
    /// Mesh tilt τ = hᵀq: growth of the compression per metre across the face (m/m = rad).
    Tilt,
}

impl MeshQuantity {
    fn name_unit(self) -> (&'static str, &'static str) {
        match self {
            MeshQuantity::Force => ("mesh force", "N"),
            MeshQuantity::ElasticForce => ("elastic force", "N"),
            MeshQuantity::Deflection => ("deflection", "m"),
            MeshQuantity::Dte => ("dte", "m"),
            MeshQuantity::Stiffness => ("mesh stiffness", "N/m"),
            MeshQuantity::Phase => ("mesh phase", ""),
            MeshQuantity::Contact => ("contact", ""),
            MeshQuantity::Excitation => ("excitation", "m"),
            MeshQuantity::SliceLoad(_) => ("slice load", "N"),
            MeshQuantity::LoadCentroid => ("load centroid", "m"),
            MeshQuantity::Moment => ("mesh moment", "N·m"),
            MeshQuantity::Tilt => ("mesh tilt", "rad"),
        }
    }

    /// True for the quantities of a mesh across the face (slice load, centroid, moment).
    pub(crate) fn is_face(self) -> bool {
        matches!(
            self,
            MeshQuantity::SliceLoad(_) | MeshQuantity::LoadCentroid | MeshQuantity::Moment
        )
    }
}

/// A section resultant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SectionComponent {
    /// Shear force in x (N).
    ShearX,
    /// Shear force in y (N).
    ShearY,
    /// Axial force, tension positive (N).
    Axial,
    /// Bending moment about x (N·m).
    MomentX,
    /// Bending moment about y (N·m).
    MomentY,
    /// Torque about +z (N·m).
    Torque,
}

/// What to record.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Probe {
    /// A mesh quantity of the mesh named `mesh`.
    Mesh {
        /// Mesh name.
        mesh: String,
        /// Quantity.
        quantity: MeshQuantity,
    },
    /// Motion of the node nearest to `position` (m) on shaft `shaft`.
    Node {
        /// Shaft name.
        shaft: String,
        /// Axial position (m).
        position: f64,
        /// DOF.
        dof: Dof,
        /// Displacement, velocity or acceleration.
        kind: MotionKind,
    },
    /// A section resultant at `position` (m) on shaft `shaft`.
    Section {
        /// Shaft name.
        shaft: String,
        /// Axial position (m).
        position: f64,
        /// Component.
        component: SectionComponent,
    },
    /// Reaction of the bearing named `bearing` on the shaft, in one DOF (N, N·m).
    Bearing {
        /// Bearing name.
        bearing: String,
        /// DOF.
        dof: Dof,
    },
    /// Discrete energy of the model (J).
    Energy,
}

impl Probe {
    /// A mesh probe.
    pub fn mesh(mesh: &str, quantity: MeshQuantity) -> Probe {
        Probe::Mesh {
            mesh: mesh.to_string(),
            quantity,
        }
    }

    /// A node displacement probe.
    pub fn node(shaft: &str, position: f64, dof: Dof) -> Probe {
        Probe::Node {
            shaft: shaft.to_string(),
            position,
            dof,
            kind: MotionKind::Displacement,
        }
    }
}

/// A resolved probe: a mesh quantity, a linear functional of (q, q̇, q̈) in the full model, or
/// the energy.
#[derive(Clone, Debug)]
pub(crate) enum Tap {
    Mesh(usize, MeshQuantity),
    /// A quantity of the `len` slice springs from `start` of one mesh with half face width
    /// `half` (m) (THEORY.md §D.6).
    Group {
        start: usize,
        len: usize,
        q: MeshQuantity,
        half: f64,
    },
    Linear {
        x: Vec<(usize, f64)>,
        v: Vec<(usize, f64)>,
        a: Vec<(usize, f64)>,
    },
    /// A linear functional of (q, q̇, q̈) stored densely (a reduced basis: nearly every
    /// coordinate has an entry); an empty vector for a zero part.
    Dense {
        x: Vec<f64>,
        v: Vec<f64>,
        a: Vec<f64>,
    },
    Energy,
}

/// A sparse functional of a space of dimension `n` densely, or empty when it is zero.
pub(crate) fn dense(l: &[(usize, f64)], n: usize) -> Vec<f64> {
    if l.is_empty() {
        return Vec::new();
    }
    let mut d = vec![0.0; n];
    for &(i, v) in l {
        d[i] += v;
    }
    d
}

/// A resolved probe with its name and unit.
#[derive(Clone, Debug)]
pub(crate) struct Resolved {
    pub name: String,
    pub unit: String,
    pub tap: Tap,
}

/// The default probes: force, elastic force, deflection and DTE of every mesh.
pub fn default_probes(sys: &System) -> Vec<Probe> {
    let mut p = Vec::new();
    for m in &sys.meshes {
        for q in [
            MeshQuantity::Force,
            MeshQuantity::ElasticForce,
            MeshQuantity::Deflection,
            MeshQuantity::Dte,
        ] {
            p.push(Probe::mesh(&m.name, q));
        }
    }
    p
}

fn err(index: usize, message: String) -> DynamicsError {
    DynamicsError::Probe { index, message }
}

fn shaft_of(
    sys: &System,
    index: usize,
    shaft: &str,
    position: f64,
) -> Result<usize, DynamicsError> {
    let s = sys.shaft_index(shaft).ok_or_else(|| {
        let names: Vec<String> = sys.shafts.iter().map(|s| format!("`{}`", s.name)).collect();
        err(
            index,
            format!(
                "there is no shaft `{shaft}`; the shafts are {}",
                names.join(", ")
            ),
        )
    })?;
    let ns = &sys.shafts[s].nodes;
    let (lo, hi) = (
        sys.nodes[ns[0]].position,
        sys.nodes[ns[ns.len() - 1]].position,
    );
    if !(position.is_finite() && position >= lo - 1e-12 && position <= hi + 1e-12) {
        return Err(err(
            index,
            format!("position {position} m on shaft `{shaft}` is outside {lo}–{hi} m"),
        ));
    }
    Ok(s)
}

/// Resolve probes against the System (full-model functionals).
pub(crate) fn resolve(sys: &System, probes: &[Probe]) -> Result<Vec<Resolved>, DynamicsError> {
    let mut out = Vec::with_capacity(probes.len());
    for (index, p) in probes.iter().enumerate() {
        out.push(match p {
            Probe::Mesh { mesh, quantity } => {
                let m = sys
                    .meshes
                    .iter()
                    .position(|x| &x.name == mesh)
                    .ok_or_else(|| {
                        let names: Vec<String> =
                            sys.meshes.iter().map(|s| format!("`{}`", s.name)).collect();
                        err(
                            index,
                            format!(
                                "there is no mesh `{mesh}`; the meshes are {}",
                                names.join(", ")
                            ),
                        )
                    })?;
                let (n, u) = quantity.name_unit();
                let name = match quantity {
                    MeshQuantity::SliceLoad(j) => format!("{n} {j} `{mesh}`"),
                    _ => format!("{n} `{mesh}`"),
                };
                let tap = match quantity {
                    // The tilt is a linear functional of q for any slice count.
                    MeshQuantity::Tilt => Tap::Linear {
                        x: super::slices::tilt_vector(&sys.meshes[m]),
                        v: vec![],
                        a: vec![],
                    },
                    q => Tap::Mesh(m, *q),
                };
                Resolved {
                    name,
                    unit: u.to_string(),
                    tap,
                }
            }
            Probe::Node {
                shaft,
                position,
                dof,
                kind,
            } => {
                let s = shaft_of(sys, index, shaft, *position)?;
                let node = sys.node_at(s, *position);
                let l = vec![(sys.dof(node, dof.index()), 1.0)];
                let (base, rot) = match kind {
                    MotionKind::Displacement => ("", if dof.is_rotation() { "rad" } else { "m" }),
                    MotionKind::Velocity => {
                        (" velocity", if dof.is_rotation() { "rad/s" } else { "m/s" })
                    }
                    MotionKind::Acceleration => (
                        " acceleration",
                        if dof.is_rotation() {
                            "rad/s²"
                        } else {
                            "m/s²"
                        },
                    ),
                };
                let name = format!("{}{base} {}", dof.symbol(), node_place(sys, node, shaft));
                let tap = match kind {
                    MotionKind::Displacement => Tap::Linear {
                        x: l,
                        v: vec![],
                        a: vec![],
                    },
                    MotionKind::Velocity => Tap::Linear {
                        x: vec![],
                        v: l,
                        a: vec![],
                    },
                    MotionKind::Acceleration => Tap::Linear {
                        x: vec![],
                        v: vec![],
                        a: l,
                    },
                };
                Resolved {
                    name,
                    unit: rot.to_string(),
                    tap,
                }
            }
            Probe::Section {
                shaft,
                position,
                component,
            } => {
                let s = shaft_of(sys, index, shaft, *position)?;
                let x = section_functional(sys, s, *position, *component as usize);
                let names = [
                    "shear x",
                    "shear y",
                    "axial force",
                    "bending moment x",
                    "bending moment y",
                    "torque",
                ];
                let unit = if (*component as usize) < 3 {
                    "N"
                } else {
                    "N·m"
                };
                Resolved {
                    name: format!(
                        "{} `{shaft}` at {position:.6} m",
                        names[*component as usize]
                    ),
                    unit: unit.to_string(),
                    tap: Tap::Linear {
                        x,
                        v: vec![],
                        a: vec![],
                    },
                }
            }
            Probe::Bearing { bearing, dof } => {
                let b = sys
                    .bearings
                    .iter()
                    .find(|b| &b.name == bearing)
                    .ok_or_else(|| {
                        let names: Vec<String> = sys
                            .bearings
                            .iter()
                            .map(|s| format!("`{}`", s.name))
                            .collect();
                        err(
                            index,
                            format!(
                                "there is no bearing `{bearing}`; the bearings are {}",
                                names.join(", ")
                            ),
                        )
                    })?;
                let d = sys.dof(b.node, dof.index());
                let k = b.stiffness[dof.index()];
                let c = b.damping[dof.index()];
                Resolved {
                    name: format!("bearing `{bearing}` reaction {}", dof.name()),
                    unit: if dof.is_rotation() { "N·m" } else { "N" }.to_string(),
                    tap: Tap::Linear {
                        x: if k != 0.0 { vec![(d, -k)] } else { vec![] },
                        v: if c != 0.0 { vec![(d, -c)] } else { vec![] },
                        a: vec![],
                    },
                }
            }
            Probe::Energy => Resolved {
                name: "energy".into(),
                unit: "J".into(),
                tap: Tap::Energy,
            },
        });
    }
    Ok(out)
}

/// The section resultant `comp` (0..6) at `position` on shaft `s` as a functional of q.
fn section_functional(sys: &System, s: usize, position: f64, comp: usize) -> Vec<(usize, f64)> {
    let els = &sys.shafts[s].elements;
    let end = |e: usize| sys.nodes[sys.elements[e].nodes[1]].position;
    // The first element ending at or after the position: the lower-z one at a shared node.
    let pick = els
        .iter()
        .copied()
        .find(|&e| position <= end(e))
        .unwrap_or(els[els.len() - 1]);
    let el = &sys.elements[pick];
    let (z0, z1) = (
        sys.nodes[el.nodes[0]].position,
        sys.nodes[el.nodes[1]].position,
    );
    let t = ((position - z0) / (z1 - z0)).clamp(0.0, 1.0);
    let ke = timoshenko::stiffness(&el.section, &el.material, el.length);
    // Station at node 0: −(K_e u)[comp]; at node 1: +(K_e u)[6 + comp].
    let mut l = Vec::with_capacity(12);
    for (j, (a, b)) in ke.row(comp).iter().zip(ke.row(6 + comp).iter()).enumerate() {
        let v = -(1.0 - t) * a + t * b;
        if v != 0.0 {
            l.push((6 * el.nodes[j / 6] + j % 6, v));
        }
    }
    l
}

/// Append one sample of every probe.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn record(
    taps: &[Tap],
    meshes: &[MeshRt],
    steps: &[MeshStep],
    space: &Space,
    x: &[f64],
    v: &[f64],
    a: &[f64],
    rec: &mut [Vec<f64>],
    plain: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if !plain && std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: `record_avx` only needs AVX, which the CPU has (checked just above).
        unsafe { record_avx(taps, meshes, steps, space, x, v, a, rec) };
        return;
    }
    record_body(taps, meshes, steps, space, x, v, a, rec, plain);
}

/// [`record`] compiled for AVX: the same operations in the same order (Rust contracts no
/// multiply-add), so the same numbers, four lanes per instruction in the functionals instead of
/// two.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[allow(clippy::too_many_arguments)]
fn record_avx(
    taps: &[Tap],
    meshes: &[MeshRt],
    steps: &[MeshStep],
    space: &Space,
    x: &[f64],
    v: &[f64],
    a: &[f64],
    rec: &mut [Vec<f64>],
) {
    record_body(taps, meshes, steps, space, x, v, a, rec, false);
}

/// The body of [`record`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn record_body(
    taps: &[Tap],
    meshes: &[MeshRt],
    steps: &[MeshStep],
    space: &Space,
    x: &[f64],
    v: &[f64],
    a: &[f64],
    rec: &mut [Vec<f64>],
    plain: bool,
) {
    // `plain`: the serial sums of the functionals (test builds' cross-check of the kernels).
    #[inline(always)]
    fn ap(plain: bool, l: &[(usize, f64)], x: &[f64]) -> f64 {
        if plain {
            apply(l, x)
        } else {
            lanes::apply(l, x)
        }
    }
    for (tap, out) in taps.iter().zip(rec.iter_mut()) {
        let val = match tap {
            Tap::Mesh(j, q) => {
                let st = &steps[*j];
                match q {
                    MeshQuantity::Force => st.total,
                    MeshQuantity::ElasticForce => st.elastic,
                    MeshQuantity::Deflection => st.delta,
                    MeshQuantity::Dte => ap(plain, &meshes[*j].dte, x),
                    MeshQuantity::Stiffness => st.k,
                    MeshQuantity::Phase => st.phase,
                    MeshQuantity::Contact => st.state as f64,
                    MeshQuantity::Excitation => st.e - st.twist - meshes[*j].gap,
                    MeshQuantity::SliceLoad(_) => st.elastic,
                    MeshQuantity::LoadCentroid => f64::NAN,
                    MeshQuantity::Moment => 0.0,
                    MeshQuantity::Tilt => f64::NAN,
                }
            }
            Tap::Group {
                start,
                len,
                q,
                half,
            } => group_value(meshes, &steps[*start..*start + *len], *start, *q, *half, x),
            Tap::Linear {
                x: lx,
                v: lv,
                a: la,
            } => {
                // The physical acceleration: the recursion's plus M⁻¹g·q per mesh (§E.4).
                // Four partial sums per functional (`lanes`): a reduced basis gives a functional
                // an entry for nearly every coordinate, and one serial chain per probe was most
                // of the recording's cost.
                let mut val = ap(plain, lx, x) + ap(plain, lv, v) + ap(plain, la, a);
                if !la.is_empty() {
                    for (m, st) in meshes.iter().zip(steps) {
                        if st.q != 0.0 {
                            val += st.q * apply(la, &m.minv_g);
                        }
                    }
                }
                val
            }
            Tap::Dense {
                x: lx,
                v: lv,
                a: la,
            } => {
                // The same value as `Linear`, from dense functionals: contiguous, no gather.
                let mut val = lanes::dot(lx, x) + lanes::dot(lv, v) + lanes::dot(la, a);
                if !la.is_empty() {
                    for (m, st) in meshes.iter().zip(steps) {
                        if st.q != 0.0 {
                            val += st.q * lanes::dot(la, &m.minv_g);
                        }
                    }
                }
                val
            }
            Tap::Energy => {
                let mut e = 0.5 * space.mass.quad(v) + 0.5 * space.stiff.quad(x);
                for (m, st) in meshes.iter().zip(steps) {
                    e += st.potential(m) - 0.5 * m.kappa * st.delta * st.delta;
                }
                e
            }
        };
        out.push(val);
    }
}

#[cfg(test)]
thread_local! {
    /// Test builds: recordings set up on this thread use the serial sums.
    pub(crate) static PLAIN_PROBES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// A quantity of the slice springs `steps` (from index `start` of `meshes`) of one mesh of half
/// face width `half` (m): sums for forces and stiffness, the mean deflection (the face centre's),
/// the elastic-load centroid and moment about the centre (THEORY.md §D.6).
#[inline]
fn group_value(
    meshes: &[MeshRt],
    steps: &[MeshStep],
    start: usize,
    q: MeshQuantity,
    half: f64,
    x: &[f64],
) -> f64 {
    let m0 = &meshes[start];
    let s0 = &steps[0];
    match q {
        MeshQuantity::Force => steps.iter().map(|s| s.total).sum(),
        MeshQuantity::ElasticForce => steps.iter().map(|s| s.elastic).sum(),
        MeshQuantity::Deflection => steps.iter().map(|s| s.delta).sum::<f64>() / steps.len() as f64,
        MeshQuantity::Dte => apply(&m0.dte, x),
        MeshQuantity::Stiffness => steps.iter().map(|s| s.k).sum(),
        MeshQuantity::Phase => s0.phase,
        MeshQuantity::Contact => super::plan::group_state(steps, 0, steps.len()) as f64,
        MeshQuantity::Excitation => s0.e - s0.twist - m0.gap,
        MeshQuantity::SliceLoad(j) => steps[j].elastic,
        MeshQuantity::LoadCentroid | MeshQuantity::Moment => {
            let mut total = 0.0;
            let mut moment = 0.0;
            for (s, m) in steps.iter().zip(&meshes[start..]) {
                total += s.elastic;
                moment += s.elastic * m.zeta;
            }
            if q == MeshQuantity::Moment {
                moment
            } else if total != 0.0 {
                half + moment / total
            } else {
                half
            }
        }
        // Resolved as a linear functional (`resolve`).
        MeshQuantity::Tilt => f64::NAN,
    }
}

/// Where a node probe reads, for its name: "at `pinion`" when a gear sits on the node, else
/// "of `shaft` at 40 mm" (the node's axial position on its shaft).
fn node_place(sys: &System, node: usize, shaft: &str) -> String {
    if let Some(g) = sys.gears.iter().find(|g| g.node == node) {
        return format!("at `{}`", g.name);
    }
    let mm = sys.nodes[node].position * 1e3;
    format!("of `{shaft}` at {} mm", crate::series::fmt_num(mm))
}
