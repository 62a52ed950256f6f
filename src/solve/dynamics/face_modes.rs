//! Modes and Campbell diagrams with the meshes cut into slices (THEORY.md §D.6): the System
//! whose stiffness matrix holds each sliced mesh's slices at their mean stiffness, so the mesh's
//! tilt stiffness (k b²/12 for a uniform face) appears in the modes.

use super::{DynamicsError, DynamicsParams};
use crate::fe::{MeshFace, System};

/// The 2×2 stiffness of a sliced mesh on its deflection δ = gᵀq and tilt τ = hᵀq (N/m, N, N·m):
/// the slices `(k_j, ζ_j)` (N/m, m) in parallel, K_a = Σ k_j ζ_jᵃ, and the hub twist `c_hub` (m/N)
/// in series with all of them. Eliminating the common twist t = c Σ f_j,
/// f_j = k_j (δ + ζ_j τ − t), gives K − w d dᵀ with d = (K_0, K_1) and w = c/(1 + c K_0):
/// (k_gg, k_gh, k_hh) = (K_0 − w K_0², K_1 − w K_0 K_1, K_2 − w K_1²).
pub fn face_stiffness(slices: &[(f64, f64)], c_hub: f64) -> (f64, f64, f64) {
    let (mut k0, mut k1, mut k2) = (0.0, 0.0, 0.0);
    for &(k, z) in slices {
        k0 += k;
        k1 += k * z;
        k2 += k * z * z;
    }
    let w = if c_hub > 0.0 {
        c_hub / (1.0 + c_hub * k0)
    } else {
        0.0
    };
    (k0 - w * k0 * k0, k1 - w * k0 * k1, k2 - w * k1 * k1)
}

/// The System `sys` for modes and Campbell diagrams with the mesh laws of `params` (THEORY.md
/// §D.6): each mesh at the mean stiffness of its law at the run's initial pinion torque (the
/// System's own stiffness without a law), and a mesh with `slices` > 1 as its slices at their
/// mean stiffness (secant, or tangent when the law's stiffness and `face` share are the
/// tangent's) with the hub twist in series: its translational stiffness k (the single
/// spring's), its tilt stiffness (k_p b²/12 (1 − 1/n²) for a uniform face, k_p the tooth
/// pairs' stiffness, which the body twist about the axis does not soften) and their coupling
/// ([`MeshFace`]). With `slices` = 1 (or none) and no stiffness law the System is returned
/// unchanged. The force–deflection law is refused with slices > 1, as in a run.
pub fn at_face_slices(sys: &System, params: &DynamicsParams) -> Result<System, DynamicsError> {
    let prep = super::setup::prepare(sys, params)?;
    let mut out = sys.clone();
    for (start, len) in super::slices::groups(&prep.meshes) {
        let first = &prep.meshes[start];
        let m = &mut out.meshes[first.parent];
        if len == 1 {
            m.mesh_stiffness = first.k_mean;
            m.face = None;
            continue;
        }
        let slices: Vec<(f64, f64)> = prep.meshes[start..start + len]
            .iter()
            .map(|p| (p.k_mean, p.zeta))
            .collect();
        let (k_gg, k_gh, k_hh) = face_stiffness(&slices, first.twist);
        m.mesh_stiffness = k_gg;
        m.face = Some(MeshFace {
            h: super::slices::tilt_vector(m),
            k_gh,
            k_hh,
        });
    }
    Ok(out)
}
