//! The floor of the 1D step loop: a hand-written loop of exactly the paper's 1D run-up and
//! exactly the engine's step (THEORY.md §E.1: the same Newmark predictor–corrector form, the
//! same closed-form branch solve, the same truncating periodic interpolation of the one
//! stiffness row), with nothing else: no energy audit, no divergence test, no branch counts,
//! no envelopes, no progress polling. `geardyn bench` times the engine's run against it in the
//! same invocation (`oned-floor-*`, docs/BENCHMARKS.md), and a test checks that both give the
//! same peak force, which makes it an independent reference of the engine's loop too.
//!
//! It takes the model's public data (not the engine's prepared mesh) and covers what the paper
//! run-up uses: a constant torque, the parametric excitation with one stiffness row at that
//! torque, the secant law, no friction, a run-up (constant acceleration) from t = 0.

use super::checks::plan;
use super::{Excitation, MeshLaw, MeshStiffness, OnedModel};
use crate::sweep::{SpeedProfile, TorqueProfile};
use std::f64::consts::PI;

/// What the floor loop produced.
pub(crate) struct FloorRun {
    /// Steps taken.
    pub steps: usize,
    /// Largest and smallest total mesh force over the run, the initial state included (N).
    pub max_force: f64,
    pub min_force: f64,
    /// DTE at every step with recording (m; the initial state first), else empty.
    pub dte: Vec<f64>,
    /// Total mesh force at every step with recording (N), else empty.
    pub force: Vec<f64>,
}

