//! Tooth friction in the 1D model (THEORY.md §A.11): ISO/TR 14179-2's mean mesh loss, the
//! single-pair friction torque, the energy audit with friction, and the bad inputs.

use super::energy::{rattle_model, rattle_speed};
use super::run_for;
use crate::control::Control;
use crate::geometry::{Gear, GearSpec, Pair, PairSpec};
use crate::solve::friction::{ContactPath, ToothFriction};
use crate::solve::oned::*;
use crate::sweep::TorqueProfile;
use crate::units::RPM;

/// A spur pair z1 = 20, z2 = 40, m = 3 mm, b = 20 mm, α = 20° (ε_α ≈ 1.64).
pub(super) fn spur_pair() -> Pair {
    let spec = |teeth| GearSpec {
        teeth,
        normal_module: 3e-3,
        face_width: 20e-3,
        ..GearSpec::default()
    };
    let p = Gear::new(&spec(20)).unwrap();
    let w = Gear::new(&spec(40)).unwrap();
    Pair::new(p, w, &PairSpec::default()).unwrap()
}

/// The 1D model of `pair` at 100 N·m with constant stiffness 3e8 N/m, ζ = `zeta`, inertias
/// `i1`, `i2` (kg·m²) and friction μ = `mu`.
fn model(pair: &Pair, mu: f64, zeta: f64, i1: f64, i2: f64) -> OnedModel {
    OnedModel {
        inertia1: i1,
        inertia2: i2,
        base_radius1: pair.pinion.base_radius,
        base_radius2: pair.wheel.base_radius,
        teeth1: pair.pinion.teeth,
        stiffness: MeshStiffness::Constant(3e8),
        back_stiffness: None,
        excitation: Excitation::Parametric,
        ste: None,
        damping: Damping::Ratio(zeta),
        backlash: 0.0,
        torque: TorqueProfile::Constant(100.0),
        friction: Some(ToothFriction::of_pair(pair, mu)),
        law: crate::solve::oned::MeshLaw::Secant,
    }
}

fn run(m: &OnedModel, w: f64, cycles: f64, record: Record) -> OnedResults {
    let p = OnedParams {
        record,
        ..OnedParams::default()
    };
    simulate(m, &run_for(m, w, cycles), &p, &Control::none()).unwrap()
}

#[test]
fn steady_mean_loss_is_iso_s_mu_h_v_p() {
    // ISO/TR 14179-2: P_V = μ·H_V·P under the load shared equally in double contact (the
    // model's share) and the nominal normal force T/r_b1. The run differs from it by the
    // normal force the friction moments themselves change, N = F/(1 + Λ(φ)) (first order in μ:
    // at most about μ·g_α/r_b1, partly cancelling between approach and recess: measured
    // −0.36 % at μ = 0.05, −0.03 % at μ = 0.01) and by the ringing the jump of Λ at the pitch
    // point starts (ζ = 0.05, 1500 rpm: mesh frequency 0.1 of the contact mode): 2 % is the
    // issue's bound. At μ = 0.01 the first-order term is five times smaller: 0.5 %.
    let pair = spur_pair();
    let hv = ContactPath::of_pair(&pair).iso_loss_factor();
    let (i1, i2) = (pair.pinion.polar_inertia(), pair.wheel.polar_inertia());
    for (mu, tol) in [(0.05, 0.02), (0.01, 0.005)] {
        let m = model(&pair, mu, 0.05, i1, i2);
        let w = 1500.0 * RPM;
        let r = run(&m, w, 400.0, Record::none());
        let p = 100.0 * w;
        // The mean of T·ω1 over the steps: the sum of ~1e5 equal terms, roundoff only.
        assert!((r.input_power / p - 1.0).abs() < 1e-9, "{}", r.input_power);
        let dev = r.mesh_power_loss / (mu * hv * p) - 1.0;
        println!(
            "μ {mu}: H_V {hv:.5}, loss {:.3} W vs μH_VP {:.3} W ({:+.3} %), energy error {:.2e}",
            r.mesh_power_loss,
            mu * hv * p,
            100.0 * dev,
            r.run.energy.energy_error
        );
        assert!(dev.abs() < tol, "μ {mu}: {dev}");
        // The audit closes with the friction's work in it (roundoff: ~1e-12 of the swing; the
        // issue-13 bound 1e-9), and friction did work on the vibration.
        assert!(r.run.energy.energy_error < 1e-9, "{:?}", r.run.energy);
        assert!(r.run.energy.friction_work != 0.0);
    }
    // Without friction the loss is zero and the run is the frictionless one to the bit.
    let mut m = model(&pair, 0.05, 0.05, i1, i2);
    let with = run(&m, 1500.0 * RPM, 20.0, Record::none());
    m.friction = None;
    let without = run(&m, 1500.0 * RPM, 20.0, Record::none());
    assert_eq!(
        (without.mesh_power_loss, without.run.energy.friction_work),
        (0.0, 0.0)
    );
    assert!(with.max_force != without.max_force);
    // μ = 0 through the friction loop: the same arithmetic (factor exactly 1), bit for bit.
    let zero = model(&pair, 0.0, 0.05, i1, i2);
    let z = run(&zero, 1500.0 * RPM, 20.0, Record::none());
    assert_eq!(z.max_force, without.max_force);
    assert_eq!(z.run.energy.input_work, without.run.energy.input_work);
}

