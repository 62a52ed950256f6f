//! The 1D gear-pair model (`oned(pair, #{ … })`), its run-ups (`.simulate(sweep, #{ … })`)
//! and steady-state speed points (`steady(model, speeds, #{ … })`).

use super::api_ste::{Ste, SteTab};
use super::api_sweep::torque_of;
use super::args::{count, engine_err, fail, num, qfloats, qnum, type_of, Opts, RResult};
use super::{def, qgetters, run_control, warn_call, Ctx, QRow};
use crate::geometry::Pair;
use crate::quantity::Quantity;
use crate::series::fmt_num;
use crate::solve::friction::{ToothFriction, DEFAULT_BAND};
use crate::solve::oned::{
    self, Damping, Excitation, MeshLaw, MeshStiffness, OnedModel, OnedParams, OnedResults, Record,
    SteadyResults,
};
use crate::stiffness::ForceDeflection;
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::table::PhaseTable;
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext};
use std::sync::Arc;

/// A 1D run with its time axis shared by every series.
#[derive(Clone)]
pub struct OnedRun {
    /// The results.
    pub results: Arc<OnedResults>,
    /// Times of the recorded samples (s).
    pub time: Arc<Vec<f64>>,
}

/// Steady-state points of a 1D model.
#[derive(Clone)]
pub struct Steady(pub Arc<SteadyResults>);

/// Mesh stiffness from a script value: an STE (its k over phase), an STE table (k(φ, T)), a
/// stiffness (a quantity, e.g. `3e8*N_per_m`) or `#{ phase: [fractions], k: [stiffnesses] }`.
/// Also returns the STE table when there is one.
pub fn stiffness_of(v: &Dynamic, what: &str) -> RResult<(MeshStiffness, Option<PhaseTable>)> {
    if let Some(s) = v.read_lock::<Ste>() {
        let r = &s.result;
        let k = PhaseTable::new(vec![r.torque], r.k.len(), r.k.clone()).map_err(engine_err)?;
        let e = PhaseTable::new(vec![r.torque], r.ste.len(), r.ste.clone()).map_err(engine_err)?;
        return Ok((MeshStiffness::Table(k), Some(e)));
    }
    if let Some(t) = v.read_lock::<SteTab>() {
        return Ok((
            MeshStiffness::Table(t.table.k.clone()),
            Some(t.table.ste.clone()),
        ));
    }
    if let Some(m) = v.read_lock::<Map>() {
        let o = Opts::new(what, &m, STIFFNESS_MAP_OPTIONS)?;
        let (Some(p), Some(k)) = (o.floats("phase")?, o.floats("k")?) else {
            return fail(format!("{what}: a stiffness map needs `phase` (fractions of a mesh period in [0, 1)) and `k` (stiffnesses, e.g. [3e8*N_per_m, 2e8*N_per_m])"));
        };
        let row = PhaseTable::resample(&p, &k, p.len().max(64)).map_err(engine_err)?;
        return Ok((
            MeshStiffness::Table(PhaseTable::single(row).map_err(engine_err)?),
            None,
        ));
    }
    if v.is_float() || v.is_int() || v.is::<Quantity>() {
        return Ok((MeshStiffness::Constant(qnum(v, what, "N_per_m")?), None));
    }
    fail(format!("{what}: give an STE (pair.ste(…)), an STE table, a stiffness (e.g. 3e8*N_per_m) or #{{ phase, k }}; got {}", type_of(v)))
}

pub const ONED_OPTIONS: &[&str] = &[
    "inertia1 [kg*m**2]",
    "inertia2 [kg*m**2]",
    "torque [Nm]",
    "damping_ratio",
    "damping [Ns_per_m]",
    "backlash [um]",
    "stiffness [N_per_m]",
    "back_stiffness [N_per_m]",
    "excitation",
    "ste",
    "law",
    "friction",
];

