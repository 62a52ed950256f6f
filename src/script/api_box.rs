//! The `gearbox` script type: shafts, gears, bearings, meshes, torques and brakes assembled into
//! the 3D model by the engine's builder (`crate::model::Gearbox`). Results of statics and
//! modes are in `api_box_results.rs`.

use super::args::{engine_err, fail, qnum, type_of, Opts, RResult};
use super::quantity_ops::qv;
use super::{def, Ctx};
use crate::fe::System;
use crate::geometry::{Gear, Pair};
use crate::material::Material;
use crate::model::{
    self, BearingSpec, BrakeSpec, ConnectOptions, DampingSpec, GearboxSpec, LoadInertia,
    PairStiffness, PointMass, SectionSpec, ShaftSpec,
};
use crate::series::fmt_num;
use crate::units::MM;
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext, Position};
use std::sync::Arc;

/// Options of `shaft(#{ … })` (units declared once: lengths in mm).
pub const SHAFT_OPTIONS: &[&str] = &[
    "name",
    "length [mm]",
    "diameter [mm]",
    "bore [mm]",
    "sections",
    "material",
    "element_length [mm]",
];

/// Options of one `sections` entry of `shaft(#{ … })`.
pub const SECTION_OPTIONS: &[&str] = &["length [mm]", "diameter [mm]", "bore [mm]"];

/// Options of `box.bearing(shaft, at, #{ … })`: stiffnesses, torsional stiffnesses and dampings.
pub const BEARING_OPTIONS: &[&str] = &[
    "name",
    "radial [N_per_m]",
    "kx [N_per_m]",
    "ky [N_per_m]",
    "axial [N_per_m]",
    "tilt [Nm_per_rad]",
    "tilt_x [Nm_per_rad]",
    "tilt_y [Nm_per_rad]",
    "damping [Ns_per_m]",
    "cx [Ns_per_m]",
    "cy [Ns_per_m]",
    "axial_damping [Ns_per_m]",
    "tilt_damping [Nms_per_rad]",
];

/// Options of `box.mass(shaft, at, #{ … })`: mass and inertias.
pub const MASS_OPTIONS: &[&str] = &["name", "mass [kg]", "ip [kg*m**2]", "id [kg*m**2]"];

/// Options of `box.brake(shaft, at, #{ … })`: torsional stiffness and damping.
pub const BRAKE_OPTIONS: &[&str] = &["stiffness [Nm_per_rad]", "damping [Nms_per_rad]"];

/// Options of `box.load(shaft, at, #{ … })`: load inertia and torque.
pub const LOAD_OPTIONS: &[&str] = &["inertia [kg*m**2]", "torque [Nm]"];

/// Options of `ball_bearing(#{ … })`: geometry lengths, contact angle, radial load.
pub const BALL_BEARING_OPTIONS: &[&str] = &[
    "name",
    "balls",
    "ball_diameter [mm]",
    "pitch_diameter [mm]",
    "inner_groove_radius [mm]",
    "outer_groove_radius [mm]",
    "contact_angle [deg]",
    "load [N]",
    "material",
];

/// Options of `box.connect(pair, #{ … })`: line-of-centres angle, stiffness, damping.
pub const CONNECT_OPTIONS: &[&str] = &[
    "psi [deg]",
    "stiffness [N_per_m]",
    "damping [Ns_per_m]",
    "name",
];

/// Default largest element length of a shaft (m): 5 mm gives the paper's 120 mm shafts 24
/// elements, and tutorial 8 shows its 12 lowest frequencies within 0.3 % of 2.5 mm elements.
pub const DEFAULT_ELEMENT_LENGTH: f64 = 5.0 * MM;

/// The script's `gearbox`: the engine's model builder ([`crate::model::Gearbox`]) with the
/// script line of every named item recorded as its origin.
#[derive(Clone, Default)]
pub struct Gearbox(pub model::Gearbox);

impl std::ops::Deref for Gearbox {
    type Target = model::Gearbox;
    fn deref(&self) -> &model::Gearbox {
        &self.0
    }
}

impl std::ops::DerefMut for Gearbox {
    fn deref_mut(&mut self) -> &mut model::Gearbox {
        &mut self.0
    }
}

