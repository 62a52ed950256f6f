//! Tooth friction in the 3D model (THEORY.md §A.11): ISO/TR 14179-2's mean mesh loss on
//! near-rigid shafts and on the paper gearbox (single spring and 10 slices), μ = 0 to the bit,
//! the energy audit with friction, and the friction's torque against the 1D model's Λ(φ).

use super::tests::sys_of;
use super::tests_oned::{shaft_inertia, stiff_helical_spec, stiff_spur_spec};
use super::*;
use crate::control::Control;
use crate::solve::friction::{ContactPath, ToothFriction};
use crate::solve::oned::MeshStiffness;
use crate::sweep::SpeedProfile;
use crate::units::RPM;

/// A spur version of the paper pair (28/53, m = 3.175 mm, α = 20°, b = 26 mm).
fn spur_pair() -> crate::geometry::Pair {
    use crate::geometry::{Gear, GearSpec, Pair, PairSpec};
    let spec = |teeth| GearSpec {
        teeth,
        normal_module: 3.175e-3,
        face_width: 26e-3,
        ..GearSpec::default()
    };
    Pair::new(
        Gear::new(&spec(28)).unwrap(),
        Gear::new(&spec(53)).unwrap(),
        &PairSpec::default(),
    )
    .unwrap()
}

/// The paper pair (helical, or its spur version when `spur`) on shafts and bearings 1e4 times
/// stiffer (load inertia on the wheel), constant transverse stiffness 5e8 N/m, mesh damping
/// ζ = 0.05, friction μ = `mu` on the pair's path (`None`: frictionless), over `cycles` mesh
/// periods at 1500 rpm; the pair with the run.
fn stiff_run(
    spur: bool,
    mu: Option<f64>,
    cycles: f64,
) -> (DynamicsResults, crate::fe::System, crate::geometry::Pair) {
    stiff_run_at(spur, mu, cycles, 1500.0 * RPM)
}

/// [`stiff_run`] at the input speed `w` (rad/s).
fn stiff_run_at(
    spur: bool,
    mu: Option<f64>,
    cycles: f64,
    w: f64,
) -> (DynamicsResults, crate::fe::System, crate::geometry::Pair) {
    let (spec, r1, r2) = if spur {
        stiff_spur_spec(1e4)
    } else {
        stiff_helical_spec(1e4)
    };
    let sys = sys_of(&spec);
    let pair = if spur {
        spur_pair()
    } else {
        crate::examples::paper_pair(0.0).unwrap()
    };
    // The fixture carries the pair's base radii: the same path.
    assert!((pair.pinion.base_radius / r1 - 1.0).abs() < 1e-9);
    assert!((pair.wheel.base_radius / r2 - 1.0).abs() < 1e-9);
    let law = MeshLaw {
        stiffness: Some(MeshStiffness::Constant(5e8)),
        damping: Some(MeshDamping::Ratio(0.05)),
        friction: mu.map(|m| ToothFriction::of_pair(&pair, m)),
        ..MeshLaw::default()
    };
    let f_mesh = 28.0 * w / (2.0 * std::f64::consts::PI);
    let sweep = SpeedProfile::Constant {
        speed: w,
        duration: cycles / f_mesh,
    };
    let mut probes = probes::default_probes(&sys);
    probes.push(Probe::mesh("pair", MeshQuantity::Phase));
    let p = DynamicsParams {
        meshes: vec![law],
        probes,
        ..DynamicsParams::default()
    };
    (simulate(&sys, &sweep, &p, &Control::none()).unwrap(), sys, pair)
}

/// The loss factor of the model's own load share on `pair`'s path, quasi-static under the
/// nominal force: (1 + 1/u)·mean L(φ)/(μ·r_b1) from the 1D code's contacts (64 face slices for a
/// helical pair; `crate::solve::friction`), an implementation independent of the 3D one.
fn model_loss_factor(pair: &crate::geometry::Pair) -> f64 {
    let f = ToothFriction::of_pair(pair, 1.0);
    let (_, loss) = f.oned_rows(1.0, 1.0);
    let mean = loss.iter().sum::<f64>() / loss.len() as f64;
    (1.0 + pair.pinion.base_radius / pair.wheel.base_radius) * mean / pair.pinion.base_radius
}

