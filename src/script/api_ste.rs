//! STE and mesh stiffness bindings: `pair.ste(#{ … })` (the `ste` object, its plots and CSV)
//! and `pair.iso6336()`; the `ste_table` bindings are in `api_ste_table.rs`.

use super::api_series::Row;
use super::args::{count, engine_err, fail, type_of, Opts, RResult};
use super::quantity_ops::{qv, qv_in};
use super::{def, getter, qgetters, warn_call, Ctx, QRow};
use crate::geometry::Pair;
use crate::series::{fmt_num, Series};
use crate::stiffness::{
    self, Convention, FlankModification, Iso6336Options, Modifications, ReliefShape, ReliefStart,
    SteOptions, SteResult, TipRelief,
};
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext, INT};
use std::sync::Arc;

/// The script's STE object: one LTCA result and what it was computed for.
#[derive(Clone)]
pub struct Ste {
    /// The result.
    pub result: Arc<SteResult>,
    /// Legend label, e.g. "100 N·m, misalignment 20 µm", or the user's.
    pub label: String,
    /// What was computed, e.g. "100 N·m, misalignment 20 µm".
    pub case: String,
    /// Pair name "pinion/wheel".
    pub pair: String,
    /// Common face width (m).
    pub face_width: f64,
    /// ISO 6336 c_γα for the cross-check (N/(mm·µm)).
    pub iso_c_gamma: f64,
}

pub use super::api_ste_table::SteTab;

pub const STE_OPTIONS: &[&str] = &[
    "torque [Nm]",
    "positions",
    "slices",
    "misalignment [um]",
    "convention",
    "tip_relief",
    "crowning [um]",
    "helix_slope [um]",
    "pinion",
    "wheel",
    "label",
    "torques [Nm]",
];

fn relief(v: &Dynamic, what: &str) -> RResult<TipRelief> {
    let Some(m) = v.read_lock::<Map>() else {
        return fail(format!("{what}: `tip_relief` must be a map #{{ amount, start_diameter | start_roll_angle, shape }}, got {}", type_of(v)));
    };
    let o = Opts::new(what, &m, TIP_RELIEF_OPTIONS)?;
    let start = match (o.f64("start_diameter")?, o.f64("start_roll_angle")?) {
        (Some(d), None) => ReliefStart::Diameter(d),
        (None, Some(a)) => ReliefStart::RollAngle(a),
        _ => return fail(format!("{what}: tip_relief needs exactly one of `start_diameter` (a length, e.g. 58*mm) or `start_roll_angle` (an angle, e.g. 20*deg)")),
    };
    let shape = match o.str("shape")?.as_deref() {
        None | Some("linear") => ReliefShape::Linear,
        Some("parabolic") => ReliefShape::Parabolic,
        Some(s) => {
            return fail(format!(
                "{what}: tip_relief shape \"{s}\" is unknown; use \"linear\" or \"parabolic\""
            ))
        }
    };
    Ok(TipRelief {
        amount: o.req_f64("amount")?,
        start,
        shape,
    })
}

fn flank(o: &Opts, what: &str, base: FlankModification) -> RResult<FlankModification> {
    let mut f = base;
    if let Some(r) = o.get("tip_relief") {
        f.tip_relief = Some(relief(r, what)?);
    }
    if let Some(c) = o.f64("crowning")? {
        f.crowning = c;
    }
    if let Some(h) = o.f64("helix_slope")? {
        f.helix_slope = h;
    }
    Ok(f)
}

