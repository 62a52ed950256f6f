//! Finite-element model of a gearbox: elements, assembly and the assembled [`System`].
//!
//! - [`timoshenko`]: 12×12 Timoshenko shaft element (THEORY.md §C).
//! - [`mesh`]: the gear-mesh coupling vector g (THEORY.md §D).
//! - [`bearing`]: bearings, brakes, disks and point masses as node-level diagonal terms.
//! - [`assemble`]: spec → [`System`] (sparse M, K0, C0, mesh vectors, forces), with checks
//!   for free rigid-body motions ([`constraint`]).
//! - [`gyroscopic`]: gyroscopic matrices of spinning shafts and disks (Campbell data).
//! - [`eigen`]: generalized symmetric eigensolvers (dense, and shift-invert block Krylov).
//!
//! **Brakes.** A brake ties θz of a node to ground by a torsional spring. A rigid brake
//! (`stiffness: None`) is a penalty spring of 1e4 × the end-to-end torsional stiffness of its
//! shaft (1/Σ L_e/(GJ)_e), so its compliance is 1e-4 of the shaft's, and the matrices keep
//! the full DOF set (the time integrator needs no DOF elimination). The eigensolvers reduce
//! with the shifted stiffness, so the penalty does not spoil the low modes. Its reaction is
//! −k θz.
//!
//! **Load inertias.** A load inertia adds polar inertia to θz of a node and applies its load
//! torque. A train carrying a load inertia may roll freely about z: that rigid rolling motion
//! is kept in [`System::rigid_modes`]; modes show it at 0 Hz and statics use inertia relief.
//! Every other free motion is refused with [`FeError::Unconstrained`].

pub mod assembly;
pub mod bearing;
pub mod constraint;
pub mod eigen;
pub mod examples;
pub mod gyroscopic;
pub mod mesh;
pub mod placement;
pub mod sparse;
pub mod timoshenko;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_modal;
#[cfg(test)]
mod tests_system;

pub use assembly::assemble;
pub use examples::bench_cases;
pub use placement::{place_shafts, ShaftPlacement};

use crate::model::{DampingSpec, ModelError};
use faer::sparse::SparseColMat;

/// Number of DOFs per node: [ux, uy, uz, θx, θy, θz].
pub const NODE_DOFS: usize = 6;

/// An error while assembling or solving a model.
#[derive(Debug, thiserror::Error)]
pub enum FeError {
    /// The spec is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The model can move without strain.
    #[error("the model is not constrained: {motions}")]
    Unconstrained {
        /// Description of each free motion, separated by "; ".
        motions: String,
    },
    /// A linear-algebra step failed.
    #[error("{0}")]
    Numeric(String),
}

/// A finite-element node on a shaft.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Node {
    /// Index of the shaft.
    pub shaft: usize,
    /// Axial position on the shaft (m).
    pub position: f64,
    /// Global coordinates (m).
    pub point: [f64; 3],
}

/// A shaft of the assembled model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShaftInfo {
    /// Shaft name.
    pub name: String,
    /// Global node indices, in axial order.
    pub nodes: Vec<usize>,
    /// Element indices, in axial order.
    pub elements: Vec<usize>,
    /// Placement in space.
    pub placement: ShaftPlacement,
}

/// A Timoshenko element of the assembled model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BeamElement {
    /// Index of the shaft.
    pub shaft: usize,
    /// Global node indices [start, end].
    pub nodes: [usize; 2],
    /// Length (m).
    pub length: f64,
    /// Cross-section.
    pub section: timoshenko::Section,
    /// Material.
    pub material: crate::material::Material,
}