fn at(nc: &NativeCallContext) -> (String, usize) {
    let pos: Position = nc.call_position();
    (
        nc.call_source().unwrap_or("<script>").to_string(),
        pos.line().unwrap_or(0),
    )
}

fn shaft_from(map: &Map) -> RResult<ShaftSpec> {
    let o = Opts::new("shaft", map, SHAFT_OPTIONS)?;
    let name = o.str("name")?.unwrap_or_else(|| "shaft".into());
    let sections = match o.get("sections") {
        Some(v) => {
            let Some(arr) = v.read_lock::<Array>() else {
                return fail(format!("shaft `{name}`: `sections` must be an array of #{{ length, diameter, bore }}, got {}", type_of(v)));
            };
            arr.iter().enumerate().map(|(i, s)| {
                let Some(m) = s.read_lock::<Map>() else {
                    return fail(format!("shaft `{name}`: section {i} must be a map #{{ length, diameter, bore }}"));
                };
                let what = format!("shaft `{name}`: section {i}");
                let so = Opts::new(&what, &m, SECTION_OPTIONS)?;
                Ok(SectionSpec { length: so.req_f64("length")?, outer_diameter: so.req_f64("diameter")?, inner_diameter: so.f64_or("bore", 0.0)? })
            }).collect::<RResult<Vec<_>>>()?
        }
        None => vec![SectionSpec {
            length: o.req_f64("length")?,
            outer_diameter: o.req_f64("diameter")?,
            inner_diameter: o.f64_or("bore", 0.0)?,
        }],
    };
    if o.has("sections") && (o.has("length") || o.has("diameter")) {
        return fail(format!(
            "shaft `{name}`: give either `sections` or `length` and `diameter`, not both"
        ));
    }
    let material = match o.get("material") {
        Some(m) => super::api_gear::material(m, "shaft")?,
        None => Material::steel(),
    };
    Ok(ShaftSpec {
        name,
        sections,
        material,
        element_length: o.f64_or("element_length", DEFAULT_ELEMENT_LENGTH)?,
    })
}

fn shaft_summary(s: &ShaftSpec) -> String {
    let secs: Vec<String> = s
        .sections
        .iter()
        .map(|x| {
            let bore = if x.inner_diameter > 0.0 {
                format!(" (bore {} mm)", fmt_num(x.inner_diameter / MM))
            } else {
                String::new()
            };
            format!(
                "{} mm × ⌀{} mm{bore}",
                fmt_num(x.length / MM),
                fmt_num(x.outer_diameter / MM)
            )
        })
        .collect();
    format!(
        "shaft `{}`: {} mm long, {}; {}, elements ≤ {} mm",
        s.name,
        fmt_num(s.length() / MM),
        secs.join(" + "),
        s.material.name,
        fmt_num(s.element_length / MM)
    )
}

impl Gearbox {
    fn note(&mut self, nc: &NativeCallContext, tag: &str) {
        let (src, line) = at(nc);
        if line > 0 {
            self.0.set_origin(tag, format!("{src}:{line}"));
        }
    }

    /// The assembled system; an error names the item and the line that added it.
    pub fn system(&self) -> RResult<Arc<System>> {
        self.0
            .assemble()
            .map(Arc::new)
            .map_err(|e| e.message.into())
    }

    /// An engine error message with notes saying where the items it names were added.
    pub fn located(&self, msg: &str) -> Box<rhai::EvalAltResult> {
        self.0.located(&msg).message.into()
    }

    fn summary(&self) -> String {
        let mut s = format!(
            "gearbox: {} shaft(s), {} gear(s), {} bearing(s), {} mesh(es), {} input torque(s), {} brake(s), {} load inertia(s)",
            self.spec.shafts.len(), self.spec.gears.len(), self.spec.bearings.len(), self.spec.meshes.len(),
            self.spec.torques.len(), self.spec.brakes.len(), self.spec.loads.len()
        );
        for sh in &self.spec.shafts {
            s.push_str(&format!("\n  {}", shaft_summary(sh)));
        }
        for g in &self.spec.gears {
            s.push_str(&format!(
                "\n  gear `{}` on `{}` at {} mm ({} kg)",
                g.gear,
                g.shaft,
                fmt_num(g.position / MM),
                fmt_num(g.mass)
            ));
        }
        s
    }
}

