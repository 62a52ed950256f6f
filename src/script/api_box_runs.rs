//! Analyses of a `gearbox` that lead to other script types: the STE with flexible shafts
//! (`box.ste(pair, #{ shafts: "flexible" })`), the 1D model of its first mesh
//! (`box.simulate_1d(sweep, #{ … })`) and its Campbell diagram (`box.campbell(#{ … })`). The
//! engine does the work (`crate::model::Gearbox`, `crate::solve::campbell`); this file converts
//! options.

use super::api_box::Gearbox;
use super::args::{count, engine_err, fail, qnum, Opts, RResult};
use super::quantity_ops::qv;
use super::{def, Ctx};
use crate::geometry::Pair;
use crate::series::fmt_num;
use crate::solve::modal::{self, ModalParams};
use rhai::{Dynamic, Engine, Map, NativeCallContext};
use std::sync::Arc;

/// Options of `box.campbell(#{ … })`: speeds in rpm, f_max in Hz, torque.
pub const CAMPBELL_OPTIONS: &[&str] = &[
    "speeds [rpm]",
    "modes",
    "points",
    "mesh_harmonics",
    "shaft_harmonics",
    "gyroscopic",
    "f_max [Hz]",
    "title",
    "width",
    "height",
    "law",
    "stiffness",
    "torque [Nm]",
];

/// Register `ste`, `simulate_1d` and `campbell` on a gearbox.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    register_box_ste(engine, ctx);
    register_box_ste_table(engine);
    register_box_oned(engine, ctx);
    register_box_campbell(engine);
}

/// `box.ste(pair, #{ shafts, torque, … })`: the STE of a connected pair, rigid or flexible shafts.
fn register_box_ste(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "ste", &["box: &mut gearbox", "pair: mesh", "opts: map", "ste"],
        "The STE of a connected pair with #{ shafts: \"rigid\" | \"flexible\" (misalignment from the static deflection at this torque), torque (pinion torque, e.g. 100*Nm), … pair.ste options }.",
        move |nc: NativeCallContext, b: &mut Gearbox, p: Pair, m: Map| -> RResult<super::api_ste::Ste> {
            let mut m = m;
            let shafts = m.remove("shafts").map(|v| v.to_string()).unwrap_or_else(|| "flexible".into());
            let torque = match m.get("torque") {
                Some(t) => qnum(t, "ste: torque", "Nm")?,
                None => return fail("ste: option `torque` (pinion torque, e.g. 100*Nm) is required"),
            };
            if shafts == "flexible" {
                let sys = b.system()?;
                let mesh = b.mesh_of(&p).map_err(engine_err)?;
                let f = b.flexible_misalignment(&sys, mesh, torque).map_err(engine_err)?;
                m.insert("misalignment".into(), qv(f, "m"));
                if !m.contains_key("label") {
                    m.insert("label".into(), Dynamic::from(format!("flexible shafts, misalignment {} µm", fmt_num(f / 1e-6))));
                }
            } else if shafts != "rigid" {
                return fail(format!("ste: shafts \"{shafts}\" is unknown; use \"rigid\" or \"flexible\""));
            } else if !m.contains_key("label") {
                m.insert("label".into(), Dynamic::from("rigid shafts"));
            }
            super::api_ste::compute(&nc, &c, &p, &m)
        });
}

