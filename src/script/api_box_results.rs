//! Modes (`box.modes(n)`) and statics (`box.static()`) of a `gearbox`, and their result types;
//! the analyses that lead to other types are in `api_box_runs.rs`.

use super::api_box::Gearbox;
use super::args::{count, engine_err, fail, Opts, RResult};
use super::quantity_ops::qv;
use super::{def, getter};
use crate::fe::System;
use crate::geometry::Pair;
use crate::plot::LinePlot;
use crate::series::{fmt_num, Series};
use crate::solve::modal::{self, ModalParams, ModalResults};
use crate::solve::statics::StaticResults;
use crate::units::MM;
use rhai::{Array, Dynamic, Engine, Map, INT};
use std::sync::Arc;

/// Options of `box.modes(n, #{ … })`.
pub const MODES_OPTIONS: &[&str] = &["law", "stiffness", "torque [Nm]"];

/// Options of `box.face_load(pair, #{ … })`: face gaps in um, torque.
pub const FACE_LOAD_OPTIONS: &[&str] = &[
    "slices",
    "crowning [um]",
    "misalignment [um]",
    "torque [Nm]",
];

/// Options of `box.static(#{ … })`: the input torque.
pub const STATIC_OPTIONS: &[&str] = &["torque [Nm]"];

/// Modes of an assembled gearbox.
#[derive(Clone)]
pub struct Modes {
    /// The modes.
    pub results: Arc<ModalResults>,
    /// The system they belong to.
    pub system: Arc<System>,
    /// The mesh stiffness the modes use, named (THEORY.md §A.9).
    pub note: String,
}

/// The static solution of a gearbox.
#[derive(Clone)]
pub struct Static {
    /// The solution.
    pub results: Arc<StaticResults>,
    /// The system it belongs to.
    pub system: Arc<System>,
    /// The gearbox it was solved for (to find a pair's mesh).
    pub gearbox: Arc<crate::model::Gearbox>,
}

const DOFS: [&str; 6] = ["ux", "uy", "uz", "theta_x", "theta_y", "theta_z"];
const DOF_UNITS: [&str; 6] = ["m", "m", "m", "rad", "rad", "rad"];

fn dof_index(dof: &str) -> RResult<usize> {
    DOFS.iter().position(|d| *d == dof).map_or_else(
        || {
            fail(format!(
                "dof \"{dof}\" is unknown; use one of {}",
                DOFS.join(", ")
            ))
        },
        Ok,
    )
}

fn shaft_index(sys: &System, shaft: &str) -> RResult<usize> {
    sys.shaft_index(shaft).map_or_else(
        || {
            let names: Vec<&str> = sys.shafts.iter().map(|s| s.name.as_str()).collect();
            fail(format!(
                "there is no shaft `{shaft}`; shafts: {}",
                names.join(", ")
            ))
        },
        Ok,
    )
}

/// A DOF of every node of a shaft as a series over the axial position (m).
fn along(sys: &System, shaft: usize, dof: usize, q: &[f64], name: &str, unit: &str) -> Series {
    let nodes = &sys.shafts[shaft].nodes;
    let x = nodes.iter().map(|&nd| sys.nodes[nd].position).collect();
    let y = nodes.iter().map(|&nd| q[sys.dof(nd, dof)]).collect();
    Series::new(name, unit, "axial position", "m", x, y).expect("one value per node")
}

fn modes_summary(m: &Modes) -> String {
    let mut s = format!("{} modes ({}):", m.results.modes.len(), m.note);
    for (i, md) in m.results.modes.iter().enumerate() {
        s.push_str(&format!(
            "\n  {:>2}  {:>10} Hz  {}",
            i + 1,
            fmt_num(md.frequency),
            md.label
        ));
    }
    s
}

