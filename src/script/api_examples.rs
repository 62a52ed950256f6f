//! The engine's examples in scripts: `paper_pair(backlash)` and `paper_gearbox(pair, torque,
//! #{ … })`, the paper's pair and two-shaft gearbox of `crate::examples` (wrapped by `std/paper`).

use super::api_box::Gearbox;
use super::args::{engine_err, fail, num, Opts, RResult};
use super::def;
use crate::examples::{self, PaperOptions};
use crate::geometry::Pair;
use rhai::{Dynamic, Engine, Map};

fn paper_options(torque: &Dynamic, map: &Map) -> RResult<PaperOptions> {
    let o = Opts::new(
        "paper_gearbox",
        map,
        &[
            "span",
            "gear_at",
            "k_radial",
            "k_axial",
            "element_length",
            "drive_inertia",
            "load_inertia",
            "coupling",
            "coupling_damping",
            "shaft_modulus",
        ],
    )?;
    let d = PaperOptions::default();
    let non_negative = |key: &str, unit: &str| -> RResult<f64> {
        let v = o.f64_or(key, 0.0)?;
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            fail(format!(
                "paper_gearbox: `{key}` must be ≥ 0 {unit}, got {v}"
            ))
        }
    };
    let coupling = match o.f64("coupling")? {
        Some(k) if !(k.is_finite() && k > 0.0) => {
            return fail(format!("paper_gearbox: `coupling` must be a torsional stiffness > 0 N·m/rad (leave it out for a rigid brake), got {k}"))
        }
        k => k,
    };
    let shaft_modulus = o.f64_or("shaft_modulus", d.shaft_modulus)?;
    if !(shaft_modulus.is_finite() && shaft_modulus > 0.0) {
        return fail(format!(
            "paper_gearbox: `shaft_modulus` must be > 0 Pa (Table 2: 2e11), got {shaft_modulus}"
        ));
    }
    Ok(PaperOptions {
        torque: num(torque, "paper_gearbox: torque")?,
        span: o.f64_or("span", d.span)?,
        gear_at: o.f64_or("gear_at", d.gear_at)?,
        k_radial: o.f64_or("k_radial", d.k_radial)?,
        k_axial: o.f64_or("k_axial", d.k_axial)?,
        element_length: o.f64_or("element_length", d.element_length)?,
        drive_inertia: non_negative("drive_inertia", "kg·m²")?,
        load_inertia: non_negative("load_inertia", "kg·m²")?,
        coupling,
        coupling_damping: non_negative("coupling_damping", "N·m·s/rad")?,
        shaft_modulus,
    })
}

/// Register the example constructors.
pub fn register(engine: &mut Engine) {
    def(engine, "paper_pair", &["backlash: number", "mesh"],
        "The paper's pair (Table 2): 28-tooth right-hand pinion and 53-tooth left-hand wheel, m_n 3.175 mm, α_n 20°, β 20°, b 26 mm, ISO 53 rack A, 20 mm bores, with `backlash` (m, transverse).",
        |backlash: Dynamic| -> RResult<Pair> {
            examples::paper_pair(num(&backlash, "paper_pair: backlash")?).map_err(engine_err)
        });
    def(engine, "paper_pair", &["backlash: number", "opts: map", "mesh"],
        "The paper's pair with `backlash` (m) and #{ hub_radius (m, both gear bodies' hub, from which the body twists in series with the mesh; default the 10 mm shaft radius, allowed from the 10 mm bore radius to the root radius) }.",
        |backlash: Dynamic, m: Map| -> RResult<Pair> {
            let o = Opts::new("paper_pair", &m, &["hub_radius"])?;
            examples::paper_pair_with_hub(num(&backlash, "paper_pair: backlash")?, o.f64("hub_radius")?).map_err(engine_err)
        });
    def(engine, "paper_gearbox", &["pair: mesh", "torque: number", "opts: map", "gearbox"],
        "The paper's two-shaft gearbox around `pair` with input `torque` (N·m): #{ span (m, default 120 mm), gear_at (m, 40 mm), k_radial (N/m, 5e8), k_axial (N/m, 1e8), element_length (m, 5 mm), drive_inertia (kg·m², at the input's start, default 0), load_inertia (kg·m², at the output's end, default 0), coupling (N·m/rad, the load's torsional coupling to ground; default a rigid brake), coupling_damping (N·m·s/rad, 0), shaft_modulus (Pa, 2e11) }; shafts input/output, bearings \"input A\"…\"output B\", drive and load as load inertias (θz), brake at the output's end.",
        |pair: Pair, torque: Dynamic, m: Map| -> RResult<Gearbox> {
            let o = paper_options(&torque, &m)?;
            examples::paper_gearbox(&pair, &o).map(Gearbox).map_err(engine_err)
        });
}
