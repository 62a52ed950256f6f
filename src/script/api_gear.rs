//! `gear(...)` and `mesh(...)`: involute gears and external pairs (geometry only; the
//! stiffness bindings are in `api_ste.rs`).

use super::args::{engine_err, fail, qnum, type_of, Opts, RResult};
use super::quantity_ops::qv;
use super::{def, getter, qgetters, warn_call, Ctx, QRow};
use crate::geometry::{Gear, GearSpec, Pair, PairSpec, Rack};
use crate::material::Material;
use crate::series::fmt_num;
use crate::units::{DEG, MM};
use rhai::{Dynamic, Engine, Map, NativeCallContext, INT};
use std::sync::Arc;

/// Options of `gear(#{ … })`.
pub const GEAR_OPTIONS: &[&str] = &[
    "teeth",
    "module [mm]",
    "pressure_angle [deg]",
    "helix_angle [deg]",
    "face_width [mm]",
    "rack",
    "shift",
    "bore [mm]",
    "hub_radius [mm]",
    "material",
    "name",
];

/// A material from a script map `#{ name, E, nu, rho }` (as `std/materials` provides).
pub fn material(v: &Dynamic, what: &str) -> RResult<Material> {
    let Some(m) = v.read_lock::<Map>() else {
        return fail(format!(
            "{what}: `material` must be a map #{{ E, nu, rho }} (e.g. mat::steel from std/materials), got {}",
            type_of(v)
        ));
    };
    let o = Opts::new(what, &m, MATERIAL_OPTIONS)?;
    let mat = Material {
        name: o.str("name")?.unwrap_or_else(|| "material".into()),
        e: o.req_f64("E")?,
        nu: o.req_f64("nu")?,
        rho: o.req_f64("rho")?,
    };
    mat.validate().map_err(engine_err)?;
    Ok(mat)
}

fn rack(v: &Dynamic) -> RResult<Rack> {
    if let Ok(s) = v.clone().into_string() {
        let mut chars = s.trim().chars();
        return match (chars.next(), chars.next()) {
            (Some(c), None) => Rack::iso53(c.to_ascii_uppercase()).map_err(engine_err),
            _ => fail(format!("gear: rack \"{s}\" is unknown; use \"A\", \"B\", \"C\", \"D\" (ISO 53) or #{{ addendum, dedendum, tip_radius }}")),
        };
    }
    let Some(m) = v.read_lock::<Map>() else {
        return fail(format!(
            "gear: `rack` must be \"A\"–\"D\" or a map, got {}",
            type_of(v)
        ));
    };
    let o = Opts::new("gear: rack", &m, RACK_OPTIONS)?;
    Ok(Rack {
        addendum: o.req_f64("addendum")?,
        dedendum: o.req_f64("dedendum")?,
        tip_radius: o.req_f64("tip_radius")?,
    })
}

/// Build a gear from its script options.
pub fn gear_from_map(map: &Map) -> RResult<Gear> {
    let o = Opts::new("gear", map, GEAR_OPTIONS)?;
    let teeth = match o.get("teeth") {
        Some(v) => super::args::int(v, "gear: teeth")?,
        None => return fail("gear: option `teeth` is required"),
    };
    let mut spec = GearSpec {
        name: o.str("name")?.unwrap_or_else(|| "gear".into()),
        teeth,
        normal_module: o.req_f64("module")?,
        face_width: o.req_f64("face_width")?,
        ..GearSpec::default()
    };
    if let Some(a) = o.f64("pressure_angle")? {
        spec.pressure_angle = a;
    }
    spec.helix_angle = o.f64_or("helix_angle", 0.0)?;
    spec.shift = o.f64_or("shift", 0.0)?;
    spec.bore_diameter = o.f64_or("bore", 0.0)?;
    spec.hub_radius = o.f64("hub_radius")?;
    if let Some(r) = o.get("rack") {
        spec.rack = rack(r)?;
    }
    if let Some(m) = o.get("material") {
        spec.material = material(m, "gear")?;
    }
    Gear::new(&spec).map_err(engine_err)
}