/// A mesh of the assembled model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshCoupling {
    /// Mesh name.
    pub name: String,
    /// Pinion gear name.
    pub gear1: String,
    /// Wheel gear name.
    pub gear2: String,
    /// Global nodes of [pinion, wheel].
    pub nodes: [usize; 2],
    /// Geometry (normal, arms, contact line).
    pub geometry: mesh::MeshGeometry,
    /// Mesh vector g as (global DOF, value) pairs, 12 entries (–, m).
    pub g: Vec<(usize, f64)>,
    /// Mean mesh stiffness along the normal (N/m).
    pub mesh_stiffness: f64,
    /// Mesh damping along the normal (N·s/m).
    pub mesh_damping: f64,
    /// Backlash half-width (m).
    pub backlash: f64,
    /// Pinion teeth (–).
    pub pinion_teeth: u32,
    /// Base radius of the pinion (m).
    pub base_radius1: f64,
    /// Base radius of the wheel (m).
    pub base_radius2: f64,
    /// Contact face width: the smaller of the two gears' (m).
    pub face_width: f64,
    /// +1 or −1: pinion driving about ±z.
    pub driving: f64,
    /// Hub-twist compliance of both gear bodies along the normal, c_hub·cos²β_b (m/N; THEORY.md
    /// §A.10): the part of 1/mesh_stiffness shared by the whole face; 0 when not known.
    #[serde(default)]
    pub hub_compliance: f64,
    /// The mesh cut into slices across the face for modes and Campbell diagrams (THEORY.md
    /// §D.6): its tilt and coupling stiffness in the stiffness matrix; `None`: one spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face: Option<MeshFace>,
}

/// The stiffness of a mesh cut into slices across the face, beyond its translational
/// `mesh_stiffness` (THEORY.md §D.6): the mesh adds k g gᵀ + k_gh (g hᵀ + h gᵀ) + k_hh h hᵀ,
/// h the tilt functional (τ = hᵀq, the growth of the compression across the face, m/m).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshFace {
    /// Tilt functional h as (global DOF, value) pairs on the gears' rotations (–): τ = hᵀq in
    /// m/m per rad.
    pub h: Vec<(usize, f64)>,
    /// Coupling stiffness between the deflection δ = gᵀq and the tilt τ (N; Σ k_j ζ_j).
    pub k_gh: f64,
    /// Tilt stiffness (N·m; Σ k_j ζ_j², k b²/12 for a uniform face).
    pub k_hh: f64,
}

impl MeshFace {
    /// Twice the strain energy of the face's tilt and coupling terms, 2 k_gh δ τ + k_hh τ² (J),
    /// for the deflection `delta` (m) and tilt `tau` (m/m).
    pub fn energy2(&self, delta: f64, tau: f64) -> f64 {
        2.0 * self.k_gh * delta * tau + self.k_hh * tau * tau
    }

    /// Append k_gh (g hᵀ + h gᵀ) + k_hh h hᵀ for the mesh vector `g` to triplets `t`.
    pub fn add_to(&self, t: &mut Vec<sparse::Entry>, g: &[(usize, f64)]) {
        for &(i, a) in g {
            for &(j, b) in &self.h {
                t.push(faer::sparse::Triplet::new(i, j, self.k_gh * a * b));
                t.push(faer::sparse::Triplet::new(j, i, self.k_gh * a * b));
            }
        }
        sparse::add_rank_one(t, &self.h, self.k_hh);
    }
}

/// Springs and dampers from a node to ground (a bearing).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroundSpring {
    /// Name.
    pub name: String,
    /// Global node.
    pub node: usize,
    /// Stiffness per node DOF (N/m, N·m/rad).
    pub stiffness: [f64; 6],
    /// Damping per node DOF (N·s/m, N·m·s/rad).
    pub damping: [f64; 6],
}

/// A torsional brake.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Brake {
    /// Global node.
    pub node: usize,
    /// Global θz DOF.
    pub dof: usize,
    /// Torsional stiffness (N·m/rad).
    pub stiffness: f64,
    /// Torsional damping (N·m·s/rad).
    pub damping: f64,
}

/// A gear of the assembled model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GearNode {
    /// Gear name.
    pub name: String,
    /// Global node.
    pub node: usize,
}

/// A rigid disk (gear or point mass) on a node, for gyroscopic terms.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Disk {
    /// Global node.
    pub node: usize,
    /// Polar moment of inertia (kg·m²).
    pub polar_inertia: f64,
    /// Diametral moment of inertia (kg·m²).
    pub diametral_inertia: f64,
}