fn bearing_from(shaft: &str, position: f64, map: &Map, index: usize) -> RResult<BearingSpec> {
    let o = Opts::new("bearing", map, BEARING_OPTIONS)?;
    Ok(BearingSpec {
        name: o.str("name")?.unwrap_or_else(|| format!("B{}", index + 1)),
        shaft: shaft.to_string(),
        position,
        radial: o.f64_or("radial", 0.0)?,
        kx: o.f64("kx")?,
        ky: o.f64("ky")?,
        axial: o.f64_or("axial", 0.0)?,
        tilt: o.f64_or("tilt", 0.0)?,
        tilt_x: o.f64("tilt_x")?,
        tilt_y: o.f64("tilt_y")?,
        radial_damping: o.f64_or("damping", 0.0)?,
        cx: o.f64("cx")?,
        cy: o.f64("cy")?,
        axial_damping: o.f64_or("axial_damping", 0.0)?,
        tilt_damping: o.f64_or("tilt_damping", 0.0)?,
    })
}

/// An axial position on a shaft (a length, e.g. `40*mm`), in m.
fn at_of(v: &Dynamic, what: &str) -> RResult<f64> {
    qnum(v, what, "mm")
}

/// Register the gearbox type and its building methods.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<ShaftSpec>("shaft");
    engine.register_type_with_name::<Gearbox>("gearbox");
    register_building(engine);
    register_loads(engine);
    register_files(engine, ctx);
    engine.register_fn("to_string", |s: &mut ShaftSpec| shaft_summary(s));
    engine.register_fn("to_debug", |s: &mut ShaftSpec| shaft_summary(s));
    engine.register_fn("to_string", |b: &mut Gearbox| b.summary());
    engine.register_fn("to_debug", |b: &mut Gearbox| b.summary());
}