/// The LTCA options of `ste` / `ste_table`, the label and the `torques` of a table.
pub(super) fn ste_options(map: &Map) -> RResult<(SteOptions, Option<String>, Option<Vec<f64>>)> {
    let o = Opts::new("ste", map, STE_OPTIONS)?;
    let mut opts = SteOptions {
        torque: o.f64_or("torque", 0.0)?,
        ..SteOptions::default()
    };
    if let Some(p) = o.get("positions") {
        opts.positions = count(p, "ste: positions", 4)?;
    }
    if let Some(n) = o.get("slices") {
        opts.slices = Some(count(n, "ste: slices", 1)?);
    }
    opts.misalignment = o.f64_or("misalignment", 0.0)?;
    opts.convention = match o.str("convention")?.as_deref() {
        None | Some("exact") => Convention::Exact,
        Some("ross") => Convention::Ross,
        Some(s) => {
            return fail(format!(
                "ste: convention \"{s}\" is unknown; use \"exact\" or \"ross\""
            ))
        }
    };
    // Options at the top level apply to both gears; `pinion: #{…}` / `wheel: #{…}` per gear.
    let both = flank(&o, "ste", FlankModification::default())?;
    let mut mods = Modifications {
        pinion: both,
        wheel: both,
    };
    for (key, slot) in [("pinion", &mut mods.pinion), ("wheel", &mut mods.wheel)] {
        if let Some(v) = o.get(key) {
            let Some(m) = v.read_lock::<Map>() else {
                return fail(format!(
                    "ste: option `{key}` must be a map #{{ tip_relief, crowning, helix_slope }}"
                ));
            };
            let what = format!("ste: {key}");
            let g = Opts::new(&what, &m, FLANK_OPTIONS)?;
            *slot = flank(&g, &what, *slot)?;
        }
    }
    opts.modifications = mods;
    let torques = o.floats("torques")?;
    Ok((opts, o.str("label")?, torques))
}

fn describe(opts: &SteOptions) -> String {
    let mut s = format!("{} N·m", fmt_num(opts.torque));
    if opts.misalignment != 0.0 {
        s.push_str(&format!(
            ", misalignment {} µm",
            fmt_num(opts.misalignment / 1e-6)
        ));
    }
    let m = &opts.modifications;
    if m.pinion.tip_relief.is_some() || m.wheel.tip_relief.is_some() {
        let amt = m
            .pinion
            .tip_relief
            .or(m.wheel.tip_relief)
            .map_or(0.0, |r| r.amount);
        s.push_str(&format!(", tip relief {} µm", fmt_num(amt / 1e-6)));
    }
    if m.pinion.crowning > 0.0 || m.wheel.crowning > 0.0 {
        s.push_str(&format!(
            ", crowning {} µm",
            fmt_num(m.pinion.crowning.max(m.wheel.crowning) / 1e-6)
        ));
    }
    s
}

/// Run the LTCA of `p` with script options `map` (warnings at the calling line).
pub fn compute(nc: &NativeCallContext, ctx: &Ctx, p: &Pair, map: &Map) -> RResult<Ste> {
    let (opts, label, _) = ste_options(map)?;
    if !map.contains_key("torque") {
        return fail("ste: option `torque` (N·m, > 0) is required");
    }
    let result = stiffness::ste(p, &opts).map_err(engine_err)?;
    for w in &result.warnings {
        warn_call(ctx, nc, w);
    }
    let iso = stiffness::iso6336(
        p,
        &Iso6336Options {
            torque: Some(opts.torque),
            ..Default::default()
        },
    );
    Ok(Ste {
        result: Arc::new(result),
        label: label.unwrap_or_else(|| describe(&opts)),
        case: describe(&opts),
        pair: format!("{}/{}", p.pinion.spec.name, p.wheel.spec.name),
        face_width: p.face_width,
        iso_c_gamma: iso.c_gamma_alpha,
    })
}

