//! Static deflection under the input torque with every mesh at its mean stiffness:
//! K̄ u = f, K̄ = K0 + Σ k_mean g gᵀ.
//!
//! **Free rolling (inertia relief).** When the model keeps allowed rigid rolling modes Φ_r
//! (a train carrying a load inertia and no brake), an unbalanced torque accelerates the train
//! uniformly. The elastic part then solves K̄ u = f − MΦ_r Φ_rᵀ f (the d'Alembert forces of that
//! acceleration are included), with u made M-orthogonal to Φ_r. The singular K̄ is made
//! definite by penalty springs on one θz DOF per rolling mode; because the right-hand side is
//! orthogonal to Φ_r those springs carry no force, so the solution is unchanged.
//!
//! **Section forces** are the resultants exerted by the part of the shaft at higher z on the part
//! at lower z (the positive-face convention): tension and a torque vector along +z are positive.
//! A shaft driven by +T at its start therefore carries torque −T up to its gear.
//!
//! **Misalignment** (convention shared with the STE/LTCA stage). f (m) is the separation of the
//! two flanks along the contact normal, varying linearly across the face: from 0 at the face end
//! with the lower axial coordinate z to f at the other end (f < 0: gap |f|·(1 − z/b)).
//! Derivation: a relative small rotation Δθ = θ1 − θ2 of the gear bodies (rigid disks on their
//! nodes) changes the compression at a point r of the contact by Δθ·(r × n). Along the contact
//! line ℓ (in the plane of action, perpendicular to n; scaled to unit z component,
//! ℓ = e_z − (n_z/|n_t|) t̂ with t̂ the transverse line of action), the compression changes by
//! Δθ·(ℓ × n) per unit z, so the separation slope is −Δθ·(ℓ × n) and f = −b Δθ·(ℓ × n) with b
//! the contact face width. Only the rotation about the normal of the plane of action
//! m = t̂ × e_z contributes: f = b (Δθ·m)/cos β_b. For spur gears f = b Δθ·m. Relative
//! translations and twist change the compression uniformly and are in δ, not in f.
//! Neglected: the same rotation also shifts the gap between different contact lines by
//! (Δθ·m) sin β_b × (their distance along t̂), which a z-only gap cannot express.

use crate::fe::mesh::{cross, dot, separation_slope};
use crate::fe::sparse::{from_triplets, mul_vec, triplets_of};
use crate::fe::timoshenko;
use crate::fe::{FeError, System};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Displacement of one node.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NodeDisplacement {
    /// Shaft name.
    pub shaft: String,
    /// Axial position on the shaft (m).
    pub position: f64,
    /// [ux, uy, uz (m), θx, θy, θz (rad)].
    pub u: [f64; 6],
}

/// Force of a ground spring on the shaft.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BearingReaction {
    /// Bearing name.
    pub name: String,
    /// [Fx, Fy, Fz (N), Mx, My (N·m), 0] exerted by the bearing on the shaft.
    pub force: [f64; 6],
}

/// Section resultants at one station (positive-face convention, module doc).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SectionForces {
    /// Axial position on the shaft (m).
    pub position: f64,
    /// Shear force in x (N).
    pub shear_x: f64,
    /// Shear force in y (N).
    pub shear_y: f64,
    /// Axial force, tension positive (N).
    pub axial: f64,
    /// Bending moment about x (N·m).
    pub moment_x: f64,
    /// Bending moment about y (N·m).
    pub moment_y: f64,
    /// Torque about +z (N·m).
    pub torque: f64,
}

/// Section resultants along one shaft: both ends of every element.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShaftLoads {
    /// Shaft name.
    pub name: String,
    /// Stations in axial order (two per element).
    pub stations: Vec<SectionForces>,
}

/// Static state of one mesh.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshStatics {
    /// Mesh name.
    pub name: String,
    /// Mesh deflection δ = gᵀu (m), positive when the drive flanks are compressed.
    pub deflection: f64,
    /// Normal mesh force k_mean δ (N).
    pub force: f64,
    /// Misalignment f (m), convention in the module doc.
    pub misalignment: f64,
    /// Relative rotation θ1 − θ2 of the gear nodes (rad).
    pub relative_rotation: [f64; 3],
    /// Relative rotation about the normal of the plane of action m = t̂ × e_z (rad).
    pub tilt_in_plane_of_action: f64,
    /// Contact face width used for f (m).
    pub face_width: f64,
    /// True when the drive flanks carry the load (δ ≥ 0); false means the static torque loads
    /// the back flanks, i.e. the mesh's `driving` direction is set opposite to the torque flow.
    pub drive_flank: bool,
}

/// Result of [`statics`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticResults {
    /// Full displacement vector (m, rad).
    pub displacement: Vec<f64>,
    /// Per node.
    pub nodes: Vec<NodeDisplacement>,
    /// Per bearing.
    pub bearings: Vec<BearingReaction>,
    /// Reaction torque of each brake on its shaft (N·m).
    pub brake_torques: Vec<f64>,
    /// Per shaft section resultants.
    pub shafts: Vec<ShaftLoads>,
    /// Per mesh.
    pub meshes: Vec<MeshStatics>,
    /// Rigid rolling accelerations (modal coordinates, 1/s²·√kg·m) under inertia relief.
    pub rigid_accelerations: Vec<f64>,
}

/// Static solution under the system's own force vector (input and load torques).
pub fn statics(sys: &System) -> Result<StaticResults, FeError> {
    statics_with_force(sys, &sys.force)
}