#[test]
fn steady_3d_loss_on_stiff_shafts_is_iso_s_mu_h_v_p_and_mu_zero_is_frictionless() {
    // ISO/TR 14179-2: P_V = μ·H_V·P under the equal load share of the contacts and the nominal
    // normal force (spur: N/2 per pair in double contact, H_V's own assumption). The run differs
    // from it by the normal force the friction moments change (first order in μ, about
    // μ·g_α/r_b1, partly cancelling between approach and recess; the 1D model measured −0.36 %
    // at μ = 0.05) and by the ringing the jump at the pitch point starts (ζ = 0.05; mesh
    // frequency 700 Hz, well below the contact mode): 2 % is the bound.
    // The helical pair: H_V's bracket 1 − ε_α + ε1² + ε2² is the spur share; the equal share
    // per contact length across the face (ε_β = 0.89 here) moves it towards (ε1² + ε2²)/ε_α,
    // about 18 % more on this pair, so the helical reference is the model's share, quasi-static
    // ([`model_loss_factor`]), with the same 2 %.
    let mu = 0.05;
    let p = 100.0 * 1500.0 * RPM;
    for spur in [true, false] {
        let (r, _, pair) = stiff_run(spur, Some(mu), 300.0);
        let hv = ContactPath::of_pair(&pair).iso_loss_factor();
        let href = if spur { hv } else { model_loss_factor(&pair) };
        // T·ω at a constant torque and speed: the mean of equal terms, roundoff only.
        assert!((r.input_power / p - 1.0).abs() < 1e-9, "{}", r.input_power);
        let dev = r.mesh_power_loss / (mu * href * p) - 1.0;
        println!(
            "stiff shafts, spur {spur}: H_V {hv:.5}, model share {:.5}, loss {:.3} W vs {:.3} W ({:+.3} %), energy error {:.2e}, friction work {:.3e} J",
            model_loss_factor(&pair),
            r.mesh_power_loss,
            mu * href * p,
            100.0 * dev,
            r.run.energy.energy_error,
            r.run.energy.friction_work
        );
        assert!(dev.abs() < 0.02, "{spur}: {dev}");
        if spur {
            // The spur share is H_V's: the two references agree (phase grid, band: 1e-3).
            assert!((model_loss_factor(&pair) / hv - 1.0).abs() < 1e-3);
        }
        // The audit books the friction's work −½(Gₙ + G₊)ᵀΔx with the loads the steps
        // carried, and friction did work. The frictionless stiff run's own residual (the
        // 1e4-stiffer shafts' roundoff) sets the bound: 1e-6.
        assert!(r.run.energy.energy_error < 1e-6, "{:?}", r.run.energy);
        assert!(r.run.energy.friction_work != 0.0);
    }
    // μ = 0 through the friction code (zero loads subtracted): the frictionless run to the bit.
    let (zero, ..) = stiff_run(false, Some(0.0), 40.0);
    let (none, ..) = stiff_run(false, None, 40.0);
    println!("frictionless stiff run: energy error {:.2e}", none.run.energy.energy_error);
    assert_eq!(zero.probes, none.probes);
    assert_eq!(zero.run.energy, none.run.energy);
    assert_eq!((none.mesh_power_loss, none.input_power), (0.0, 0.0));
    assert_eq!(zero.mesh_power_loss, 0.0);
    let (with, ..) = stiff_run(false, Some(mu), 40.0);
    assert!(with.probes[0].values != none.probes[0].values);
}

#[test]
fn the_3d_friction_torque_on_stiff_shafts_is_the_1d_model_s() {
    // On near-rigid shafts the 3D pair turns as the 1D model's two rotors, so the friction
    // moments about the axes change the transverse normal force as in 1D: quasi-statically
    // N(φ) = F/(1 + Λ(φ)) with F = T1/r_b1 and Λ of the rotors' inertias (THEORY.md §A.11).
    // Compared: N_μ − N_0 of the 3D runs (f·cos β_b, the same steps) against F/(1 + Λ) − F,
    // after the first 30 % (the start-up ringing), at 100 rpm (mesh frequency 47 Hz against the
    // 1.6 kHz contact mode: quasi-static). The rest: the ringing the jumps of Λ (pitch point,
    // contact-count changes) start, damped by ζ = 0.05 within a few ms; 10 % of the RMS.
    let (with, sys, pair) = stiff_run_at(true, Some(0.05), 20.0, 100.0 * RPM);
    let (without, ..) = stiff_run_at(true, None, 20.0, 100.0 * RPM);
    let fr = ToothFriction::of_pair(&pair, 0.05);
    let (i1, i2) = (shaft_inertia(&sys, 0), shaft_inertia(&sys, 1));
    let cb = pair.base_helix_angle.cos();
    let f = 100.0 / pair.pinion.base_radius;
    let el = with
        .probes
        .iter()
        .position(|p| p.name.contains("elastic"))
        .expect("elastic force probe");
    let ph = with.probes.len() - 1;
    let n = with.probes[el].values.len();
    let (mut d2, mut r2) = (0.0, 0.0);
    for i in (3 * n / 10)..n {
        let dn = (with.probes[el].values[i] - without.probes[el].values[i]) * cb;
        let lam = fr.oned_factor(with.probes[ph].values[i], i1, i2);
        let expect = f / (1.0 + lam) - f;
        d2 += (dn - expect).powi(2);
        r2 += expect * expect;
    }
    let rel = (d2 / r2).sqrt();
    println!("3D vs 1D friction effect on N: RMS difference {:.2} % of the 1D one ({:.3} N RMS)", 100.0 * rel, (r2 / (n as f64 * 0.7)).sqrt());
    assert!(rel < 0.1, "{rel}");
}

