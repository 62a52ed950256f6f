//! Results of the 1D model's runs (`oned_results`) and steady-state points (`steady_results`):
//! series, summaries, envelopes, plots and files; and the run warnings shared with 3D runs.

use super::api_oned::{OnedRun, Steady};
use super::api_series::Row;
use super::args::{engine_err, fail, RResult};
use super::quantity_ops::qv;
use super::{def, getter, qgetters, warn_call, Ctx, QRow};
use crate::series::{fmt_num, Series};
use crate::solve::oned::{OnedResults, Quantity, RunRecord, SteadyResults};
use crate::units::RPM;
use rhai::{Engine, NativeCallContext, INT};
use std::sync::Arc;

impl OnedRun {
    fn series(&self, q: Quantity) -> RResult<Series> {
        if !self.results.has(q) {
            return fail(format!(
                "the run did not record `{}`; run it with record: \"all\" or record: [\"{}\", …]",
                q.name(),
                q.name()
            ));
        }
        Ok(Series::on_time(
            &q.name().replace('_', " "),
            q.unit(),
            &self.time,
            Arc::new(self.results.values(q)),
        ))
    }
}

/// Summary shown by `print(run)`.
pub fn run_summary(r: &OnedRun) -> String {
    let r = &r.results;
    let mut s = format!(
        "1D run: {} steps of {} µs ({} per mesh period at the top speed); static force {} N, max {} N, min {} N, dynamic factor {}; contact loss {} %, back contact {} %",
        r.run.steps, fmt_num(r.run.step / 1e-6), fmt_num(r.run.steps_per_mesh), fmt_num(r.static_force), fmt_num(r.max_force), fmt_num(r.min_force),
        fmt_num(r.dynamic_factor), fmt_num(100.0 * r.contact_loss_share), fmt_num(100.0 * r.back_contact_share),
    );
    if r.input_power != 0.0 {
        s.push_str(&format!(
            "\n  tooth friction: mean mesh power loss {} W of {} W input ({} %)",
            fmt_num(r.mesh_power_loss),
            fmt_num(r.input_power),
            fmt_num(100.0 * r.mesh_power_loss / r.input_power)
        ));
    }
    s.push_str(&record_note(&r.run));
    s.push_str(&stop_note(&r.run));
    s
}

/// The summary lines of the step choice and the energy audit; shared by the 1D and 3D results.
pub fn record_note(run: &RunRecord) -> String {
    let e = &run.energy;
    format!(
        "\n  {}\n  energy: input work {} J, dissipated {} J, excitation work {} J,{} kinetic {} J, elastic {} J at the end; balance error {} % of the {} J swing",
        run.step_note,
        fmt_num(e.input_work),
        fmt_num(e.dissipated),
        fmt_num(e.excitation_work),
        if e.friction_work != 0.0 {
            format!(" friction work {} J,", fmt_num(e.friction_work))
        } else {
            String::new()
        },
        fmt_num(e.kinetic),
        fmt_num(e.elastic),
        fmt_num(100.0 * e.energy_error),
        fmt_num(e.swing)
    )
}