/// `shaft(#{ … })`, `gearbox()`, and adding shafts, gears, masses, bearings and meshes.
fn register_building(engine: &mut Engine) {
    def(engine, "shaft", &["opts: map", "shaft"],
        "A shaft along z: #{ name, length (a length, e.g. 120*mm), diameter (length), bore (length) | sections: [#{ length, diameter, bore }], material (default steel), element_length (length, default 5 mm) }.",
        |m: Map| shaft_from(&m));
    def(
        engine,
        "gearbox",
        &["gearbox"],
        "An empty gearbox; add shafts, gears, bearings, meshes, torques and brakes to it.",
        Gearbox::default,
    );
    def(
        engine,
        "add",
        &["box: &mut gearbox", "shaft: shaft", "()"],
        "Add a shaft (the first one is placed at the origin; meshes place the others).",
        |nc: NativeCallContext, b: &mut Gearbox, s: ShaftSpec| -> RResult<()> {
            let name = s.name.clone();
            b.add_shaft(s).map_err(engine_err)?;
            b.note(&nc, &name);
            Ok(())
        },
    );
    def(engine, "mount", &["box: &mut gearbox", "gear: gear", "shaft: string", "at: quantity (mm)", "()"],
        "Mount a gear (a rigid disk with the blank's mass and inertias) with its mid-face at axial position `at` (a length, e.g. 40*mm) on a shaft. The bore must fit the shaft (within 1 %; a larger bore needs a `hub_radius`), and the shaft radius becomes the gear's hub radius unless it has one (THEORY §A.10).",
        |nc: NativeCallContext, b: &mut Gearbox, g: Gear, shaft: &str, pos: Dynamic| -> RResult<()> {
            b.mount(&g, shaft, at_of(&pos, "mount: at")?).map_err(engine_err)?;
            b.note(&nc, &g.spec.name);
            Ok(())
        });
    def(engine, "mass", &["box: &mut gearbox", "shaft: string", "at: quantity (mm)", "opts: map", "()"],
        "A point mass with inertias (coupling, rotor) at `at` (a length) on a shaft: #{ name, mass (e.g. 2*kg), ip (polar, e.g. 0.01*kg*m**2), id (diametral, kg·m²) }.",
        |nc: NativeCallContext, b: &mut Gearbox, shaft: &str, pos: Dynamic, m: Map| -> RResult<()> {
            let o = Opts::new("mass", &m, MASS_OPTIONS)?;
            let name = o.str("name")?.unwrap_or_else(|| format!("M{}", b.spec.masses.len() + 1));
            b.note(&nc, &name);
            b.add_mass(PointMass { name, shaft: shaft.into(), position: at_of(&pos, "mass: at")?, mass: o.f64_or("mass", 0.0)?, polar_inertia: o.f64_or("ip", 0.0)?, diametral_inertia: o.f64_or("id", 0.0)? });
            Ok(())
        });
    def(engine, "bearing", &["box: &mut gearbox", "shaft: string", "at: quantity (mm)", "opts: map", "()"],
        "A bearing to ground at `at` (a length) on a shaft: #{ name, radial (stiffness, e.g. 5e8*N_per_m), kx, ky, axial (N/m), tilt (e.g. 1e5*Nm_per_rad), tilt_x, tilt_y, damping (radial, e.g. 500*Ns_per_m), cx, cy, axial_damping (N·s/m), tilt_damping (N·m·s/rad, e.g. 1*Nm*s/rad) }.",
        |nc: NativeCallContext, b: &mut Gearbox, shaft: &str, pos: Dynamic, m: Map| -> RResult<()> {
            let bs = bearing_from(shaft, at_of(&pos, "bearing: at")?, &m, b.spec.bearings.len())?;
            b.note(&nc, &bs.name);
            b.add_bearing(bs);
            Ok(())
        });
    for (params, doc) in [
        (&["box: &mut gearbox", "pair: mesh", "()"][..], "Connect a mounted pinion and wheel; the wheel's shaft is placed at the centre distance along +x, the mean mesh stiffness comes from an LTCA at the input torque."),
        (&["box: &mut gearbox", "pair: mesh", "opts: map", "()"][..], "Connect a pair with #{ psi (line-of-centres angle, e.g. 90*deg), stiffness (transverse mean mesh stiffness, e.g. 3e8*N_per_m, or an STE), damping (along the normal, e.g. 1000*Ns_per_m), name }."),
    ] {
        if params.len() == 3 {
            def(engine, "connect", params, doc, |nc: NativeCallContext, b: &mut Gearbox, p: Pair| connect(&nc, b, p, &Map::new()));
        } else {
            def(engine, "connect", params, doc, |nc: NativeCallContext, b: &mut Gearbox, p: Pair, m: Map| connect(&nc, b, p, &m));
        }
    }
}