fn energy_map(sys: &System, m: &modal::Mode, names: &[String]) -> Map {
    let mut out = Map::new();
    let e = &m.energy;
    let mut put = |k: String, v: f64| {
        out.insert(k.into(), Dynamic::from_float(v));
    };
    for (i, v) in e.meshes.iter().enumerate() {
        put(
            format!("mesh {}", names.get(i).cloned().unwrap_or_default()),
            *v,
        );
    }
    for (i, sh) in sys.shafts.iter().enumerate() {
        put(
            format!("{} bending", sh.name),
            e.shaft_bending.get(i).copied().unwrap_or(0.0),
        );
        put(
            format!("{} torsion", sh.name),
            e.shaft_torsion.get(i).copied().unwrap_or(0.0),
        );
        put(
            format!("{} axial", sh.name),
            e.shaft_axial.get(i).copied().unwrap_or(0.0),
        );
    }
    for (i, b) in sys.bearings.iter().enumerate() {
        put(
            format!("bearing {}", b.name),
            e.bearings.get(i).copied().unwrap_or(0.0),
        );
    }
    for (i, v) in e.brakes.iter().enumerate() {
        put(format!("brake {}", i + 1), *v);
    }
    out
}

/// The static solution of `b` at its own torques, scaled so the input torque is `torque` when given.
pub fn solve_static(b: &Gearbox, torque: Option<f64>) -> RResult<Static> {
    let sys = b.system()?;
    let r = b.statics_of(&sys, torque).map_err(engine_err)?;
    Ok(Static {
        results: Arc::new(r),
        gearbox: Arc::new(b.0.clone()),
        system: sys,
    })
}

fn static_summary(s: &Static) -> String {
    let mut out = String::from("static solution:");
    for m in &s.results.meshes {
        out.push_str(&format!(
            "\n  mesh `{}`: normal force {} N, deflection {} µm, misalignment {} µm across {} mm{}",
            m.name,
            fmt_num(m.force),
            fmt_num(m.deflection / 1e-6),
            fmt_num(m.misalignment / 1e-6),
            fmt_num(m.face_width / MM),
            if m.drive_flank {
                ""
            } else {
                " (back flank loaded!)"
            }
        ));
    }
    for b in &s.results.bearings {
        let f = b.force;
        out.push_str(&format!(
            "\n  bearing `{}`: Fx {} N, Fy {} N, Fz {} N",
            b.name,
            fmt_num(f[0]),
            fmt_num(f[1]),
            fmt_num(f[2])
        ));
    }
    for (i, t) in s.results.brake_torques.iter().enumerate() {
        out.push_str(&format!("\n  brake {}: {} N·m", i + 1, fmt_num(*t)));
    }
    out
}

fn section_series(s: &Static, shaft: &str, what: &str) -> RResult<Series> {
    let Some(loads) = s.results.shafts.iter().find(|l| l.name == shaft) else {
        return fail(format!(
            "there is no shaft `{shaft}` in the static solution"
        ));
    };
    let x = loads.stations.iter().map(|st| st.position).collect();
    let (name, unit, y): (&str, &str, Vec<f64>) = match what {
        "torque" => (
            "internal torque",
            "N·m",
            loads.stations.iter().map(|st| st.torque).collect(),
        ),
        "moment" => (
            "bending moment",
            "N·m",
            loads
                .stations
                .iter()
                .map(|st| st.moment_x.hypot(st.moment_y))
                .collect(),
        ),
        "shear" => (
            "shear force",
            "N",
            loads
                .stations
                .iter()
                .map(|st| st.shear_x.hypot(st.shear_y))
                .collect(),
        ),
        "axial" => (
            "axial force",
            "N",
            loads.stations.iter().map(|st| st.axial).collect(),
        ),
        other => {
            return fail(format!(
                "\"{other}\" is unknown; use torque, moment, shear or axial"
            ))
        }
    };
    Series::new(
        &format!("{name} in `{shaft}`"),
        unit,
        "axial position",
        "m",
        x,
        y,
    )
    .map_err(engine_err)
}

