//! Option conversion of `box.simulate(sweep, #{ … })`: probe maps, mesh laws, damping,
//! reduction and decimation into `crate::solve::dynamics::DynamicsParams`.

use super::api_box::Gearbox;
use super::api_oned::stiffness_of;
use super::api_sweep::torque_of;
use super::args::{count, fail, type_of, Opts, RResult};
use crate::solve::dynamics::probes::{Dof, MeshQuantity, MotionKind, Probe, SectionComponent};
use crate::solve::dynamics::{
    DampingModel, DynamicsParams, FaceSlices, MeshDamping, MeshLaw, Reduction, MAX_SLICES,
};
use rhai::{Array, Dynamic, Map};

/// Options of one probe map of `simulate(…, #{ probes })`: `at` is a length.
pub const PROBE_OPTIONS: &[&str] = &[
    "mesh", "quantity", "slice", "shaft", "at [mm]", "dof", "kind", "section", "bearing",
];

/// Options of `box.simulate(sweep, #{ … })` (units declared once).
pub const SIMULATE_OPTIONS: &[&str] = &[
    "stiffness",
    "steps_per_mesh",
    "damping_ratio",
    "mesh_damping_ratio",
    "mesh_damping [Ns_per_m]",
    "probes",
    "every",
    "reduction",
    "cutoff [Hz]",
    "torque [Nm]",
    "slices",
    "crowning [um]",
    "misalignment [um]",
    "law",
    "friction",
];

fn mesh_quantity(s: &str) -> RResult<MeshQuantity> {
    Ok(match s {
        "force" | "mesh_force" => MeshQuantity::Force,
        "elastic_force" => MeshQuantity::ElasticForce,
        "deflection" => MeshQuantity::Deflection,
        "dte" => MeshQuantity::Dte,
        "stiffness" => MeshQuantity::Stiffness,
        "phase" => MeshQuantity::Phase,
        "contact" => MeshQuantity::Contact,
        "slice_load" => MeshQuantity::SliceLoad(0),
        "load_centroid" => MeshQuantity::LoadCentroid,
        "mesh_moment" | "moment" => MeshQuantity::Moment,
        "tilt" => MeshQuantity::Tilt,
        o => return fail(format!("probe: mesh quantity \"{o}\" is unknown; use force, elastic_force, deflection, dte, stiffness, phase, contact, slice_load, load_centroid, mesh_moment or tilt")),
    })
}

pub fn dof(s: &str) -> RResult<Dof> {
    Dof::from_name(s).map_or_else(
        || {
            fail(format!(
                "probe: dof \"{s}\" is unknown; use ux, uy, uz, theta_x, theta_y or theta_z"
            ))
        },
        Ok,
    )
}

/// The probes of one probe map; `slices` is the run's slice count (THEORY.md §D.6): a
/// `slice_load` probe without `slice` records every slice.
fn probe_of(v: &Dynamic, i: usize, slices: usize) -> RResult<Vec<Probe>> {
    if v.clone().into_string().is_ok_and(|s| s == "energy") {
        return Ok(vec![Probe::Energy]);
    }
    let Some(m) = v.read_lock::<Map>() else {
        return fail(format!("probe {i} must be a map (#{{ mesh, quantity }}, #{{ shaft, at, dof, kind }}, #{{ shaft, at, section }}, #{{ bearing, dof }}) or \"energy\", got {}", type_of(v)));
    };
    let what = format!("probe {i}");
    let o = Opts::new(&what, &m, PROBE_OPTIONS)?;
    if let Some(mesh) = o.str("mesh")? {
        let quantity = mesh_quantity(&o.str("quantity")?.unwrap_or_else(|| "force".into()))?;
        if quantity == MeshQuantity::SliceLoad(0) {
            let which: Vec<usize> = match o.get("slice") {
                Some(j) => {
                    let j = super::args::int(j, &format!("{what}: slice"))?;
                    if j < 0 || j as usize >= slices {
                        return fail(format!("{what}: `slice` {j} is outside the allowed range 0–{} (the run has `slices: {slices}`)", slices - 1));
                    }
                    vec![j as usize]
                }
                None => (0..slices).collect(),
            };
            return Ok(which
                .into_iter()
                .map(|j| Probe::Mesh {
                    mesh: mesh.clone(),
                    quantity: MeshQuantity::SliceLoad(j),
                })
                .collect());
        }
        if o.get("slice").is_some() {
            return fail(format!(
                "{what}: `slice` goes with `quantity: \"slice_load\"` only"
            ));
        }
        return Ok(vec![Probe::Mesh { mesh, quantity }]);
    }
    Ok(vec![probe_one(&o, &what)?])
}