/// The assembled linear model: M q̈ + C q̇ + (K0 + Σ k_m g_m g_mᵀ) q = f.
#[derive(Clone, Debug)]
pub struct System {
    /// Number of DOFs.
    pub n_dof: usize,
    /// Nodes; node i owns DOFs 6i..6i+6.
    pub nodes: Vec<Node>,
    /// Shafts.
    pub shafts: Vec<ShaftInfo>,
    /// Shaft elements.
    pub elements: Vec<BeamElement>,
    /// Gears.
    pub gears: Vec<GearNode>,
    /// Rigid disks (gears and point masses).
    pub disks: Vec<Disk>,
    /// Meshes.
    pub meshes: Vec<MeshCoupling>,
    /// Bearings.
    pub bearings: Vec<GroundSpring>,
    /// Brakes.
    pub brakes: Vec<Brake>,
    /// Mass matrix M (kg, kg·m, kg·m²), full symmetric storage.
    pub mass: SparseColMat<usize, f64>,
    /// Stiffness K0 without the meshes (N/m, …), full symmetric storage.
    pub stiffness: SparseColMat<usize, f64>,
    /// Damping C0 without mesh damping (N·s/m, …): dampers plus Rayleigh terms.
    pub damping: SparseColMat<usize, f64>,
    /// Constant external force vector: input and load torques (N, N·m).
    pub force: Vec<f64>,
    /// θz DOFs carrying input torques.
    pub input_dofs: Vec<usize>,
    /// θz DOFs of brakes.
    pub brake_dofs: Vec<usize>,
    /// θz DOFs of load inertias.
    pub load_dofs: Vec<usize>,
    /// Allowed free rigid motions (rolling of trains with a load inertia), M-orthonormal.
    pub rigid_modes: Vec<Vec<f64>>,
    /// Damping model requested (modal damping is applied by the solver).
    pub damping_spec: DampingSpec,
}

impl System {
    /// Global DOF index of local DOF `local` (0..6) of `node`.
    pub fn dof(&self, node: usize, local: usize) -> usize {
        NODE_DOFS * node + local
    }

    /// Mesh `m`'s vector g as a dense vector of length n_dof (–, m).
    pub fn mesh_vector(&self, m: usize) -> Vec<f64> {
        let mut g = vec![0.0; self.n_dof];
        for &(i, v) in &self.meshes[m].g {
            g[i] += v;
        }
        g
    }

    /// Mesh deflection δ = gᵀq (m) of mesh `m` for state `q`.
    pub fn mesh_deflection(&self, m: usize, q: &[f64]) -> f64 {
        self.meshes[m].g.iter().map(|&(i, v)| v * q[i]).sum()
    }

    /// K0 + Σ k_mean g gᵀ (N/m, …): the stiffness with every mesh at its mean stiffness.
    pub fn stiffness_with_mean_mesh(&self) -> SparseColMat<usize, f64> {
        let mut t = sparse::triplets_of(&self.stiffness);
        for m in &self.meshes {
            sparse::add_rank_one(&mut t, &m.g, m.mesh_stiffness);
            if let Some(f) = &m.face {
                f.add_to(&mut t, &m.g);
            }
        }
        sparse::from_triplets(self.n_dof, &t)
    }

    /// C0 + Σ c_m g gᵀ (N·s/m, …): damping with the mesh dampers.
    pub fn damping_with_mesh(&self) -> SparseColMat<usize, f64> {
        let mut t = sparse::triplets_of(&self.damping);
        for m in &self.meshes {
            if m.mesh_damping > 0.0 {
                sparse::add_rank_one(&mut t, &m.g, m.mesh_damping);
            }
        }
        sparse::from_triplets(self.n_dof, &t)
    }

    /// Index of the shaft named `name`.
    pub fn shaft_index(&self, name: &str) -> Option<usize> {
        self.shafts.iter().position(|s| s.name == name)
    }

    /// Global DOF of local DOF `dof` (0..6: ux, uy, uz, θx, θy, θz) at the node of shaft `shaft`
    /// nearest to `position` (m), e.g. a probe; `None` for an unknown shaft or dof ≥ 6.
    pub fn probe_dof(&self, shaft: &str, position: f64, dof: usize) -> Option<usize> {
        let s = self.shaft_index(shaft)?;
        (dof < NODE_DOFS).then(|| self.dof(self.node_at(s, position), dof))
    }

    /// The node of shaft `shaft` nearest to axial `position` (m).
    pub fn node_at(&self, shaft: usize, position: f64) -> usize {
        nearest_node(&self.nodes, &self.shafts[shaft].nodes, position)
    }
}

/// Of the nodes `candidates` (indices into `nodes`, not empty), the first one nearest to axial
/// `position` (m).
fn nearest_node(nodes: &[Node], candidates: &[usize], position: f64) -> usize {
    let mut best = candidates[0];
    for &n in candidates {
        if (nodes[n].position - position).abs() < (nodes[best].position - position).abs() {
            best = n;
        }
    }
    best
}