/// Getters of a run record shared by the 1D and 3D results on `type_name`: the energy audit
/// (energies as quantities in J; `energy_error` a plain fraction), `step_note` and `diverged`.
pub fn register_record_getters<T: rhai::Variant + Clone>(
    engine: &mut Engine,
    type_name: &str,
    rec: fn(&T) -> &RunRecord,
) {
    type E = crate::solve::EnergyAudit;
    type Field = (&'static str, &'static str, &'static str, fn(&E) -> f64);
    #[rustfmt::skip]
    let numbers: [Field; 8] = [
        ("input_work", "J", "Work of the applied torque over the run (J).", |e| e.input_work),
        ("dissipated", "J", "Energy taken out by the dampers over the run (J).", |e| e.dissipated),
        ("excitation_work", "J", "Work of the mesh excitation: stiffness variation and STE motion (J).", |e| e.excitation_work),
        ("friction_work", "J", "Work of the tooth friction on the vibration over the run (J; 0 without `friction`).", |e| e.friction_work),
        ("kinetic_energy", "J", "Kinetic energy at the end of the run (J).", |e| e.kinetic),
        ("elastic_energy", "J", "Elastic energy of structure and meshes at the end of the run (J).", |e| e.elastic),
        ("energy_swing", "J", "Range of the kinetic plus elastic energy over the run (J).", |e| e.swing),
        ("energy_error", "", "Residual of the energy balance as a fraction of the energy swing (1; warned above 0.01).", |e| e.energy_error),
    ];
    for (name, unit, doc, f) in numbers {
        getter(
            engine,
            type_name,
            name,
            &super::qtype(unit),
            doc,
            move |r: &mut T| qv(f(&rec(r).energy), unit),
        );
    }
    getter(
        engine,
        type_name,
        "step_note",
        "string",
        "How the time step was chosen: automatically from the contact mode (and why) or given.",
        move |r: &mut T| rec(r).step_note.clone(),
    );
    getter(
        engine,
        type_name,
        "diverged",
        "bool",
        "True when the run stopped because the state blew up (results partial).",
        move |r: &mut T| rec(r).is_diverged(),
    );
}

/// The summary line of a run that stopped early (its [`RunRecord::status`]), empty for a
/// complete run; shared by the 1D and 3D results.
pub fn stop_note(run: &RunRecord) -> String {
    run.status().map(|s| format!("\n  {s}")).unwrap_or_default()
}

/// Show a run's warnings at the calling line, and its status when a stop request ended it
/// (a divergence is among the warnings already); shared by the 1D and 3D runs.
pub fn warn_run(ctx: &Ctx, nc: &NativeCallContext, run: &RunRecord) {
    for w in &run.warnings {
        warn_call(ctx, nc, w);
    }
    if run.interrupted {
        if let Some(s) = run.status() {
            warn_call(ctx, nc, &s);
        }
    }
}

/// A series over speed (rad/s) redrawn over speed in rpm, for plots against rpm.
pub fn over_rpm(s: &Series) -> Series {
    Series {
        x_name: "pinion speed".into(),
        x_unit: "rpm".into(),
        x: Arc::new(s.x.iter().map(|w| w / RPM).collect()),
        ..s.clone()
    }
}

/// One per-speed statistic of `e` as a series over speed (rad/s).
fn per_speed(speed: &[f64], e: [&Vec<f64>; 6], name: &str, what: &str) -> RResult<Series> {
    let (label, unit, y) = match name {
        "force_max" => ("mesh force max", "N", e[0]),
        "force_min" => ("mesh force min", "N", e[1]),
        "force_rms" => ("mesh force rms", "N", e[2]),
        "dte_max" => ("dte max", "m", e[3]),
        "dte_min" => ("dte min", "m", e[4]),
        "dte_rms" => ("dte rms", "m", e[5]),
        _ => return fail(format!("{what}: \"{name}\" is unknown; use force_max, force_min, force_rms, dte_max, dte_min or dte_rms")),
    };
    Series::new(label, unit, "speed", "rad/s", speed.to_vec(), y.clone()).map_err(engine_err)
}

fn envelope_series(r: &OnedResults, name: &str) -> RResult<Series> {
    let e = &r.envelopes;
    if e.is_empty() {
        return fail("envelope: the run did not record envelopes; run it with record: \"default\" or include \"envelopes\"");
    }
    if let Some(s) = name.strip_prefix("deflection_") {
        let Some((label, _, y)) = e.columns().into_iter().find(|c| c.0 == name) else {
            return fail(format!("envelope: \"deflection_{s}\" is unknown; use deflection_max, deflection_min or deflection_rms"));
        };
        let label = label.replace('_', " ");
        return Series::new(&label, "m", "speed", "rad/s", e.speed.clone(), y.clone())
            .map_err(engine_err);
    }
    per_speed(
        &e.speed,
        [
            &e.force_max,
            &e.force_min,
            &e.force_rms,
            &e.dte_max,
            &e.dte_min,
            &e.dte_rms,
        ],
        name,
        "envelope",
    )
}

fn steady_series(s: &SteadyResults, name: &str) -> RResult<Series> {
    per_speed(
        &s.speed,
        [
            &s.force_max,
            &s.force_min,
            &s.force_rms,
            &s.dte_max,
            &s.dte_min,
            &s.dte_rms,
        ],
        name,
        "steady",
    )
}

/// Register the getters, envelopes, plots and files of 1D runs and steady points.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    register_run_series(engine);
    register_run_summary(engine);
    register_run_envelopes(engine);
    register_run_files(engine, ctx);
    register_steady(engine);
    engine.register_fn("to_string", |r: &mut OnedRun| run_summary(r));
    engine.register_fn("to_debug", |r: &mut OnedRun| run_summary(r));
    engine.register_fn("to_string", |s: &mut Steady| {
        format!(
            "steady-state points: {} speeds, static force {} N",
            s.0.speed.len(),
            fmt_num(s.0.static_force)
        )
    });
}