/// Register modes and statics.
pub fn register(engine: &mut Engine) {
    engine.register_type_with_name::<Modes>("modes");
    engine.register_type_with_name::<Static>("static_solution");
    register_modes(engine);
    register_statics(engine);
    register_static_results(engine);
    engine.register_fn("to_string", |m: &mut Modes| modes_summary(m));
    engine.register_fn("to_debug", |m: &mut Modes| modes_summary(m));
    engine.register_fn("to_string", |s: &mut Static| static_summary(s));
    engine.register_fn("to_debug", |s: &mut Static| static_summary(s));
}

/// `box.modes(n, #{ law, stiffness, torque })` (module of the stiffness: `api_dyn_opts::modal_stiffness`).
fn modes_with(b: &mut Gearbox, n: Dynamic, opts: &Map) -> RResult<Modes> {
    let n = count(&n, "modes: n", 1)?;
    let o = Opts::new("modes", opts, MODES_OPTIONS)?;
    let sys = b.system()?;
    let (sys, note) = super::api_dyn_opts::modal_stiffness(b, sys, &o, "modes")?;
    if n > sys.n_dof {
        return fail(format!("modes: n = {n} exceeds the {} degrees of freedom of the assembled gearbox; ask for n in [1, {}]", sys.n_dof, sys.n_dof));
    }
    let r = modal::modes(&sys, &ModalParams::lowest(n)).map_err(|e| b.located(&e.to_string()))?;
    Ok(Modes {
        results: Arc::new(r),
        system: sys,
        note,
    })
}

