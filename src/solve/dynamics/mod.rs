//! 3D dynamics: Newmark integration of the assembled gearbox with time-varying mesh stiffness
//! and backlash through a speed sweep (the paper's eqs. 5–8; THEORY.md §E).
//!
//! # The equation integrated
//!
//! Small vibrations q about the rigidly rotating reference (the input shaft turns with the
//! speed profile, every other shaft with its train ratio; a brake or a load holds the static
//! reaction):
//!
//! ```text
//! M q̈ + C q̇ + K0 q + Σ_m g_m f_m(δ_m, δ̇_m, t) = s(t)·F,      δ_m = g_mᵀ q
//! f_m = k_m(φ_m, T_m)·h(δ_m) + c_m·δ̇_m,   h(δ) = δ − b (δ > b), 0 (|δ| ≤ b), δ + b (δ < −b)
//! ```
//!
//! * **Stiffness.** [`MeshLaw::stiffness`] is a constant or a [`PhaseTable`] k(φ, T). By default
//!   ([`StiffnessFrame::Transverse`]) it is the stiffness along the *transverse* line of action
//!   that an STE gives by eq. 4, k_t = T/(STE·r_b1), i.e. the 1D model's; it is converted to the
//!   normal spring of `crate::fe` by k_n = k_t / cos² β_b (THEORY.md §A.6, the fe helper's
//!   `MeshCouplingSpec` convention), with cos² β_b = 1 − n_z² from the mesh normal.
//!   [`StiffnessFrame::Normal`] takes the values as k_n. Without a law the mesh keeps the
//!   System's constant normal `mesh_stiffness`.
//! * **Backlash** b is the half-width of the dead zone along the normal (m), as in
//!   `crate::fe::MeshCoupling::backlash` (the 1D model's `backlash` is the *total* play along the
//!   transverse line of action: b_n = backlash_1D/2 · cos β_b).
//! * **Mesh damping** c_m acts along the normal on δ̇ in every contact state (as the 1D model).
//! * **Mesh phase** (DESIGN.md §3, THEORY.md §E.2): φ_m = z_m·|ρ_m|·θ_in(t)/(2π) mod 1, θ_in the
//!   input-shaft angle of the speed profile and ρ_m the speed ratio of mesh m's pinion shaft to
//!   the input shaft through the mesh graph (ω2 = −ω1·r_b1/r_b2 per external mesh). The input
//!   shaft is the shaft carrying the first input torque (the first shaft when there is none).
//! * **Torque.** The System's force vector F (input and load torques) is scaled by
//!   s(t) = T(t)/T_ref with T_ref the System's total input torque, so loads stay in balance with
//!   the input; without a profile s = 1. A table k(φ, T) is read at mesh m's pinion torque
//!   |T_m| = |T(t)|/|ρ_m| (lossless power flow along the train; the magnitude, so a negative
//!   torque loading the back flanks reads the same rows). Both flanks use the same law.
//! * **A mesh across the face** ([`MeshLaw::slices`], THEORY.md §D.6): the mesh cut into n
//!   slice springs g_j = g + ζ_j h along the contact lines, each with k/n, c/n, its own gap
//!   (crowning widens its dead zone, misalignment shifts it) and the mesh's backlash and
//!   excitation; the springs join the multi-mesh branch solve (`slices`, `convex`).
//! * **Tooth friction** ([`MeshLaw::friction`], THEORY.md §A.11): μ·σ·f at every contact of
//!   the drive flanks along the profile, off the line of action, as a load at the Newmark
//!   predictor (`friction`); the run reports the mean mesh power loss.
//! * **Free rolling** (a train carrying a load inertia): the rigid rolling acceleration belongs
//!   to the reference motion, so the force is relieved, F → F − MΦ_rΦ_rᵀF (inertia relief as
//!   in `crate::solve::statics`), and the vibration stays bounded.
//! * **Initial state** (default): static equilibrium at the initial torque with every mesh at
//!   its mean stiffness k̄_m (in drive contact at b), at rest; the acceleration follows from the
//!   equation of motion with the actual k(φ = 0).
//!
//! The Newmark scheme, the Sherman–Morrison/Woodbury mesh correction and the exact branch solve
//! are in [`newmark`]; the pseudo-modal reduction in [`reduction`]; probes in [`probes`].
//!
//! # Choices where THEORY.md / DESIGN.md leave room
//!
//! * **K̂0 without the mesh.** THEORY.md §E.1 allows a mean mesh stiffness in the factored
//!   matrix. The full model leaves it out (κ = 0): K0 + 4M/Δt² is positive definite even when K0
//!   is singular (free rolling), and keeping the shafts uncoupled in K̂0 keeps it block-diagonal
//!   and banded (skyline factor, half-bandwidth 11). The reduced model has k̄ in its Λ and
//!   corrects by f − k̄δ; the branch solve handles both (`laws`).
//! * **Reduction with static correction.** §E.3's pseudo-modal basis is augmented with the static
//!   responses to the load and to each mesh (attachment vectors), so the mean mesh compliance and
//!   the mean force are exact whatever the truncation (`reduction`).
//! * **Modal damping in the full model** acts on the modes the step resolves (≥ 10 steps per
//!   period) as a low-rank Woodbury term; the fe stage's dense `modal_damping` is not used.
//! * **Torque profile** scales the System's whole force vector (loads included), so a load
//!   torque stays balanced with the input; table rows are read at the pinion torque T/|ρ|.
//! * **DTE** is the transverse rotational coordinate ±r_b1θz1 ± r_b2θz2 (the 1D model's), not
//!   the full deflection δ, which also holds the gear-body translations and tilts (`probes`).
//! * The **rigid brake** of `crate::fe` is a penalty spring: it adds a very stiff torsion mode
//!   that the step does not resolve; average acceleration keeps it bounded (no numerical
//!   damping) and its participation in the mesh force is negligible. The paper gearbox also has
//!   a physical ≈ 83 Hz mode, the gear pair twisting on the output shaft against the brake,
//!   which only structural damping (e.g. Rayleigh α) damps: the mesh does not deform in it.