#[test]
fn a_single_pair_carries_the_pinion_s_friction_torque_balance() {
    // A heavy wheel (I2 = 1e4·I1): the DTE equation reduces to the pinion's torque balance
    // T1 = N·r_b1 − M1 = N·(r_b1 + σμℓ1) (M1 = −σμNℓ1, §A.11), so in single contact (one pair
    // at ℓ1) the quasi-static normal force is N = T1/(r_b1 + σμℓ1). At 20 rpm the mesh runs at
    // 1e-3 of the contact mode and ζ = 0.7 damps the ringing: the dynamic part is below 1e-5
    // of N; the light pinion's share I1/I2 = 1e-4 of the wheel term: tolerance 2e-4.
    let pair = spur_pair();
    let path = ContactPath::of_pair(&pair);
    let mu = 0.1;
    let m = model(&pair, mu, 0.7, 1e-3, 10.0);
    let r = run(&m, 20.0 * RPM, 3.0, Record::all());
    let eps = path.contact_ratio();
    let (mut checked, mut near_pitch) = (0, 0);
    for (i, (&ph, &n)) in r.phase.iter().zip(&r.elastic_force).enumerate() {
        // Single contact φ ∈ (ε_α − 1, 1): one pair, at ℓ1 = T1A + φ·p_bt; skip the first
        // cycle (the start) and a margin around the ends of the zone.
        if i < r.phase.len() / 3 || ph < eps - 1.0 + 0.02 || ph > 0.98 {
            continue;
        }
        let l1 = path.start + ph * path.base_pitch;
        let x = l1 - path.pitch_point;
        if x.abs() < 0.05 * path.base_pitch {
            near_pitch += 1;
            continue; // inside the smoothed band σ is not ±1
        }
        let expect = 100.0 / (pair.pinion.base_radius + x.signum() * mu * l1);
        assert!((n / expect - 1.0).abs() < 2e-4, "φ {ph}: N {n} vs {expect}");
        checked += 1;
    }
    assert!(checked > 100 && near_pitch > 0, "{checked} {near_pitch}");
}

#[test]
fn impacts_with_friction_keep_the_energy_audit_closed() {
    // Issue 13's rattle case (84 % of the steps without contact, undamped) with μ = 0.08: the
    // crossings split the DTE equation's discrete-gradient force into the physical one and the
    // friction's part, so the balance still closes to roundoff (bound 1e-3 as without friction;
    // measured ~1e-10).
    let mut m = rattle_model();
    let pair = crate::examples::paper_pair(50e-6).unwrap();
    m.friction = Some(ToothFriction::of_pair(&pair, 0.08));
    let r = simulate(
        &m,
        &rattle_speed(0.5),
        &OnedParams::default(),
        &Control::none(),
    )
    .unwrap();
    assert!(r.contact_loss_share > 0.3, "{}", r.contact_loss_share);
    assert!(r.run.energy.energy_error < 1e-6, "{:?}", r.run.energy);
    assert!(r.run.energy.friction_work != 0.0);
    assert!(r.mesh_power_loss > 0.0);
}

#[test]
fn bad_friction_inputs_are_refused_with_the_range_or_warned() {
    let pair = spur_pair();
    for mu in [-0.1, 1.2, f64::INFINITY] {
        let m = model(&pair, mu, 0.05, 1e-3, 1e-2);
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains("0–1") && e.contains("1D model: friction"), "{e}");
    }
    let mut m = model(&pair, 0.05, 0.05, 1e-3, 1e-2);
    m.friction.as_mut().unwrap().band = 0.0;
    assert!(m.validate().unwrap_err().to_string().contains("band"));
    // μ = 0.5 runs, with the warning that names the loss it causes.
    let m = model(&pair, 0.5, 0.05, 1e-3, 1e-2);
    let r = run(&m, 1500.0 * RPM, 5.0, Record::none());
    assert!(
        r.run.warnings.iter().any(|w| w.contains("above 0.3")),
        "{:?}",
        r.run.warnings
    );
}
