//! 3D time integration of a gearbox: `box.simulate(sweep, #{ … })`, its probes and results, and
//! the paper's 1D-versus-3D comparison `compare(r1, r3)`.

use super::api_box::Gearbox;
use super::api_dyn_opts::{dof, params_of};
use super::api_oned::OnedRun;
use super::api_series::Row;
use super::args::{count, engine_err, fail, qnum, RResult};
use super::quantity_ops::qv;
use super::{def, getter, qgetters, run_control, Ctx, QRow};
use crate::series::{fmt_num, Series};
use crate::solve::dynamics::probes::{MeshQuantity, MotionKind, Probe, SectionComponent};
use crate::solve::dynamics::{self, DynamicsResults, Reduction};
use crate::sweep::SpeedProfile;
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext, INT};
use std::sync::Arc;

/// A 3D run: results, the probes asked for (same order as the recorded ones) and mesh names.
#[derive(Clone)]
pub struct Run3d {
    /// The results.
    pub results: Arc<DynamicsResults>,
    /// Probes in recording order.
    pub probes: Arc<Vec<Probe>>,
    /// Times of the samples (s).
    pub time: Arc<Vec<f64>>,
}

fn run(
    ctx: &Ctx,
    nc: &NativeCallContext,
    b: &Gearbox,
    sweep: &SpeedProfile,
    map: &Map,
) -> RResult<Run3d> {
    let sys = b.system()?;
    let params = params_of(b, &sys, map)?;
    let r = dynamics::simulate(&sys, sweep, &params, &run_control::control())
        .map_err(|e| b.located(&e.to_string()))?;
    super::api_oned_results::warn_run(ctx, nc, &r.run);
    let time = Arc::new(r.time());
    Ok(Run3d {
        results: Arc::new(r),
        probes: Arc::new(params.probes),
        time,
    })
}

impl Run3d {
    fn series_at(&self, i: usize) -> Series {
        let p = &self.results.probes[i];
        Series::on_time(&p.name, &p.unit, &self.time, Arc::new(p.values.clone()))
    }
    fn find(&self, want: impl Fn(&Probe) -> bool, hint: &str) -> RResult<Series> {
        match self.probes.iter().position(want) {
            Some(i) if i < self.results.probes.len() => Ok(self.series_at(i)),
            _ => fail(format!(
                "the run did not record {hint}; add it to `probes` in simulate(…)"
            )),
        }
    }
    /// Refuse a shaft that no probe of the run is on (a misspelt name), with the likely one.
    fn known_shaft(&self, shaft: &str) -> RResult<()> {
        let mut names: Vec<&str> = self
            .probes
            .iter()
            .filter_map(|p| match p {
                Probe::Node { shaft, .. } | Probe::Section { shaft, .. } => Some(shaft.as_str()),
                _ => None,
            })
            .collect();
        names.sort_unstable();
        names.dedup();
        if names.is_empty() || names.contains(&shaft) {
            return Ok(());
        }
        let hint = super::args::suggest(shaft, names.iter().copied())
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        fail(format!(
            "the run recorded no probe on shaft `{shaft}`{hint}; its probes are on shafts {}",
            names.join(", ")
        ))
    }
    fn first_mesh(&self, q: MeshQuantity) -> RResult<Series> {
        let Some(m) = self.results.meshes.first() else {
            return fail("the gearbox has no mesh");
        };
        let name = m.name.clone();
        self.find(
            |p| matches!(p, Probe::Mesh { mesh, quantity } if *mesh == name && *quantity == q),
            &format!("{q:?} of mesh `{name}`"),
        )
    }
}

fn summary(r: &Run3d) -> String {
    let x = &r.results;
    let mut s = format!(
        "3D run ({}): {} steps of {} µs, {} per mesh period at the top speed; {} probes, {} MB recorded\n  time: setup {} s, reduction {} s, factorisation {} s, stepping {} s (probes {} s)",
        x.reduction.description, x.run.steps, fmt_num(x.run.step / 1e-6), fmt_num(x.run.steps_per_mesh), x.probes.len(), fmt_num(x.recorded_bytes() as f64 / 1e6),
        fmt_num(x.timings.setup), fmt_num(x.timings.reduction), fmt_num(x.timings.factorisation), fmt_num(x.timings.stepping), fmt_num(x.timings.probes),
    );
    for m in &x.meshes {
        s.push_str(&format!(
            "\n  mesh `{}`: static {} N, max {} N, min {} N, dynamic factor {}; contact loss {} %",
            m.name,
            fmt_num(m.static_force),
            fmt_num(m.max_force),
            fmt_num(m.min_force),
            fmt_num(m.dynamic_factor),
            fmt_num(100.0 * m.contact_loss_share)
        ));
    }
    s.push_str(&super::api_oned_results::record_note(&x.run));
    s.push_str(&super::api_oned_results::stop_note(&x.run));
    s
}