#[test]
fn paper_gearbox_loss_is_iso_s_mu_h_v_p_single_spring_and_ten_slices() {
    // The crate's paper gearbox (flexible shafts, LTCA k(φ) at 100 N·m, brake at the output),
    // reduced (modes below 20 kHz), 1500 rpm: the mesh force now fluctuates with k(φ) and the
    // shafts, and its correlation with the loss length L(φ) adds to the first-order term of
    // the stiff case; 2 % is the bound. With 10 slices each slice carries its own
    // contacts' friction (equal shares inside the slice). The reference is the model's share
    // (helical pair: see the stiff-shaft test), quasi-static; for the slices the share of a
    // narrow face (the slices' k/n does not follow the contact length in each slice, §D.6, so
    // within a slice the share is the spur-like one: 14 % less loss than the single spring).
    let (sys, k) = super::bench::paper_system_10mm().as_ref().unwrap();
    let pair = crate::examples::paper_pair(0.0).unwrap();
    let hv = model_loss_factor(&pair);
    let mu = 0.05;
    let w = 1500.0 * RPM;
    let sweep = SpeedProfile::Constant {
        speed: w,
        duration: 0.2,
    };
    for slices in [1, 10] {
        let mut p = super::bench::paper_params(sys, k, Reduction::Cutoff(20_000.0));
        p.meshes[0].friction = Some(ToothFriction::of_pair(&pair, mu));
        p.meshes[0].slices = Some(FaceSlices::new(slices));
        let r = simulate(sys, &sweep, &p, &Control::none()).unwrap();
        let pw = 100.0 * w;
        // A slice's own contacts share its force equally: the slice is a narrow face, so its
        // reference is the share of the pair with face width b/n (the 1D code's contacts).
        let hv = if slices == 1 {
            hv
        } else {
            let mut narrow = pair.clone();
            narrow.face_width /= slices as f64;
            model_loss_factor(&narrow)
        };
        let dev = r.mesh_power_loss / (mu * hv * pw) - 1.0;
        println!(
            "paper gearbox, {slices} slices: loss {:.3} W vs μH_VP {:.3} W ({:+.3} %), energy error {:.2e}",
            r.mesh_power_loss,
            mu * hv * pw,
            100.0 * dev,
            r.run.energy.energy_error
        );
        assert!((r.input_power / pw - 1.0).abs() < 1e-9);
        assert!(dev.abs() < 0.02, "{slices}: {dev}");
        // Roundoff of the balance with the friction's work booked (the issue-13 bound).
        assert!(r.run.energy.energy_error < 1e-9, "{:?}", r.run.energy);
    }
}

#[test]
fn bad_friction_of_a_3d_run_is_refused_with_the_range() {
    let pair = crate::examples::paper_pair(0.0).unwrap();
    let sys = super::fixtures::paper_gearbox_system();
    let sweep = SpeedProfile::Constant {
        speed: 1000.0 * RPM,
        duration: 0.001,
    };
    let mut f = ToothFriction::of_pair(&pair, -0.1);
    let mut p = DynamicsParams {
        meshes: vec![MeshLaw {
            friction: Some(f.clone()),
            ..MeshLaw::default()
        }],
        ..DynamicsParams::default()
    };
    let e = simulate(&sys, &sweep, &p, &Control::none()).unwrap_err().to_string();
    assert!(e.contains("0–1") && e.contains("mesh 0"), "{e}");
    f.mu = 0.05;
    f.band = 0.5;
    p.meshes[0].friction = Some(f);
    let e = simulate(&sys, &sweep, &p, &Control::none()).unwrap_err().to_string();
    assert!(e.contains("at most 0.1"), "{e}");
}