fn hand(beta: f64) -> &'static str {
    if beta > 0.0 {
        "right hand"
    } else if beta < 0.0 {
        "left hand"
    } else {
        "spur"
    }
}

fn mm(x: f64) -> String {
    format!("{} mm", fmt_num(x / MM))
}

fn degs(x: f64) -> String {
    format!("{}°", fmt_num(x / DEG))
}

/// Summary shown by `print(gear)`.
pub fn gear_summary(g: &Gear) -> String {
    let s = &g.spec;
    format!(
        "gear `{}`: z = {}, m_n = {}, α_n = {}, β = {} ({}), b = {}, x = {}, material {}\n  radii: pitch {}, base {}, tip {}, root {}, form {}\n  transverse: m_t = {}, α_t = {}, β_b = {}, base pitch {}; blank {} kg, I_p = {} kg·m²",
        s.name, g.teeth, mm(s.normal_module), degs(s.pressure_angle), degs(s.helix_angle.abs()), hand(s.helix_angle),
        mm(s.face_width), fmt_num(s.shift), s.material.name,
        mm(g.pitch_radius), mm(g.base_radius), mm(g.tip_radius), mm(g.root_radius), mm(g.form_radius),
        mm(g.transverse_module), degs(g.transverse_pressure_angle), degs(g.base_helix_angle.abs()), mm(g.base_pitch),
        fmt_num(g.blank_mass()), fmt_num(g.polar_inertia()),
    )
}

/// Summary shown by `print(pair)`.
pub fn pair_summary(p: &Pair) -> String {
    format!(
        "mesh `{}`/`{}`: z = {}/{} (u = {}), a = {}, α_wt = {}, β_b = {}\n  path of contact {} from ℓ1 = {} to {}, base pitch {}\n  contact ratio ε_α = {}, overlap ratio ε_β = {}, total ε_γ = {}; backlash {} µm",
        p.pinion.spec.name, p.wheel.spec.name, p.pinion.teeth, p.wheel.teeth, fmt_num(p.ratio),
        mm(p.center_distance), degs(p.working_pressure_angle), degs(p.base_helix_angle.abs()),
        mm(p.path_of_contact), mm(p.contact_start), mm(p.contact_end), mm(p.base_pitch),
        fmt_num(p.contact_ratio), fmt_num(p.overlap_ratio), fmt_num(p.total_contact_ratio),
        fmt_num(p.backlash / 1e-6),
    )
}

fn pair_from(pinion: &Gear, wheel: &Gear, map: &Map) -> RResult<Pair> {
    let o = Opts::new("mesh", map, MESH_OPTIONS)?;
    let spec = PairSpec {
        center_distance: o.f64("center_distance")?,
        backlash: o.f64_or("backlash", 0.0)?,
    };
    Pair::new(pinion.clone(), wheel.clone(), &spec).map_err(engine_err)
}

/// Register gears and pairs.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Gear>("gear");
    engine.register_type_with_name::<Pair>("mesh");
    register_constructors(engine, ctx);
    register_gear_properties(engine);
    register_mesh_properties(engine);
    engine.register_fn("to_string", |g: &mut Gear| gear_summary(g));
    engine.register_fn("to_debug", |g: &mut Gear| gear_summary(g));
    engine.register_fn("to_string", |p: &mut Pair| pair_summary(p));
    engine.register_fn("to_debug", |p: &mut Pair| pair_summary(p));
}