fn probe_one(o: &Opts, what: &str) -> RResult<Probe> {
    if let Some(bearing) = o.str("bearing")? {
        return Ok(Probe::Bearing {
            bearing,
            dof: dof(&o.str("dof")?.unwrap_or_else(|| "uy".into()))?,
        });
    }
    let Some(shaft) = o.str("shaft")? else {
        return fail(format!(
            "{what}: give `mesh`, `shaft` (with `at`) or `bearing`"
        ));
    };
    let position = o.req_f64("at")?;
    if let Some(c) = o.str("section")? {
        let component = match c.as_str() {
            "torque" => SectionComponent::Torque,
            "moment_x" => SectionComponent::MomentX,
            "moment_y" => SectionComponent::MomentY,
            "shear_x" => SectionComponent::ShearX,
            "shear_y" => SectionComponent::ShearY,
            "axial" => SectionComponent::Axial,
            o => return fail(format!("{what}: section \"{o}\" is unknown; use torque, moment_x, moment_y, shear_x, shear_y or axial")),
        };
        return Ok(Probe::Section {
            shaft,
            position,
            component,
        });
    }
    let kind = match o.str("kind")?.as_deref() {
        None | Some("displacement") => MotionKind::Displacement,
        Some("velocity") => MotionKind::Velocity,
        Some("acceleration") => MotionKind::Acceleration,
        Some(k) => {
            return fail(format!(
                "{what}: kind \"{k}\" is unknown; use displacement, velocity or acceleration"
            ))
        }
    };
    Ok(Probe::Node {
        shaft,
        position,
        dof: dof(&o.str("dof")?.unwrap_or_else(|| "theta_z".into()))?,
        kind,
    })
}

/// The tangent stiffness of mesh `i` at its operating pinion torque (law "tangent", THEORY.md
/// §A.9): the LTCA's Σk_j of a single STE at its own torque, or the FDF tangent of an STE table
/// at the pinion torque the statics give for the run's (or the gearbox's) input torque.
fn tangent_of(
    b: &Gearbox,
    sys: &crate::fe::System,
    i: usize,
    v: &Dynamic,
    ste: Option<&crate::table::PhaseTable>,
    torque: Option<&Dynamic>,
) -> RResult<crate::solve::oned::MeshStiffness> {
    use crate::solve::oned::{MeshLaw as Law1d, MeshStiffness};
    use crate::table::PhaseTable;
    let engine = |e: String| -> Box<rhai::EvalAltResult> { e.into() };
    if let Some(s) = v.read_lock::<super::api_ste::Ste>() {
        let r = &s.result;
        let t = PhaseTable::new(vec![r.torque], r.k_tangent.len(), r.k_tangent.clone())
            .map_err(|e| engine(e.to_string()))?;
        return Ok(MeshStiffness::Table(t));
    }
    let (Some(ste), Some(m)) = (ste, b.spec.meshes.get(i)) else {
        return fail(format!(
            "simulate: law \"tangent\" needs an STE or an STE table as the stiffness of mesh {i}"
        ));
    };
    let input = match torque {
        Some(t) => torque_of(t, "simulate: torque")?.torque(0.0),
        None => b.input_torque(),
    };
    let unit = b
        .statics_of(sys, Some(1.0))
        .map_err(|e| engine(e.to_string()))?;
    let per_unit = unit.meshes[i].force * m.base_radius1 * m.base_helix_angle.cos();
    Law1d::tangent_stiffness(ste, m.base_radius1, per_unit * input)
        .map_err(|e| engine(format!("simulate: mesh {i}: {e}")))
}