/// `box.modes(n)` and the modes' properties, energy shares, shapes and plot.
fn register_modes(engine: &mut Engine) {
    def(engine, "polar_inertia", &["box: &mut gearbox", "shaft: string", "quantity (kg*m**2)"],
        "Polar inertia (kg·m²) of everything on `shaft`: the shaft itself, its gear blanks, point masses and load inertias (the rigid rotor a 1D model lumps, THEORY §I.1).",
        |b: &mut Gearbox, shaft: &str| -> RResult<Dynamic> {
            match b.shaft_polar_inertia(shaft) {
                Some(i) => Ok(qv(i, "kg*m**2")),
                None => {
                    let names: Vec<String> = b.spec.shafts.iter().map(|s| format!("`{}`", s.name)).collect();
                    fail(format!("polar_inertia: no shaft `{shaft}`; the gearbox has {}", names.join(", ")))
                }
            }
        });
    def(engine, "modes", &["box: &mut gearbox", "n: int", "modes"],
        "The n lowest natural frequencies and mode shapes of the assembled gearbox (the connect mesh stiffness; box.modes(n, #{ law: \"tangent\", stiffness, torque }) for the tangent at the operating torque), each named by its largest strain-energy share.",
        |b: &mut Gearbox, n: Dynamic| -> RResult<Modes> { modes_with(b, n, &Map::new()) });
    def(engine, "modes", &["box: &mut gearbox", "n: int", "opts: map", "modes"],
        "The n lowest modes with the mesh stiffness of #{ law: \"connect\" (default: the connect stiffness) | \"tangent\" (the mean tangent dF/dδ of `stiffness`, an STE or STE table per mesh, at the operating pinion torque; `torque`: input torque, e.g. 100*Nm, default the gearbox's), stiffness, torque }; the summary names the stiffness used (THEORY.md §A.9).",
        |b: &mut Gearbox, n: Dynamic, o: Map| -> RResult<Modes> { modes_with(b, n, &o) });
    getter(
        engine,
        "modes",
        "frequencies",
        "array",
        "Natural frequencies, ascending (quantities in Hz).",
        |m: &mut Modes| -> Array {
            m.results
                .frequencies()
                .into_iter()
                .map(|f| qv(f, "Hz"))
                .collect()
        },
    );
    getter(engine, "modes", "labels", "array", "Each mode's name from its largest strain-energy share, e.g. \"mesh `pinion/wheel` (71 %)\".", |m: &mut Modes| -> Array {
        m.results.modes.iter().map(|x| Dynamic::from(x.label.clone())).collect()
    });
    getter(
        engine,
        "modes",
        "count",
        "int",
        "Number of modes.",
        |m: &mut Modes| m.results.modes.len() as INT,
    );
    def(engine, "energy", &["modes: &mut modes", "i: int", "map"],
        "Strain-energy shares (0–1) of mode i (0-based): per mesh, per shaft bending/torsion/axial, per bearing and brake.",
        |m: &mut Modes, i: INT| -> RResult<Map> {
            let md = m.results.modes.get(i as usize).ok_or_else(|| format!("energy: mode {i} is outside 0..={}", m.results.modes.len() - 1))?;
            let names: Vec<String> = m.system.meshes.iter().map(|x| x.name.clone()).collect();
            Ok(energy_map(&m.system, md, &names))
        });
    def(engine, "shape", &["modes: &mut modes", "i: int", "shaft: string", "dof: string", "series"],
        "Mode i's shape (mass-normalised) along a shaft for one DOF: ux, uy, uz (m/√kg) or theta_x, theta_y, theta_z (rad/√(kg·m²)).",
        |m: &mut Modes, i: INT, shaft: &str, dof: &str| -> RResult<Series> {
            let md = m.results.modes.get(i as usize).ok_or_else(|| format!("shape: mode {i} is outside 0..={}", m.results.modes.len() - 1))?;
            let (s, d) = (shaft_index(&m.system, shaft)?, dof_index(dof)?);
            Ok(along(&m.system, s, d, &md.shape, &format!("{shaft} {dof}"), ""))
        });
    def(engine, "plot", &["modes: &mut modes", "i: int", "plot"],
        "Plot mode i's deformed shaft lines: lateral ux, uy and torsion θz·(shaft radius) of every shaft, normalised to the largest.",
        |m: &mut Modes, i: INT| -> RResult<super::api_plot::Plot> {
            let md = m.results.modes.get(i as usize).ok_or_else(|| format!("plot: mode {i} is outside 0..={}", m.results.modes.len() - 1))?;
            let sys = &m.system;
            let mut curves = Vec::new();
            for (si, sh) in sys.shafts.iter().enumerate() {
                let r = 0.5 * sys.elements.iter().filter(|e| e.shaft == si).map(|e| e.section.outer_diameter).fold(0.0, f64::max);
                for (d, label, scale) in [(0, "ux", 1.0), (1, "uy", 1.0), (5, "θz·r", r)] {
                    let mut s = along(sys, si, d, &md.shape, &format!("{} {label}", sh.name), "");
                    s = s.map_y(&s.name.clone(), "", |v| v * scale);
                    s.x = Arc::new(s.x.iter().map(|x| x / MM).collect());
                    s.x_unit = "mm".into();
                    curves.push(s);
                }
            }
            let peak = curves.iter().map(|c| c.y.iter().fold(0.0f64, |a, v| a.max(v.abs()))).fold(0.0, f64::max);
            let curves: Vec<Series> = curves.iter().map(|c| c.map_y(&c.name, "", |v| if peak > 0.0 { v / peak } else { v })).collect();
            let mut p = LinePlot::from_series(&curves);
            p.title = format!("mode {}: {} Hz, {}", i + 1, fmt_num(md.frequency), md.label);
            p.y_label = "normalised displacement (–)".into();
            Ok(super::api_plot::Plot(p))
        });
}

