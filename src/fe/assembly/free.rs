//! The free-motion check of an assembled model and its allowed rigid modes.
//!
//! Every ground spring (bearing direction, brake) and every mesh at its mean stiffness enters
//! the rigid-coordinate test of [`crate::fe::constraint`]. Rigid rolling of a train carrying a
//! load inertia is allowed and returned M-orthonormal; every other free motion is refused.

use crate::fe::constraint::{free_motions, Spring};
use crate::fe::sparse::mul_vec;
use crate::fe::{Brake, FeError, GroundSpring, MeshCoupling, Node, ShaftInfo};
use crate::model::GearboxSpec;
use faer::sparse::SparseColMat;

/// The parts of an assembled model the free-motion check reads.
pub(super) struct Supports<'a> {
    /// Nodes of the model.
    pub nodes: &'a [Node],
    /// Shafts of the model.
    pub shafts: &'a [ShaftInfo],
    /// Bearings (ground springs per node DOF).
    pub bearings: &'a [GroundSpring],
    /// Torsional brakes.
    pub brakes: &'a [Brake],
    /// Meshes, at their mean stiffness.
    pub meshes: &'a [MeshCoupling],
}

/// Refuse free motions other than rigid rolling of a loaded train; return the allowed rigid
/// modes, M-orthonormal (Gram–Schmidt in the M inner product, M in kg, kg·m²).
pub(super) fn rigid_modes(
    spec: &GearboxSpec,
    parts: &Supports,
    mass: &SparseColMat<usize, f64>,
) -> Result<Vec<Vec<f64>>, FeError> {
    let Supports {
        nodes,
        shafts,
        bearings,
        brakes,
        meshes,
    } = *parts;
    let mids: Vec<f64> = spec.shafts.iter().map(|s| 0.5 * s.length()).collect();
    let node_of = |dof: usize| {
        let nd = &nodes[dof / 6];
        (nd.shaft, nd.position - mids[nd.shaft])
    };
    // ground springs (bearing directions and brakes), each acting on one DOF
    let mut ground: Vec<(f64, [(usize, f64); 1])> = Vec::new();
    for b in bearings {
        for d in (0..6).filter(|&d| b.stiffness[d] > 0.0) {
            ground.push((b.stiffness[d], [(6 * b.node + d, 1.0)]));
        }
    }
    ground.extend(brakes.iter().map(|b| (b.stiffness, [(b.dof, 1.0)])));
    let mut springs: Vec<Spring> = ground
        .iter()
        .map(|(k, d)| Spring { k: *k, dofs: d })
        .collect();
    springs.extend(meshes.iter().map(|m| Spring {
        k: m.mesh_stiffness,
        dofs: &m.g,
    }));
    let motions = free_motions(shafts.len(), &node_of, &springs)?;
    let names: Vec<String> = shafts.iter().map(|s| s.name.clone()).collect();
    let has_load = |s: usize| spec.loads.iter().any(|l| l.shaft == names[s]);
    let mut refused = Vec::new();
    let mut rigid = Vec::new();
    let node_list: Vec<(usize, f64)> = (0..nodes.len()).map(|n| node_of(6 * n)).collect();
    for fm in &motions {
        if fm.is_rolling() && fm.entries.iter().any(|e| has_load(e.0)) {
            rigid.push(fm.to_dofs(&node_list));
        } else {
            refused.push(fm.describe(&names));
        }
    }
    if !refused.is_empty() {
        return Err(FeError::Unconstrained {
            motions: refused.join("; "),
        });
    }
    Ok(m_orthonormal(rigid, mass))
}

/// Gram–Schmidt (twice) of `vectors` in the inner product of `mass`; drops null vectors.
fn m_orthonormal(vectors: Vec<Vec<f64>>, mass: &SparseColMat<usize, f64>) -> Vec<Vec<f64>> {
    let n = mass.nrows();
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut mv = vec![0.0; n];
    for mut v in vectors {
        for _ in 0..2 {
            for r in &out {
                mul_vec(mass, r, &mut mv);
                let c: f64 = v.iter().zip(&mv).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(r).for_each(|(a, b)| *a -= c * b);
            }
        }
        mul_vec(mass, &v, &mut mv);
        let nrm: f64 = v.iter().zip(&mv).map(|(a, b)| a * b).sum::<f64>().sqrt();
        if nrm > 0.0 {
            v.iter_mut().for_each(|a| *a /= nrm);
            out.push(v);
        }
    }
    out
}