/// Tooth friction on the path of `pair` from the `friction` option: μ (1) or
/// `#{ mu (1), band (base pitches) }` (THEORY.md §A.11); refused outside the allowed ranges.
pub fn friction_of(pair: &Pair, v: &Dynamic, what: &str) -> RResult<ToothFriction> {
    let mut f = ToothFriction::of_pair(pair, 0.0);
    if let Some(m) = v.read_lock::<Map>() {
        let o = Opts::new(what, &m, FRICTION_OPTIONS)?;
        f.mu = o.req_f64("mu")?;
        f.band = o.f64_or("band", DEFAULT_BAND)?;
    } else if v.is_float() || v.is_int() || v.is::<Quantity>() {
        f.mu = num(v, what)?;
    } else {
        return fail(format!(
            "{what}: give the friction coefficient μ (0–1, e.g. 0.05) or #{{ mu, band }}; got {}",
            type_of(v)
        ));
    }
    f.validate()
        .map_err(|e| engine_err(format!("{what}: {e}")))?;
    Ok(f)
}

/// Build the 1D model of `pair` from script options.
pub fn model_of(pair: &Pair, map: &Map) -> RResult<OnedModel> {
    let o = Opts::new("oned", map, ONED_OPTIONS)?;
    let Some(kv) = o.get("stiffness") else {
        return fail("oned: option `stiffness` is required: an STE (pair.ste(#{ torque })), an STE table, a stiffness (e.g. 3e8*N_per_m) or #{ phase, k }");
    };
    let (mut stiffness, ste_from_k) = stiffness_of(kv, "oned: stiffness")?;
    let back_stiffness = o
        .get("back_stiffness")
        .map(|v| stiffness_of(v, "oned: back_stiffness").map(|s| s.0))
        .transpose()?;
    let ste = match o.get("ste") {
        Some(v) => match stiffness_of(v, "oned: ste")? {
            (_, Some(e)) => Some(e),
            _ => return fail("oned: option `ste` must be an STE or an STE table"),
        },
        None => ste_from_k,
    };
    let excitation = match o.str("excitation")?.as_deref() {
        None | Some("parametric") => Excitation::Parametric,
        Some("ste") => Excitation::Ste,
        Some("both") => Excitation::Both,
        Some(s) => return fail(format!("oned: excitation \"{s}\" is unknown; use \"parametric\" (TVMS), \"ste\" (displacement) or \"both\"")),
    };
    let torque = match o.get("torque") {
        Some(v) => torque_of(v, "oned: torque")?,
        None => match kv.read_lock::<Ste>() {
            Some(s) => TorqueProfile::Constant(s.result.torque),
            None => return fail(
                "oned: option `torque` (a torque, e.g. 100*Nm, or a torque profile) is required",
            ),
        },
    };
    let damping = match (o.f64("damping_ratio")?, o.f64("damping")?) {
        (Some(z), None) => Damping::Ratio(z),
        (None, Some(c)) => Damping::Constant(c),
        (None, None) => Damping::Ratio(0.05),
        _ => return fail("oned: give `damping_ratio` (–) or `damping` (a damping coefficient, e.g. 500*Ns_per_m), not both"),
    };
    let law = law_of(&o, pair, kv, ste.as_ref(), &torque, &mut stiffness)?;
    let model = OnedModel {
        inertia1: o.f64_or("inertia1", pair.pinion.polar_inertia())?,
        inertia2: o.f64_or("inertia2", pair.wheel.polar_inertia())?,
        base_radius1: pair.pinion.base_radius,
        base_radius2: pair.wheel.base_radius,
        teeth1: pair.pinion.teeth,
        stiffness,
        back_stiffness,
        excitation: if excitation != Excitation::Parametric || ste.is_some() {
            excitation
        } else {
            Excitation::Parametric
        },
        ste: if excitation == Excitation::Parametric {
            None
        } else {
            ste
        },
        damping,
        backlash: o.f64_or("backlash", pair.backlash)?,
        torque,
        law,
        friction: o
            .get("friction")
            .map(|v| friction_of(pair, v, "oned: friction"))
            .transpose()?,
    };
    model.validate().map_err(engine_err)?;
    Ok(model)
}