mod audit;
mod bench;
mod convex;
mod crossing;
mod face_modes;
mod fdf;
mod friction;
mod lanes;
mod laws;
pub mod newmark;
mod plan;
pub mod probes;
pub mod reduction;
pub mod results;
mod setup;
mod skyline;
pub mod slices;
mod space;

pub use bench::bench_cases;
pub use face_modes::{at_face_slices, face_stiffness};
pub use fdf::at_tangent_stiffness;
#[cfg(test)]
pub(crate) use fixtures::{
    full_and_reduced, paper_gearbox_spec, paper_gearbox_system, paper_params, paper_stiffness_table,
};
pub use newmark::simulate;
pub use probes::{Dof, MeshQuantity, MotionKind, Probe, SectionComponent};
pub use results::{
    compare_with_oned, Comparison, Divergence, DynamicsResults, MeshEnvelopes, MeshSummary,
    ProbeSeries, ReductionInfo, Timings,
};
pub use slices::{face_statics, FaceLoad, FaceSlices, MAX_SLICES};

use crate::solve::oned::MeshStiffness;
use crate::sweep::{SweepError, TorqueProfile};
use crate::table::PhaseTable;

/// Error in a 3D dynamics run.
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    /// A run parameter is out of range.
    #[error("3D run: `{what}` {value} is outside the allowed range {range}")]
    Param {
        /// Parameter name.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, with unit.
        range: &'static str,
    },
    /// A force–deflection law that cannot be used as given (THEORY.md §A.9).
    #[error("3D run, mesh `{mesh}`: {message}")]
    Fdf {
        /// Mesh name.
        mesh: String,
        /// What is wrong, with the allowed range or the alternative.
        message: String,
    },
    /// A mesh law is invalid.
    #[error("3D run, mesh `{mesh}`: {what} {value} {unit} is outside the allowed range {range}")]
    MeshLaw {
        /// Mesh name.
        mesh: String,
        /// Quantity.
        what: &'static str,
        /// The value given.
        value: f64,
        /// Unit.
        unit: &'static str,
        /// Allowed range with unit.
        range: &'static str,
    },
    /// A mesh cut into slices cannot be set up as asked (THEORY.md §D.6).
    #[error("3D run, mesh `{mesh}`: {message}")]
    Slices {
        /// Mesh name.
        mesh: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// More mesh laws than meshes.
    #[error("3D run: {given} mesh laws given but the gearbox has {meshes} meshes")]
    TooManyLaws {
        /// Laws given.
        given: usize,
        /// Meshes of the System.
        meshes: usize,
    },
    /// A probe names something that does not exist.
    #[error("3D run, probe {index}: {message}")]
    Probe {
        /// Index of the probe in the list.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A torque profile with a System that has no input torque to scale.
    #[error("3D run: a torque profile is given but the gearbox has no input torque (total input {total} N·m); add a torque at the input with box.torque(...)")]
    NoInputTorque {
        /// The System's total input torque (N·m).
        total: f64,
    },
    /// An initial state of the wrong length or not finite.
    #[error("3D run: the initial {what} has {got} entries, or a non-finite one; it needs {need} finite values")]
    Initial {
        /// "displacement" or "velocity".
        what: &'static str,
        /// Entries given.
        got: usize,
        /// DOF count.
        need: usize,
    },
    /// The run would need more memory than the budget (`--max-memory`).
    #[error("{0}")]
    Budget(String),
    /// The run would record more samples than memory allows.
    #[error("3D run: {samples} samples × {probes} probes would be recorded; the limit is {limit} values; record fewer probes or use a larger `every`")]
    TooManySamples {
        /// Samples per probe.
        samples: u64,
        /// Probes recorded.
        probes: usize,
        /// Largest number of recorded values.
        limit: u64,
    },
    /// A matrix that must be positive definite is not.
    #[error("3D run: {0}")]
    Numeric(String),
    /// A mode computation failed.
    #[error(transparent)]
    Fe(#[from] crate::fe::FeError),
    /// A speed or torque profile is invalid.
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// Frame in which a mesh stiffness is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessFrame {
    /// Along the transverse line of action, as an STE gives it (k_t = T/(STE·r_b1)); converted
    /// with k_n = k_t / cos² β_b.
    #[default]
    Transverse,
    /// Along the contact normal (the spring of `crate::fe`).
    Normal,
}

/// Viscous mesh damping along the normal.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshDamping {
    /// Damping coefficient c_m (N·s/m), ≥ 0.
    Constant(f64),
    /// Damping ratio ζ (0–1) on the mean normal stiffness and the mesh's modal mass
    /// m_m = 1/(gᵀM⁻¹g): c_m = 2ζ√(k̄·m_m).
    Ratio(f64),
}

/// The law of one mesh; `None` fields keep the System's values.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshLaw {
    /// Stiffness, constant or k(φ, T) (N/m, in `frame`); `None`: the System's mean normal stiffness.
    pub stiffness: Option<MeshStiffness>,
    /// Frame of `stiffness`.
    #[serde(default)]
    pub frame: StiffnessFrame,
    /// Dead-zone half-width along the normal (m), ≥ 0; `None`: the System's.
    pub backlash: Option<f64>,
    /// Mesh damping; `None`: the System's.
    pub damping: Option<MeshDamping>,
    /// STE over phase and torque along the *transverse* line of action (m), as the 1D model's
    /// `ste`: its fluctuation e = STE − mean (times cos β_b along the normal) is a displacement
    /// excitation, f = k·h(δ − e) + c·(δ̇ − ė) (Özgüven–Houser with a constant stiffness, both
    /// forms together with a table); `None`: no displacement excitation (the paper's form).
    #[serde(default)]
    pub ste: Option<PhaseTable>,
    /// The mesh cut into slice springs across the face with their lead gaps (THEORY.md §D.6);
    /// `None`: one spring at the face centre (§D.1), as `FaceSlices::new(1)`.
    #[serde(default)]
    pub slices: Option<FaceSlices>,
    /// The force–deflection law (FDF, THEORY.md §A.9) of an STE table over torques, along the
    /// transverse line of action (forces T/r_b1 in N, approaches in m) as the 1D model takes it;
    /// converted to the normal in the run. When given it is the mesh's force law and
    /// `stiffness` is not used; `None`: the linear law of `stiffness`.
    #[serde(default)]
    pub fdf: Option<crate::stiffness::ForceDeflection>,
    /// Coulomb tooth friction on the drive flanks of this mesh (THEORY.md §A.11): forces off the
    /// line of action at the contact points and the mesh power loss; `None`: frictionless.
    #[serde(default)]
    pub friction: Option<crate::solve::friction::ToothFriction>,
    /// The LTCA's split of the stiffness across the face over phase and torque (THEORY.md
    /// §D.6; an STE's or STE table's `face_shares`, load basis for the secant law, tangent
    /// basis for `law: "tangent"`): with `slices` > 1 each slice takes k(φ, T)·w_j(φ, T), and
    /// `slices` may not exceed the LTCA's slices; `None`: each slice k/n.
    #[serde(default)]
    pub face: Option<crate::stiffness::FaceShare>,
}