/// Run the floor loop of `model` through the run-up `speed` at `spm` steps per mesh period
/// at the top speed, recording the DTE and the total mesh force at every step when `record`.
/// Refuses (with what it lacks) a model or profile outside what the paper run-up uses.
pub(crate) fn floor_runup(
    model: &OnedModel,
    speed: &SpeedProfile,
    spm: f64,
    record: bool,
) -> Result<FloorRun, String> {
    let &SpeedProfile::Runup {
        from: w0,
        to: w1,
        duration,
    } = speed
    else {
        return Err("the floor loop runs a run-up (constant acceleration) only".into());
    };
    let TorqueProfile::Constant(torque) = model.torque else {
        return Err("the floor loop runs a constant torque only".into());
    };
    let MeshStiffness::Table(table) = &model.stiffness else {
        return Err("the floor loop runs a stiffness table only".into());
    };
    if model.excitation != Excitation::Parametric
        || model.law != MeshLaw::Secant
        || model.friction.is_some()
        || model.back_stiffness.is_some()
    {
        return Err(
            "the floor loop runs the paper's model only: parametric excitation, secant law, one flank stiffness, no friction".into(),
        );
    }
    model.validate().map_err(|e| e.to_string())?;
    speed.validate().map_err(|e| e.to_string())?;
    let row = table.at_torque(torque);
    let n_row = row.len();
    let (n_steps, dt) = plan(speed, model.teeth1, spm);
    // Constants of the step (§E.1): K̂ = m·a0 + c·a1, w = 1/K̂.
    let (m, c, b) = (
        model.equivalent_mass(),
        model.damping_coefficient(),
        0.5 * model.backlash,
    );
    let (half, quarter, a0) = (0.5 * dt, 0.25 * dt * dt, 4.0 / (dt * dt));
    let w = 1.0 / (m * 4.0 / (dt * dt) + c * 2.0 / dt);
    let force = torque * (1.0 / model.base_radius1);
    let zf = model.teeth1 as f64 / (2.0 * PI);
    let alpha = (w1 - w0) / duration;
    let theta_end = 0.5 * (w0 + w1) * duration;
    // The stiffness at phase φ ≥ 0: truncation, not floor (no libm call).
    let k_at = |phase: f64| {
        let s = phase * n_row as f64;
        let i = s as usize;
        let f = s - i as f64;
        let i0 = if i < n_row { i } else { i % n_row };
        let i1 = if i0 + 1 == n_row { 0 } else { i0 + 1 };
        row[i0] + f * (row[i1] - row[i0])
    };
    // Static equilibrium at phase 0 (δ = b + F/k on the drive flank, at rest).
    let k0 = k_at(0.0);
    let mut x = if force > 0.0 {
        b + force / k0
    } else if force < 0.0 {
        -b + force / k0
    } else {
        0.0
    };
    let el0 = if x > b {
        k0 * (x - b)
    } else if x < -b {
        k0 * (x + b)
    } else {
        0.0
    };
    let mut v = 0.0f64;
    let mut a = (force - el0) / m;
    let (mut fmax, mut fmin) = (el0, el0);
    let cap = if record { n_steps + 1 } else { 0 };
    let (mut dte, mut fout) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
    if record {
        dte.push(x);
        fout.push(el0);
    }
    for n in 1..=n_steps {
        let t = n as f64 * dt;
        let theta = if t < duration {
            w0 * t + 0.5 * alpha * t * t
        } else {
            theta_end + w1 * (t - duration)
        };
        let cycles = zf * theta;
        let phase = cycles - (cycles as u64) as f64;
        let k = k_at(phase);
        // Predictors, the load's share g and the free deflection s = δ̃ + g (§E.1).
        let xt = x + dt * v + quarter * a;
        let vt = v + half * a;
        let g = w * (force - c * vt);
        let s = xt + g;
        let (u, f) = if s > b {
            let wk = w * k;
            let u = (g - wk * (xt - b)) / (1.0 + wk);
            (u, k * (xt - b + u))
        } else if s < -b {
            let wk = w * k;
            let u = (g - wk * (xt + b)) / (1.0 + wk);
            (u, k * (xt + b + u))
        } else {
            (g, 0.0)
        };
        a = u * a0;
        x = xt + u;
        v = vt + half * a;
        let total = f + c * v;
        fmax = if total > fmax { total } else { fmax };
        fmin = if total < fmin { total } else { fmin };
        if record {
            dte.push(x);
            fout.push(total);
        }
    }
    Ok(FloorRun {
        steps: n_steps,
        max_force: fmax,
        min_force: fmin,
        dte,
        force: fout,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Control;
    use crate::solve::oned::{simulate, OnedParams, Record};

    #[test]
    fn the_floor_loop_gives_the_engines_run_up() {
        // The paper's 1D run-up (2.24 M steps) by the floor loop and by the engine: the same
        // model, step and arithmetic, so the peak and the least force and every recorded DTE
        // and force agree to roundoff. 1e-12 relative: the two loops order no operation
        // differently, so any difference is a different step (a changed predictor, branch
        // solve or interpolation), which shows at 1e-6 or more over this many steps.
        let model = super::super::bench::paper_model().unwrap();
        let sweep = super::super::bench::paper_sweep();
        let floor = floor_runup(model, &sweep, 32.0, true).unwrap();
        let r = simulate(
            model,
            &sweep,
            &OnedParams {
                steps_per_mesh: Some(32.0),
                record: Record::forces_and_dte(),
                ..OnedParams::default()
            },
            &Control::none(),
        )
        .unwrap();
        assert_eq!(r.run.steps, floor.steps);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(r.max_force, floor.max_force) <= 1e-12,
            "{} vs {}",
            r.max_force,
            floor.max_force
        );
        assert!(rel(r.min_force, floor.min_force) <= 1e-12);
        let (force, dte) = (&r.mesh_force, &r.dte);
        assert_eq!(
            (force.len(), dte.len()),
            (floor.force.len(), floor.dte.len())
        );
        let worst = |a: &[f64], b: &[f64]| {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            a.iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / scale
        };
        assert!(worst(force, &floor.force) <= 1e-12);
        assert!(worst(dte, &floor.dte) <= 1e-12);
        // Not a trivial run: the run-up passes the contact resonance (dynamic factor > 1.1).
        assert!(floor.max_force > 1.1 * 100.0 / model.base_radius1);
    }

    #[test]
    fn the_fused_bookkeeping_gives_the_two_pass_results() {
        // Without envelopes the stepping pass books every step itself (newmark.rs `Book`,
        // recording through `Sink`); with envelopes a second pass over the block buffer does
        // it. The KS backlash case at Ω = 1 loses contact and impacts (crossings, a carried
        // force difference q ≠ 0, runs on all branches), so both paths see every kind of step.
        // They do the same operations on the same values, so every summary, the energy audit
        // and every recorded sample must be equal exactly (0 tolerance: any difference is a
        // step booked twice, skipped or booked with another step's values).
        use crate::solve::oned::tests::{ks_model, run_for, speed_at};
        let m = ks_model(1024);
        let sp = run_for(&m, speed_at(&m, 1.0), 300.0);
        let run = |envelopes: bool, every: usize| {
            let rec = Record {
                envelopes,
                every,
                ..Record::all()
            };
            let params = OnedParams {
                steps_per_mesh: Some(64.0),
                record: rec,
                ..OnedParams::default()
            };
            simulate(&m, &sp, &params, &Control::none()).unwrap()
        };
        for every in [1, 7] {
            let (two, one) = (run(true, every), run(false, every));
            assert!(!two.envelopes.is_empty() && one.envelopes.is_empty());
            assert_eq!(one.run.steps, two.run.steps);
            assert_eq!(one.run.energy, two.run.energy);
            assert_eq!(
                (one.max_force, one.min_force),
                (two.max_force, two.min_force)
            );
            assert_eq!(one.contact_loss_share, two.contact_loss_share);
            assert_eq!(one.back_contact_share, two.back_contact_share);
            for (a, b) in [
                (&one.speed, &two.speed),
                (&one.phase, &two.phase),
                (&one.dte, &two.dte),
                (&one.dte_velocity, &two.dte_velocity),
                (&one.deflection, &two.deflection),
                (&one.elastic_force, &two.elastic_force),
                (&one.mesh_force, &two.mesh_force),
            ] {
                assert_eq!(a.len(), one.run.steps / every + 1);
                assert_eq!(a, b);
            }
            assert_eq!(one.contact, two.contact);
            // The branch counts against the recorded contact states (an independent count):
            // with every step recorded, the share of steps 1..=n in free flight.
            if every == 1 {
                let free = one.contact[1..].iter().filter(|&&c| c == 0).count();
                let steps = one.run.steps as f64;
                assert_eq!(one.contact_loss_share, free as f64 / steps);
                assert!(one.contact_loss_share > 0.1, "the KS case loses contact");
            }
        }
    }

    #[test]
    fn the_floor_loop_refuses_what_it_does_not_model() {
        let mut model = super::super::bench::paper_model().unwrap().clone();
        let sweep = super::super::bench::paper_sweep();
        model.law = MeshLaw::Tangent;
        assert!(floor_runup(&model, &sweep, 32.0, false).is_err());
        let steady = SpeedProfile::Constant {
            speed: 100.0,
            duration: 0.1,
        };
        let model = super::super::bench::paper_model().unwrap();
        assert!(floor_runup(model, &steady, 32.0, false).is_err());
    }
}
