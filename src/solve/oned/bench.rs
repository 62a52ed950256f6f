//! The paper's 1D run-up as a benchmark (the crate's paper example, `crate::examples`), and a
//! plain RK4 reference integrator of the same equation (same step, same tables) that gives the
//! benchmark figure a reference and the tests an independent integrator.

use super::floor::floor_runup;
use super::newmark::{mesh_law, plan, static_deflection};
use super::prepare::Mesh;
use super::{simulate, OnedError, OnedModel, OnedParams, Record};
use crate::control::Control;
use crate::sweep::{SpeedClock, SpeedProfile};
use std::f64::consts::PI;

/// The 1D model of the crate's paper example (`crate::examples::paper_oned`: the LTCA mesh
/// stiffness of the paper pair at 100 N·m, I1 = I2 = 0.0115 kg·m², ζ = 0.05, no backlash),
/// built once per process so that a case times the run only.
pub(super) fn paper_model() -> Result<&'static OnedModel, String> {
    static MODEL: std::sync::OnceLock<Result<OnedModel, String>> = std::sync::OnceLock::new();
    MODEL
        .get_or_init(|| {
            let pair = crate::examples::paper_pair(0.0).map_err(|e| e.to_string())?;
            crate::examples::paper_oned(&pair, 100.0).map_err(|e| e.to_string())
        })
        .as_ref()
        .map_err(|e| e.clone())
}

/// The paper's 1D run-up (1000→15000 rpm in 10 s).
pub(crate) fn paper_sweep() -> SpeedProfile {
    SpeedProfile::Runup {
        from: 1000.0 * crate::units::RPM,
        to: 15000.0 * crate::units::RPM,
        duration: 10.0,
    }
}

/// A benchmark case running the floor loop ([`floor_runup`]) of the paper run-up at 32 steps
/// per mesh period, recording the DTE and the total mesh force when `record`.
fn floor_case(record: bool) -> crate::bench::Case {
    crate::bench::Case {
        name: if record {
            "oned-floor-recording"
        } else {
            "oned-floor-summaries"
        },
        what: if record {
            "reference: the paper's 1D run-up by the hand-written floor loop (same model, same step), recording force and DTE"
        } else {
            "reference: the paper's 1D run-up by the hand-written floor loop (same model, same step), recording nothing"
        },
        target: None,
        run: Box::new(move || {
            let t0 = std::time::Instant::now();
            match paper_model().and_then(|m| floor_runup(m, &paper_sweep(), 32.0, record)) {
                Ok(r) => format!(
                    "{} steps, {:.1} M steps/s, {} samples of force and {} of DTE, max force {:.3} N, min force {:.3} N",
                    r.steps,
                    r.steps as f64 / t0.elapsed().as_secs_f64() / 1e6,
                    r.force.len(),
                    r.dte.len(),
                    r.max_force,
                    r.min_force
                ),
                Err(e) => format!("error: {e}"),
            }
        }),
    }
}

/// The paper's case-2 1D models (`(secant, fdf)`): the pair with the flexible-shaft
/// misalignment of the paper gearbox at 100 N·m, the secant law of the LTCA there and the FDF
/// law of the LTCA's STE table at 25–400 N·m with that misalignment (THEORY.md §A.9). Built
/// once per process.
fn misaligned_models() -> Result<&'static (OnedModel, OnedModel), String> {
    static MODELS: std::sync::OnceLock<Result<(OnedModel, OnedModel), String>> =
        std::sync::OnceLock::new();
    MODELS
        .get_or_init(|| {
            let gb = crate::examples::paper().map_err(|e| e.to_string())?;
            let sys = gb.assemble().map_err(|e| e.to_string())?;
            let f = gb
                .flexible_misalignment(&sys, 0, 100.0)
                .map_err(|e| e.to_string())?;
            let pair = crate::examples::paper_pair(0.0).map_err(|e| e.to_string())?;
            let torques = [25.0, 50.0, 75.0, 100.0, 150.0, 200.0, 300.0, 400.0];
            let fdf = crate::examples::paper_oned_fdf(&pair, 100.0, &torques, f)?;
            let mut secant = fdf.clone();
            secant.law = super::MeshLaw::Secant;
            let r = crate::stiffness::ste(
                &pair,
                &crate::stiffness::SteOptions {
                    torque: 100.0,
                    misalignment: f,
                    ..Default::default()
                },
            )
            .map_err(|e| e.to_string())?;
            secant.stiffness = super::MeshStiffness::Table(
                crate::table::PhaseTable::new(vec![100.0], r.k.len(), r.k)
                    .map_err(|e| e.to_string())?,
            );
            Ok((secant, fdf))
        })
        .as_ref()
        .map_err(|e| e.clone())
}