/// Structural damping of the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingModel {
    /// The System's C0 (bearing and brake dampers plus Rayleigh terms); a System built with
    /// modal damping gets that ratio as [`DampingModel::Modal`].
    #[default]
    System,
    /// The System's dampers plus a modal damping ratio ζ (0–1) on the modes with the mean mesh
    /// stiffness: in a [`Reduction`] on every coordinate of the basis (diagonal there); in the
    /// full model on every mode below 1/(10Δt) (≥ 10 steps per period), as the low-rank term
    /// MΦ·diag(2ζω)·ΦᵀM handled by Woodbury (faster modes cannot be resolved by the step and
    /// stay undamped).
    Modal {
        /// Damping ratio ζ (–).
        ratio: f64,
    },
}

/// Model reduction (THEORY.md §E.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reduction {
    /// The full model (the default).
    #[default]
    Full,
    /// Pseudo-modal: the `n` lowest modes with the mean mesh stiffness, plus static corrections.
    Modes(usize),
    /// Pseudo-modal: every mode below this frequency (Hz), plus static corrections.
    Cutoff(f64),
}

/// How the state starts.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialState {
    /// Static equilibrium at the initial torque with mean mesh stiffness, at rest (module doc).
    #[default]
    Static,
    /// Zero displacement and velocity.
    Rest,
    /// Given displacement (m, rad) and velocity (m/s, rad/s), n_dof entries each.
    Given {
        /// Displacement q (m, rad).
        displacement: Vec<f64>,
        /// Velocity q̇ (m/s, rad/s).
        velocity: Vec<f64>,
    },
}