/// Register 3D simulation, its results and the comparison with the 1D model.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Run3d>("dynamics_results");
    engine.register_type_with_name::<Reduction>("reduction");
    register_simulate(engine, ctx);
    register_results(engine);
    register_run_record(engine);
    register_probes(engine);
    register_export(engine, ctx);
    register_compare(engine);
    engine.register_fn("to_string", |r: &mut Run3d| summary(r));
    engine.register_fn("to_debug", |r: &mut Run3d| summary(r));
    engine.register_fn("to_string", |r: &mut Reduction| format!("{r:?}"));
}

/// `modes(n)` and `box.simulate(sweep[, opts])`.
fn register_simulate(engine: &mut Engine, ctx: &Ctx) {
    def(engine, "modes", &["n: int", "reduction"],
        "Pseudo-modal reduction to the n lowest modes with the mean mesh stiffness (plus static corrections), for simulate(…, #{ reduction: modes(n) }).",
        |n: Dynamic| -> RResult<Reduction> { Ok(Reduction::Modes(count(&n, "modes: n", 1)?)) });
    for (params, doc) in [
        (&["box: &mut gearbox", "sweep: sweep", "dynamics_results"][..], "Integrate the 3D gearbox through a speed sweep (Newmark average acceleration, rank-one mesh updates, exact backlash solve; 32 steps per mesh period at the top speed)."),
        (&["box: &mut gearbox", "sweep: sweep", "opts: map", "dynamics_results"][..], "Integrate the 3D gearbox with #{ stiffness (STE, table, a stiffness e.g. 3e8*N_per_m, or one per mesh), steps_per_mesh, damping_ratio (modal ζ), mesh_damping_ratio | mesh_damping (e.g. 1000*Ns_per_m), torque (e.g. 100*Nm, or a profile), probes: [#{ mesh, quantity } | #{ shaft, at (a length, e.g. 40*mm), dof, kind } | #{ shaft, at, section } | #{ bearing, dof } | \"energy\"], every, reduction: modes(n) | cutoff: f_max (a frequency, e.g. 5000*Hz), slices (1–50: the mesh cut into slice springs across the face carrying the tooth pairs' stiffness, the gear bodies' hub twist in series with all of them, THEORY.md §D.6; default 1, the single spring), crowning (a length, e.g. 10*um: lead crowning of both gears, with slices), misalignment (a length, e.g. 15*um: assembly/lead separation across the face, with slices), law: \"secant\" (default) | \"tangent\" (dF/dδ at the operating pinion torque from an STE or STE table) | \"fdf\" (the force–deflection law of an STE table over torques, box.ste_table(pair, #{ torques, torque }), along the normal, THEORY.md §A.9; one spring per mesh, the run's torques inside the rows), friction (Coulomb μ on the drive flanks of every mesh, 0–1, warned above 0.3, or #{ mu, band (sign change at the pitch point, base pitches, default 0.01) }: forces off the line of action at the contact points, THEORY.md §A.11; default none) }; mesh probe quantities: force, elastic_force, deflection, dte, stiffness, phase, contact, slice_load (#{ slice: j } or every slice, N), load_centroid (m from the low-z face end), mesh_moment (N·m), tilt (rad)."),
    ] {
        let c = Arc::clone(ctx);
        if params.len() == 3 {
            def(engine, "simulate", params, doc, move |nc: NativeCallContext, b: &mut Gearbox, s: SpeedProfile| run(&c, &nc, b, &s, &Map::new()));
        } else {
            def(engine, "simulate", params, doc, move |nc: NativeCallContext, b: &mut Gearbox, s: SpeedProfile, m: Map| run(&c, &nc, b, &s, &m));
        }
    }
}

