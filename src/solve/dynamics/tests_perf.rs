//! The fast kernels of the 3D step against the plain forms they replace (issue 19): the fused
//! modal-damping step (`Space::step_solve`, THEORY.md §E.1 "Modal damping in the step") against
//! the two-pass residual-then-Woodbury form with serial sums, and the probes' multi-accumulator
//! functionals against the serial ones. The same algebra in another order, so the runs agree to
//! roundoff.

use super::space::PLAIN_LOWRANK;
use super::*;
use crate::control::Control;
use crate::sweep::SpeedProfile;
use crate::units::{MM, RPM};

/// Largest |a − b| over the series, relative to the largest |a| (1 where a is all zero).
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let d = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    d / if scale > 0.0 { scale } else { 1.0 }
}

/// A run of `sys` with `params`: the modal-damping step in `form` (0 fused with the lane
/// kernels, 1 the plain two-pass form, 2 the fused algebra with serial sums), the probes with
/// serial sums when `form` is not 0.
fn run_form(
    sys: &crate::fe::System,
    sweep: &SpeedProfile,
    params: &DynamicsParams,
    form: u8,
) -> DynamicsResults {
    PLAIN_LOWRANK.with(|p| p.set(form));
    super::probes::PLAIN_PROBES.with(|p| p.set(form != 0));
    let r = simulate(sys, sweep, params, &Control::none());
    PLAIN_LOWRANK.with(|p| p.set(0));
    super::probes::PLAIN_PROBES.with(|p| p.set(false));
    r.unwrap()
}

/// [`run_form`] with the fast forms, or the plain ones when `plain`.
fn run(
    sys: &crate::fe::System,
    sweep: &SpeedProfile,
    params: &DynamicsParams,
    plain: bool,
) -> DynamicsResults {
    run_form(sys, sweep, params, u8::from(plain))
}

/// Probes of motion at the input shaft's gear (velocity, acceleration) and its torque: linear
/// functionals of (q, q̇, q̈).
fn motion_probes(sys: &crate::fe::System) -> Vec<Probe> {
    let mut p = probes::default_probes(sys);
    p.push(Probe::Node {
        shaft: "input".into(),
        position: 40.0 * MM,
        dof: Dof::Uy,
        kind: MotionKind::Velocity,
    });
    p.push(Probe::Node {
        shaft: "input".into(),
        position: 40.0 * MM,
        dof: Dof::ThetaZ,
        kind: MotionKind::Acceleration,
    });
    p.push(Probe::Section {
        shaft: "input".into(),
        position: 20.0 * MM,
        component: SectionComponent::Torque,
    });
    p
}

/// Full model with modal damping ζ = 0.03 on the modes below 1/(10Δt), one mesh (156 DOFs, 30-odd
/// damped modes) and the two-stage train (two meshes), a run-up from the static state through
/// 4000 steps.
///
/// * The lane kernels against the same fused algebra with serial sums: the same products
///   summed in another order, ~1e-16 of the state per step: 1e-12 of each series' largest
///   value for the mesh quantities, the DTE and the torque (measured ≤ 3.3e-13), 1e-10 for the
///   node motion (see below; measured 1.2e-11); 10× both for the two-mesh train.
/// * The fused algebra against the plain two-pass form (residual with the damping force, then
///   the Woodbury solve, as before issue 19): the same algebra, the slow modes' damping force
///   cancelled before the solve or after it: 100× those bounds (measured within 1.4× of the
///   lane-vs-serial differences); the damping loss of the energy audit to 1e-12 and 1e-10.
#[test]
fn fused_modal_damping_step_equals_the_plain_form_to_roundoff() {
    let sweep = SpeedProfile::Runup {
        from: 4000.0 * RPM,
        to: 6000.0 * RPM,
        duration: 4000.0 / (32.0 * 28.0 * 6000.0 / 60.0),
    };
    let one = paper_gearbox_system();
    let two = crate::fe::assemble(&crate::fe::examples::fixture_two_stage(10.0 * MM)).unwrap();
    for sys in [one, two] {
        let law = MeshLaw {
            damping: Some(MeshDamping::Ratio(0.05)),
            ..MeshLaw::table(paper_stiffness_table())
        };
        let params = DynamicsParams {
            meshes: vec![law; sys.meshes.len()],
            probes: motion_probes(&sys),
            damping: DampingModel::Modal { ratio: 0.03 },
            steps_per_mesh: Some(32.0),
            ..DynamicsParams::default()
        };
        let fast = run_form(&sys, &sweep, &params, 0);
        let serial = run_form(&sys, &sweep, &params, 2);
        let plain = run_form(&sys, &sweep, &params, 1);
        assert!(
            fast.reduction.description.contains("modal damping"),
            "{}",
            fast.reduction.description
        );
        assert!(fast.run.steps >= 4000, "{}", fast.run.steps);
        let mut worst = (0.0f64, 0.0f64);
        for ((a, s), p) in fast.probes.iter().zip(&serial.probes).zip(&plain.probes) {
            let (ds, dp) = (
                rel_diff(&s.values, &a.values),
                rel_diff(&p.values, &a.values),
            );
            eprintln!(
                "{} meshes, {}: lanes vs serial {ds:.2e}, fused vs two-pass {dp:.2e}",
                sys.meshes.len(),
                a.name
            );
            // The node velocity and acceleration are small signals carried by the modes above
            // 1/(10Δt), which stay undamped (average acceleration adds no numerical damping):
            // any reordering of a sum, even of the same algebra, moves them by ~5e-12 of their
            // largest value over 4000 steps; 1e-10 for them, 1e-12 for the mesh quantities,
            // the DTE and the section torque.
            // The two-mesh train near its first mesh's resonance amplifies roundoff about 10×
            // more (its mesh forces: 1.2e-12 between serial and lane sums of the same algebra).
            let base = if sys.meshes.len() == 1 { 1e-12 } else { 1e-11 };
            let motion = a.name.contains("velocity") || a.name.contains("acceleration");
            let tol = if motion { 100.0 * base } else { base };
            assert!(ds < tol, "{}: {ds:e}", a.name);
            assert!(dp < 100.0 * tol, "{}: {dp:e}", a.name);
            worst = (worst.0.max(ds / tol), worst.1.max(dp / tol));
        }
        eprintln!(
            "worst share of the tolerance: lanes {:.3}, two-pass {:.3} (of 100)",
            worst.0, worst.1
        );
        let (ea, es, ep) = (
            fast.run.energy.dissipated,
            serial.run.energy.dissipated,
            plain.run.energy.dissipated,
        );
        let base = if sys.meshes.len() == 1 { 1e-12 } else { 1e-11 };
        assert!((ea - es).abs() <= base * es.abs(), "{ea:e} {es:e}");
        assert!((ea - ep).abs() <= 100.0 * base * ep.abs(), "{ea:e} {ep:e}");
        assert!(ep > 0.0);
    }
}