/// `box.face_load(pair, #{ slices, … })`: the static face-load distribution (THEORY.md §D.6),
/// the gear bodies' hub twist in series with the slices.
fn face_load(b: &Gearbox, p: &Pair, m: &Map) -> RResult<Map> {
    let o = Opts::new("face_load", m, FACE_LOAD_OPTIONS)?;
    let Some(faces) = super::api_dyn_opts::faces_of(&o, "face_load")? else {
        return fail(format!(
            "face_load: option `slices` (1–{}) is required",
            crate::solve::dynamics::MAX_SLICES
        ));
    };
    let sys = b.system()?;
    let mesh = b.mesh_of(p).map_err(engine_err)?;
    let scale = match o.f64("torque")? {
        None => 1.0,
        Some(t) => {
            let given = b.input_torque();
            if given == 0.0 {
                return fail("face_load: the gearbox has no input torque to scale; add box.torque(shaft, at, T)");
            }
            t / given
        }
    };
    let params = crate::solve::dynamics::DynamicsParams {
        meshes: vec![
            crate::solve::dynamics::MeshLaw {
                slices: Some(faces),
                ..Default::default()
            };
            sys.meshes.len()
        ],
        ..Default::default()
    };
    let faces = crate::solve::dynamics::face_statics(&sys, &params, scale).map_err(engine_err)?;
    let f = &faces[mesh];
    let series = Series::new(
        &format!("slice load `{}`", f.mesh),
        "N",
        "face position z",
        "m",
        f.positions.clone(),
        f.loads.clone(),
    )
    .map_err(engine_err)?;
    let mut out = Map::new();
    out.insert("load".into(), Dynamic::from(series));
    out.insert("centroid".into(), qv(f.centroid, "m"));
    out.insert("moment".into(), qv(f.moment, "N*m"));
    out.insert("tilt".into(), qv(f.tilt, "rad"));
    out.insert("deflection".into(), qv(f.deflection, "m"));
    out.insert("in_contact".into(), Dynamic::from_int(f.in_contact as INT));
    Ok(out)
}

/// `box.static()`, `box.static(torque)`, misalignment, deflections and section loads.
fn register_statics(engine: &mut Engine) {
    def(engine, "static", &["box: &mut gearbox", "static_solution"],
        "Static solution under the gearbox's torques with the mean mesh stiffness: deflections, bearing reactions, shaft loads and each mesh's misalignment.",
        |b: &mut Gearbox| solve_static(b, None));
    def(
        engine,
        "static",
        &["box: &mut gearbox", "opts: map", "static_solution"],
        "Static solution with #{ torque (the input torque, e.g. 100*Nm, scaling every load) }.",
        |b: &mut Gearbox, m: Map| -> RResult<Static> {
            let o = Opts::new("static", &m, STATIC_OPTIONS)?;
            solve_static(b, o.f64("torque")?)
        },
    );
    def(
        engine,
        "face_load",
        &["box: &mut gearbox", "pair: mesh", "opts: map", "map"],
        "Static load across the face of the mesh of `pair`, cut into slice springs tied to both gears (THEORY.md §D.6): #{ slices (1–50, required), crowning (a length, e.g. 10*um), misalignment (a length, e.g. 15*um: assembly/lead separation across the face; the shafts' own tilt is in the model), torque (input torque, e.g. 100*Nm, scaling every load) } → #{ load: series (N over face position in m from the low-z end), centroid (length from the low-z end), moment (torque about the face centre), tilt (angle), deflection (length), in_contact (slices) }.",
        |b: &mut Gearbox, p: Pair, m: Map| -> RResult<Map> { face_load(b, &p, &m) },
    );
    def(engine, "misalignment", &["s: &mut static_solution", "pair: mesh", "quantity (m)"],
        "Mesh misalignment f in the plane of action (a length): flank separation across the face, the `misalignment` input of pair.ste.",
        |s: &mut Static, p: Pair| -> RResult<Dynamic> { Ok(qv(s.results.meshes[s.gearbox.mesh_of(&p).map_err(engine_err)?].misalignment, "m")) });
    def(
        engine,
        "mesh_force",
        &["s: &mut static_solution", "pair: mesh", "quantity (N)"],
        "Static normal mesh force (a force, N).",
        |s: &mut Static, p: Pair| -> RResult<Dynamic> {
            Ok(qv(
                s.results.meshes[s.gearbox.mesh_of(&p).map_err(engine_err)?].force,
                "N",
            ))
        },
    );
    def(engine, "deflection", &["s: &mut static_solution", "shaft: string", "dof: string", "series"],
        "Static displacement along a shaft for one DOF: ux, uy, uz (m), theta_x, theta_y, theta_z (rad).",
        |s: &mut Static, shaft: &str, dof: &str| -> RResult<Series> {
            let (si, d) = (shaft_index(&s.system, shaft)?, dof_index(dof)?);
            Ok(along(&s.system, si, d, &s.results.displacement, &format!("{shaft} {dof}"), DOF_UNITS[d]))
        });
    def(engine, "loads", &["s: &mut static_solution", "shaft: string", "what: string", "series"],
        "Section resultants along a shaft: \"torque\" (N·m), \"moment\" (bending, N·m), \"shear\" (N) or \"axial\" (N).",
        |s: &mut Static, shaft: &str, what: &str| section_series(s, shaft, what));
}

