//! Results of a 3D run: probe series, speed, per-mesh summaries, timings and run state.
//!
//! Samples are taken at steps 0, `every`, 2·`every`, … (step 0 is the initial state); the time of
//! sample i is i·`every`·`step` and is not stored. Memory is 8 bytes per sample per probe plus
//! 8 for the speed. Summaries (extreme forces, dynamic factor, contact shares) use every step.

use crate::series::Series;
use std::sync::Arc;

/// One recorded probe.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbeSeries {
    /// Probe name, e.g. "mesh force `m1`".
    pub name: String,
    /// Unit of the values.
    pub unit: String,
    /// Samples (unit `unit`).
    pub values: Vec<f64>,
}

/// Summary of one mesh over every step of the run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshSummary {
    /// Mesh name.
    pub name: String,
    /// Pinion teeth (–).
    pub teeth: u32,
    /// Pinion-shaft speed per input speed (–, signed).
    pub speed_ratio: f64,
    /// Mean normal stiffness at the initial torque (N/m).
    pub mean_stiffness: f64,
    /// Static normal mesh force at the largest |torque| of the run, mean stiffness (N).
    pub static_force: f64,
    /// Largest total normal mesh force (N).
    pub max_force: f64,
    /// Smallest total normal mesh force (N).
    pub min_force: f64,
    /// Dynamic factor: extreme total force in the static force's direction / static force (–).
    pub dynamic_factor: f64,
    /// Share of steps without contact (0–1).
    pub contact_loss_share: f64,
    /// Share of steps in back-flank contact (0–1).
    pub back_contact_share: f64,
    /// Mesh cycles completed (–).
    pub cycles: f64,
}

pub use crate::solve::run::MeshEnvelopes;
pub use crate::solve::{Divergence, RunRecord};

/// Wall times of the run's stages (s).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// Preparation: laws, statics, probes (s).
    pub setup: f64,
    /// Modes and basis of a reduction (s).
    pub reduction: f64,
    /// Factorisation of the effective and mass matrices and W = A⁻¹G (s).
    pub factorisation: f64,
    /// The time-stepping loop, probes included (s).
    pub stepping: f64,
    /// Share of `stepping` spent evaluating and storing probes, estimated by timing every 1024th recording (s).
    pub probes: f64,
}

/// What a reduction kept.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReductionInfo {
    /// "full", "pseudo-modal".
    pub method: String,
    /// DOFs of the assembled model.
    pub full_dofs: usize,
    /// Coordinates integrated.
    pub kept: usize,
    /// Free modes kept (with mean mesh stiffness).
    pub modes: usize,
    /// Static-correction vectors added (force and mesh attachment vectors).
    pub static_vectors: usize,
    /// Highest kept free-mode frequency (Hz); 0 for the full model.
    pub highest_mode: f64,
    /// One-line description.
    pub description: String,
}

/// Results of a 3D run ([`super::simulate`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DynamicsResults {
    /// Step, step counts, decimation, warnings and how the run stopped.
    #[serde(flatten)]
    pub run: RunRecord,
    /// Input shaft speed at the samples (rad/s).
    pub speed: Vec<f64>,
    /// Recorded probes.
    pub probes: Vec<ProbeSeries>,
    /// Per-mesh summaries.
    pub meshes: Vec<MeshSummary>,
    /// Per-mesh-cycle envelopes, one set per mesh (empty sets when not asked for).
    pub envelopes: Vec<MeshEnvelopes>,
    /// Wall times.
    pub timings: Timings,
    /// What the integrated model is.
    pub reduction: ReductionInfo,
    /// Mean mesh power loss of the tooth friction over the steps, all meshes (W; 0 without
    /// friction; THEORY.md §A.11).
    #[serde(default)]
    pub mesh_power_loss: f64,
    /// Mean input power T·ω of the input shaft over the steps (W; computed only with friction,
    /// else 0).
    #[serde(default)]
    pub input_power: f64,
}

impl DynamicsResults {
    /// Number of recorded samples per probe.
    pub fn samples(&self) -> usize {
        self.run.samples()
    }

    /// Times of the samples (s).
    pub fn time(&self) -> Vec<f64> {
        self.run.time()
    }

    /// Bytes held by the recorded samples and envelopes.
    pub fn recorded_bytes(&self) -> usize {
        8 * self.samples() * (self.probes.len() + 1)
            + self.envelopes.iter().map(|e| e.bytes()).sum::<usize>()
    }

