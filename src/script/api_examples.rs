//! The engine's examples in scripts: `paper_pair(backlash)` and `paper_gearbox(pair, torque,
//! #{ … })`, the paper's pair and two-shaft gearbox of `crate::examples` (wrapped by `std/paper`).

use super::api_box::Gearbox;
use super::args::{engine_err, num, Opts, RResult};
use super::def;
use crate::examples::{self, PaperOptions};
use crate::geometry::Pair;
use rhai::{Dynamic, Engine, Map};

fn paper_options(torque: &Dynamic, map: &Map) -> RResult<PaperOptions> {
    let o = Opts::new(
        "paper_gearbox",
        map,
        &["span", "gear_at", "k_radial", "k_axial", "element_length"],
    )?;
    let d = PaperOptions::default();
    Ok(PaperOptions {
        torque: num(torque, "paper_gearbox: torque")?,
        span: o.f64_or("span", d.span)?,
        gear_at: o.f64_or("gear_at", d.gear_at)?,
        k_radial: o.f64_or("k_radial", d.k_radial)?,
        k_axial: o.f64_or("k_axial", d.k_axial)?,
        element_length: o.f64_or("element_length", d.element_length)?,
    })
}

/// Register the example constructors.
pub fn register(engine: &mut Engine) {
    def(engine, "paper_pair", &["backlash: number", "mesh"],
        "The paper's pair (Table 2): 28-tooth right-hand pinion and 53-tooth left-hand wheel, m_n 3.175 mm, α_n 20°, β 20°, b 26 mm, ISO 53 rack A, 20 mm bores, with `backlash` (m, transverse).",
        |backlash: Dynamic| -> RResult<Pair> {
            examples::paper_pair(num(&backlash, "paper_pair: backlash")?).map_err(engine_err)
        });
    def(engine, "paper_gearbox", &["pair: mesh", "torque: number", "opts: map", "gearbox"],
        "The paper's two-shaft gearbox around `pair` with input `torque` (N·m): #{ span (m, default 120 mm), gear_at (m, 40 mm), k_radial (N/m, 5e8), k_axial (N/m, 1e8), element_length (m, 5 mm) }; shafts input/output, bearings \"input A\"…\"output B\", brake at the output's end.",
        |pair: Pair, torque: Dynamic, m: Map| -> RResult<Gearbox> {
            let o = paper_options(&torque, &m)?;
            examples::paper_gearbox(&pair, &o).map(Gearbox).map_err(engine_err)
        });
}