impl Ste {
    /// STE over mesh phase (m).
    pub fn curve(&self) -> Series {
        let r = &self.result;
        Series::new(
            "STE",
            "m",
            "mesh phase",
            "cycles",
            r.phase.clone(),
            r.ste.clone(),
        )
        .expect("equal lengths")
    }
    /// STE over one closed mesh period (φ = 0…1, the first sample repeated at φ = 1) in µm,
    /// named by its label, for plots.
    pub fn curve_um(&self) -> Series {
        closed(&self.label, "µm", &self.result.phase, &self.result.ste, 1e6)
    }
    /// Tangent mesh stiffness Σk_j of loaded slices over mesh phase (N/m).
    pub fn k_tangent(&self) -> Series {
        let r = &self.result;
        Series::new(
            "tangent mesh stiffness",
            "N/m",
            "mesh phase",
            "cycles",
            r.phase.clone(),
            r.k_tangent.clone(),
        )
        .expect("equal lengths")
    }
    /// Secant TVMS over mesh phase (N/m).
    pub fn k(&self) -> Series {
        let r = &self.result;
        Series::new(
            "mesh stiffness",
            "N/m",
            "mesh phase",
            "cycles",
            r.phase.clone(),
            r.k.clone(),
        )
        .expect("equal lengths")
    }
}

/// Summary shown by `print(ste)`, with the ISO 6336 cross-check.
pub fn ste_summary(s: &Ste) -> String {
    let r = &s.result;
    let per_width = r.k_mean() / 1e6 / (s.face_width / 1e-3);
    format!(
        "STE of `{}` ({}) at {} ({} positions × {} slices): mean {} µm, peak to peak {} µm\n  mesh stiffness k = T/(STE·r_b1): mean {} N/m = {} N/(mm·µm) per face width; ISO 6336 c_γα = {} N/(mm·µm) (ISO/PE = {})",
        s.pair, s.label, s.case, r.phase.len(), r.slices, fmt_num(r.mean() / 1e-6), fmt_num(r.ptp() / 1e-6),
        fmt_num(r.k_mean()), fmt_num(per_width), fmt_num(s.iso_c_gamma), fmt_num(s.iso_c_gamma / per_width),
    ) + hub_line(s).as_str()
}

/// The hub-twist line of the summary: the bodies' share of the STE and the pairs alone, when
/// the gears have a hub (THEORY §A.10).
fn hub_line(s: &Ste) -> String {
    let r = &s.result;
    let [c1, c2] = r.hub_compliance;
    if c1 + c2 == 0.0 {
        return String::new();
    }
    let iso = s.iso_c_gamma * 1e6 * (s.face_width / 1e-3);
    format!(
        "\n  hub twist of the gear bodies in series: pinion {} µm, wheel {} µm of the STE; the tooth pairs alone: mean {} N/m (ISO/pairs = {})",
        fmt_num(c1 * r.force / 1e-6), fmt_num(c2 * r.force / 1e-6), fmt_num(r.k_mean_pairs()), fmt_num(iso / r.k_mean_pairs()),
    )
}

/// A series to plot from an STE object (its curve in µm), if `v` is one.
pub fn plot_series(v: &Dynamic) -> Option<Series> {
    v.read_lock::<Ste>().map(|s| s.curve_um())
}

/// True when `v` is an STE object.
pub fn is_ste(v: &Dynamic) -> bool {
    v.is::<Ste>()
}

/// Register the STE, table and ISO 6336 functions.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Ste>("ste");
    super::api_ste_table::register_type(engine);
    register_ste(engine, ctx);
    super::api_ste_table::register_tables(engine, ctx);
    register_iso(engine);
    register_ste_getters(engine);
    register_ste_results(engine);
    register_ste_plots(engine, ctx);
    engine.register_fn("to_string", |s: &mut Ste| ste_summary(s));
    engine.register_fn("to_debug", |s: &mut Ste| ste_summary(s));
}

/// `pair.ste(#{ … })`.
fn register_ste(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "ste", &["pair: &mut mesh", "opts: map", "ste"],
        "Loaded tooth contact: STE and mesh stiffness over one mesh period. #{ torque (a torque, e.g. 100*Nm; required), positions (default 64), slices (default 50 helical, 1 spur), misalignment (a length, normal separation across the face, e.g. 20*um), tip_relief: #{ amount (length), start_diameter (length) | start_roll_angle (angle), shape \"linear\"|\"parabolic\" }, crowning (length), helix_slope (length) — both gears, or per gear in pinion: #{…} / wheel: #{…}; convention \"exact\"|\"ross\", label }.",
        move |nc: NativeCallContext, p: &mut Pair, map: Map| compute(&nc, &c, p, &map));
}

