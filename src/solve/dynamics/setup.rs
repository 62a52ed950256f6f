//! Preparation of a run: kinematics, mesh laws, torque scaling, statics, the full space.

use super::laws::MeshRt;
use super::laws::{ELaw, KLaw};
use super::skyline::Skyline;
use super::space::{Csr, PairOp, Space};
use super::{
    DampingModel, DynamicsError, DynamicsParams, InitialState, MeshDamping, Reduction,
    StiffnessFrame,
};
use crate::fe::sparse::{from_triplets, mul_vec, triplets_of};
use crate::fe::System;
use crate::solve::campbell::shaft_speed_ratios;
use crate::solve::oned::MeshStiffness;
use crate::solve::statics::statics_with_force;
use crate::table::PhaseTable;
use faer::sparse::{SparseColMat, Triplet};
use std::f64::consts::PI;

/// A mesh prepared independently of the integration space (full-model vectors).
#[derive(Clone, Debug)]
pub(crate) struct MeshPrep {
    pub name: String,
    pub k: KLaw,
    pub b: f64,
    pub c: f64,
    pub k_mean: f64,
    pub teeth: u32,
    pub ratio: f64,
    pub cycles_per_rad: f64,
    pub torque_ratio: f64,
    pub g: Vec<(usize, f64)>,
    pub dte: Vec<(usize, f64)>,
    /// STE displacement excitation along the normal (m).
    pub e: ELaw,
    /// Its value at t = 0 (m).
    pub e0: f64,
    /// Index of the System mesh this spring belongs to (–).
    pub parent: usize,
    /// Constant flank separation of a slice along the normal, added to e (m; THEORY.md §D.6).
    pub gap: f64,
    /// Axial offset of the slice from the face centre (m); 0 for a single spring.
    pub zeta: f64,
    /// Hub-twist compliance in series with the mesh's slices (m/N along the normal; THEORY.md
    /// §D.6), carried by the first slice of a sliced mesh only; 0 otherwise.
    pub twist: f64,
}

/// Kinematics and loads of a run.
#[derive(Clone, Debug)]
pub(crate) struct Prep {
    pub meshes: Vec<MeshPrep>,
    /// Reference force vector (relieved of rigid rolling) (N, N·m).
    pub force: Vec<f64>,
    /// T_ref: the System's total input torque (N·m); 1 when no profile.
    pub torque_ref: f64,
    /// The System's total input torque (N·m).
    pub input_torque: f64,
    /// Modal damping ratio, if any.
    pub modal_ratio: Option<f64>,
    pub warnings: Vec<String>,
}

fn law_err(
    mesh: &str,
    what: &'static str,
    value: f64,
    unit: &'static str,
    range: &'static str,
) -> DynamicsError {
    DynamicsError::MeshLaw {
        mesh: mesh.to_string(),
        what,
        value,
        unit,
        range,
    }
}

/// Scale a table's values by `f`.
fn scaled(t: &PhaseTable, f: f64) -> PhaseTable {
    PhaseTable {
        torques: t.torques.clone(),
        n: t.n,
        values: t.values.iter().map(|v| v * f).collect(),
    }
}