/// Torques, brakes, loads and damping of a gearbox.
fn register_loads(engine: &mut Engine) {
    def(engine, "torque", &["box: &mut gearbox", "shaft: string", "at: quantity (mm)", "torque: quantity (Nm)", "()"],
        "An input torque about +z (e.g. 100*Nm) at `at` (a length) on a shaft; its shaft is the input (turning about +z for a positive torque).",
        |b: &mut Gearbox, shaft: &str, pos: Dynamic, t: Dynamic| -> RResult<()> {
            b.add_torque(shaft, at_of(&pos, "torque: at")?, qnum(&t, "torque: torque", "Nm")?);
            Ok(())
        });
    def(
        engine,
        "brake",
        &[
            "box: &mut gearbox",
            "shaft: string",
            "at: quantity (mm)",
            "()",
        ],
        "A rigid torsional brake (θz held) at `at` (a length) on a shaft: it reacts the torque.",
        |b: &mut Gearbox, shaft: &str, pos: Dynamic| -> RResult<()> {
            b.add_brake(BrakeSpec::rigid(shaft, at_of(&pos, "brake: at")?));
            Ok(())
        },
    );
    def(engine, "brake", &["box: &mut gearbox", "shaft: string", "at: quantity (mm)", "opts: map", "()"],
        "A torsional brake with #{ stiffness (torsional, e.g. 1e4*Nm_per_rad; rigid if absent), damping (N·m·s/rad, e.g. 2*Nm*s/rad) } at `at` (a length) on a shaft.",
        |b: &mut Gearbox, shaft: &str, pos: Dynamic, m: Map| -> RResult<()> {
            let o = Opts::new("brake", &m, BRAKE_OPTIONS)?;
            b.add_brake(BrakeSpec { shaft: shaft.into(), position: at_of(&pos, "brake: at")?, stiffness: o.f64("stiffness")?, damping: o.f64_or("damping", 0.0)? });
            Ok(())
        });
    def(engine, "load", &["box: &mut gearbox", "shaft: string", "at: quantity (mm)", "opts: map", "()"],
        "A load inertia #{ inertia (e.g. 0.05*kg*m**2), torque (e.g. 80*Nm, opposing the driven rotation) } at `at` (a length) on a shaft (the train may then roll freely).",
        |b: &mut Gearbox, shaft: &str, pos: Dynamic, m: Map| -> RResult<()> {
            let o = Opts::new("load", &m, LOAD_OPTIONS)?;
            b.add_load(LoadInertia { shaft: shaft.into(), position: at_of(&pos, "load: at")?, inertia: o.req_f64("inertia")?, torque: o.f64_or("torque", 0.0)? });
            Ok(())
        });
    def(engine, "damping", &["box: &mut gearbox", "opts: map", "()"],
        "Structural damping: #{ rayleigh: [α (1/s, e.g. 5/s), β (s, e.g. 1e-5*s)] } (C = αM + βK) or #{ ratio: ζ } (modal, every mode).",
        |b: &mut Gearbox, m: Map| -> RResult<()> {
            let o = Opts::new("damping", &m, DAMPING_OPTIONS)?;
            let damping = match (o.get("rayleigh"), o.f64("ratio")?) {
                (Some(r), None) => {
                    let ab = r.read_lock::<Array>().map(|a| a.clone()).unwrap_or_default();
                    let [a, b] = &ab[..] else { return fail("damping: `rayleigh` must be [α, β], α a rate (e.g. 5/s) and β a time (e.g. 1e-5*s)") };
                    let alpha = qnum(a, "damping: rayleigh[0] (α)", "s**-1")?;
                    let beta = qnum(b, "damping: rayleigh[1] (β)", "s")?;
                    DampingSpec::Rayleigh { alpha, beta }
                }
                (None, Some(ratio)) => DampingSpec::Modal { ratio },
                _ => return fail("damping: give `rayleigh: [α, β]` or `ratio: ζ`"),
            };
            b.set_damping(damping);
            Ok(())
        });
}

/// `to_json`, `gearbox_from_json` and the `ball_bearing` stiffness helper.
fn register_files(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "to_json", &["box: &mut gearbox", "path: string", "string"],
        "Write the model description (shafts, gears, bearings, meshes, loads) as JSON; returns the path written.",
        move |b: &mut Gearbox, path: &str| -> RResult<String> {
            let spec = b.resolved_spec().map_err(engine_err)?;
            let text = serde_json::to_string_pretty(&spec).map_err(engine_err)?;
            super::api_plot::save_bytes(&c, path, text.as_bytes())
        });
    let c = Arc::clone(ctx);
    def(engine, "gearbox_from_json", &["path: string", "gearbox"],
        "Load a model description written by `to_json` (path relative to the script); it can be analysed but not re-meshed by pair.",
        move |path: &str| -> RResult<Gearbox> {
            let full = c.input_path(path).map_err(|e| format!("gearbox_from_json: {e}"))?;
            let text = std::fs::read_to_string(&full).map_err(|e| format!("gearbox_from_json: cannot read `{}`: {e}", full.display()))?;
            super::api_json::refuse_non_finite_json(&text, path, "gearbox_from_json", "a model needs finite numbers")?;
            let spec: GearboxSpec = serde_json::from_str(&text).map_err(|e| format!("gearbox_from_json: `{path}` line {}: {e}{}", e.line(), unknown_field_hint(&e.to_string())))?;
            model::Gearbox::from_spec(spec).map(Gearbox).map_err(engine_err)
        });
    def(engine, "ball_bearing", &["opts: map", "map"],
        "Radial stiffness of a radial ball bearing at its operating load, as bearing options: #{ balls, ball_diameter, pitch_diameter, inner_groove_radius, outer_groove_radius (lengths, e.g. 7.9*mm), contact_angle (an angle, default 0*deg), load (radial force, e.g. 2*kN, required), material (default steel), name } → #{ radial (a stiffness, N/m) } (Stribeck load share and Hertz contact; see std/bearings).",
        |m: Map| -> RResult<Map> {
            let o = Opts::new("ball_bearing", &m, BALL_BEARING_OPTIONS)?;
            let mat = match o.get("material") {
                Some(v) => super::api_gear::material(v, "ball_bearing")?,
                None => Material::steel(),
            };
            let balls = match o.get("balls") {
                Some(v) => super::args::count(v, "ball_bearing: balls", 1)? as u32,
                None => return fail("ball_bearing: option `balls` is required"),
            };
            let b = crate::bearings::BallBearing {
                name: o.str("name")?.unwrap_or_else(|| "ball bearing".into()),
                balls,
                ball_diameter: o.req_f64("ball_diameter")?,
                pitch_diameter: o.req_f64("pitch_diameter")?,
                inner_groove_radius: o.req_f64("inner_groove_radius")?,
                outer_groove_radius: o.req_f64("outer_groove_radius")?,
                contact_angle: o.f64_or("contact_angle", 0.0)?,
                e: mat.e,
                nu: mat.nu,
            };
            let k = b.radial_stiffness(o.req_f64("load")?).map_err(engine_err)?;
            let mut out = Map::new();
            out.insert("radial".into(), qv(k, "N/m"));
            Ok(out)
        });
}