/// `pair.iso6336()` and `pair.iso6336(#{ … })`.
fn register_iso(engine: &mut Engine) {
    def(engine, "iso6336", &["pair: &mut mesh", "map"],
        "ISO 6336-1 method B stiffness: #{ c_prime_th, c_prime, c_gamma_alpha, c_gamma_beta (stiffness per face width; `/ N_per_mm_um` gives ISO's N/(mm·µm)), c_m, c_r, c_b (plain), q_prime (flexibility, `/ mm_um_per_N`), mesh_stiffness, single_stiffness (N/m), n_e1 (resonance speed), reduced_mass (per face width, kg/m), warnings } for a load ≥ 100 N/mm.",
        |p: &mut Pair| iso_map(p, &Iso6336Options::default()));
    def(engine, "iso6336", &["pair: &mut mesh", "opts: map", "map"],
        "ISO 6336-1 method B stiffness with #{ torque (a torque), application_factor, web_ratio (b_s/b), rim_thickness (a length) }.",
        |p: &mut Pair, m: Map| -> RResult<Map> {
            let o = Opts::new("iso6336", &m, ISO6336_OPTIONS)?;
            let opts = Iso6336Options {
                torque: o.f64("torque")?,
                application_factor: o.f64_or("application_factor", 1.0)?,
                web_ratio: o.f64("web_ratio")?,
                rim_thickness: o.f64_or("rim_thickness", 0.0)?,
            };
            iso_map(p, &opts)
        });
}

/// The `ste` object's properties.
fn register_ste_getters(engine: &mut Engine) {
    #[rustfmt::skip]
    let numbers: [QRow<Ste>; 6] = [
        ("mean", "m", "Mean STE over the mesh period (m).", |s| s.result.mean()),
        ("k_mean_pairs", "N/m", "Mean secant stiffness of the tooth pairs alone, without the hub twist of the gear bodies (N/m, THEORY §A.10).", |s| s.result.k_mean_pairs()),
        ("ptp", "m", "Peak-to-peak STE (m).", |s| s.result.ptp()),
        ("k_mean", "N/m", "Mean secant mesh stiffness T/(STE·r_b1) (N/m, transverse line of action).", |s| s.result.k_mean()),
        ("torque", "N*m", "Pinion torque (N·m).", |s| s.result.torque),
        ("force", "N", "Transverse base-tangent force F = T/r_b1 (N).", |s| s.result.force),
    ];
    qgetters(engine, "ste", &numbers);
    #[rustfmt::skip]
    let curves: [Row<Ste, Series>; 3] = [
        ("k", "Secant mesh stiffness over mesh phase (N/m).", |s| s.k()),
        ("k_tangent", "Tangent mesh stiffness Σk_j of loaded slices over mesh phase (N/m).", |s| s.k_tangent()),
        ("curve", "STE over mesh phase (m).", |s| s.curve()),
    ];
    for (name, doc, f) in curves {
        getter(engine, "ste", name, "series", doc, f);
    }
    getter(
        engine,
        "ste",
        "label",
        "string",
        "Legend label of this STE.",
        |s: &mut Ste| s.label.clone(),
    );
    getter(
        engine,
        "ste",
        "components",
        "map",
        "The STE split by compliance over mesh phase (m each, summing to the STE): #{ hertz, bending_pinion, shear_pinion, axial_pinion, foundation_pinion, hub_pinion, bending_wheel, shear_wheel, axial_wheel, foundation_wheel, hub_wheel, gaps } (THEORY §A.10); divide by `force` for the compliance (m/N).",
        |s: &mut Ste| -> Map {
            let r = &s.result;
            stiffness::STE_PARTS
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let y = Series::new(name, "m", "mesh phase", "", r.phase.clone(), r.part(i))
                        .expect("equal lengths");
                    ((*name).into(), Dynamic::from(y))
                })
                .collect()
        },
    );
}