/// The mesh law of option `law` (THEORY.md §A.9): "secant" keeps `stiffness`; "tangent"
/// replaces it by the tangent stiffness at the initial torque (the LTCA's of a single STE at
/// that torque, or the FDF's of an STE table); "fdf" builds the force–deflection law of the
/// STE table (`ste` or `stiffness`).
fn law_of(
    o: &Opts,
    pair: &Pair,
    kv: &Dynamic,
    ste: Option<&PhaseTable>,
    torque: &TorqueProfile,
    stiffness: &mut MeshStiffness,
) -> RResult<MeshLaw> {
    let rb = pair.pinion.base_radius;
    let t0 = torque.torque(0.0);
    match o.str("law")?.as_deref() {
        None | Some("secant") => Ok(MeshLaw::Secant),
        Some("fdf") => match ste {
            Some(t) => Ok(MeshLaw::Fdf(ForceDeflection::new(t, rb).map_err(engine_err)?)),
            None => fail("oned: law \"fdf\" needs an STE table over 2 or more torques as `stiffness` or `ste`, e.g. pair.ste_table(#{ torques: [25*Nm, 50*Nm, 100*Nm, 200*Nm] })"),
        },
        Some("tangent") => {
            if let Some(s) = kv.read_lock::<Ste>() {
                let r = &s.result;
                if (t0 - r.torque).abs() > 1e-9 * r.torque.abs() {
                    return fail(format!("oned: law \"tangent\" with an STE uses the LTCA's tangent stiffness at its torque {} N·m, but the model's torque starts at {} N·m: give an STE at that torque or an STE table bracketing it", fmt_num(r.torque), fmt_num(t0)));
                }
                *stiffness = MeshStiffness::Table(PhaseTable::new(vec![r.torque], r.k_tangent.len(), r.k_tangent.clone()).map_err(engine_err)?);
                return Ok(MeshLaw::Tangent);
            }
            match ste {
                Some(t) => {
                    *stiffness = MeshLaw::tangent_stiffness(t, rb, t0).map_err(engine_err)?;
                    Ok(MeshLaw::Tangent)
                }
                None => fail("oned: law \"tangent\" needs an STE (pair.ste(#{ torque })) or an STE table as `stiffness`"),
            }
        }
        Some(s) => fail(format!("oned: law \"{s}\" is unknown; use \"secant\" (eq. 4, k = T/(STE·r_b1), the default), \"fdf\" (force–deflection law of an STE table) or \"tangent\" (dF/dδ at the operating torque)")),
    }
}

fn params_of(map: &Map) -> RResult<OnedParams> {
    let o = Opts::new("simulate", map, ONED_SIMULATE_OPTIONS)?;
    let mut p = OnedParams::default();
    if let Some(n) = o.f64("steps_per_mesh")? {
        p.steps_per_mesh = Some(n);
    }
    if let Some(r) = o.get("record") {
        p.record = if let Ok(s) = r.clone().into_string() {
            match s.as_str() {
                "all" => Record::all(),
                "default" => Record::default(),
                "forces" => Record::forces_and_dte(),
                "none" => Record::none(),
                other => return fail(format!("simulate: record \"{other}\" is unknown; use \"all\", \"default\", \"forces\", \"none\" or an array of names")),
            }
        } else {
            let Some(arr) = r.read_lock::<Array>() else {
                return fail("simulate: `record` must be a string or an array of quantity names");
            };
            let mut rec = Record::none();
            for name in arr.iter().map(|v| v.to_string()) {
                match name.as_str() {
                    "speed" => rec.speed = true,
                    "phase" => rec.phase = true,
                    "dte" => rec.dte = true,
                    "dte_velocity" => rec.dte_velocity = true,
                    "deflection" => rec.deflection = true,
                    "elastic_force" => rec.elastic_force = true,
                    "mesh_force" => rec.mesh_force = true,
                    "contact" => rec.contact = true,
                    "envelopes" => rec.envelopes = true,
                    other => return fail(format!("simulate: cannot record \"{other}\"; allowed: speed, phase, dte, dte_velocity, deflection, elastic_force, mesh_force, contact, envelopes")),
                }
            }
            rec
        };
    }
    if let Some(e) = o.get("every") {
        p.record.every = count(e, "simulate: every", 1)?;
    }
    Ok(p)
}