/// `gear(#{ … })` and `mesh(pinion, wheel[, #{ … }])`.
fn register_constructors(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "gear", &["opts: map", "gear"],
        "An external involute gear: #{ teeth, module (normal, a length: 3*mm), pressure_angle (an angle, default 20*deg), helix_angle (an angle, + right hand), face_width (a length), rack (\"A\"–\"D\" or #{ addendum, dedendum, tip_radius } × m_n), shift (plain, × m_n), bore (diameter, a length), hub_radius (a length: where the body is held, Sainsot's r_int; default half the bore, or the shaft radius once mounted; in [bore/2, r_f)), material, name }.",
        move |nc: NativeCallContext, map: Map| -> RResult<Gear> {
            let g = gear_from_map(&map)?;
            for w in &g.warnings {
                warn_call(&c, &nc, w);
            }
            Ok(g)
        });
    for (params, doc) in [
        (&["pinion: gear", "wheel: gear", "mesh"][..], "An external pair; the pinion drives. Tight-mesh centre distance from the shifts, no backlash."),
        (&["pinion: gear", "wheel: gear", "opts: map", "mesh"][..], "An external pair with #{ center_distance (a length; default from the shifts), backlash (a length along the transverse line of action, e.g. 50*um) }."),
    ] {
        let c = Arc::clone(ctx);
        if params.len() == 3 {
            def(engine, "mesh", params, doc, move |nc: NativeCallContext, a: Gear, b: Gear| -> RResult<Pair> {
                let p = pair_from(&a, &b, &Map::new())?;
                p.warnings.iter().for_each(|w| warn_call(&c, &nc, w));
                Ok(p)
            });
        } else {
            def(engine, "mesh", params, doc, move |nc: NativeCallContext, a: Gear, b: Gear, m: Map| -> RResult<Pair> {
                let p = pair_from(&a, &b, &m)?;
                p.warnings.iter().for_each(|w| warn_call(&c, &nc, w));
                Ok(p)
            });
        }
    }
}

/// The `gear` object's properties (geometry in m and rad, blank mass and inertia).
fn register_gear_properties(engine: &mut Engine) {
    getter(
        engine,
        "gear",
        "name",
        "string",
        "Gear name.",
        |g: &mut Gear| g.spec.name.clone(),
    );
    getter(
        engine,
        "gear",
        "teeth",
        "int",
        "Number of teeth z.",
        |g: &mut Gear| g.teeth as INT,
    );
    getter(
        engine,
        "gear",
        "warnings",
        "array",
        "Warnings about this gear (undercut, pointed tip).",
        |g: &mut Gear| -> rhai::Array {
            g.warnings
                .iter()
                .map(|w| Dynamic::from(w.clone()))
                .collect()
        },
    );
    #[rustfmt::skip]
    let numbers: [QRow<Gear>; 16] = [
        ("module", "m", "Normal module m_n (m).", |g| g.spec.normal_module),
        ("hub_radius", "m", "Hub radius r_int where the body is held (m): the given one, else half the bore; 0 for a solid free blank (no hub twist).", |g| g.hub_radius().unwrap_or(0.0)),
        ("helix_angle", "rad", "Helix angle β (rad), + right hand.", |g| g.spec.helix_angle),
        ("face_width", "m", "Face width b (m).", |g| g.spec.face_width),
        ("pitch_radius", "m", "Reference (pitch) radius r (m).", |g| g.pitch_radius),
        ("base_radius", "m", "Base radius r_b (m).", |g| g.base_radius),
        ("tip_radius", "m", "Tip radius r_a (m).", |g| g.tip_radius),
        ("root_radius", "m", "Root radius r_f (m).", |g| g.root_radius),
        ("form_radius", "m", "Form radius r_F, start of the involute (m).", |g| g.form_radius),
        ("transverse_module", "m", "Transverse module m_t (m).", |g| g.transverse_module),
        ("transverse_pressure_angle", "rad", "Transverse pressure angle α_t (rad).", |g| g.transverse_pressure_angle),
        ("base_helix_angle", "rad", "Base helix angle β_b (rad), signed.", |g| g.base_helix_angle),
        ("base_pitch", "m", "Transverse base pitch p_bt (m).", |g| g.base_pitch),
        ("mass", "kg", "Blank mass: solid disk of pitch diameter less the bore (kg).", |g| g.blank_mass()),
        ("polar_inertia", "kg*m**2", "Blank polar moment of inertia I_p (kg·m²).", |g| g.polar_inertia()),
        ("diametral_inertia", "kg*m**2", "Blank diametral moment of inertia I_d (kg·m²).", |g| g.diametral_inertia()),
    ];
    qgetters(engine, "gear", &numbers);
}