/// Parameters of a 3D run ([`simulate`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DynamicsParams {
    /// Per-mesh laws in the System's mesh order; missing entries keep the System's values.
    pub meshes: Vec<MeshLaw>,
    /// Input torque over time (N·m); `None`: the System's constant torques.
    pub torque: Option<TorqueProfile>,
    /// Time steps per period of the fastest mesh at the top speed (1–100000); `None` (the
    /// default): chosen from the model's contact modes (THEORY.md §E.5).
    pub steps_per_mesh: Option<f64>,
    /// Structural damping.
    pub damping: DampingModel,
    /// What to record; empty: force, elastic force, deflection and DTE of every mesh.
    pub probes: Vec<Probe>,
    /// Record every `every`-th step (≥ 1).
    pub every: usize,
    /// Per-mesh-cycle envelopes (max/min/RMS of force, max/min of deflection) over every step.
    #[serde(default = "yes")]
    pub envelopes: bool,
    /// Model reduction.
    pub reduction: Reduction,
    /// Initial state.
    pub initial: InitialState,
}

impl Default for DynamicsParams {
    /// The automatic step, System laws and damping, default probes every step, full model.
    fn default() -> Self {
        DynamicsParams {
            meshes: Vec::new(),
            torque: None,
            steps_per_mesh: None,
            damping: DampingModel::System,
            probes: Vec::new(),
            every: 1,
            envelopes: true,
            reduction: Reduction::Full,
            initial: InitialState::Static,
        }
    }
}

fn yes() -> bool {
    true
}

impl MeshLaw {
    /// A law with the stiffness table `table` (transverse, N/m), other values from the System.
    pub fn table(table: PhaseTable) -> Self {
        MeshLaw {
            stiffness: Some(MeshStiffness::Table(table)),
            ..MeshLaw::default()
        }
    }
}

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_energy;
#[cfg(test)]
mod tests_face;
#[cfg(test)]
mod tests_fdf;
#[cfg(test)]
mod tests_friction;
#[cfg(test)]
mod tests_more;
#[cfg(test)]
mod tests_oned;
#[cfg(test)]
mod tests_perf;
#[cfg(test)]
mod tests_run;
#[cfg(test)]
mod tests_slices;