/// Summary shown by `print(model)`.
pub fn model_summary(m: &OnedModel) -> String {
    let exc = match m.excitation {
        Excitation::Parametric => "parametric (TVMS)",
        Excitation::Ste => "STE displacement",
        Excitation::Both => "TVMS and STE",
    };
    let law = match &m.law {
        MeshLaw::Secant => "secant (eq. 4)".to_string(),
        MeshLaw::Tangent => "tangent (dF/dδ at the operating torque)".to_string(),
        MeshLaw::Fdf(l) => {
            let (lo, hi) = l.torque_range();
            format!("fdf (force–deflection over {}–{} N·m; k and f_n are the mean tangent at the operating torque)", fmt_num(lo), fmt_num(hi))
        }
    };
    format!(
        "1D gear-pair model: m_eq = {} kg, mean mesh stiffness {} N/m, f_n = {} Hz (resonance at {} rpm pinion), damping c = {} N·s/m, backlash {} µm, excitation {exc}, law {law}",
        fmt_num(m.equivalent_mass()), fmt_num(m.mean_stiffness()), fmt_num(m.natural_frequency()),
        fmt_num(m.natural_frequency() * 60.0 / m.teeth1 as f64), fmt_num(m.damping_coefficient()), fmt_num(m.backlash / 1e-6),
    )
}