/// Mesh laws, kinematics and the reference force.
pub(crate) fn prepare(sys: &System, p: &DynamicsParams) -> Result<Prep, DynamicsError> {
    if p.meshes.len() > sys.meshes.len() {
        return Err(DynamicsError::TooManyLaws {
            given: p.meshes.len(),
            meshes: sys.meshes.len(),
        });
    }
    let mut warnings = Vec::new();
    let input_shaft = sys
        .input_dofs
        .first()
        .map_or(0, |&d| sys.nodes[d / 6].shaft);
    if sys.input_dofs.is_empty() {
        warnings.push(format!(
            "the gearbox has no input torque; the speed profile is taken as the speed of shaft `{}`",
            sys.shafts[input_shaft].name
        ));
    }
    let ratios = shaft_speed_ratios(sys, input_shaft);
    let t_in: f64 = sys.input_dofs.iter().map(|&d| sys.force[d]).sum();
    let torque_ref = match &p.torque {
        Some(tp) => {
            tp.validate()?;
            if t_in == 0.0 || !t_in.is_finite() {
                return Err(DynamicsError::NoInputTorque { total: t_in });
            }
            t_in
        }
        None => 1.0,
    };
    let t0 = p.torque.as_ref().map_or(t_in, |tp| tp.torque(0.0));
    let mut meshes = Vec::with_capacity(sys.meshes.len());
    for (j, m) in sys.meshes.iter().enumerate() {
        let law = p.meshes.get(j).cloned().unwrap_or_default();
        let nz = m.geometry.normal[2];
        let cos2 = (1.0 - nz * nz).max(1e-12);
        let conv = match law.frame {
            StiffnessFrame::Transverse => 1.0 / cos2,
            StiffnessFrame::Normal => 1.0,
        };
        let ratio = ratios[sys.nodes[m.nodes[0]].shaft].unwrap_or(1.0);
        if ratio * m.driving * t_in < 0.0 {
            warnings.push(format!(
                "mesh `{}`: its pinion turns about {}z with the input but the mesh is set up for the pinion driving about {}z; the input torque loads its back flanks (negative mesh force)",
                m.name,
                if ratio * t_in.signum() > 0.0 { "+" } else { "−" },
                if m.driving > 0.0 { "+" } else { "−" }
            ));
        }
        let torque_ratio = 1.0 / ratio.abs();
        let k = match &law.stiffness {
            None => KLaw::Const(m.mesh_stiffness),
            Some(MeshStiffness::Constant(v)) => {
                if !(v.is_finite() && *v > 0.0) {
                    return Err(law_err(&m.name, "stiffness", *v, "N/m", "> 0 N/m"));
                }
                KLaw::Const(v * conv)
            }
            Some(MeshStiffness::Table(t)) => {
                if let Some(i) = t.values.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
                    return Err(law_err(
                        &m.name,
                        "stiffness table value",
                        t.values[i],
                        "N/m",
                        "> 0 N/m",
                    ));
                }
                match (t.torque_count(), &p.torque) {
                    (1, _) => KLaw::Row(t.row(0).iter().map(|v| v * conv).collect()),
                    (_, None) => KLaw::Row(
                        t.at_torque(t_in.abs() * torque_ratio)
                            .iter()
                            .map(|v| v * conv)
                            .collect(),
                    ),
                    (_, Some(tp)) if tp.is_constant() => KLaw::Row(
                        t.at_torque(tp.torque(0.0).abs() * torque_ratio)
                            .iter()
                            .map(|v| v * conv)
                            .collect(),
                    ),
                    _ => KLaw::Table(scaled(t, conv)),
                }
            }
        };
        // The force–deflection law (THEORY.md §A.9) replaces the linear law when given.
        let k = match &law.fdf {
            Some(f) => {
                super::fdf::klaw(&m.name, &law, f, cos2.sqrt(), torque_ratio, t_in, &p.torque)?
            }
            None => k,
        };
        let b = law.backlash.unwrap_or(m.backlash);
        if !(b.is_finite() && b >= 0.0) {
            return Err(law_err(&m.name, "backlash", b, "m", "≥ 0 m"));
        }
        let k_mean = k.mean_at(t0.abs() * torque_ratio);
        let c = match law.damping {
            None => m.mesh_damping,
            Some(MeshDamping::Constant(c)) => {
                if !(c.is_finite() && c >= 0.0) {
                    return Err(law_err(&m.name, "damping", c, "N·s/m", "≥ 0 N·s/m"));
                }
                c
            }
            Some(MeshDamping::Ratio(z)) => {
                if !(z.is_finite() && (0.0..=1.0).contains(&z)) {
                    return Err(law_err(&m.name, "damping ratio", z, "", "0–1"));
                }
                2.0 * z * (k_mean * modal_mass(sys, &m.g)?).sqrt()
            }
        };
        let e = match &law.ste {
            None => ELaw::None,
            Some(t) => excitation(&m.name, t, cos2.sqrt(), torque_ratio, t_in, &p.torque)?,
        };
        // Transverse DTE: the θz entries of g divided by cos β_b.
        let cb = cos2.sqrt();
        let dte =
            m.g.iter()
                .filter(|e| e.0 % 6 == 5)
                .map(|&(i, v)| (i, v / cb))
                .collect();
        let faces = law.slices.unwrap_or_default();
        faces.validate(&m.name, law.face.as_ref())?;
        let whole = MeshPrep {
            name: m.name.clone(),
            k,
            b,
            c,
            k_mean,
            teeth: m.pinion_teeth,
            ratio,
            cycles_per_rad: m.pinion_teeth as f64 * ratio.abs() / (2.0 * PI),
            torque_ratio,
            g: m.g.clone(),
            dte,
            e0: e.eval(0.0, t0.abs() * torque_ratio).0,
            e,
            parent: j,
            gap: 0.0,
            zeta: 0.0,
            twist: 0.0,
        };
        meshes.extend(super::slices::expand(
            m,
            j,
            whole,
            &faces,
            t0.abs() * torque_ratio,
            law.face.as_ref(),
        )?);
    }
    // Reference force, relieved of rigid rolling.
    let mut force = sys.force.clone();
    relieve(sys, &mut force);
    let modal_ratio = match (p.damping, &sys.damping_spec) {
        (DampingModel::Modal { ratio }, _) => Some(ratio),
        (DampingModel::System, crate::model::DampingSpec::Modal { ratio }) => Some(*ratio),
        _ => None,
    };
    if let Some(r) = modal_ratio {
        if !(r.is_finite() && (0.0..1.0).contains(&r)) {
            return Err(DynamicsError::Param {
                what: "modal damping ratio",
                value: r,
                range: "0–1",
            });
        }
    }
    Ok(Prep {
        meshes,
        force,
        torque_ref,
        input_torque: t_in,
        modal_ratio,
        warnings,
    })
}

