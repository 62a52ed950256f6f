//! Checks, plans and limits of a 1D run: its parameter ranges, the step count, the static
//! state, the divergence limit, the dynamic factor and the warnings on its inputs and step.

use super::newmark::{InitialState, OnedParams, DIVERGENCE_FACTOR};
use super::prepare::Mesh;
use super::results::Divergence;
use super::{OnedError, OnedModel};
use crate::sweep::SpeedProfile;
use std::f64::consts::PI;

/// Elastic force k·h(δ) and contact state at `phase`, `torque` (used for initial states).
pub(crate) fn mesh_law(mesh: &Mesh, delta: f64, phase: f64, torque: f64) -> (f64, i8) {
    if let Some(fdf) = &mesh.fdf {
        let p = fdf.state(delta, phase, torque, mesh.b);
        return (p.f, p.s.signum() as i8);
    }
    if delta > mesh.b {
        (mesh.kd.eval(phase, torque) * (delta - mesh.b), 1)
    } else if delta < -mesh.b {
        (mesh.kb.eval(phase, torque) * (delta + mesh.b), -1)
    } else {
        (0.0, 0)
    }
}

/// Static equilibrium δ (m) at phase `phase` under static force `force` (N) and `torque` (N·m).
pub(crate) fn static_deflection(mesh: &Mesh, phase: f64, torque: f64, force: f64) -> f64 {
    if let Some(fdf) = &mesh.fdf {
        // With tooth friction the drive flank carries F/(1 + Λ) (THEORY.md §A.11).
        let drive = if force > 0.0 {
            force / (1.0 + mesh.friction_factor(phase))
        } else {
            force
        };
        return fdf.static_deflection(phase, torque, drive, mesh.b);
    }
    if force > 0.0 {
        // With tooth friction the drive flank carries F/(1 + Λ) (THEORY.md §A.11).
        mesh.b + force / (mesh.kd.eval(phase, torque) * (1.0 + mesh.friction_factor(phase)))
    } else if force < 0.0 {
        -mesh.b + force / mesh.kb.eval(phase, torque)
    } else {
        0.0
    }
}

/// Step count and step (s) for `spm` steps per mesh period at the top speed of `speed`.
pub(crate) fn plan(speed: &SpeedProfile, teeth: u32, spm: f64) -> (usize, f64) {
    let duration = speed.duration();
    let f_mesh = teeth as f64 * speed.max_speed() / (2.0 * PI);
    let n = (duration * f_mesh * spm).ceil().max(1.0);
    let n = if n < 1e15 {
        n as usize
    } else {
        usize::MAX >> 1
    };
    (n, duration / n as f64)
}

pub(crate) fn check_params(p: &OnedParams) -> Result<(), OnedError> {
    let spm = p.steps_per_mesh.unwrap_or(1.0);
    if !(1.0..=1e5).contains(&spm) {
        return Err(OnedError::Param {
            what: "steps_per_mesh",
            value: spm,
            range: "1–100000 steps per mesh period",
        });
    }
    if p.record.every == 0 {
        return Err(OnedError::Param {
            what: "every",
            value: 0.0,
            range: "≥ 1 step",
        });
    }
    if let InitialState::Given { dte, velocity } = p.initial {
        for (what, v) in [("initial dte", dte), ("initial velocity", velocity)] {
            if !v.is_finite() {
                return Err(OnedError::Param {
                    what,
                    value: v,
                    range: "finite (m, m/s)",
                });
            }
        }
    }
    Ok(())
}

/// Dynamic factor: the extreme total force on the loaded side over the static force (1):
/// max/F for F > 0, min/F for F < 0 (back-flank drive), NaN for F = 0.
pub(crate) fn dynamic_factor(max: f64, min: f64, static_force: f64) -> f64 {
    if static_force > 0.0 {
        max / static_force
    } else if static_force < 0.0 {
        min / static_force
    } else {
        f64::NAN
    }
}

/// Divergence limit on |δ| (m): `DIVERGENCE_FACTOR` × (half backlash + largest static
/// deflection + largest |e| + |x0|), where `force` is the largest |static force| (N).
pub(crate) fn divergence_limit(mesh: &Mesh, force: f64, x0: f64) -> f64 {
    DIVERGENCE_FACTOR * (mesh.b + force.abs() / mesh.k_range.0 + mesh.e_max + x0.abs()).max(1e-12)
}

/// Warnings on the model's inputs (an STE table that the excitation ignores).
pub(crate) fn input_warnings(model: &OnedModel) -> Vec<String> {
    let mut w: Vec<String> = (model.ste.is_some()
        && model.excitation == super::Excitation::Parametric)
        .then(|| {
            "an STE table is given but the excitation is `parametric`; the STE is ignored (use `ste` or `both`)".to_string()
        })
        .into_iter()
        .collect();
    w.extend(model.friction.as_ref().and_then(|f| f.warning()));
    w
}

/// A warning of steady-state runs when the mesh opened (`open_steps` > 0) at fewer than 128
/// steps per mesh period: the KS1991 case at Ω = 1 reads its peak-to-peak deflection 3 % low at
/// 64 (THEORY.md §E.1).
pub(crate) fn impact_warning(open_steps: usize, spm: f64) -> Option<String> {
    (open_steps > 0 && spm < 128.0).then(|| {
        format!("the mesh lost contact in {open_steps} steps at {spm} steps per mesh period; impacts need 128–256 steps per mesh period for about 1e-3 accuracy")
    })
}

/// A warning when `spm` steps per mesh period at the top speed `top_speed` (rad/s) is
/// coarser than 16 (the mesh stiffness variation is then poorly resolved).
pub(crate) fn coarse_warning(spm: f64, top_speed: f64) -> Option<String> {
    (spm < 16.0).then(|| {
        format!(
            "{spm} steps per mesh period at the top speed {:.1} rpm is coarser than 16; the mesh stiffness variation is poorly resolved",
            top_speed / crate::units::RPM
        )
    })
}

/// Warnings on the step size: coarse for the mesh period or for the stiffest natural frequency.
pub(crate) fn step_warnings(mesh: &Mesh, dt: f64, spm: f64, top_speed: f64) -> Vec<String> {
    let mut w: Vec<String> = coarse_warning(spm, top_speed).into_iter().collect();
    let omega = (mesh.k_range.1 / mesh.m).sqrt();
    let per_period = 2.0 * PI / (omega * dt);
    if per_period < 20.0 {
        w.push(format!(
            "the step {dt:.3e} s gives {per_period:.1} steps per period of the stiffest mesh natural frequency {:.1} Hz (fewer than 20: Newmark period error above 0.8 %); use at least {:.0} steps per mesh period",
            omega / (2.0 * PI),
            (spm * 20.0 / per_period).ceil()
        ));
    }
    w
}

/// The divergence of a step at time `t` (s), speed `w` (rad/s) with deflection `delta` beyond
/// `limit` (m); out of line, off the step loop's path.
#[cold]
#[inline(never)]
pub(crate) fn diverged(t: f64, w: f64, delta: f64, limit: f64) -> Divergence {
    Divergence {
        time: t,
        speed: w,
        quantity: "mesh deflection".to_string(),
        value: delta,
        limit,
    }
}