/// Register the 1D model, its runs and steady points.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<OnedModel>("oned");
    engine.register_type_with_name::<OnedRun>("oned_results");
    engine.register_type_with_name::<Steady>("steady_results");
    let c = Arc::clone(ctx);
    def(engine, "oned", &["pair: mesh", "opts: map", "oned"],
        "The paper's 1D model (eq. 3) of `pair`: #{ stiffness (STE, STE table, a stiffness e.g. 3e8*N_per_m, or #{ phase (fractions of a mesh period), k (stiffnesses) }; required), torque (a torque e.g. 100*Nm, or a profile; default the STE's), inertia1, inertia2 (moments of inertia, e.g. 0.002*kg*m**2; default the gear blanks), damping_ratio (–, default 0.05) | damping (a damping coefficient, e.g. 500*Ns_per_m), backlash (a length, total, e.g. 50*um; default the pair's), back_stiffness, excitation \"parametric\" | \"ste\" | \"both\", ste, law \"secant\" (eq. 4 k = T/(STE·r_b1), default) | \"tangent\" (dF/dδ at the initial torque) | \"fdf\" (force–deflection law of an STE table over torques, THEORY.md §A.9), friction (Coulomb μ on the drive flanks, 0–1, warned above 0.3; or #{ mu, band (sign change at the pitch point, base pitches, default 0.01) }; default none) }.",
        move |nc: NativeCallContext, pair: Pair, map: Map| -> RResult<OnedModel> {
            let m = model_of(&pair, &map)?;
            // A friction coefficient above lubricated steel's range is warned at this line.
            if let Some(w) = m.friction.as_ref().and_then(|f| f.warning()) {
                warn_call(&c, &nc, &w);
            }
            Ok(m)
        });
    #[rustfmt::skip]
    let numbers: [QRow<OnedModel>; 5] = [
        ("equivalent_mass", "kg", "Equivalent mass m_eq = I1 I2/(I1 r_b2² + I2 r_b1²) (kg).", |m| m.equivalent_mass()),
        ("natural_frequency", "Hz", "Mesh natural frequency √(k̄/m_eq)/2π with the mean stiffness (Hz).", |m| m.natural_frequency()),
        ("mean_stiffness", "N/m", "Mean drive-flank mesh stiffness at the initial torque (N/m).", |m| m.mean_stiffness()),
        ("damping_coefficient", "N*s/m", "Viscous mesh damping c (N·s/m).", |m| m.damping_coefficient()),
        ("resonance_speed", "rad/s", "Pinion speed whose mesh frequency equals f_n (a rotation speed, prints in rpm).", |m| m.natural_frequency() * 2.0 * std::f64::consts::PI / m.teeth1 as f64),
    ];
    qgetters(engine, "oned", &numbers);
    let c = Arc::clone(ctx);
    def(engine, "simulate", &["model: &mut oned", "sweep: sweep", "oned_results"],
        "Integrate the 1D model through a speed sweep (Newmark average acceleration, exact backlash branch solve, 32 steps per mesh period at the top speed).",
        move |nc: NativeCallContext, m: &mut OnedModel, sweep: SpeedProfile| run(&c, &nc, m, &sweep, &Map::new()));
    let c = Arc::clone(ctx);
    def(engine, "simulate", &["model: &mut oned", "sweep: sweep", "opts: map", "oned_results"],
        "Integrate the 1D model through a sweep with #{ steps_per_mesh (default: chosen from the model, see `r.step_note`), record (\"default\" | \"all\" | \"forces\" | \"none\" | [names]), every (record every n-th step) }.",
        move |nc: NativeCallContext, m: &mut OnedModel, sweep: SpeedProfile, o: Map| run(&c, &nc, m, &sweep, &o));
    let c = Arc::clone(ctx);
    def(engine, "steady", &["model: oned", "speeds: array", "opts: map", "steady_results"],
        "Steady-state response at each pinion speed (rotation speeds, e.g. [1000*rpm, 2000*rpm]) in the order given, each continuing from the previous state (sweep up then down to see jumps): #{ settle_cycles (default 200), measure_cycles (default 50), steps_per_mesh (default 64) }.",
        move |nc: NativeCallContext, m: OnedModel, speeds: Dynamic, o: Map| -> RResult<Steady> {
            let o = Opts::new("steady", &o, STEADY_OPTIONS)?;
            let speeds = qfloats(&speeds, "steady: speeds", "rpm")?;
            if speeds.is_empty() {
                return fail("steady: `speeds` is empty; give at least one pinion speed, e.g. linspace(1000*rpm, 5000*rpm, 21)");
            }
            let settle = o.get("settle_cycles").map(|v| count(v, "steady: settle_cycles", 0)).transpose()?.unwrap_or(200);
            let measure = o.get("measure_cycles").map(|v| count(v, "steady: measure_cycles", 1)).transpose()?.unwrap_or(50);
            let spm = o.get("steps_per_mesh").map(|v| count(v, "steady: steps_per_mesh", 4)).transpose()?.unwrap_or(64);
            let r = oned::steady(&m, &speeds, settle, measure, spm, &run_control::control()).map_err(engine_err)?;
            r.warnings.iter().for_each(|w| warn_call(&c, &nc, w));
            Ok(Steady(Arc::new(r)))
        });

    super::api_oned_results::register(engine, ctx);
    engine.register_fn("to_string", |m: &mut OnedModel| model_summary(m));
    engine.register_fn("to_debug", |m: &mut OnedModel| model_summary(m));
}

/// Run the 1D model through `sweep` with script options `opts` (warnings at the calling line).
pub fn run(
    ctx: &Ctx,
    nc: &NativeCallContext,
    m: &OnedModel,
    sweep: &SpeedProfile,
    opts: &Map,
) -> RResult<OnedRun> {
    let params = params_of(opts)?;
    let r = oned::simulate(m, sweep, &params, &run_control::control()).map_err(engine_err)?;
    super::api_oned_results::warn_run(ctx, nc, &r.run);
    let time = Arc::new(r.time());
    Ok(OnedRun {
        results: Arc::new(r),
        time,
    })
}

/// Options of `stiffness_map_options` (units in brackets, DESIGN.md §2).
pub const STIFFNESS_MAP_OPTIONS: &[&str] = &["phase", "k [N_per_m]"];

/// Options of `friction_options` (units in brackets, DESIGN.md §2).
pub const FRICTION_OPTIONS: &[&str] = &["mu", "band"];

/// Options of `simulate` (units in brackets, DESIGN.md §2).
pub const ONED_SIMULATE_OPTIONS: &[&str] = &["steps_per_mesh", "record", "every"];