/// F → F − MΦ_rΦ_rᵀF for the System's rigid rolling modes.
pub(crate) fn relieve(sys: &System, f: &mut [f64]) {
    let mut mp = vec![0.0; sys.n_dof];
    for phi in &sys.rigid_modes {
        let a: f64 = phi.iter().zip(f.iter()).map(|(x, y)| x * y).sum();
        mul_vec(&sys.mass, phi, &mut mp);
        f.iter_mut().zip(&mp).for_each(|(fi, m)| *fi -= a * m);
    }
}

/// Modal mass of a mesh, 1/(gᵀM⁻¹g) (kg).
fn modal_mass(sys: &System, g: &[(usize, f64)]) -> Result<f64, DynamicsError> {
    let m = Skyline::factor(&sys.mass)
        .ok_or_else(|| DynamicsError::Numeric("the mass matrix is not positive definite".into()))?;
    let mut x = vec![0.0; sys.n_dof];
    for &(i, v) in g {
        x[i] += v;
    }
    m.solve_in_place(&mut x);
    let c: f64 = g.iter().map(|&(i, v)| v * x[i]).sum();
    Ok(1.0 / c)
}

/// Static states with mean mesh stiffness.
#[derive(Clone, Debug)]
pub(crate) struct StaticParts {
    /// Under the reference force (m, rad).
    pub u1: Vec<f64>,
    /// Under the backlash offsets Σ k̄ b g of drive contact (m, rad).
    pub ub: Vec<f64>,
    /// Under the excitation offsets Σ k̄ e(0) g (m, rad).
    pub ue: Vec<f64>,
    /// The hub twist of each spring's mesh in the three states (m; THEORY.md §D.6; 0 for a
    /// mesh without one).
    pub twist: [Vec<f64>; 3],
}

impl StaticParts {
    /// The hub twist (m) of spring `j` in the static state at load scale `s` (–).
    pub(crate) fn twist_at(&self, j: usize, s: f64) -> f64 {
        s * self.twist[0][j] + sign(s) * self.twist[1][j] + self.twist[2][j]
    }
}