/// `box.ste_table(pair, #{ torques, shafts, … })`: an STE table of a connected pair whose rows
/// each take the misalignment of their own torque (flexible shafts), for the FDF law.
fn register_box_ste_table(engine: &mut Engine) {
    def(engine, "ste_table", &["box: &mut gearbox", "pair: mesh", "opts: map", "ste_table"],
        "STE and stiffness tables of a connected pair over #{ torques: [torques, ascending, > 0, e.g. [25*Nm, 50*Nm, 100*Nm]], shafts: \"flexible\" (default) | \"rigid\", torque (a torque, e.g. 100*Nm: with flexible shafts every row takes the misalignment at this operating torque; without it each row takes its own, which makes the STE proportional to the load), … pair.ste options }: the force–deflection law of the mounted pair (law: \"fdf\").",
        move |b: &mut Gearbox, p: Pair, m: Map| -> RResult<super::api_ste::SteTab> {
            let mut m = m;
            let shafts = match m.remove("shafts").map(|v| v.to_string()).as_deref() {
                None | Some("flexible") => crate::model::ShaftModel::Flexible,
                Some("rigid") => crate::model::ShaftModel::Rigid,
                Some(s) => return fail(format!("ste_table: shafts \"{s}\" is unknown; use \"rigid\" or \"flexible\"")),
            };
            let hold = m.remove("torque").map(|t| qnum(&t, "ste_table: torque", "Nm")).transpose()?;
            let (opts, _, torques) = super::api_ste::ste_options(&m)?;
            let Some(torques) = torques else {
                return fail("ste_table: option `torques` (array of torques, ascending, > 0, e.g. [25*Nm, 50*Nm, 100*Nm]) is required");
            };
            let mesh = b.mesh_of(&p).map_err(engine_err)?;
            let (table, f) = b.ste_table(mesh, shafts, &torques, &opts, hold).map_err(engine_err)?;
            let origin = match shafts {
                crate::model::ShaftModel::Flexible if hold.is_some() => format!(
                    "LTCA of `{}/{}` with flexible shafts, misalignment {} µm (at {} N·m) on every row",
                    p.pinion.spec.name, p.wheel.spec.name, fmt_num(f[0] / 1e-6), fmt_num(hold.unwrap_or(0.0))),
                crate::model::ShaftModel::Flexible => format!(
                    "LTCA of `{}/{}` with flexible shafts, misalignment {}–{} µm",
                    p.pinion.spec.name, p.wheel.spec.name,
                    fmt_num(f[0] / 1e-6), fmt_num(f[f.len() - 1] / 1e-6)),
                crate::model::ShaftModel::Rigid => format!("LTCA of `{}/{}` with rigid shafts", p.pinion.spec.name, p.wheel.spec.name),
            };
            Ok(super::api_ste::SteTab { table: Arc::new(table), origin })
        });
}

/// `box.simulate_1d(sweep, #{ … })`: the 1D model of the gearbox's first mesh.
fn register_box_oned(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "simulate_1d", &["box: &mut gearbox", "sweep: sweep", "opts: map", "oned_results"],
        "The paper's 1D model of the gearbox's first mesh, with the mounted gears' polar inertias: #{ stiffness (required), steps_per_mesh, … oned options }.",
        move |nc: NativeCallContext, b: &mut Gearbox, sweep: crate::sweep::SpeedProfile, m: Map| -> RResult<super::api_oned::OnedRun> {
            let Some(first) = b.connections.first() else {
                return fail("simulate_1d: the gearbox has no mesh; connect a pair first");
            };
            let mut model_opts = m.clone();
            let mut run_opts = Map::new();
            for k in ["steps_per_mesh", "record", "every"] {
                if let Some(v) = model_opts.remove(k) {
                    run_opts.insert(k.into(), v);
                }
            }
            let (i1, i2) = b.mesh_inertias(first.mesh);
            if let (false, Some(i1)) = (model_opts.contains_key("inertia1"), i1) {
                model_opts.insert("inertia1".into(), qv(i1, "kg*m**2"));
            }
            if let (false, Some(i2)) = (model_opts.contains_key("inertia2"), i2) {
                model_opts.insert("inertia2".into(), qv(i2, "kg*m**2"));
            }
            if !model_opts.contains_key("torque") {
                let t = b.input_torque();
                if t != 0.0 {
                    model_opts.insert("torque".into(), qv(t, "N*m"));
                }
            }
            let model = super::api_oned::model_of(&first.pair, &model_opts)?;
            super::api_oned::run(&c, &nc, &model, &sweep, &run_opts)
        });
}