/// The `mesh` object's properties (contact ratios, centre distance, line of action) and
/// `mesh_frequency`.
fn register_mesh_properties(engine: &mut Engine) {
    getter(
        engine,
        "mesh",
        "pinion",
        "gear",
        "The driving gear.",
        |p: &mut Pair| p.pinion.clone(),
    );
    getter(
        engine,
        "mesh",
        "wheel",
        "gear",
        "The driven gear.",
        |p: &mut Pair| p.wheel.clone(),
    );
    #[rustfmt::skip]
    let numbers: [QRow<Pair>; 15] = [
        ("contact_ratio", "", "Transverse contact ratio ε_α (–).", |p| p.contact_ratio),
        ("overlap_ratio", "", "Overlap ratio ε_β (–).", |p| p.overlap_ratio),
        ("total_contact_ratio", "", "Total contact ratio ε_γ = ε_α + ε_β (–).", |p| p.total_contact_ratio),
        ("center_distance", "m", "Centre distance a (m).", |p| p.center_distance),
        ("working_pressure_angle", "rad", "Transverse working pressure angle α_wt (rad).", |p| p.working_pressure_angle),
        ("base_helix_angle", "rad", "Base helix angle β_b of the pinion (rad), signed.", |p| p.base_helix_angle),
        ("path_of_contact", "m", "Length of the path of contact g_α (m).", |p| p.path_of_contact),
        ("contact_start", "m", "Start of contact A as pinion roll length ℓ1 from its tangency point T1 (m).", |p| p.contact_start),
        ("contact_end", "m", "End of contact E as pinion roll length ℓ1 (m).", |p| p.contact_end),
        ("line_of_action", "m", "Length T1T2 of the transverse line of action between tangency points (m).", |p| p.line_of_action),
        ("base_pitch", "m", "Transverse base pitch p_bt (m).", |p| p.base_pitch),
        ("ratio", "", "Gear ratio u = z2/z1 (–).", |p| p.ratio),
        ("backlash", "m", "Backlash along the transverse line of action (m).", |p| p.backlash),
        ("face_width", "m", "Common face width (m).", |p| p.face_width),
        ("mesh_period", "rad", "Mesh period as a pinion rotation, 2π/z1 (rad).", |p| p.mesh_period_angle()),
    ];
    qgetters(engine, "mesh", &numbers);
    def(
        engine,
        "mesh_frequency",
        &["pair: &mut mesh", "speed: quantity (rpm)", "quantity (Hz)"],
        "Mesh frequency f_m = z1·n/60 at pinion speed `speed` (a rotation speed, e.g. 1500*rpm), in Hz.",
        |p: &mut Pair, speed: Dynamic| -> RResult<Dynamic> {
            let w = qnum(&speed, "mesh_frequency: speed", "rpm")?;
            Ok(qv(p.mesh_frequency(w), "Hz"))
        },
    );
}

/// Options of `material_options` (units in brackets, DESIGN.md §2).
pub const MATERIAL_OPTIONS: &[&str] = &["name", "E [GPa]", "nu", "rho [kg/m**3]"];

/// Options of `gear: rack` (units in brackets, DESIGN.md §2).
pub const RACK_OPTIONS: &[&str] = &["addendum", "dedendum", "tip_radius"];

/// Options of `mesh` (units in brackets, DESIGN.md §2).
pub const MESH_OPTIONS: &[&str] = &["center_distance [mm]", "backlash [um]"];