/// The static state at load scale s is s·u1 + sign(s)·u_b + u_e (the mesh force
/// k̄(δ − t − e − b), t the hub twist of a sliced mesh, THEORY.md §D.6).
pub(crate) fn static_parts(
    sys: &System,
    meshes: &[MeshPrep],
    force: &[f64],
) -> Result<StaticParts, DynamicsError> {
    let mut s2 = sys.clone();
    s2.meshes = expanded_couplings(sys, meshes);
    let tw = super::slices::twist_groups(meshes);
    let springs = |o: &dyn Fn(&MeshPrep) -> f64| -> Vec<super::slices::StaticSpring> {
        meshes
            .iter()
            .map(|p| (p.k_mean, p.g.as_slice(), o(p)))
            .collect()
    };
    let solve = |f: &[f64]| -> Result<Vec<f64>, DynamicsError> {
        if f.iter().any(|&v| v != 0.0) {
            Ok(statics_with_force(&s2, f)?.displacement)
        } else {
            Ok(vec![0.0; sys.n_dof])
        }
    };
    let (u1, t1) = super::slices::twisted_statics(&springs(&|_| 0.0), &tw, force, solve)?;
    let mut fb = vec![0.0; sys.n_dof];
    for p in meshes {
        for &(i, v) in &p.g {
            fb[i] += p.k_mean * p.b * v;
        }
    }
    let (ub, tb) = super::slices::twisted_statics(&springs(&|p| p.b), &tw, &fb, solve)?;
    let mut fe = vec![0.0; sys.n_dof];
    for p in meshes {
        for &(i, v) in &p.g {
            fe[i] += p.k_mean * (p.e0 + p.gap) * v;
        }
    }
    let (ue, te) = super::slices::twisted_statics(&springs(&|p| p.e0 + p.gap), &tw, &fe, solve)?;
    Ok(StaticParts {
        u1,
        ub,
        ue,
        twist: [t1, tb, te],
    })
}

/// The System's mesh couplings as the prepared springs (slices included): each a copy of its
/// System mesh with the spring's own vector g, mean stiffness and dead zone.
pub(crate) fn expanded_couplings(
    sys: &System,
    meshes: &[MeshPrep],
) -> Vec<crate::fe::MeshCoupling> {
    meshes
        .iter()
        .map(|p| {
            let mut c = sys.meshes[p.parent].clone();
            c.name = p.name.clone();
            c.g = p.g.clone();
            c.mesh_stiffness = p.k_mean;
            c.backlash = p.b;
            c
        })
        .collect()
}

/// Sum of sparse matrices with scales.
pub(crate) fn combine(
    n: usize,
    parts: &[(&SparseColMat<usize, f64>, f64)],
) -> SparseColMat<usize, f64> {
    let mut t: Vec<Triplet<usize, usize, f64>> = Vec::new();
    for (a, s) in parts {
        if *s != 0.0 {
            t.extend(
                triplets_of(a)
                    .into_iter()
                    .map(|e| Triplet::new(e.row, e.col, e.val * s)),
            );
        }
    }
    from_triplets(n, &t)
}

/// The full space: K0, C0, M, A = K0 + a0 M + a1 C0.
pub(crate) fn full_space(
    sys: &System,
    force: Vec<f64>,
    a0: f64,
    a1: f64,
    springs: usize,
) -> Result<Space, DynamicsError> {
    let n = sys.n_dof;
    let a = combine(
        n,
        &[(&sys.stiffness, 1.0), (&sys.mass, a0), (&sys.damping, a1)],
    );
    let solver = Skyline::factor(&a).ok_or_else(|| {
        DynamicsError::Numeric(
            "the effective matrix K0 + 4M/Δt² + 2C/Δt is not positive definite".into(),
        )
    })?;
    let mass_solver = Skyline::factor(&sys.mass)
        .ok_or_else(|| DynamicsError::Numeric("the mass matrix is not positive definite".into()))?;
    let stiff = Csr::from_symmetric(&sys.stiffness);
    let op = PairOp::new(&stiff, &Csr::from_symmetric(&sys.damping));
    Ok(Space {
        n,
        mass: Csr::from_symmetric(&sys.mass),
        stiff,
        op,
        solver,
        mass_solver: Some(mass_solver),
        force,
        basis: None,
        full_mass: None,
        kappa: vec![0.0; springs],
        static_diag: None,
        lowrank: None,
        dense_inverse: None,
        reduced: None,
    })
}