/// A benchmark case running one of the misaligned models (`fdf` false: the secant one).
fn misaligned_case(fdf: bool) -> crate::bench::Case {
    let sweep = SpeedProfile::Runup {
        from: 1000.0 * crate::units::RPM,
        to: 15000.0 * crate::units::RPM,
        duration: 10.0,
    };
    crate::bench::Case {
        name: if fdf {
            "oned-runup-paper-misaligned-fdf"
        } else {
            "oned-runup-paper-misaligned-secant"
        },
        what: if fdf {
            "the paper's case-2 1D run-up (misaligned STE) with the FDF law of an 8-row STE table, 32 steps/mesh, recording force and DTE"
        } else {
            "the paper's case-2 1D run-up (misaligned STE) with the secant law (eq. 4), 32 steps/mesh, recording force and DTE"
        },
        target: None,
        run: Box::new(move || {
            match misaligned_models().and_then(|(s, f)| {
                timed_run(if fdf { f } else { s }, &sweep, Record::forces_and_dte())
            }) {
                Ok((r, secs)) => format!(
                    "{} steps, {:.1} M steps/s, max force {:.1} N, dynamic factor {:.4}",
                    r.run.steps,
                    r.run.steps as f64 / secs / 1e6,
                    r.max_force,
                    r.dynamic_factor
                ),
                Err(e) => format!("error: {e}"),
            }
        }),
    }
}

/// [`paper_model`] with tooth friction μ = 0.05 on the paper pair's path, built once per
/// process as [`paper_model`] is, so that its case times the run only.
fn paper_model_with_friction() -> Result<&'static OnedModel, String> {
    static MODEL: std::sync::OnceLock<Result<OnedModel, String>> = std::sync::OnceLock::new();
    MODEL
        .get_or_init(|| {
            let pair = crate::examples::paper_pair(0.0).map_err(|e| e.to_string())?;
            let mut m = crate::examples::paper_oned(&pair, 100.0).map_err(|e| e.to_string())?;
            m.friction = Some(crate::solve::friction::ToothFriction::of_pair(&pair, 0.05));
            Ok(m)
        })
        .as_ref()
        .map_err(|e| e.clone())
}

/// One timed run of `model` on `sweep` at 32 steps per mesh period recording `record`: the
/// results and the run's wall time (s), for the cases' "M steps/s".
fn timed_run(
    model: &OnedModel,
    sweep: &SpeedProfile,
    record: Record,
) -> Result<(super::OnedResults, f64), String> {
    let params = OnedParams {
        steps_per_mesh: Some(32.0),
        record,
        ..OnedParams::default()
    };
    let t0 = std::time::Instant::now();
    let r = simulate(model, sweep, &params, &Control::none()).map_err(|e| e.to_string())?;
    Ok((r, t0.elapsed().as_secs_f64()))
}