/// The static solution's properties and its plots along the shafts.
fn register_static_results(engine: &mut Engine) {
    getter(
        engine,
        "static_solution",
        "reactions",
        "array",
        "Bearing reactions on the shafts: [#{ name, fx, fy, fz (forces, N), mx, my (moments, N·m) }].",
        |s: &mut Static| -> Array {
            s.results
                .bearings
                .iter()
                .map(|b| {
                    let mut m = Map::new();
                    m.insert("name".into(), Dynamic::from(b.name.clone()));
                    let keys = [("fx", "N"), ("fy", "N"), ("fz", "N"), ("mx", "N*m"), ("my", "N*m")];
                    for ((k, unit), v) in keys.iter().zip(b.force) {
                        m.insert((*k).into(), qv(v, unit));
                    }
                    Dynamic::from_map(m)
                })
                .collect()
        },
    );
    getter(
        engine,
        "static_solution",
        "brake_torques",
        "array",
        "Reaction torque of each brake (quantities, N·m).",
        |s: &mut Static| -> Array {
            s.results
                .brake_torques
                .iter()
                .map(|t| qv(*t, "N*m"))
                .collect()
        },
    );
    def(engine, "plot", &["s: &mut static_solution", "what: string", "plot"],
        "Plot along every shaft: \"deflection\" (lateral |u|, µm), \"torque\" (N·m) or \"moment\" (N·m).",
        |s: &mut Static, what: &str| -> RResult<super::api_plot::Plot> {
            let mut curves = Vec::new();
            for (si, sh) in s.system.shafts.iter().enumerate() {
                let c = match what {
                    "deflection" => {
                        let ux = along(&s.system, si, 0, &s.results.displacement, "", "");
                        let uy = along(&s.system, si, 1, &s.results.displacement, "", "");
                        let y = ux.y.iter().zip(uy.y.iter()).map(|(a, b)| a.hypot(*b) / 1e-6).collect();
                        Series::new(&sh.name, "µm", "axial position", "m", (*ux.x).clone(), y).map_err(engine_err)?
                    }
                    "torque" | "moment" => Series { name: sh.name.clone(), ..section_series(s, &sh.name, what)? },
                    other => return fail(format!("plot: \"{other}\" is unknown; use deflection, torque or moment")),
                };
                curves.push(Series { x: Arc::new(c.x.iter().map(|x| x / MM).collect()), x_unit: "mm".into(), ..c });
            }
            let mut p = LinePlot::from_series(&curves);
            (p.title, p.y_label) = match what {
                "deflection" => ("static lateral deflection along the shafts".into(), "deflection (µm)".into()),
                "torque" => ("internal torque along the shafts".into(), "torque (N·m)".into()),
                _ => ("bending moment along the shafts".into(), "bending moment (N·m)".into()),
            };
            Ok(super::api_plot::Plot(p))
        });
}