/// The STE shares of `s` that are not zero, in µm over a closed period, for the components plot.
fn component_curves(s: &Ste) -> Vec<Series> {
    let r = &s.result;
    let mut out = vec![closed("STE (total)", "µm", &r.phase, &r.ste, 1e6)];
    for (i, name) in stiffness::STE_PARTS.iter().enumerate() {
        let y = r.part(i);
        if y.iter().any(|v| v.abs() > 1e-6 * r.mean().abs()) {
            out.push(closed(&name.replace('_', " "), "µm", &r.phase, &y, 1e6));
        }
    }
    out
}

/// `ste.harmonics(n)` and `ste.face_load(i)`.
fn register_ste_results(engine: &mut Engine) {
    def(
        engine,
        "harmonics",
        &["s: &mut ste", "n: int", "array"],
        "STE harmonics 1..n of the mesh frequency as [#{ order, amplitude (a length), phase (an angle) }].",
        |s: &mut Ste, n: INT| -> RResult<Array> {
            if !(1..=1000).contains(&n) {
                return fail(format!("harmonics: n = {n} must lie in 1..=1000"));
            }
            Ok(s.result
                .harmonics(n as usize)
                .into_iter()
                .enumerate()
                .map(|(h, (a, p))| {
                    let mut m = Map::new();
                    m.insert("order".into(), Dynamic::from_int(h as INT + 1));
                    m.insert("amplitude".into(), qv(a, "m"));
                    m.insert("phase".into(), qv(p, "rad"));
                    Dynamic::from_map(m)
                })
                .collect())
        },
    );
    def(engine, "face_load", &["s: &mut ste", "position: int", "series"],
        "Load per slice across the face at mesh position `position` (0-based), summed over tooth pairs (N over z in m from the low-z face end).",
        |s: &mut Ste, i: INT| -> RResult<Series> {
            let r = &s.result;
            if i < 0 || i as usize >= r.phase.len() {
                return fail(format!("face_load: position {i} is outside 0..={}", r.phase.len() - 1));
            }
            Series::new(&format!("load at φ = {}", fmt_num(r.phase[i as usize])), "N", "face position z", "m", r.slice_positions(), r.face_load(i as usize))
                .map_err(engine_err)
        });
}

/// `ste.plot()`, `ste.plot(what)` and `ste.to_csv(path)`.
fn register_ste_plots(engine: &mut Engine, ctx: &Ctx) {
    def(
        engine,
        "plot",
        &["s: &mut ste", "plot"],
        "Plot the STE (µm) over one mesh period.",
        |s: &mut Ste| {
            let mut p = plot_of(
                &[s.curve_um()],
                &format!("STE of {} at {}", s.pair, s.label),
            );
            p.y_label = "STE (µm)".into();
            super::api_plot::Plot(p)
        },
    );
    def(engine, "plot", &["s: &mut ste", "what: string", "plot"],
        "Plot \"ste\" (µm), \"k\" (N/m), \"face_load\" (N across the face at 4 positions) or \"components\" (the STE split by compliance, µm: Hertz, bending, shear, axial, foundation and hub twist of each gear, gaps) of this STE.",
        |s: &mut Ste, what: &str| -> RResult<super::api_plot::Plot> {
            let curves = match what {
                "ste" => vec![s.curve_um()],
                "k" => vec![closed("mesh stiffness", "N/m", &s.result.phase, &s.result.k, 1.0)],
                "components" => component_curves(s),
                "face_load" => {
                    let r = &s.result;
                    let n = r.phase.len();
                    (0..4).map(|q| {
                        let i = q * n / 4;
                        let z = r.slice_positions().iter().map(|z| z / 1e-3).collect();
                        Series::new(&format!("φ = {}", fmt_num(r.phase[i])), "N", "face position z", "mm", z, r.face_load(i)).expect("equal lengths")
                    }).collect()
                }
                other => return fail(format!("plot: \"{other}\" is unknown; use \"ste\", \"k\", \"face_load\" or \"components\"")),
            };
            let title = match what { "k" => "mesh stiffness", "face_load" => "load across the face", "components" => "STE by compliance", _ => "STE" };
            Ok(super::api_plot::Plot(plot_of(&curves, &format!("{title} of {} at {}", s.pair, s.label))))
        });
    let c = Arc::clone(ctx);
    def(engine, "to_csv", &["s: &mut ste", "path: string", "string"],
        "Write phase, torque, ste_m, k as CSV (re-importable with ste_table(path, …)); returns the path written.",
        move |s: &mut Ste, path: &str| -> RResult<String> {
            let t = s.result.to_table().map_err(engine_err)?;
            super::api_plot::save_bytes(&c, path, t.to_csv().as_bytes())
        });
}