/// Options of `steady` (units in brackets, DESIGN.md §2).
pub const STEADY_OPTIONS: &[&str] = &["settle_cycles", "measure_cycles", "steps_per_mesh"];

#[cfg(test)]
mod tests {
    use crate::script::{run_file, Context};
    use std::sync::Arc;

    /// Run `src` as a script file; its result and the warnings it raised.
    fn run(name: &str, src: &str) -> (Result<(), String>, Vec<String>) {
        let dir = std::env::temp_dir().join(format!("geardyn-oned-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("t.rhai");
        std::fs::write(&file, src).unwrap();
        let mut c = Context::new(&dir, &dir);
        c.echo_warnings = false;
        c.announce_writes = false;
        let ctx = Arc::new(c);
        let r = run_file(&ctx, &file);
        let w = ctx.warnings.lock().unwrap().clone();
        let _ = std::fs::remove_dir_all(&dir);
        (r, w)
    }

    const PAIR: &str = "let p = gear(#{ teeth: 20, module: 3*mm, face_width: 20*mm });\nlet w = gear(#{ teeth: 40, module: 3*mm, face_width: 20*mm });\nlet pr = mesh(p, w);\n";

    #[test]
    fn friction_is_refused_or_warned_at_its_script_line() {
        // Line 4: a negative μ is refused with the allowed range and the line.
        let (r, _) = run(
            "neg",
            &format!(
                "{PAIR}let m = oned(pr, #{{ stiffness: 3e8*N_per_m, torque: 100*Nm, friction: -0.1 }});\n"
            ),
        );
        let e = r.unwrap_err();
        assert!(
            e.contains("t.rhai:4") && e.contains("allowed range 0–1"),
            "{e}"
        );
        // μ = 0.4 runs, warned at line 4 with the loss it causes.
        let (r, w) = run(
            "warn",
            &format!("{PAIR}let m = oned(pr, #{{ stiffness: 3e8*N_per_m, torque: 100*Nm, friction: #{{ mu: 0.4 }} }});\n"),
        );
        assert!(r.is_ok(), "{r:?}");
        assert!(
            w.iter()
                .any(|w| w.contains("t.rhai:4") && w.contains("above 0.3")),
            "{w:?}"
        );
        // A run reports the loss and the friction work; μ = 0.05 gives no warning.
        let (r, w) = run(
            "ok",
            &format!("{PAIR}let m = oned(pr, #{{ stiffness: 3e8*N_per_m, torque: 100*Nm, friction: 0.05 }});\nlet r = m.simulate(constant(1500*rpm, 0.05*s));\nassert(r.mesh_power_loss > 0.0 && r.mesh_power_loss < 0.02 * r.input_power, \"loss\");\nassert(r.friction_work != 0.0, \"work\");\n"),
        );
        assert!(r.is_ok(), "{r:?}");
        assert!(w.iter().all(|w| !w.contains("friction")), "{w:?}");
    }

    #[test]
    fn sweep_arguments_are_speeds_and_times_or_refused_with_the_fix() {
        // speed_at of a constant-acceleration run-up at half time is the mean speed (closed
        // form (n1 + n2)/2); exact in floating point up to one rounding.
        let (r, _) = run(
            "sweep",
            "let sw = runup(1000*rpm, 3000*rpm, 2*s);\nassert(abs(sw.speed_at(1*s) - 2000*rpm) < 1e-9*rpm, \"mid\");\nassert(sw.duration == 2*s && sw.max_speed == 3000*rpm, \"props\");\nlet p = profile([[0*s, 500*rpm], [1*s, 1500*rpm]]);\nassert(abs(p.speed_at(0.5*s) - 1000*rpm) < 1e-9*rpm, \"profile\");\n",
        );
        assert!(r.is_ok(), "{r:?}");
        for (src, want) in [
            (
                "runup(1000, 3000*rpm, 2*s)",
                "runup: `from` is a rotation speed (rad/s): write `1000*rpm`",
            ),
            (
                "runup(1000*rpm, 3000*rpm, 2)",
                "runup: `duration` is a time (s): write `2*s`",
            ),
            (
                "constant(25*Hz, 1*s)",
                "constant: `speed` expects rotation speed (rad/s), got frequency (Hz)",
            ),
            (
                "torque_ramp(50, 100*Nm, 0.1*s)",
                "torque_ramp: `from` is a torque (N·m): write `50*Nm`",
            ),
            (
                "profile([[0*s, 500*rpm], [1, 1500*rpm]])",
                "profile: `point 1 time` is a time (s): write `1*s`",
            ),
            (
                "torque_table([[0*s, 50*N], [1*s, 100*Nm]])",
                "torque_table: `point 0 value` expects torque (N·m), got force (N)",
            ),
        ] {
            let (r, _) = run("slip", &format!("\n{src};\n"));
            let e = r.unwrap_err();
            assert!(e.contains("t.rhai:2") && e.contains(want), "{src}: {e}");
        }
    }

    #[test]
    fn model_options_take_units_and_results_are_quantities() {
        // Closed forms: f_n = √(k̄/m_eq)/2π (THEORY.md §A, eq. 3), the resonance speed's mesh
        // frequency z1·n equals f_n, and the static force is T/r_b1; 1e-9 relative is rounding.
        let (r, _) = run(
            "results",
            &format!("{PAIR}let m = oned(pr, #{{ stiffness: 3e8*N_per_m, torque: 100*Nm, backlash: 50*um }});\nassert(abs(m.natural_frequency - sqrt(m.mean_stiffness / m.equivalent_mass) / (2*PI())) < 1e-9 * m.natural_frequency, \"fn\");\nassert(abs(m.resonance_speed * 20 / rev - m.natural_frequency) < 1e-9 * m.natural_frequency, \"resonance\");\nlet r = m.simulate(constant(1500*rpm, 0.02*s));\nassert(abs(r.static_force - 100*Nm / p.base_radius) < 1e-9 * r.static_force, \"static\");\nassert(r.step > 0*s && r.energy_swing > 0*J, \"run\");\n"),
        );
        assert!(r.is_ok(), "{r:?}");
        for (opts, want) in [
            (
                "stiffness: 3e8, torque: 100*Nm",
                "oned: `stiffness` is a stiffness (N/m): write `3e8*N_per_m`",
            ),
            (
                "stiffness: 3e8*N_per_m, torque: 100",
                "oned: `torque` is a torque (N·m): write `100*Nm`",
            ),
            (
                "stiffness: 3e8*N_per_m, torque: 100*Nm, backlash: 50",
                "oned: `backlash` is a length (m): write `50*um`",
            ),
            (
                "stiffness: 3e8*N_per_m, torque: 100*Nm, inertia1: 0.002",
                "oned: `inertia1` is a moment of inertia (kg·m²): write `0.002*kg*m**2`",
            ),
            (
                "stiffness: 3e8*N_per_m, torque: 100*Nm, damping: 500",
                "oned: `damping` is a damping coefficient (N·s/m): write `500*Ns_per_m`",
            ),
            (
                "stiffness: #{ phase: [0.0, 0.5], k: [3e8, 2e8] }, torque: 100*Nm",
                "oned: `stiffness: k[0]` is a stiffness (N/m): write `3e8*N_per_m`",
            ),
            (
                "stiffness: 3e8*N_per_m, torque: 100*Nm, friction: 0.05*N",
                "oned: `friction` is a plain number, got force (N)",
            ),
        ] {
            let (r, _) = run(
                "oslip",
                &format!("{PAIR}let m = oned(pr, #{{ {opts} }});\n"),
            );
            let e = r.unwrap_err();
            assert!(e.contains("t.rhai:4") && e.contains(want), "{opts}: {e}");
        }
        let (r, _) = run(
            "steady",
            &format!("{PAIR}let m = oned(pr, #{{ stiffness: 3e8*N_per_m, torque: 100*Nm }});\nsteady(m, [1000, 2000], #{{}});\n"),
        );
        let e = r.unwrap_err();
        assert!(
            e.contains("t.rhai:5")
                && e.contains("steady: `speeds[0]` is a rotation speed (rad/s): write `1000*rpm`"),
            "{e}"
        );
    }
}