/// The recorded quantities of a 1D run as series over time (s), and the times themselves.
fn register_run_series(engine: &mut Engine) {
    for (name, q, doc) in [
        (
            "mesh_force",
            Quantity::MeshForce,
            "Total mesh force, elastic + damping, over time (N).",
        ),
        (
            "elastic_force",
            Quantity::ElasticForce,
            "Elastic mesh force k·h(δ) over time (N).",
        ),
        (
            "dte",
            Quantity::Dte,
            "Dynamic transmission error x = r_b1θ1 + r_b2θ2 over time (m).",
        ),
        (
            "dte_velocity",
            Quantity::DteVelocity,
            "DTE velocity over time (m/s).",
        ),
        (
            "deflection",
            Quantity::Deflection,
            "Mesh deflection δ = x − e over time (m).",
        ),
        ("speed", Quantity::Speed, "Pinion speed over time (rad/s)."),
        (
            "phase",
            Quantity::Phase,
            "Mesh phase over time (fraction of a mesh period).",
        ),
        (
            "contact",
            Quantity::Contact,
            "Contact state over time: 1 drive, 0 none, −1 back.",
        ),
    ] {
        getter(
            engine,
            "oned_results",
            name,
            "series",
            doc,
            move |r: &mut OnedRun| r.series(q),
        );
    }
    getter(
        engine,
        "oned_results",
        "time",
        "series",
        "Times of the recorded samples (s).",
        |r: &mut OnedRun| Series::on_time("time", "s", &r.time, Arc::clone(&r.time)),
    );
}

/// The summary of a 1D run: forces (N), shares (0–1), natural frequency (Hz), the run record;
/// dimensioned numbers come back as quantities.
fn register_run_summary(engine: &mut Engine) {
    #[rustfmt::skip]
    let numbers: [QRow<OnedRun>; 10] = [
        ("dynamic_factor", "", "Largest total mesh force / static force (–).", |r| r.results.dynamic_factor),
        ("static_force", "N", "Static mesh force T/r_b1 (N).", |r| r.results.static_force),
        ("max_force", "N", "Largest total mesh force (N).", |r| r.results.max_force),
        ("min_force", "N", "Smallest total mesh force (N).", |r| r.results.min_force),
        ("contact_loss_share", "", "Share of time without contact (0–1).", |r| r.results.contact_loss_share),
        ("back_contact_share", "", "Share of time in back-flank contact (0–1).", |r| r.results.back_contact_share),
        ("natural_frequency", "Hz", "Mesh natural frequency at the initial torque (Hz).", |r| r.results.natural_frequency),
        ("step", "s", "Time step (s).", |r| r.results.run.step),
        ("mesh_power_loss", "W", "Mean mesh power loss of the tooth friction over the run (W; 0 without `friction`).", |r| r.results.mesh_power_loss),
        ("input_power", "W", "Mean input power T·ω1 over the run (W; computed with `friction`, else 0).", |r| r.results.input_power),
    ];
    qgetters(engine, "oned_results", &numbers);
    getter(
        engine,
        "oned_results",
        "steps",
        "int",
        "Steps taken.",
        |r: &mut OnedRun| r.results.run.steps as INT,
    );
    #[rustfmt::skip]
    let flags: [Row<OnedRun, bool>; 1] = [
        ("interrupted", "True when Ctrl-C stopped the run (results partial).", |r| r.results.run.interrupted),
    ];
    for (name, doc, f) in flags {
        getter(engine, "oned_results", name, "bool", doc, f);
    }
    register_record_getters::<OnedRun>(engine, "oned_results", |r| &r.results.run);
}

/// `r.envelope(name)` and `r.plot(what)`.
fn register_run_envelopes(engine: &mut Engine) {
    def(engine, "envelope", &["r: &mut oned_results", "name: string", "series"],
        "Per-mesh-cycle envelope against pinion speed (rad/s): force_max, force_min, force_rms (N), dte_max, dte_min, dte_rms, deflection_max, deflection_min, deflection_rms (m).",
        |r: &mut OnedRun, name: &str| envelope_series(&r.results, name));
    def(engine, "plot", &["r: &mut oned_results", "what: string", "plot"],
        "Plot a recorded quantity over time (e.g. \"mesh_force\"), or \"envelope\": mesh-force max/min/RMS per mesh cycle against pinion speed (rpm).",
        |r: &mut OnedRun, what: &str| -> RResult<super::api_plot::Plot> {
            if what == "envelope" {
                let curves: Vec<Series> = ["force_max", "force_rms", "force_min"]
                    .iter().map(|n| envelope_series(&r.results, n).map(|s| over_rpm(&s))).collect::<RResult<_>>()?;
                let mut p = crate::plot::LinePlot::from_series(&curves);
                p.title = "1D mesh force per mesh cycle".into();
                p.y_label = "mesh force (N)".into();
                return Ok(super::api_plot::Plot(p));
            }
            let Some(q) = Quantity::from_name(what) else {
                return fail(format!("plot: \"{what}\" is unknown; use mesh_force, elastic_force, dte, dte_velocity, deflection, speed, phase, contact or envelope"));
            };
            Ok(super::api_plot::Plot(crate::plot::LinePlot::from_series(&[r.series(q)?])))
        });
}

