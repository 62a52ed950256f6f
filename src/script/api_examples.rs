//! The engine's examples in scripts: `paper_pair(backlash)` and `paper_gearbox(pair, torque,
//! #{ … })`, the paper's pair and two-shaft gearbox of `crate::examples` (wrapped by `std/paper`).

use super::api_box::Gearbox;
use super::args::{engine_err, fail, qnum, Opts, RResult};
use super::def;
use crate::examples::{self, PaperOptions};
use crate::geometry::Pair;
use crate::quantity::{Dim, Quantity};
use rhai::{Dynamic, Engine, Map};

/// Options of `paper_gearbox(pair, torque, #{ … })` (units declared once).
pub const PAPER_GEARBOX_OPTIONS: &[&str] = &[
    "span [mm]",
    "gear_at [mm]",
    "k_radial [N_per_m]",
    "k_axial [N_per_m]",
    "element_length [mm]",
    "drive_inertia [kg*m**2]",
    "load_inertia [kg*m**2]",
    "coupling [Nm_per_rad]",
    "coupling_damping [Nms_per_rad]",
    "shaft_modulus [GPa]",
];

/// Options of `paper_pair(backlash, #{ … })`.
pub const PAPER_PAIR_OPTIONS: &[&str] = &["hub_radius [mm]"];

fn paper_options(torque: &Dynamic, map: &Map) -> RResult<PaperOptions> {
    let o = Opts::new("paper_gearbox", map, PAPER_GEARBOX_OPTIONS)?;
    let d = PaperOptions::default();
    // A value of `key` as a quantity of its declared dimension, for the range in an error.
    let shown = |key: &str, v: f64| Quantity::new(v, super::quantity_ops::unit_dim(o.unit(key)));
    let non_negative = |key: &str| -> RResult<f64> {
        let v = o.f64_or(key, 0.0)?;
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            fail(format!(
                "paper_gearbox: `{key}` must be ≥ 0 {}, got {}",
                o.unit(key),
                shown(key, v)
            ))
        }
    };
    let coupling = match o.f64("coupling")? {
        Some(k) if !(k.is_finite() && k > 0.0) => {
            return fail(format!("paper_gearbox: `coupling` must be a torsional stiffness > 0 Nm_per_rad (leave it out for a rigid brake), got {}", shown("coupling", k)))
        }
        k => k,
    };
    let shaft_modulus = o.f64_or("shaft_modulus", d.shaft_modulus)?;
    if !(shaft_modulus.is_finite() && shaft_modulus > 0.0) {
        return fail(format!(
            "paper_gearbox: `shaft_modulus` must be > 0 GPa (Table 2: 200*GPa), got {}",
            Quantity::new(shaft_modulus, Dim::PRESSURE)
        ));
    }
    Ok(PaperOptions {
        torque: qnum(torque, "paper_gearbox: torque", "Nm")?,
        span: o.f64_or("span", d.span)?,
        gear_at: o.f64_or("gear_at", d.gear_at)?,
        k_radial: o.f64_or("k_radial", d.k_radial)?,
        k_axial: o.f64_or("k_axial", d.k_axial)?,
        element_length: o.f64_or("element_length", d.element_length)?,
        drive_inertia: non_negative("drive_inertia")?,
        load_inertia: non_negative("load_inertia")?,
        coupling,
        coupling_damping: non_negative("coupling_damping")?,
        shaft_modulus,
    })
}

/// Register the example constructors.
pub fn register(engine: &mut Engine) {
    def(engine, "paper_pair", &["backlash: quantity (um)", "mesh"],
        "The paper's pair (Table 2): 28-tooth right-hand pinion and 53-tooth left-hand wheel, m_n 3.175 mm, α_n 20°, β 20°, b 26 mm, ISO 53 rack A, 20 mm bores, with `backlash` (a length, transverse, e.g. 50*um).",
        |backlash: Dynamic| -> RResult<Pair> {
            examples::paper_pair(qnum(&backlash, "paper_pair: backlash", "um")?).map_err(engine_err)
        });
    def(engine, "paper_pair", &["backlash: quantity (um)", "opts: map", "mesh"],
        "The paper's pair with `backlash` (a length, e.g. 50*um) and #{ hub_radius (a length, e.g. 12*mm: both gear bodies' hub, from which the body twists in series with the mesh; default the 10 mm shaft radius, allowed from the 10 mm bore radius to the root radius) }.",
        |backlash: Dynamic, m: Map| -> RResult<Pair> {
            let o = Opts::new("paper_pair", &m, PAPER_PAIR_OPTIONS)?;
            examples::paper_pair_with_hub(qnum(&backlash, "paper_pair: backlash", "um")?, o.f64("hub_radius")?).map_err(engine_err)
        });
    def(engine, "paper_gearbox", &["pair: mesh", "torque: quantity (Nm)", "opts: map", "gearbox"],
        "The paper's two-shaft gearbox around `pair` with input `torque` (e.g. 100*Nm): #{ span (a length, default 120*mm), gear_at (length, 40*mm), k_radial (stiffness, 5e8*N_per_m), k_axial (stiffness, 1e8*N_per_m), element_length (length, 5*mm), drive_inertia (kg*m**2, at the input's start, default 0), load_inertia (kg*m**2, at the output's end, default 0), coupling (torsional stiffness in Nm_per_rad, the load's torsional coupling to ground; default a rigid brake), coupling_damping (Nm*s/rad, 0), shaft_modulus (a pressure, 200*GPa) }; shafts input/output, bearings \"input A\"…\"output B\", drive and load as load inertias (θz), brake at the output's end.",
        |pair: Pair, torque: Dynamic, m: Map| -> RResult<Gearbox> {
            let o = paper_options(&torque, &m)?;
            examples::paper_gearbox(&pair, &o).map(Gearbox).map_err(engine_err)
        });
}