/// The force–deflection law of mesh `i` (law "fdf", THEORY.md §A.9) from the STE table `ste`
/// of its stiffness value `v` (a `box.ste_table` or `pair.ste_table` object), transverse, with
/// the mesh's pinion base radius.
fn fdf_of(
    b: &Gearbox,
    i: usize,
    v: &Dynamic,
    ste: Option<&crate::table::PhaseTable>,
) -> RResult<crate::stiffness::ForceDeflection> {
    let is_table = v.read_lock::<super::api_ste::SteTab>().is_some();
    let (Some(ste), Some(m), true) = (ste, b.spec.meshes.get(i), is_table) else {
        return fail(format!("simulate: law \"fdf\" needs an STE table over 2 or more torques as the stiffness of mesh {i}, e.g. box.ste_table(pair, #{{ torques: [25*Nm, 50*Nm, 100*Nm, 200*Nm] }})"));
    };
    crate::stiffness::ForceDeflection::new(ste, m.base_radius1)
        .map_err(|e| format!("simulate: mesh {i}: {e}").into())
}

/// The mesh stiffness of `box.modes` / `box.campbell` (`func`) from their options `law`,
/// `stiffness`, `torque` (THEORY.md §A.9): without `law` (or `law: "connect"`) the System as
/// assembled (the `connect` stiffness, the paper's reproduction); `law: "tangent"` (or `"fdf"`,
/// whose small motions about the load see the same tangent) each listed mesh at the mean tangent
/// of its STE or STE table at its operating pinion torque. Returns the System and the note
/// naming the stiffness used ("mesh `pair` at tangent stiffness 2.73e8 N/m at 100 N·m").
pub fn modal_stiffness(
    b: &Gearbox,
    sys: std::sync::Arc<crate::fe::System>,
    o: &Opts,
    func: &str,
) -> RResult<(std::sync::Arc<crate::fe::System>, String)> {
    let connect = || {
        let k: Vec<String> = sys
            .meshes
            .iter()
            .map(|m| {
                format!(
                    "`{}` {} N/m",
                    m.name,
                    crate::series::fmt_num(m.mesh_stiffness)
                )
            })
            .collect();
        format!("mesh at the connect stiffness (normal): {}", k.join(", "))
    };
    match o.str("law")?.as_deref() {
        None | Some("connect") => {
            if o.get("stiffness").is_some() || o.get("torque").is_some() {
                return fail(format!("{func}: `stiffness` and `torque` go with `law: \"tangent\"` (the tangent at the operating torque); without `law` the modes use the connect stiffness"));
            }
            let note = connect();
            Ok((sys, note))
        }
        Some("tangent") | Some("fdf") => {
            let Some(k) = o.get("stiffness") else {
                return fail(format!("{func}: law \"tangent\" needs `stiffness`: an STE (pair.ste(#{{ torque }})) or an STE table per mesh, e.g. box.ste_table(pair, #{{ torques: [25*Nm, 50*Nm, 100*Nm, 200*Nm], torque: 100*Nm }})"));
            };
            let list: Vec<Dynamic> = match k.read_lock::<Array>() {
                Some(a) => a.clone(),
                None => vec![k.clone()],
            };
            if list.len() > sys.meshes.len() {
                return fail(format!("{func}: {} stiffnesses given but the gearbox has {} meshes", list.len(), sys.meshes.len()));
            }
            let input = match o.get("torque") {
                Some(t) => torque_of(t, &format!("{func}: torque"))?.torque(0.0),
                None => b.input_torque(),
            };
            let mut tangents = Vec::new();
            let mut notes = Vec::new();
            for (i, v) in list.iter().enumerate() {
                let (_, ste) = stiffness_of(v, &format!("{func}: stiffness of mesh {i}"))?;
                let t = tangent_of(b, &sys, i, v, ste.as_ref(), o.get("torque"))?;
                let (kt, at) = match &t {
                    crate::solve::oned::MeshStiffness::Table(t) => (t.mean_at(t.torques[0]), t.torques[0]),
                    crate::solve::oned::MeshStiffness::Constant(k) => (*k, input),
                };
                tangents.push((i, kt));
                notes.push((i, kt, at));
            }
            let (s2, kn) = crate::solve::dynamics::at_tangent_stiffness(&sys, &tangents);
            let text: Vec<String> = notes
                .iter()
                .zip(&kn)
                .map(|(&(i, kt, at), k)| {
                    format!(
                        "mesh `{}` at tangent stiffness {} N/m at {} N·m pinion torque (normal {} N/m)",
                        sys.meshes[i].name,
                        crate::series::fmt_num(kt),
                        crate::series::fmt_num(at),
                        crate::series::fmt_num(*k)
                    )
                })
                .collect();
            Ok((std::sync::Arc::new(s2), text.join("; ")))
        }
        Some(s) => fail(format!("{func}: law \"{s}\" is unknown; use \"connect\" (the connect stiffness, the default) or \"tangent\" (dF/dδ at the operating torque, with `stiffness` and optionally `torque`)")),
    }
}