/// `r.to_csv(path)` and `r.to_json(path)`.
fn register_run_files(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "to_csv", &["r: &mut oned_results", "path: string", "string"],
        "Write the recorded series as CSV (time and one column per quantity); returns the path written.",
        move |r: &mut OnedRun, path: &str| super::api_plot::save_bytes(&c, path, r.results.to_csv().as_bytes()));
    let c = Arc::clone(ctx);
    def(engine, "to_json", &["r: &mut oned_results", "path: string", "string"],
        "Write the run (summaries, warnings, envelopes and recorded series) as JSON; non-finite numbers (a diverged run) become the strings \"NaN\", \"Infinity\", \"-Infinity\" as in to_json(value, path), with a warning; returns the path written.",
        move |nc: NativeCallContext, r: &mut OnedRun, path: &str| -> RResult<String> {
            let value = rhai::serde::to_dynamic(&*r.results)?;
            let mut w = super::api_json::JsonWriter { refuse: false, encoded: 0, first: None };
            let json = super::api_json::to_value(&value, "", &mut w)?;
            let text = serde_json::to_string(&json).map_err(engine_err)?;
            let written = super::api_plot::save_bytes(&c, path, text.as_bytes())?;
            if let Some(first) = w.first {
                super::warn_call(&c, &nc, &format!("to_json: wrote {} non-finite numbers as the strings \"NaN\", \"Infinity\", \"-Infinity\" (the first at {first}); read them back with read_json(path, #{{ non_finite: \"keep\" }})", w.encoded));
            }
            Ok(written)
        });
}

/// The `steady_results` series over speed (rad/s) and their plot.
fn register_steady(engine: &mut Engine) {
    for (name, doc) in [
        ("force_max", "Largest total mesh force per speed (N)."),
        ("force_min", "Smallest total mesh force per speed (N)."),
        ("force_rms", "RMS of the total mesh force per speed (N)."),
        ("dte_max", "Largest DTE per speed (m)."),
        ("dte_min", "Smallest DTE per speed (m)."),
        ("dte_rms", "RMS DTE per speed (m)."),
    ] {
        getter(
            engine,
            "steady_results",
            name,
            "series",
            doc,
            move |s: &mut Steady| steady_series(&s.0, name),
        );
    }
    type Field = fn(&SteadyResults) -> &Vec<f64>;
    let ratios: [(&str, &str, &str, Field); 2] = [
        (
            "dynamic_factor",
            "dynamic factor",
            "Dynamic factor per speed (–) over speed (rad/s).",
            |s| &s.dynamic_factor,
        ),
        (
            "contact_loss_share",
            "contact loss share",
            "Share of the measured window without contact (0–1) over speed (rad/s).",
            |s| &s.contact_loss_share,
        ),
    ];
    for (name, label, doc, field) in ratios {
        getter(
            engine,
            "steady_results",
            name,
            "series",
            doc,
            move |s: &mut Steady| -> RResult<Series> {
                Series::new(
                    label,
                    "",
                    "speed",
                    "rad/s",
                    s.0.speed.clone(),
                    field(&s.0).clone(),
                )
                .map_err(engine_err)
            },
        );
    }
    def(engine, "plot", &["s: &mut steady_results", "plot"],
        "Plot the steady-state mesh-force max and min against pinion speed (rpm), in the order the speeds were run.",
        |s: &mut Steady| {
            let curves: Vec<Series> = ["force_max", "force_min"].iter().filter_map(|n| steady_series(&s.0, n).ok()).map(|x| over_rpm(&x)).collect();
            let mut p = crate::plot::LinePlot::from_series(&curves);
            p.title = "steady-state mesh force".into();
            p.y_label = "mesh force (N)".into();
            super::api_plot::Plot(p)
        });
}