/// Benchmark cases: the paper's 1D run-up (Newmark, recording force and DTE, and recording
/// nothing) and a plain RK4 loop of the same equation.
pub fn bench_cases() -> Vec<crate::bench::Case> {
    use crate::bench::Case;
    use crate::sweep::SpeedProfile;
    use crate::units::RPM;
    let sweep = || SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 15000.0 * RPM,
        duration: 10.0,
    };
    vec![
        Case {
            name: "oned-runup-paper",
            what:
                "1D run-up 1000→15000 rpm in 10 s, z1 = 28, 32 steps/mesh, recording force and DTE",
            target: Some(0.15),
            run: Box::new(move || {
                match paper_model().and_then(|m| timed_run(m, &sweep(), Record::forces_and_dte())) {
                    Ok((r, s)) => {
                        format!(
                            "{} steps, {:.1} M steps/s, {} B/sample, {:.1} MB recorded, max force {:.3} N, dynamic factor {:.4}",
                            r.run.steps,
                            r.run.steps as f64 / s / 1e6,
                            r.bytes_per_sample(),
                            r.recorded_bytes() as f64 / 1e6,
                            r.max_force,
                            r.dynamic_factor
                        )
                    }
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "oned-runup-paper-summaries",
            what: "the same run-up recording nothing but the summaries (compute only)",
            target: None,
            run: Box::new(move || {
                match paper_model().and_then(|m| timed_run(m, &sweep(), Record::none())) {
                    Ok((r, s)) => format!(
                        "{} steps, {:.1} M steps/s, max force {:.3} N",
                        r.run.steps,
                        r.run.steps as f64 / s / 1e6,
                        r.max_force
                    ),
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "oned-runup-paper-friction",
            what: "the oned-runup-paper run-up with tooth friction μ = 0.05 (THEORY.md §A.11)",
            target: None,
            run: Box::new(move || {
                match paper_model_with_friction()
                    .and_then(|m| timed_run(m, &sweep(), Record::forces_and_dte()))
                {
                    Ok((r, s)) => format!(
                        "{} steps, {:.1} M steps/s, max force {:.3} N, mean mesh power loss {:.1} W of {:.1} W",
                        r.run.steps,
                        r.run.steps as f64 / s / 1e6,
                        r.max_force,
                        r.mesh_power_loss,
                        r.input_power
                    ),
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "oned-runup-paper-rk4",
            what: "reference: the same run-up by a plain RK4 loop (same step, same tables)",
            target: None,
            run: Box::new(move || {
                let t0 = std::time::Instant::now();
                match paper_model()
                    .and_then(|m| rk4_reference(m, &sweep(), 32).map_err(|e| e.to_string()))
                {
                    Ok(r) => {
                        let s = t0.elapsed().as_secs_f64();
                        format!(
                            "{} steps of {:.3e} s, {:.1} M steps/s, max force {:.3} N, max DTE {:.4e} m",
                            r.force.len() - 1,
                            r.dt,
                            (r.force.len() - 1) as f64 / s / 1e6,
                            r.force.iter().copied().fold(f64::NAN, f64::max),
                            r.dte.iter().copied().fold(f64::NAN, f64::max)
                        )
                    }
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        misaligned_case(false),
        misaligned_case(true),
        floor_case(false),
        floor_case(true),
    ]
}

/// A plain RK4 integration of the same equation, same step, same tables (for tests and the
/// benchmark's reference figure): recorded DTE (m) and total mesh force (N) at every step.
pub(crate) struct Rk4Run {
    /// Step (s).
    pub dt: f64,
    /// DTE at every step (m).
    pub dte: Vec<f64>,
    /// Total mesh force at every step (N).
    pub force: Vec<f64>,
}

/// Integrate `model` through `speed` with classical RK4 at `spm` steps per mesh period.
pub(crate) fn rk4_reference(
    model: &OnedModel,
    speed: &SpeedProfile,
    spm: usize,
) -> Result<Rk4Run, OnedError> {
    speed.validate()?;
    let mesh = Mesh::new(model)?;
    let (n, dt) = plan(speed, mesh.teeth, spm as f64);
    let zf = mesh.teeth as f64 / (2.0 * PI);
    let mut clock = SpeedClock::new(speed);
    let torque_at = |t: f64| mesh.const_torque.unwrap_or_else(|| model.torque.torque(t));
    // Acceleration and total mesh force at (t, x, v).
    let mut rhs = |t: f64, x: f64, v: f64| {
        let (theta, w, _) = clock.at(t);
        let phase = zf * theta;
        let tq = torque_at(t);
        let (e, de) = mesh.exc.eval(phase, tq);
        let rel = v - de * zf * w;
        let (el, _) = mesh_law(&mesh, x - e, phase, tq);
        let f = el + mesh.c * rel;
        ((tq / mesh.r_b1 - f) / mesh.m, f)
    };
    let tq0 = torque_at(0.0);
    let (e0, de0) = mesh.exc.eval(0.0, tq0);
    let mut x = e0 + static_deflection(&mesh, 0.0, tq0, tq0 / mesh.r_b1);
    let mut v = de0 * zf * speed.speed(0.0);
    let mut dte = Vec::with_capacity(n + 1);
    let mut force = Vec::with_capacity(n + 1);
    dte.push(x);
    force.push(rhs(0.0, x, v).1);
    for i in 0..n {
        let t = i as f64 * dt;
        let h = 0.5 * dt;
        let (a1, _) = rhs(t, x, v);
        let (a2, _) = rhs(t + h, x + h * v, v + h * a1);
        let (a3, _) = rhs(t + h, x + h * (v + h * a1), v + h * a2);
        let (a4, _) = rhs(t + dt, x + dt * (v + h * a2), v + dt * a3);
        x += dt * (v + dt / 6.0 * (a1 + a2 + a3));
        v += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        dte.push(x);
        force.push(rhs(t + dt, x, v).1);
    }
    Ok(Rk4Run { dt, dte, force })
}