fn connect(nc: &NativeCallContext, b: &mut Gearbox, p: Pair, m: &Map) -> RResult<()> {
    let o = Opts::new("connect", m, CONNECT_OPTIONS)?;
    let stiffness = match o.get("stiffness") {
        None => PairStiffness::Ltca,
        Some(v) => match v.read_lock::<super::api_ste::Ste>() {
            Some(s) => PairStiffness::Transverse(s.result.k_mean()),
            None => PairStiffness::Transverse(qnum(v, &o.what("stiffness"), o.unit("stiffness"))?),
        },
    };
    let opts = ConnectOptions {
        name: o.str("name")?,
        psi: o.f64_or("psi", 0.0)?,
        stiffness,
        damping: o.f64_or("damping", 0.0)?,
    };
    let mesh = b.connect(&p, opts).map_err(engine_err)?;
    let name = b.spec.meshes[mesh].name.clone();
    b.note(nc, &name);
    Ok(())
}

/// " (did you mean `x`?)" for serde's "unknown field `y`, expected one of `x`, …".
fn unknown_field_hint(msg: &str) -> String {
    let Some(rest) = msg.strip_prefix("unknown field `") else {
        return String::new();
    };
    let Some((word, expected)) = rest.split_once('`') else {
        return String::new();
    };
    let names: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    super::args::suggest(word, names.iter().copied())
        .map(|s| format!(" (did you mean `{s}`?)"))
        .unwrap_or_default()
}

/// Options of `damping` (units in brackets, DESIGN.md §2).
pub const DAMPING_OPTIONS: &[&str] = &["rayleigh", "ratio"];

#[cfg(test)]
mod tests {
    use crate::quantity::{Dim, Quantity};
    use crate::script::quantity_ops::unit_dim;
    use rhai::{Dynamic, Map};
    use std::sync::Arc;

    /// Evaluate `src` with the session engine (prelude units, every binding).
    fn eval(src: &str) -> Result<Dynamic, String> {
        let dir = std::env::temp_dir();
        let ctx = Arc::new(crate::script::Context::new(&dir, &dir));
        let engine = crate::script::engine(&ctx);
        engine.eval::<Dynamic>(src).map_err(|e| e.to_string())
    }

    fn q(m: &Map, key: &str) -> Quantity {
        m[key]
            .clone()
            .try_cast::<Quantity>()
            .unwrap_or_else(|| panic!("`{key}` is not a quantity: {}", m[key]))
    }