/// The first mesh's series, speed and time over time (s).
fn register_results(engine: &mut Engine) {
    #[rustfmt::skip]
    let mesh: [Row<Run3d, RResult<Series>>; 4] = [
        ("mesh_force", "Total normal force of the first mesh over time (N).", |r| r.first_mesh(MeshQuantity::Force)),
        ("elastic_force", "Elastic normal force of the first mesh over time (N).", |r| r.first_mesh(MeshQuantity::ElasticForce)),
        ("dte", "Transverse DTE of the first mesh over time (m).", |r| r.first_mesh(MeshQuantity::Dte)),
        ("deflection", "Normal deflection of the first mesh over time (m).", |r| r.first_mesh(MeshQuantity::Deflection)),
    ];
    for (name, doc, f) in mesh {
        getter(engine, "dynamics_results", name, "series", doc, f);
    }
    #[rustfmt::skip]
    let curves: [Row<Run3d, Series>; 2] = [
        ("speed", "Input-shaft speed over time (rad/s).", |r| Series::on_time("speed", "rad/s", &r.time, Arc::new(r.results.speed.clone()))),
        ("time", "Times of the samples (s).", |r| Series::on_time("time", "s", &r.time, Arc::clone(&r.time))),
    ];
    for (name, doc, f) in curves {
        getter(engine, "dynamics_results", name, "series", doc, f);
    }
}

/// Dynamic factor, probe names, steps, step (s), interruption, reduction and wall times.
fn register_run_record(engine: &mut Engine) {
    #[rustfmt::skip]
    let numbers: [QRow<Run3d>; 5] = [
        ("dynamic_factor", "", "Dynamic factor of the first mesh (–).", |r| r.results.meshes.first().map_or(f64::NAN, |m| m.dynamic_factor)),
        ("static_force", "N", "Static normal force of the first mesh at the initial torque (N).", |r| r.results.meshes.first().map_or(f64::NAN, |m| m.static_force)),
        ("step", "s", "Time step (s).", |r| r.results.run.step),
        ("mesh_power_loss", "W", "Mean mesh power loss of the tooth friction over the run, all meshes (W; 0 without `friction`).", |r| r.results.mesh_power_loss),
        ("input_power", "W", "Mean input power T·ω of the input shaft over the run (W; computed with `friction`, else 0).", |r| r.results.input_power),
    ];
    qgetters(engine, "dynamics_results", &numbers);
    getter(
        engine,
        "dynamics_results",
        "probes",
        "array",
        "Names of the recorded probes.",
        |r: &mut Run3d| -> Array {
            r.results
                .probes
                .iter()
                .map(|p| Dynamic::from(p.name.clone()))
                .collect()
        },
    );
    getter(
        engine,
        "dynamics_results",
        "steps",
        "int",
        "Steps taken.",
        |r: &mut Run3d| r.results.run.steps as INT,
    );
    getter(
        engine,
        "dynamics_results",
        "interrupted",
        "bool",
        "True when Ctrl-C stopped the run (results partial).",
        |r: &mut Run3d| r.results.run.interrupted,
    );
    super::api_oned_results::register_record_getters::<Run3d>(engine, "dynamics_results", |r| {
        &r.results.run
    });
    getter(
        engine,
        "dynamics_results",
        "reduction",
        "string",
        "What the integrated model kept, e.g. \"full model, 294 DOFs\".",
        |r: &mut Run3d| r.results.reduction.description.clone(),
    );
    getter(
        engine,
        "dynamics_results",
        "timings",
        "map",
        "Wall times of the run (quantities in s): setup, reduction, factorisation, stepping, probes.",
        |r: &mut Run3d| -> Map {
            let t = &r.results.timings;
            let mut m = Map::new();
            for (k, v) in [
                ("setup", t.setup),
                ("reduction", t.reduction),
                ("factorisation", t.factorisation),
                ("stepping", t.stepping),
                ("probes", t.probes),
            ] {
                m.insert(k.into(), qv(v, "s"));
            }
            m
        },
    );
}