/// `box.campbell(#{ … })`: the Campbell diagram against the input-shaft speed.
fn register_box_campbell(engine: &mut Engine) {
    def(engine, "campbell", &["box: &mut gearbox", "opts: map", "campbell"],
        "Campbell diagram of the gearbox against the input-shaft speed: #{ speeds: [from, to] (rotation speeds, e.g. [0*rpm, 6000*rpm]), modes (default 10), points (default 60), mesh_harmonics (default 2), shaft_harmonics (default 1), gyroscopic (default false), f_max (a frequency, e.g. 5000*Hz), title, law: \"connect\" (default) | \"tangent\" with stiffness (STE or STE table per mesh) and torque (input torque, e.g. 100*Nm) as box.modes(n, opts) }; mesh-order and shaft-order lines, crossings marked; the default title names the mesh stiffness used.",
        |b: &mut Gearbox, m: Map| -> RResult<super::api_report::Campbell> {
            let o = Opts::new("campbell", &m, CAMPBELL_OPTIONS)?;
            let Some(sp) = o.floats("speeds")? else {
                return fail("campbell: option `speeds: [from, to]` (input-shaft speeds, e.g. [0*rpm, 6000*rpm]) is required");
            };
            let (Some(&w0), Some(&w1)) = (sp.first(), sp.last()) else {
                return fail("campbell: `speeds` must be [from, to], e.g. [0*rpm, 6000*rpm]");
            };
            let sys = b.system()?;
            let (sys, note) = super::api_dyn_opts::modal_stiffness(b, sys, &o, "campbell")?;
            let n = o.get("modes").map(|v| count(v, "campbell: modes", 1)).transpose()?.unwrap_or(10);
            let modal = modal::modes(&sys, &ModalParams::lowest(n)).map_err(|e| b.located(&e.to_string()))?;
            let reference = b.input_shaft(&sys);
            let params = crate::solve::campbell::CampbellParams {
                reference_shaft: reference,
                speed_min: w0,
                speed_max: w1,
                points: o.get("points").map(|v| count(v, "campbell: points", 2)).transpose()?.unwrap_or(60),
                mesh_harmonics: o.get("mesh_harmonics").map(|v| count(v, "campbell: mesh_harmonics", 0)).transpose()?.unwrap_or(2),
                shaft_harmonics: o.get("shaft_harmonics").map(|v| count(v, "campbell: shaft_harmonics", 0)).transpose()?.unwrap_or(1),
                gyroscopic: o.bool("gyroscopic")?.unwrap_or(false),
            };
            let c = crate::solve::campbell::campbell(&sys, &modal, &params).map_err(|e| b.located(&e.to_string()))?;
            // One rendering and crossing path for every Campbell diagram: hand the data to `campbell(#{…})`.
            let labels = c.legend_labels(&modal, fmt_num);
            let mut map = Map::new();
            let arr = |v: &[f64], unit: &str| -> Dynamic { Dynamic::from_array(v.iter().map(|x| qv(*x, unit)).collect()) };
            map.insert("speeds".into(), arr(&c.speeds, "rad/s"));
            map.insert("frequencies".into(), Dynamic::from_array(c.frequencies.iter().map(|f| arr(f, "Hz")).collect()));
            map.insert("labels".into(), Dynamic::from_array(labels.into_iter().map(Dynamic::from).collect()));
            map.insert("orders".into(), arr(&c.distinct_orders(), ""));
            for k in ["f_max", "title", "width", "height"] {
                if let Some(v) = o.get(k) {
                    map.insert(k.into(), v.clone());
                }
            }
            if !map.contains_key("title") {
                map.insert("title".into(), Dynamic::from(format!("Campbell diagram against `{}` speed ({note})", sys.shafts[reference].name)));
            }
            super::api_report::campbell(&map)
        });
}