    #[test]
    fn declared_units_of_the_gearbox_tables_are_table_units() {
        // The less common declarations of these bindings: the torsional damping of brakes,
        // bearings and the paper gearbox's coupling (N·m·s/rad, the radian dropped next to a
        // length, quantity.rs's angle rule) and the Rayleigh α (1/s).
        assert_eq!(unit_dim("Nm*s/rad"), Dim([2, 1, -1, 0, 0]));
        assert_eq!(unit_dim("s**-1"), Dim::FREQUENCY);
        assert_eq!(unit_dim("kg*m**2"), Dim::INERTIA);
        assert_eq!(unit_dim("Nm_per_rad"), Dim::TORQUE);
        assert_eq!(unit_dim("N*m"), Dim::TORQUE);
        assert_eq!(unit_dim("N/m"), Dim::STIFFNESS);
        // Every declaration of these files' option tables reads as table units (`unit_dim`
        // panics naming the bad one), and a bracket is never left empty.
        use crate::script::{api_box_results as r, api_box_runs as u, api_dyn_opts as d};
        use crate::script::{api_examples as x, args::opt_unit};
        let tables: [&[&str]; 16] = [
            super::SHAFT_OPTIONS,
            super::SECTION_OPTIONS,
            super::BEARING_OPTIONS,
            super::MASS_OPTIONS,
            super::BRAKE_OPTIONS,
            super::LOAD_OPTIONS,
            super::BALL_BEARING_OPTIONS,
            super::CONNECT_OPTIONS,
            r::MODES_OPTIONS,
            r::FACE_LOAD_OPTIONS,
            r::STATIC_OPTIONS,
            u::CAMPBELL_OPTIONS,
            d::PROBE_OPTIONS,
            d::SIMULATE_OPTIONS,
            x::PAPER_GEARBOX_OPTIONS,
            x::PAPER_PAIR_OPTIONS,
        ];
        let declared: Vec<&str> = tables
            .iter()
            .flat_map(|t| t.iter().filter_map(|e| opt_unit(e)))
            .collect();
        assert!(declared.len() >= 40, "{} declared units", declared.len());
        for u in declared {
            assert!(!unit_dim(u).is_none(), "`{u}` declares no dimension");
        }
    }