/// `probe(shaft, at, dof)`, `probe(name)`, `torque_at(shaft, at)`, `torques()`.
fn register_probes(engine: &mut Engine) {
    def(engine, "probe", &["r: &mut dynamics_results", "shaft: string", "at: quantity (mm)", "dof: string", "series"],
        "A recorded node displacement (m, rad) at the node nearest to `at` (a length, e.g. 40*mm) on a shaft: dof ux, uy, uz, theta_x, theta_y, theta_z.",
        |r: &mut Run3d, shaft: &str, at: Dynamic, d: &str| -> RResult<Series> {
            let (at, d) = (qnum(&at, "probe: at", "mm")?, dof(d)?);
            r.known_shaft(shaft)?;
            r.find(|p| matches!(p, Probe::Node { shaft: s, position, dof: pd, kind: MotionKind::Displacement } if s == shaft && (position - at).abs() < 1e-9 && *pd == d),
                   &format!("the {} displacement of `{shaft}` at {} mm", d.name(), fmt_num(at / 1e-3)))
        });
    def(
        engine,
        "probe",
        &["r: &mut dynamics_results", "name: string", "series"],
        "A recorded probe by its name (see `.probes`).",
        |r: &mut Run3d, name: &str| -> RResult<Series> {
            match r.results.probe_index(name) {
                Some(i) => Ok(r.series_at(i)),
                None => fail(format!(
                    "no probe named \"{name}\"; recorded: {}",
                    r.results
                        .probes
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            }
        },
    );
    def(engine, "torque_at", &["r: &mut dynamics_results", "shaft: string", "at: quantity (mm)", "series"],
        "The recorded internal torque of a shaft at `at` (a length, e.g. 40*mm) over time (N·m): the paper's dynamic torque.",
        |r: &mut Run3d, shaft: &str, at: Dynamic| -> RResult<Series> {
            let at = qnum(&at, "torque_at: at", "mm")?;
            r.known_shaft(shaft)?;
            r.find(|p| matches!(p, Probe::Section { shaft: s, position, component: SectionComponent::Torque } if s == shaft && (position - at).abs() < 1e-9),
                   &format!("the torque of `{shaft}` at {} mm", fmt_num(at / 1e-3)))
        });
    def(
        engine,
        "torques",
        &["r: &mut dynamics_results", "array"],
        "Every recorded shaft-torque probe over time (N·m).",
        |r: &mut Run3d| -> Array {
            (0..r.results.probes.len())
                .filter(|&i| {
                    matches!(
                        r.probes.get(i),
                        Some(Probe::Section {
                            component: SectionComponent::Torque,
                            ..
                        })
                    )
                })
                .map(|i| Dynamic::from(r.series_at(i)))
                .collect()
        },
    );
}

/// `r.to_csv(path)`.
fn register_export(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(
        engine,
        "to_csv",
        &["r: &mut dynamics_results", "path: string", "string"],
        "Write time, speed and every probe as CSV; returns the path written.",
        move |r: &mut Run3d, path: &str| -> RResult<String> {
            let mut all = vec![Series::on_time(
                "speed",
                "rad/s",
                &r.time,
                Arc::new(r.results.speed.clone()),
            )];
            all.extend((0..r.results.probes.len()).map(|i| r.series_at(i)));
            let text = crate::export::series_csv(&all).map_err(engine_err)?;
            super::api_plot::save_bytes(&c, path, text.as_bytes())
        },
    );
}

/// `compare(r1, r3)`.
fn register_compare(engine: &mut Engine) {
    def(engine, "compare", &["r1: oned_results", "r3: dynamics_results", "map"],
        "The paper's comparison: #{ dynamic_factor_1d, dynamic_factor_3d, difference (plain numbers), peak_rpm_1d, peak_rpm_3d (input speeds of the largest dynamic factor, quantities printed in rpm; NaN when not found) } of the first mesh.",
        |r1: OnedRun, r3: Run3d| -> RResult<Map> {
            let Some(m) = r3.results.meshes.first() else { return fail("compare: the 3D run has no mesh") };
            let Some(c) = dynamics::compare_with_oned(&r1.results, &r3.results, &m.name) else {
                return fail("compare: the 3D run did not record its mesh force");
            };
            let mut out = Map::new();
            out.insert("mesh".into(), Dynamic::from(c.mesh.clone()));
            out.insert("dynamic_factor_1d".into(), Dynamic::from_float(c.dynamic_factor_1d));
            out.insert("dynamic_factor_3d".into(), Dynamic::from_float(c.dynamic_factor_3d));
            out.insert("difference".into(), Dynamic::from_float(c.difference));
            out.insert("peak_rpm_1d".into(), qv(c.peak_speed_1d.unwrap_or(f64::NAN), "rad/s"));
            out.insert("peak_rpm_3d".into(), qv(c.peak_speed_3d.unwrap_or(f64::NAN), "rad/s"));
            Ok(out)
        });
}