pub fn params_of(b: &Gearbox, sys: &crate::fe::System, map: &Map) -> RResult<DynamicsParams> {
    let o = Opts::new("simulate", map, SIMULATE_OPTIONS)?;
    let mut p = DynamicsParams::default();
    let faces = faces_of(&o, "simulate")?;
    let (tangent, fdf) = match o.str("law")?.as_deref() {
        None | Some("secant") => (false, false),
        Some("tangent") if o.get("stiffness").is_some() => (true, false),
        Some("tangent") => return fail("simulate: law \"tangent\" needs `stiffness`: an STE (pair.ste(#{ torque })) or an STE table per mesh"),
        Some("fdf") if o.get("stiffness").is_some() => (false, true),
        Some("fdf") => return fail("simulate: law \"fdf\" needs `stiffness`: an STE table over 2 or more torques per mesh, e.g. box.ste_table(pair, #{ torques: [25*Nm, 50*Nm, 100*Nm, 200*Nm] })"),
        Some(s) => return fail(format!("simulate: law \"{s}\" is unknown; use \"secant\" (eq. 4, the default), \"tangent\" (dF/dδ at the operating torque) or \"fdf\" (the force–deflection law of an STE table)")),
    };
    if let Some(k) = o.get("stiffness") {
        let list: Vec<Dynamic> = match k.read_lock::<Array>() {
            Some(a) if !(k.is_array() && a.iter().all(|x| x.is_float() || x.is_int())) => a.clone(),
            _ => vec![k.clone()],
        };
        for (i, v) in list.iter().enumerate() {
            let (mut stiffness, ste) =
                stiffness_of(v, &format!("simulate: stiffness of mesh {i}"))?;
            if tangent {
                stiffness = tangent_of(b, sys, i, v, ste.as_ref(), o.get("torque"))?;
            }
            if fdf {
                p.meshes.push(MeshLaw {
                    fdf: Some(fdf_of(b, i, v, ste.as_ref())?),
                    ..MeshLaw::default()
                });
                continue;
            }
            p.meshes.push(MeshLaw {
                stiffness: Some(stiffness),
                ..MeshLaw::default()
            });
        }
    }
    let damping = match (o.f64("mesh_damping_ratio")?, o.f64("mesh_damping")?) {
        (Some(z), None) => Some(MeshDamping::Ratio(z)),
        (None, Some(c)) => Some(MeshDamping::Constant(c)),
        (None, None) => None,
        _ => {
            return fail(
                "simulate: give `mesh_damping_ratio` (–) or `mesh_damping` (e.g. 1000*Ns_per_m), not both",
            )
        }
    };
    if damping.is_some() {
        p.meshes
            .resize(sys.meshes.len().max(p.meshes.len()), MeshLaw::default());
        p.meshes.iter_mut().for_each(|m| m.damping = damping);
    }
    if let Some(z) = o.f64("damping_ratio")? {
        p.damping = DampingModel::Modal { ratio: z };
    }
    if let Some(n) = o.f64("steps_per_mesh")? {
        p.steps_per_mesh = Some(n);
    }
    if let Some(e) = o.get("every") {
        p.every = count(e, "simulate: every", 1)?;
    }
    if let Some(t) = o.get("torque") {
        p.torque = Some(torque_of(t, "simulate: torque")?);
    }
    p.reduction =
        match (o.get("reduction"), o.f64("cutoff")?) {
            (Some(r), None) => match r.read_lock::<Reduction>() {
                Some(r) => *r,
                None => {
                    return fail(format!(
                        "simulate: `reduction` must be modes(n), got {}",
                        type_of(r)
                    ))
                }
            },
            (None, Some(f)) => Reduction::Cutoff(f),
            (None, None) => Reduction::Full,
            _ => return fail(
                "simulate: give `reduction: modes(n)` or `cutoff: f_max` (e.g. 5000*Hz), not both",
            ),
        };
    if let Some(f) = faces {
        p.meshes
            .resize(sys.meshes.len().max(p.meshes.len()), MeshLaw::default());
        p.meshes.iter_mut().for_each(|m| m.slices = Some(f));
    }
    if let Some(v) = o.get("friction") {
        // Each mesh on its own pair's path, with the 1D model's parsing and checks (§A.11).
        p.meshes
            .resize(sys.meshes.len().max(p.meshes.len()), MeshLaw::default());
        for c in &b.connections {
            if let Some(law) = p.meshes.get_mut(c.mesh) {
                law.friction = Some(super::api_oned::friction_of(
                    &c.pair,
                    v,
                    "simulate: friction",
                )?);
            }
        }
    }
    let slices = faces.map_or(1, |f| f.count);
    p.probes = match o.get("probes") {
        Some(v) => {
            let Some(arr) = v.read_lock::<Array>() else {
                return fail("simulate: `probes` must be an array of probe maps");
            };
            let mut list = crate::solve::dynamics::probes::default_probes(sys);
            for (i, x) in arr.iter().enumerate() {
                list.extend(probe_of(x, i, slices)?);
            }
            list
        }
        None => b.default_probes(sys),
    };
    Ok(p)
}