    #[test]
    fn gearbox_results_are_quantities_in_equilibrium() {
        // The paper gearbox (pinion on the input shaft, brake at the output's end) at 100 N·m:
        // torque balance of the input shaft about its axis is F·r_b1·cos β_b = T (the bearings
        // carry no torque), and of the output shaft the brake reacts T·z2/z1 (r_b2/r_b1 =
        // z2/z1). Both hold to the linear solve's roundoff; 1e-6 leaves room for the
        // conditioning of the bearing-to-shaft stiffness ratio and still fails for a unit slip
        // (a factor 1e3) or a wrong radius.
        let src = r#"
            let p = paper_pair(50*um);
            let b = paper_gearbox(p, 100*Nm, #{ span: 120*mm, k_radial: 5e8*N_per_m, drive_inertia: 0*kg*m**2 });
            let s = b.static();
            let m = b.modes(3);
            let fl = b.face_load(p, #{ slices: 5, crowning: 5*um });
            #{ force: s.mesh_force(p), misalignment: s.misalignment(p), f0: m.frequencies[0],
               f0_text: `${m.frequencies[0]}`, ip: b.polar_inertia("input"), fx: s.reactions[0].fx,
               brake: s.brake_torques[0], centroid: fl.centroid, moment: fl.moment, tilt: fl.tilt,
               rb: p.pinion.base_radius, beta_b: p.base_helix_angle, width: p.face_width }
        "#;
        let m = eval(src).unwrap().cast::<Map>();
        let force = q(&m, "force");
        assert_eq!(force.dim, Dim::FORCE);
        let (rb, beta_b) = (q(&m, "rb"), q(&m, "beta_b"));
        assert_eq!((rb.dim, beta_b.dim), (Dim::LENGTH, Dim::ANGLE));
        let t1 = force.value * rb.value * beta_b.value.cos();
        assert!((t1 / 100.0 - 1.0).abs() < 1e-6, "pinion torque {t1} N·m");
        let brake = q(&m, "brake");
        assert_eq!(brake.dim, Dim::TORQUE);
        let t2 = 100.0 * 53.0 / 28.0;
        assert!(
            (brake.value.abs() / t2 - 1.0).abs() < 1e-6,
            "brake {brake} vs {t2} N·m"
        );
        for (key, dim) in [
            ("misalignment", Dim::LENGTH),
            ("ip", Dim::INERTIA),
            ("fx", Dim::FORCE),
            ("moment", Dim::TORQUE),
            ("tilt", Dim::ANGLE),
        ] {
            assert_eq!(q(&m, key).dim, dim, "{key}");
        }
        let f0 = q(&m, "f0");
        assert!(
            f0.dim == Dim::FREQUENCY && f0.cyclic && f0.value > 0.0,
            "{f0}"
        );
        let text = m["f0_text"].clone().into_string().unwrap();
        assert!(text.ends_with("Hz"), "{text}");
        // The load centroid lies on the face, measured from its low-z end.
        let (c, w) = (q(&m, "centroid"), q(&m, "width"));
        assert!(
            c.dim == Dim::LENGTH && c.value > 0.0 && c.value < w.value,
            "{c} on {w}"
        );
    }

    #[test]
    fn a_unit_slip_in_a_gearbox_names_the_argument_and_the_fix() {
        let pre = "let p = paper_pair(50*um); let b = gearbox(); b.add(shaft(#{ name: \"s\", length: 120*mm, diameter: 20*mm }));";
        let cases: &[(&str, &[&str])] = &[
            ("paper_pair(50e-6)", &["paper_pair: `backlash`", "length", "*um`"]),
            ("shaft(#{ length: 0.12, diameter: 20*mm })", &["shaft: `length`", "*mm`"]),
            ("b.bearing(\"s\", 40*mm, #{ radial: 5e8*N })", &["bearing: `radial`", "expects"]),
            ("b.bearing(\"s\", 0.04, #{ radial: 5e8*N_per_m })", &["bearing: `at`", "*mm`"]),
            ("b.torque(\"s\", 40*mm, 100)", &["torque: `torque`", "*Nm`"]),
            ("b.brake(\"s\", 0*mm, #{ damping: 2*Nm })", &["brake: `damping`", "expects"]),
            ("b.load(\"s\", 0*mm, #{ inertia: 0.01 })", &["load: `inertia`", "*kg*m**2`"]),
            ("b.damping(#{ rayleigh: [5, 1e-5*s] })", &["rayleigh[0]", "s**-1`"]),
            ("b.damping(#{ rayleigh: [5/s, 1e-5] })", &["rayleigh[1]", "*s`"]),
            ("b.connect(p, #{ psi: 1.57 })", &["connect: `psi`", "*deg`"]),
            ("ball_bearing(#{ balls: 8, ball_diameter: 7.9*mm, pitch_diameter: 39*mm, inner_groove_radius: 4.1*mm, outer_groove_radius: 4.2*mm, load: 2000 })", &["ball_bearing: `load`", "*N`"]),
            ("paper_gearbox(p, 100, #{})", &["paper_gearbox: `torque`", "*Nm`"]),
            ("paper_gearbox(p, 100*Nm, #{ k_radial: 5e8 })", &["paper_gearbox: `k_radial`", "*N_per_m`"]),
            ("paper_gearbox(p, 100*Nm, #{ shaft_modulus: -1*GPa })", &["> 0 GPa", "-1 GPa"]),
        ];
        for (src, want) in cases {
            let e = eval(&format!("{pre} {src}")).expect_err(src);
            for w in *want {
                assert!(e.contains(w), "{src}: `{w}` not in: {e}");
            }
        }
        // The same calls with units pass.
        let ok = format!("{pre} b.bearing(\"s\", 40*mm, #{{ radial: 5e8*N_per_m, tilt_damping: 1*Nm*s/rad }}); b.damping(#{{ rayleigh: [5/s, 1e-5*s] }}); b.brake(\"s\", 0*mm, #{{ stiffness: 1e4*Nm_per_rad, damping: 2*Nm*s/rad }}); ball_bearing(#{{ balls: 8, ball_diameter: 7.9*mm, pitch_diameter: 39*mm, inner_groove_radius: 4.1*mm, outer_groove_radius: 4.2*mm, load: 2*kN }}).radial");
        let k = eval(&ok).unwrap().try_cast::<Quantity>().expect("radial");
        assert_eq!(k.dim, Dim::STIFFNESS);
    }
}
