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
    stiff_run_at(spur, mu, cycles, 1500.0 * RPM, 0.05)
}

/// [`stiff_run`] at the input speed `w` (rad/s) with the mesh damping ratio `zeta` (1).
fn stiff_run_at(
    spur: bool,
    mu: Option<f64>,
    cycles: f64,
    w: f64,
    zeta: f64,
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
        damping: Some(MeshDamping::Ratio(zeta)),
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
    // The pinion shaft's bearing reactions in the transverse plane (last four probes).
    for b in ["input-A", "input-B"] {
        for dof in [Dof::Ux, Dof::Uy] {
            probes.push(Probe::Bearing {
                bearing: b.into(),
                dof,
            });
        }
    }
    let p = DynamicsParams {
        meshes: vec![law],
        probes,
        ..DynamicsParams::default()
    };
    (
        simulate(&sys, &sweep, &p, &Control::none()).unwrap(),
        sys,
        pair,
    )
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
        // carried (relieved of the rigid rolling, so the vibration stays bounded), and
        // friction did work: roundoff, the issue-13 bound 1e-9.
        assert!(r.run.energy.energy_error < 1e-9, "{:?}", r.run.energy);
        assert!(r.run.energy.friction_work != 0.0);
    }
    // μ = 0 through the friction code (zero loads subtracted): the frictionless run to the bit.
    let (zero, ..) = stiff_run(false, Some(0.0), 40.0);
    let (none, ..) = stiff_run(false, None, 40.0);
    println!(
        "frictionless stiff run: energy error {:.2e}",
        none.run.energy.energy_error
    );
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
    // 1.6 kHz contact mode: quasi-static) with mesh damping ζ = 0.5, so the ringing the jumps of
    // Λ start (pitch point, contact-count changes) dies within 0.2 ms (with ζ = 0.05 it lasts
    // 2 ms of the 7 ms between jumps and makes 38 % of the RMS). The rest: that ringing and the
    // damping force of the quasi-static motion; 10 % of the RMS (measured: see VALIDATION.md).
    let (with, sys, pair) = stiff_run_at(true, Some(0.05), 20.0, 100.0 * RPM, 0.5);
    let (without, ..) = stiff_run_at(true, None, 20.0, 100.0 * RPM, 0.5);
    let fr = ToothFriction::of_pair(&pair, 0.05);
    let (i1, i2) = (shaft_inertia(&sys, 0), shaft_inertia(&sys, 1));
    let cb = pair.base_helix_angle.cos();
    let f = 100.0 / pair.pinion.base_radius;
    let el = with
        .probes
        .iter()
        .position(|p| p.name.contains("elastic"))
        .expect("elastic force probe");
    let ph = with
        .probes
        .iter()
        .position(|p| p.name.contains("phase"))
        .expect("phase probe");
    let n = with.probes[el].values.len();
    let (mut d2, mut r2, mut kept) = (0.0, 0.0, 0usize);
    for i in (3 * n / 10)..n {
        let dn = (with.probes[el].values[i] - without.probes[el].values[i]) * cb;
        let phase = with.probes[ph].values[i];
        let lam = fr.oned_factor(phase, i1, i2);
        // Skip 0.03 mesh periods (0.64 ms, three decay times of the ringing) after each jump
        // of Λ (contact-count change, pitch point): there the quasi-static reference jumps
        // while the 3D response follows within the decay time.
        let recent = [0.01, 0.02, 0.03]
            .iter()
            .any(|dp| (fr.oned_factor(phase - dp, i1, i2) - lam).abs() > 2e-3);
        if recent {
            continue;
        }
        kept += 1;
        let expect = f / (1.0 + lam) - f;
        d2 += (dn - expect).powi(2);
        r2 += expect * expect;
    }
    let rel = (d2 / r2).sqrt();
    println!(
        "3D vs 1D friction effect on N: RMS difference {:.2} % of the 1D one ({:.3} N RMS, {kept} samples)",
        100.0 * rel,
        (r2 / kept.max(1) as f64).sqrt()
    );
    assert!(rel < 0.1, "{rel}");

    // The bearing reaction off the line of action (statics, closed form): the pinion's bearings
    // hold the friction force μ·σ·f·u of its contacts, u ⊥ the line of action in the
    // transverse plane, so in single contact away from the pitch point (|σ| = 1) the reaction
    // along u changes by −μ·σ·f against the frictionless run (f the normal force with
    // friction). Quasi-static at 100 rpm; the pinion's radial mode on its 1e13 N/m bearings is
    // undamped and far above the step (each jump of the friction leaves it ringing by about the
    // jump), so the mean over the single-contact samples is compared: 3 %.
    let m = &sys.meshes[0];
    let nv = m.geometry.normal;
    let h = nv[0].hypot(nv[1]);
    let d = m.driving.signum();
    let u = [d * nv[1] / h, -d * nv[0] / h];
    let nb = with.probes.len() - 4;
    let (mut checked, mut sum_du, mut sum_ex) = (0, 0.0, 0.0);
    for i in (3 * n / 10)..n {
        // Single contact with |σ| = 1 from 0.03 periods before (the ringing of the last jump
        // has died, as above) to 0.01 after (away from the 2048-sample rows' smeared jumps).
        let single = |phase: f64| {
            let (mut count, mut sigma) = (0, 0.0);
            fr.path.for_contacts(phase, |l1, _| {
                count += 1;
                sigma = fr.path.sliding_sign(l1, fr.band);
            });
            (count == 1 && sigma.abs() > 0.999).then_some(sigma)
        };
        let phase = with.probes[ph].values[i];
        let Some(sigma) = single(phase) else {
            continue;
        };
        if [-0.03, -0.02, -0.01, 0.01]
            .iter()
            .any(|dp| single(phase + dp).is_none())
        {
            continue;
        }
        let dr = |k: usize| with.probes[nb + k].values[i] - without.probes[nb + k].values[i];
        let du = (dr(0) + dr(2)) * u[0] + (dr(1) + dr(3)) * u[1];
        let expect = -0.05 * sigma * with.probes[el].values[i];
        (sum_du, sum_ex) = (sum_du + du, sum_ex + expect);
        checked += 1;
    }
    let dev = sum_du / sum_ex - 1.0;
    println!(
        "bearing reaction ⊥ line of action: {checked} single-contact samples, mean ΔR_u / (−μσf) − 1 = {:+.3} %",
        100.0 * dev
    );
    assert!(dev.abs() < 0.03, "{dev}");
    assert!(checked > 100, "{checked}");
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
        // One spring: the 2 %. Ten slices: −0.28 % before the gear bodies' hub twist
        // went in series with the slices; with it the slices carry the stiffer pair springs,
        // the end slices unload under the shafts' tilt and each slice's load follows the whole
        // pair's k(φ)/n, not its own contact length (the per-slice LTCA stiffness is a known
        // gap of §D.6), so the uniform narrow-face share misses by 2.8 %: 4 % until that lands.
        let bound = if slices == 1 { 0.02 } else { 0.04 };
        assert!(dev.abs() < bound, "{slices}: {dev}");
        // Roundoff of the balance with the friction's work booked (the issue-13 bound). The
        // sliced mesh's hub twist follows the end-of-step elastic forces, which is not the
        // discrete gradient on a step where a slice changes contact (THEORY.md §D.6, "not
        // energy-consistent"): a residual per contact change, independent of the solver (the
        // joint solve and the former root search give the same); measured 1.1e-6 here with the
        // twist as an unknown of the branch solve, so 1e-5 (was 1e-4, blamed on the search).
        let bound = if slices == 1 { 1e-9 } else { 1e-5 };
        assert!(r.run.energy.energy_error < bound, "{:?}", r.run.energy);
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
    let e = simulate(&sys, &sweep, &p, &Control::none())
        .unwrap_err()
        .to_string();
    assert!(e.contains("0–1") && e.contains("mesh 0"), "{e}");
    f.mu = 0.05;
    f.band = 0.5;
    p.meshes[0].friction = Some(f);
    let e = simulate(&sys, &sweep, &p, &Control::none())
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 0.1"), "{e}");
}