/// The initial state (x, v) in the space.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_state(
    sys: &System,
    space: &Space,
    initial: &InitialState,
    meshes: &[MeshRt],
    groups: &[(usize, usize)],
    e0: &[f64],
    s0: f64,
    st: &StaticParts,
) -> Result<(Vec<f64>, Vec<f64>), DynamicsError> {
    let n = space.n;
    match initial {
        InitialState::Rest => Ok((vec![0.0; n], vec![0.0; n])),
        InitialState::Static => match &space.static_diag {
            None => Ok((
                (0..n)
                    .map(|i| s0 * st.u1[i] + sign(s0) * st.ub[i] + st.ue[i])
                    .collect(),
                vec![0.0; n],
            )),
            Some(lam) => {
                // Static equilibrium of the reduced model itself:
                // Λη = s0·F_r + Σ κ·(b·sign(s0) + e(0))·g_r, with the hub twist of a sliced
                // mesh in series with its slices (THEORY.md §D.6).
                let mut rhs: Vec<f64> = space.force.iter().map(|f| s0 * f).collect();
                let mut springs = Vec::with_capacity(meshes.len());
                for (m, e) in meshes.iter().zip(e0) {
                    let o = m.b * sign(s0) + e;
                    for &(i, gv) in &m.g {
                        rhs[i] += m.kappa * o * gv;
                    }
                    springs.push((m.kappa, m.g.as_slice(), o));
                }
                let tw: Vec<(usize, usize, f64)> = groups
                    .iter()
                    .filter(|&&(start, len)| len > 1 && meshes[start].twist > 0.0)
                    .map(|&(start, len)| (start, len, meshes[start].twist))
                    .collect();
                let lmax = lam.iter().fold(0.0f64, |a, b| a.max(*b));
                let solve = |r: &[f64]| -> Result<Vec<f64>, DynamicsError> {
                    Ok(r.iter()
                        .zip(lam)
                        .map(|(r, l)| if *l > 1e-12 * lmax { r / l } else { 0.0 })
                        .collect())
                };
                let (x, _) = super::slices::twisted_statics(&springs, &tw, &rhs, solve)?;
                Ok((x, vec![0.0; n]))
            }
        },
        InitialState::Given {
            displacement,
            velocity,
        } => {
            for (what, vv) in [("displacement", displacement), ("velocity", velocity)] {
                if vv.len() != sys.n_dof || vv.iter().any(|a| !a.is_finite()) {
                    return Err(DynamicsError::Initial {
                        what,
                        got: vv.len(),
                        need: sys.n_dof,
                    });
                }
            }
            Ok((space.project(displacement), space.project(velocity)))
        }
    }
}

/// Modal damping ζ on the full model's modes below `f_cut` (Hz), with mean mesh stiffness, as
/// the low-rank term MΦ·diag(2ζω)·ΦᵀM (the fe helper's `modal_damping`, without forming the
/// dense matrix). Faster modes stay undamped: the step cannot resolve them. Returns the count.
pub(crate) fn add_modal_damping(
    sys: &System,
    prep: &Prep,
    space: &mut Space,
    zeta: f64,
    f_cut: f64,
    a1: f64,
) -> Result<usize, DynamicsError> {
    let mut t = triplets_of(&sys.stiffness);
    for m in &prep.meshes {
        crate::fe::sparse::add_rank_one(&mut t, &m.g, m.k_mean);
    }
    let kbar = from_triplets(sys.n_dof, &t);
    let modes = super::reduction::free_modes(&kbar, sys, super::Reduction::Cutoff(f_cut))?;
    let sigma = (2.0 * PI).powi(2) * 1e-6;
    let (mut u, mut d) = (Vec::new(), Vec::new());
    for (lam, phi) in modes.values.iter().zip(&modes.vectors) {
        if *lam > sigma && zeta > 0.0 {
            let mut mp = vec![0.0; sys.n_dof];
            mul_vec(&sys.mass, phi, &mut mp);
            u.push(mp);
            d.push(2.0 * zeta * lam.sqrt());
        }
    }
    let count = u.len();
    if count > 0 {
        space
            .add_modal_damping(u, d, a1)
            .map_err(DynamicsError::Numeric)?;
    }
    Ok(count)
}