/// The reduced paper run-up's probes (the mesh ones, the DTE, node velocity and acceleration, a
/// section torque) with the four-accumulator functionals against the serial sums: the same
/// products summed in another order, ≤ ~30 roundings of terms no larger than the value's scale,
/// so 1e-12 of each series' largest value; the probes that are no functional are bitwise equal.
#[test]
fn probe_kernels_record_the_plain_values() {
    let sys = paper_gearbox_system();
    let sweep = SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 3000.0 * RPM,
        duration: 0.02,
    };
    let mut params = paper_params(Reduction::Cutoff(20_000.0));
    params.probes = motion_probes(&sys);
    let (fast, plain) = (
        run(&sys, &sweep, &params, false),
        run(&sys, &sweep, &params, true),
    );
    for (a, b) in fast.probes.iter().zip(&plain.probes) {
        let d = rel_diff(&b.values, &a.values);
        eprintln!("{}: four lanes vs serial {d:.2e}", a.name);
        assert!(d < 1e-12, "{}: {d:e}", a.name);
    }
    assert_eq!(
        fast.probes[0].values, plain.probes[0].values,
        "the mesh force is no functional"
    );
}

/// The input speed at the samples, now evaluated after the run from the clock (issue 19: derived
/// probes out of the loop), against the run-up's closed form ω(t) = ω₀ + (ω₁ − ω₀)·t/T at the
/// sample times k·every·Δt: a linear profile, so one rounding of each formula apart, 1e-14
/// relative; and recording every 3rd step gives every 3rd sample of the run recording every step,
/// bit for bit (the same steps, the same arithmetic).
#[test]
fn speed_samples_after_the_run_follow_the_clock() {
    let sys = paper_gearbox_system();
    let (from, to, duration) = (1000.0 * RPM, 3000.0 * RPM, 0.01);
    let sweep = SpeedProfile::Runup { from, to, duration };
    let mut params = paper_params(Reduction::Cutoff(20_000.0));
    params.probes = motion_probes(&sys);
    let all = run(&sys, &sweep, &params, false);
    params.every = 3;
    let third = run(&sys, &sweep, &params, false);
    let dt = all.run.step;
    assert_eq!(all.speed.len(), all.run.steps + 1);
    for (k, w) in all.speed.iter().enumerate() {
        let t = k as f64 * dt;
        let want = from + (to - from) * t / duration;
        assert!((w - want).abs() <= 1e-14 * to, "sample {k}: {w} vs {want}");
    }
    assert_eq!(third.speed.len(), all.run.steps / 3 + 1);
    for (k, w) in third.speed.iter().enumerate() {
        assert_eq!(*w, all.speed[3 * k], "sample {k}");
    }
    for (a, b) in all.probes.iter().zip(&third.probes) {
        for (k, v) in b.values.iter().enumerate() {
            assert_eq!(*v, a.values[3 * k], "{} sample {k}", a.name);
        }
    }
}