/// A periodic curve over mesh phase drawn over a closed period, scaled by `scale`.
fn closed(name: &str, unit: &str, phase: &[f64], y: &[f64], scale: f64) -> Series {
    let mut x = phase.to_vec();
    let mut v: Vec<f64> = y.iter().map(|y| y * scale).collect();
    if let (Some(&v0), Some(&p0)) = (v.first(), x.first()) {
        x.push(p0 + 1.0);
        v.push(v0);
    }
    Series::new(name, unit, "mesh phase", "cycles", x, v).expect("equal lengths")
}

fn plot_of(curves: &[Series], title: &str) -> crate::plot::LinePlot {
    let mut p = crate::plot::LinePlot::from_series(curves);
    p.title = title.to_string();
    p
}

fn iso_map(p: &Pair, opts: &Iso6336Options) -> RResult<Map> {
    let iso = stiffness::iso6336(p, opts);
    let mut m = Map::new();
    let mut put = |k: &str, v: f64, unit: &str| {
        m.insert(k.into(), qv_in(v, unit));
    };
    put("q_prime", iso.q_prime, "mm_um_per_N");
    put("c_prime_th", iso.c_prime_th, "N_per_mm_um");
    put("c_prime", iso.c_prime, "N_per_mm_um");
    put("c_gamma_alpha", iso.c_gamma_alpha, "N_per_mm_um");
    put("c_gamma_beta", iso.c_gamma_beta, "N_per_mm_um");
    put("c_m", iso.c_m, "");
    put("c_r", iso.c_r, "");
    put("c_b", iso.c_b, "");
    put("mesh_stiffness", iso.mesh_stiffness(), "N/m");
    put("single_stiffness", iso.single_stiffness(), "N/m");
    put("n_e1", iso.resonance_speed, "rpm");
    put("reduced_mass", iso.reduced_mass, "kg/mm");
    m.insert(
        "warnings".into(),
        Dynamic::from_array(iso.warnings.into_iter().map(Dynamic::from).collect()),
    );
    Ok(m)
}

/// Options of `tip_relief_options` (units in brackets, DESIGN.md §2).
pub const TIP_RELIEF_OPTIONS: &[&str] = &[
    "amount [um]",
    "start_diameter [mm]",
    "start_roll_angle [deg]",
    "shape",
];

/// Options of `flank_options` (units in brackets, DESIGN.md §2).
pub const FLANK_OPTIONS: &[&str] = &["tip_relief", "crowning [um]", "helix_slope [um]"];

/// Options of `iso6336` (units in brackets, DESIGN.md §2).
pub const ISO6336_OPTIONS: &[&str] = &[
    "torque [Nm]",
    "application_factor",
    "web_ratio",
    "rim_thickness [mm]",
];