    /// Index of the probe named `name`.
    pub fn probe_index(&self, name: &str) -> Option<usize> {
        self.probes.iter().position(|p| p.name == name)
    }

    /// Probe `i` as a series over time (s).
    pub fn series(&self, i: usize) -> Option<Series> {
        let p = self.probes.get(i)?;
        let t = Arc::new(self.time());
        Some(Series {
            name: p.name.clone(),
            unit: p.unit.clone(),
            x_name: "time".into(),
            x_unit: "s".into(),
            x: t,
            y: Arc::new(p.values.clone()),
        })
    }

    /// The probe named `name` as a series over time.
    pub fn probe(&self, name: &str) -> Option<Series> {
        self.series(self.probe_index(name)?)
    }

    /// Total force of mesh `mesh` over time (N), if recorded.
    pub fn mesh_force(&self, mesh: &str) -> Option<Series> {
        self.probe(&format!("mesh force `{mesh}`"))
    }

    /// Elastic force of mesh `mesh` over time (N), if recorded.
    pub fn elastic_force(&self, mesh: &str) -> Option<Series> {
        self.probe(&format!("elastic force `{mesh}`"))
    }

    /// DTE of mesh `mesh` over time (m), if recorded.
    pub fn dte(&self, mesh: &str) -> Option<Series> {
        self.probe(&format!("dte `{mesh}`"))
    }

    /// Input speed over time (rad/s).
    pub fn speed_series(&self) -> Series {
        Series {
            name: "speed".into(),
            unit: "rad/s".into(),
            x_name: "time".into(),
            x_unit: "s".into(),
            x: Arc::new(self.time()),
            y: Arc::new(self.speed.clone()),
        }
    }
}

impl DynamicsResults {
    /// Probe `i` as a series over the input speed (rad/s) instead of time.
    pub fn series_over_speed(&self, i: usize) -> Option<Series> {
        let p = self.probes.get(i)?;
        Some(Series {
            name: p.name.clone(),
            unit: p.unit.clone(),
            x_name: "speed".into(),
            x_unit: "rad/s".into(),
            x: Arc::new(self.speed.clone()),
            y: Arc::new(p.values.clone()),
        })
    }
}

/// The paper's central comparison: one mesh of a 3D run beside a 1D run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Comparison {
    /// Mesh name.
    pub mesh: String,
    /// 1D dynamic factor: largest total force / static force (–).
    pub dynamic_factor_1d: f64,
    /// 3D dynamic factor of the mesh (–).
    pub dynamic_factor_3d: f64,
    /// 3D − 1D dynamic factor (–).
    pub difference: f64,
    /// Input speed at the 1D force maximum (rad/s), if its speed was recorded.
    pub peak_speed_1d: Option<f64>,
    /// Input speed at the 3D force maximum (rad/s), if the mesh force was recorded.
    pub peak_speed_3d: Option<f64>,
}

/// Compare mesh `mesh` of a 3D run with a 1D run (dynamic factors are dimensionless, so the 3D
/// normal force and the 1D transverse force compare directly); `None` for an unknown mesh.
pub fn compare_with_oned(
    r1: &crate::solve::oned::OnedResults,
    r3: &DynamicsResults,
    mesh: &str,
) -> Option<Comparison> {
    let m = r3.meshes.iter().find(|m| m.name == mesh)?;
    let argmax = |v: &[f64]| {
        v.iter()
            .enumerate()
            .fold(None, |b: Option<(usize, f64)>, (i, &x)| match b {
                Some((_, y)) if y >= x => b,
                _ => Some((i, x)),
            })
    };
    let peak_speed_1d = argmax(&r1.mesh_force).and_then(|(i, _)| r1.speed.get(i).copied());
    let peak_speed_3d = r3
        .probe_index(&format!("mesh force `{mesh}`"))
        .and_then(|i| argmax(&r3.probes[i].values))
        .and_then(|(i, _)| r3.speed.get(i).copied());
    Some(Comparison {
        mesh: mesh.to_string(),
        dynamic_factor_1d: r1.dynamic_factor,
        dynamic_factor_3d: m.dynamic_factor,
        difference: m.dynamic_factor - r1.dynamic_factor,
        peak_speed_1d,
        peak_speed_3d,
    })
}