/// Static solution under a given force vector `f` (N, N·m) of length n_dof.
pub fn statics_with_force(sys: &System, f: &[f64]) -> Result<StaticResults, FeError> {
    let n = sys.n_dof;
    if f.len() != n {
        return Err(FeError::Numeric(format!(
            "force vector has {} entries, the model has {n} DOFs",
            f.len()
        )));
    }
    let mut t = triplets_of(&sys.stiffness_with_mean_mesh());
    let mut rhs = f.to_vec();
    let mut mphi: Vec<Vec<f64>> = Vec::new();
    let mut accel = Vec::new();
    if !sys.rigid_modes.is_empty() {
        let kmax = t
            .iter()
            .filter(|e| e.row == e.col)
            .fold(0.0f64, |m, e| m.max(e.val.abs()));
        let mut chosen = Vec::new();
        for phi in &sys.rigid_modes {
            let mut mp = vec![0.0; n];
            mul_vec(&sys.mass, phi, &mut mp);
            let a: f64 = dot_n(phi, f);
            accel.push(a);
            rhs.iter_mut().zip(&mp).for_each(|(r, m)| *r -= a * m);
            let mut best = None;
            for (i, &v) in phi.iter().enumerate() {
                if i % 6 == 5
                    && !chosen.contains(&i)
                    && best.is_none_or(|b: usize| v.abs() > phi[b].abs())
                {
                    best = Some(i);
                }
            }
            if let Some(i) = best {
                chosen.push(i);
                t.push(faer::sparse::Triplet::new(i, i, kmax));
            }
            mphi.push(mp);
        }
    }
    let k = from_triplets(n, &t);
    let llt = k.sp_cholesky(Side::Lower).map_err(|_| {
        FeError::Numeric("the static stiffness matrix is not positive definite".into())
    })?;
    let mut x = Mat::<f64>::from_fn(n, 1, |i, _| rhs[i]);
    llt.solve_in_place(x.as_mut());
    let mut u: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    for (phi, mp) in sys.rigid_modes.iter().zip(&mphi) {
        let c = dot_n(mp, &u);
        u.iter_mut().zip(phi).for_each(|(a, b)| *a -= c * b);
    }
    Ok(collect(sys, u, accel))
}

fn dot_n(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn collect(sys: &System, u: Vec<f64>, rigid_accelerations: Vec<f64>) -> StaticResults {
    let nodes = sys
        .nodes
        .iter()
        .enumerate()
        .map(|(i, nd)| NodeDisplacement {
            shaft: sys.shafts[nd.shaft].name.clone(),
            position: nd.position,
            u: std::array::from_fn(|d| u[6 * i + d]),
        })
        .collect();
    let bearings = sys
        .bearings
        .iter()
        .map(|b| BearingReaction {
            name: b.name.clone(),
            force: std::array::from_fn(|d| -b.stiffness[d] * u[6 * b.node + d]),
        })
        .collect();
    let brake_torques = sys.brakes.iter().map(|b| -b.stiffness * u[b.dof]).collect();
    let shafts = sys
        .shafts
        .iter()
        .map(|s| {
            let mut stations = Vec::with_capacity(2 * s.elements.len());
            for &ei in &s.elements {
                let el = &sys.elements[ei];
                let ke = timoshenko::stiffness(&el.section, &el.material, el.length);
                let ue: Vec<f64> = (0..12).map(|i| u[6 * el.nodes[i / 6] + i % 6]).collect();
                let fe: Vec<f64> = (0..12)
                    .map(|i| (0..12).map(|j| ke[(i, j)] * ue[j]).sum())
                    .collect();
                let st = |pos: f64, s: f64, o: usize| SectionForces {
                    position: pos,
                    shear_x: s * fe[o],
                    shear_y: s * fe[o + 1],
                    axial: s * fe[o + 2],
                    moment_x: s * fe[o + 3],
                    moment_y: s * fe[o + 4],
                    torque: s * fe[o + 5],
                };
                stations.push(st(sys.nodes[el.nodes[0]].position, -1.0, 0));
                stations.push(st(sys.nodes[el.nodes[1]].position, 1.0, 6));
            }
            ShaftLoads {
                name: s.name.clone(),
                stations,
            }
        })
        .collect();
    let meshes = sys
        .meshes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let d = sys.mesh_deflection(i, &u);
            let [n1, n2] = m.nodes;
            let dth: [f64; 3] = std::array::from_fn(|k| u[6 * n1 + 3 + k] - u[6 * n2 + 3 + k]);
            let nrm = m.geometry.normal;
            let nt = (nrm[0] * nrm[0] + nrm[1] * nrm[1]).sqrt();
            let tline = [nrm[0] / nt, nrm[1] / nt, 0.0];
            let mvec = cross(tline, [0.0, 0.0, 1.0]);
            MeshStatics {
                name: m.name.clone(),
                deflection: d,
                force: m.mesh_stiffness * d,
                misalignment: m.face_width * separation_slope(&m.geometry, dth),
                relative_rotation: dth,
                tilt_in_plane_of_action: dot(dth, mvec),
                face_width: m.face_width,
                drive_flank: d >= 0.0,
            }
        })
        .collect();
    StaticResults {
        displacement: u,
        nodes,
        bearings,
        brake_torques,
        shafts,
        meshes,
        rigid_accelerations,
    }
}