/// Sign of a load scale: 1, −1, or 0 at zero load (no flank in contact: the centred gap).
pub(crate) fn sign(s: f64) -> f64 {
    if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The STE excitation of mesh `mesh` from a transverse STE table `t` (m): zero-mean rows
/// (only the fluctuation excites; the mean is the load deflection the spring already carries,
/// as in the 1D model) converted to the normal by cos β_b, sliced at the torque when it is
/// constant.
fn excitation(
    mesh: &str,
    t: &PhaseTable,
    cb: f64,
    torque_ratio: f64,
    t_in: f64,
    profile: &Option<crate::sweep::TorqueProfile>,
) -> Result<ELaw, DynamicsError> {
    if let Some(i) = t.values.iter().position(|v| !v.is_finite()) {
        return Err(law_err(mesh, "STE table value", t.values[i], "m", "finite"));
    }
    let zero_mean = |row: Vec<f64>| {
        let m = row.iter().sum::<f64>() / row.len() as f64;
        row.into_iter().map(|v| (v - m) * cb).collect::<Vec<f64>>()
    };
    Ok(match (t.torque_count(), profile) {
        (1, _) => ELaw::Row(zero_mean(t.row(0).to_vec())),
        (_, None) => ELaw::Row(zero_mean(t.at_torque(t_in.abs() * torque_ratio))),
        (_, Some(tp)) if tp.is_constant() => {
            ELaw::Row(zero_mean(t.at_torque(tp.torque(0.0).abs() * torque_ratio)))
        }
        _ => ELaw::Table(
            t.torques.clone(),
            (0..t.torque_count())
                .map(|j| zero_mean(t.row(j).to_vec()))
                .collect(),
        ),
    })
}

/// Check the run parameters' ranges.
pub(crate) fn check_params(p: &DynamicsParams) -> Result<(), DynamicsError> {
    let spm = p.steps_per_mesh.unwrap_or(1.0);
    if !(1.0..=1e5).contains(&spm) {
        return Err(DynamicsError::Param {
            what: "steps_per_mesh",
            value: spm,
            range: "1–100000 steps per mesh period",
        });
    }
    if p.every == 0 {
        return Err(DynamicsError::Param {
            what: "every",
            value: 0.0,
            range: "≥ 1 step",
        });
    }
    match p.reduction {
        Reduction::Full => {}
        Reduction::Modes(n) if n >= 1 => {}
        Reduction::Modes(n) => {
            return Err(DynamicsError::Param {
                what: "reduction modes",
                value: n as f64,
                range: "≥ 1 mode",
            })
        }
        Reduction::Cutoff(f) if f.is_finite() && f > 0.0 => {}
        Reduction::Cutoff(f) => {
            return Err(DynamicsError::Param {
                what: "reduction cutoff",
                value: f,
                range: "> 0 Hz",
            })
        }
    }
    // Tooth friction (THEORY.md §A.11): μ 0–1, band (0, 0.1] base pitches, a valid path.
    for (i, f) in p.meshes.iter().enumerate() {
        if let Some(f) = &f.friction {
            f.validate()
                .map_err(|e| DynamicsError::Numeric(format!("mesh {i}: {e}")))?;
        }
    }
    Ok(())
}