/// The `slices`, `crowning` and `misalignment` options of `func` (THEORY.md §D.6; the two gaps
/// are lengths, declared `[um]` in the caller's option table, returned in m): `None` when none
/// is given; the gaps need `slices`.
pub fn faces_of(o: &Opts, func: &str) -> RResult<Option<FaceSlices>> {
    let crowning = o.f64("crowning")?;
    let misalignment = o.f64("misalignment")?;
    let Some(v) = o.get("slices") else {
        if crowning.is_some() || misalignment.is_some() {
            return fail(format!("{func}: `crowning` and `misalignment` are gaps across the face and need `slices: n` (1–{MAX_SLICES})"));
        }
        return Ok(None);
    };
    let what = format!("{func}: slices");
    let n = count(v, &what, 1)?;
    if n > MAX_SLICES {
        return fail(format!("{func}: `slices` {n} is beyond the LTCA's face resolution; the allowed range is 1–{MAX_SLICES}"));
    }
    let f = FaceSlices {
        count: n,
        crowning: crowning.unwrap_or(0.0),
        misalignment: misalignment.unwrap_or(0.0),
    };
    if !(f.crowning.is_finite() && f.crowning >= 0.0) {
        return fail(format!(
            "{func}: `crowning` {} is outside the allowed range ≥ 0 um",
            crate::quantity::Quantity::new(f.crowning, crate::quantity::Dim::LENGTH)
        ));
    }
    if !f.misalignment.is_finite() {
        return fail(format!(
            "{func}: `misalignment` must be a finite length (e.g. 15*um), got {}",
            crate::quantity::Quantity::new(f.misalignment, crate::quantity::Dim::LENGTH)
        ));
    }
    Ok(Some(f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::oned::MeshStiffness;
    use crate::stiffness::{ste, ste_table, SteOptions};
    use std::sync::Arc;

    #[test]
    fn friction_of_a_3d_run_takes_each_mesh_s_own_path() {
        // `friction` parses as in 1D (one function) and sits on every mesh with the path of the
        // pair connected there: the paper pair's base radii and ε_α.
        let gb = Gearbox(crate::examples::paper().unwrap());
        let sys = gb.assemble().unwrap();
        let mut m = Map::new();
        m.insert("friction".into(), Dynamic::from_float(0.05));
        let p = params_of(&gb, &sys, &m).unwrap();
        let f = p.meshes[0].friction.as_ref().expect("friction on mesh 0");
        let pair = &gb.connections[0].pair;
        assert_eq!(f.mu, 0.05);
        assert_eq!(f.band, crate::solve::friction::DEFAULT_BAND);
        assert_eq!(f.path, crate::solve::friction::ContactPath::of_pair(pair));
        let mut bad = Map::new();
        bad.insert("friction".into(), Dynamic::from_float(1.5));
        let e = params_of(&gb, &sys, &bad).unwrap_err().to_string();
        assert!(e.contains("simulate: friction") && e.contains("0–1"), "{e}");
    }

    #[test]
    fn tangent_law_of_a_3d_run_takes_the_tangent_at_the_operating_torque() {
        // The paper gearbox carries 100 N·m on the pinion shaft, so the statics' pinion torque per
        // unit input torque F·r_b1·cos β_b is 1 (to the statics' roundoff, 1e-9): law "tangent"
        // with an STE table must give the FDF tangent at 100 N·m exactly, and with a single STE
        // the LTCA's own Σk_j at its torque; both differ from the secant (misaligned pair).
        let gb = Gearbox(crate::examples::paper().unwrap());
        let sys = gb.assemble().unwrap();
        let f = gb.flexible_misalignment(&sys, 0, 100.0).unwrap();
        let pair = crate::examples::paper_pair(50e-6).unwrap();
        let opts = SteOptions {
            torque: 100.0,
            misalignment: f,
            ..Default::default()
        };
        let r = ste(&pair, &opts).unwrap();
        let table = ste_table(&pair, &[50.0, 100.0, 200.0], &opts).unwrap();
        let one = Dynamic::from(super::super::api_ste::Ste {
            result: Arc::new(r.clone()),
            label: String::new(),
            case: String::new(),
            pair: String::new(),
            face_width: pair.face_width,
            iso_c_gamma: 0.0,
        });
        let tab = Dynamic::from(super::super::api_ste::SteTab {
            table: Arc::new(table.clone()),
            origin: String::new(),
        });
        let run = |k: Dynamic, law: &str| {
            let mut m = Map::new();
            m.insert("stiffness".into(), k);
            m.insert("law".into(), Dynamic::from(law.to_string()));
            params_of(&gb, &sys, &m).unwrap().meshes[0]
                .stiffness
                .clone()
                .unwrap()
        };
        let row = |k: MeshStiffness| match k {
            MeshStiffness::Table(t) => t.row(0).to_vec(),
            MeshStiffness::Constant(c) => vec![c],
        };
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert_eq!(row(run(one.clone(), "tangent")), r.k_tangent);
        let expected = crate::solve::oned::MeshLaw::tangent_stiffness(
            &table.ste,
            pair.pinion.base_radius,
            100.0,
        )
        .unwrap();
        let (got, want) = (row(run(tab, "tangent")), row(expected));
        for (a, b) in got.iter().zip(&want) {
            assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
        }
        // The misaligned pair stiffens with load (its contact spreads), so the tangent exceeds
        // the secant: 2.0× for the tooth pairs alone, 1.42× measured with the bodies' hub twist
        // in series (THEORY.md §A.10), which is linear and dilutes both alike; 1.3 leaves room
        // for the table's interpolation and still fails for a tangent taken as the secant.
        let secant = mean(&row(run(one, "secant")));
        assert!(mean(&got) > 1.3 * secant, "{} vs {secant}", mean(&got));
    }
}
