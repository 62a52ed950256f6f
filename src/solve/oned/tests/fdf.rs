//! The force–deflection (FDF) law in the 1D model (THEORY.md §A.9): statics against the LTCA,
//! the quasi-static limit, the tangent stiffness, the energy audit through impacts, and the FDF
//! of a linear spring against that spring.

use super::super::prepare::Mesh;
use super::run;
use crate::control::Control;
use crate::examples::{paper_oned_fdf, paper_pair};
use crate::solve::oned::*;
use crate::stiffness::{ste, ForceDeflection, SteOptions};
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::RPM;

#[test]
fn static_approach_equals_the_ltca_ste_at_a_row_and_between_rows() {
    // The misaligned paper pair (the flexible-shaft misalignment at 100 N·m, fixed), whose STE
    // is not linear in the load (aligned, it is: the interpolation would be exact). At a
    // tabulated torque the static approach δ − b of the model is the LTCA's STE at every table
    // phase: the same numbers, so 1e-12 relative (roundoff of F/k and back). Between rows
    // (140 N·m between 100 and 200) it is the linear interpolation in torque, whose error is at
    // most ½(T − T_a)(T_b − T)·|∂²δ/∂T²|: the bound is estimated from a finer table (rows
    // 25 N·m apart, second differences), with a factor 1.5 for that estimate's own error.
    // Measured: worst 0.82 % of the STE against a bound of 2.3 %.
    let pair = paper_pair(50e-6).unwrap();
    let gb = crate::examples::paper().unwrap();
    let f = gb
        .flexible_misalignment(&gb.assemble().unwrap(), 0, 100.0)
        .unwrap();
    let m = paper_oned_fdf(&pair, 100.0, &[50.0, 100.0, 200.0], f).unwrap();
    let ltca = |p: &crate::geometry::Pair, t: f64| {
        ste(
            p,
            &SteOptions {
                torque: t,
                misalignment: f,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let mesh = Mesh::new(&m).unwrap();
    let rb = pair.pinion.base_radius;
    let b = mesh.b;
    let at = |t: f64, k: usize, n: usize| {
        super::super::checks::static_deflection(&mesh, k as f64 / n as f64, t, t / rb) - b
    };
    let r100 = ltca(&pair, 100.0);
    let n = r100.ste.len();
    for (k, d) in r100.ste.iter().enumerate() {
        assert!((at(100.0, k, n) - d).abs() < 1e-12 * d, "phase {k}");
    }
    let r140 = ltca(&pair, 140.0);
    let fine: Vec<_> = [100.0, 125.0, 150.0]
        .iter()
        .map(|t| ltca(&pair, *t))
        .collect();
    let (mut worst, mut worst_bound) = (0.0f64, 0.0f64);
    for k in 0..n {
        let err = (at(140.0, k, n) - r140.ste[k]).abs();
        let d2 = (fine[2].ste[k] - 2.0 * fine[1].ste[k] + fine[0].ste[k]) / (25.0 * 25.0);
        let bound = 0.5 * 40.0 * 60.0 * d2.abs();
        worst = worst.max(err / r140.ste[k]);
        worst_bound = worst_bound.max(bound / r140.ste[k]);
        assert!(
            err <= 1.5 * bound + 1e-12 * r140.ste[k],
            "phase {k}: {err:e} vs bound {bound:e}"
        );
    }
    println!("between rows: worst error {worst:.3e} of the STE, bound {worst_bound:.3e}");
    assert!(
        worst > 1e-4,
        "the misaligned STE is not linear in the load: {worst}"
    );
}

/// The worst gap between the approach of a run at constant 140 N·m through `sweep` and the
/// static law, as a fraction of the static approach's ripple over phase.
fn quasi_static_gap(sweep: SpeedProfile) -> f64 {
    let pair = paper_pair(50e-6).unwrap();
    let mut m = paper_oned_fdf(&pair, 140.0, &[50.0, 100.0, 200.0], 0.0).unwrap();
    m.torque = TorqueProfile::Constant(140.0);
    let r = run(&m, &sweep, None, Record::all());
    assert!(r.run.warnings.is_empty(), "{:?}", r.run.warnings);
    let mesh = Mesh::new(&m).unwrap();
    let force = 140.0 / pair.pinion.base_radius;
    let stat = |p: f64| super::super::checks::static_deflection(&mesh, p, 140.0, force);
    let (lo, hi) = (0..512)
        .map(|k| stat(k as f64 / 512.0))
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let worst = r
        .deflection
        .iter()
        .zip(&r.phase)
        .map(|(d, p)| (d - stat(*p)).abs())
        .fold(0.0f64, f64::max);
    worst / (hi - lo)
}

#[test]
fn slow_run_follows_the_statics() {
    // Run-ups at constant 140 N·m (between rows) through 30 → 90 and 10 → 30 rpm: mesh
    // frequencies 14–42 and 5–14 Hz, far below the ~4 kHz mesh mode. The gap to the static law
    // F(δ, φ) = T/r_b1 comes from the phase kinks of the tabulated STE (each a jump of the
    // approach rate ∝ the speed, ringing at the mesh mode and damped by its 5 %): it must shrink
    // in proportion to the speed (ratio ≈ 1/3 for 3× slower; asserted < 0.45) and be below 1 %
    // of the approach's ripple at the slower sweep (measured values printed).
    let fast = quasi_static_gap(SpeedProfile::Runup {
        from: 30.0 * RPM,
        to: 90.0 * RPM,
        duration: 0.3,
    });
    let slow = quasi_static_gap(SpeedProfile::Runup {
        from: 10.0 * RPM,
        to: 30.0 * RPM,
        duration: 0.9,
    });
    println!("quasi-static gap: {fast:.3e} of the ripple at 30–90 rpm, {slow:.3e} at 10–30 rpm");
    assert!(slow < 0.45 * fast, "{slow} vs {fast}");
    assert!(slow < 0.01, "{slow}");
}

#[test]
fn tangent_converges_to_the_ltca_tangent_stiffness() {
    // The LTCA's tangent Σk_j of the loaded slices is the exact slope of its own
    // force–deflection curve: linear springs over the set of loaded slices. Aligned, every
    // slice carries load at once and F(δ) is linear: tangent = secant. Misaligned (the paper's
    // flexible-shaft misalignment at 100 N·m, held fixed) the contact spreads across the face
    // with load, the curve bends, and the FDF's three-row parabola slope converges to the
    // LTCA's tangent as the rows close in: second order on each smooth piece, less where a
    // slice enters contact between the rows. Measured mean errors are printed; asserted:
    // below 5 % at ±20 N·m, below 1 % at ±2 N·m and shrinking.
    let pair = paper_pair(50e-6).unwrap();
    let gb = crate::examples::paper().unwrap();
    let sys = gb.assemble().unwrap();
    let f = gb.flexible_misalignment(&sys, 0, 100.0).unwrap();
    let opts = SteOptions {
        misalignment: f,
        ..Default::default()
    };
    let reference = ste(
        &pair,
        &SteOptions {
            torque: 100.0,
            ..opts.clone()
        },
    )
    .unwrap();
    let rb = pair.pinion.base_radius;
    let err = |dt: f64| {
        let t =
            crate::stiffness::ste_table(&pair, &[100.0 - dt, 100.0, 100.0 + dt], &opts).unwrap();
        let law = ForceDeflection::new(&t.ste, rb).unwrap();
        let row = law.tangent_row(100.0).unwrap();
        row.iter()
            .zip(&reference.k_tangent)
            .map(|(a, b)| (a / b - 1.0).abs())
            .sum::<f64>()
            / row.len() as f64
    };
    let (coarse, fine) = (err(20.0), err(2.0));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (k_sec, k_tan) = (mean(&reference.k), mean(&reference.k_tangent));
    println!(
        "misalignment {f:.3e} m: secant {k_sec:.4e}, tangent {k_tan:.4e} N/m; FDF tangent error {coarse:.4} at ±20 N·m, {fine:.4} at ±2 N·m"
    );
    assert!(
        coarse < 0.05 && fine < 0.01 && fine < coarse,
        "{coarse} {fine}"
    );
    // A load-dependent law has k_t > k: the contact grows stiffer as it spreads.
    assert!(k_tan > 1.2 * k_sec, "{k_tan} vs {k_sec}");
}

#[test]
fn energy_balances_through_backlash_impacts() {
    // The rattle of issue 13 with the FDF law: 100 → 10 N·m at t = 0, 3000 rpm, no damping,
    // 50 µm backlash: the teeth separate and strike again, and the load passes the table's
    // rows. Trapezoidal steps on a segment and discrete-gradient steps across segments make the
    // mesh do exactly its potential change plus the parametric work, so the audit closes to
    // roundoff (≈ 1e-16 per step over ~1e5 steps): 1e-6 of the swing is the bound.
    let pair = paper_pair(50e-6).unwrap();
    let mut m = paper_oned_fdf(&pair, 100.0, &[10.0, 25.0, 50.0, 100.0, 200.0], 0.0).unwrap();
    m.damping = Damping::Constant(0.0);
    m.torque = TorqueProfile::Ramp {
        from: 100.0,
        to: 10.0,
        duration: 0.0,
    };
    let sp = SpeedProfile::Constant {
        speed: 3000.0 * RPM,
        duration: 0.5,
    };
    let r = run(&m, &sp, None, Record::none());
    println!(
        "FDF rattle: free {:.3}, back {:.3}, energy error {:.2e}, max force {:.1} N",
        r.contact_loss_share, r.back_contact_share, r.run.energy.energy_error, r.max_force
    );
    assert!(r.contact_loss_share > 0.3, "{}", r.contact_loss_share);
    assert!(r.run.energy.energy_error < 1e-6, "{:?}", r.run.energy);
    assert_eq!(r.run.energy.dissipated, 0.0);
}

#[test]
fn fdf_of_a_linear_spring_is_that_spring() {
    // Rows δ_i = F_i/k of a constant stiffness k: every FDF segment has slope k and the law is
    // the secant law's spring. With damping, backlash and the torque stepped 100 → 10 N·m (the
    // teeth separate and strike again) both runs take the same steps; they differ only in the
    // rounding of the segment formulas (the breakpoints between equal slopes are passed by the
    // discrete gradient of a single quadratic, exactly the trapezoidal force): 1e-9 relative.
    let pair = paper_pair(50e-6).unwrap();
    let k = 4e8;
    let rb = pair.pinion.base_radius;
    let torques = [10.0, 50.0, 100.0, 200.0];
    let n = 8;
    let values: Vec<f64> = torques
        .iter()
        .flat_map(|t| std::iter::repeat_n(t / rb / k, n))
        .collect();
    let table = crate::table::PhaseTable::new(torques.to_vec(), n, values).unwrap();
    let mut lin = crate::examples::paper_oned(&pair, 100.0).unwrap();
    lin.stiffness = MeshStiffness::Constant(k);
    lin.damping = Damping::Ratio(0.02);
    lin.torque = TorqueProfile::Ramp {
        from: 100.0,
        to: 10.0,
        duration: 0.0,
    };
    let mut fdf = lin.clone();
    fdf.law = MeshLaw::Fdf(ForceDeflection::new(&table, rb).unwrap());
    let sp = SpeedProfile::Constant {
        speed: 3000.0 * RPM,
        duration: 0.05,
    };
    let a = run(&lin, &sp, Some(128.0), Record::forces_and_dte());
    let b = run(&fdf, &sp, Some(128.0), Record::forces_and_dte());
    assert!(a.contact_loss_share > 0.05, "{}", a.contact_loss_share);
    let worst = a
        .mesh_force
        .iter()
        .zip(&b.mesh_force)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f64, f64::max);
    println!(
        "FDF of a spring: worst force difference {worst:.3e} N of {:.1}",
        a.max_force
    );
    assert!(worst < 1e-9 * a.max_force, "{worst}");
    assert!((a.contact_loss_share - b.contact_loss_share).abs() < 1e-12);
    // The same identity through `steady` (its own step loop) with a stiffness varying over
    // phase, k(φ) = 4e8(1 + 0.2 cos 2πφ) on 64 samples, FDF rows δ_i = F_i/k(φ_j), at
    // 64 steps per mesh period: every step lands on a table node, where the FDF's segment slope
    // is k to roundoff (between nodes it would interpolate 1/k, not k). At 20 N·m, below and at
    // the mesh resonance and at its parametric resonance: where the teeth stay in contact the
    // extreme forces agree to 1e-9; where they separate, the crossing steps of the two schemes
    // differ by design (THEORY.md §A.9: the FDF books the stiffness change at fixed deflection
    // apart from the discrete gradient, §E.4's rule puts it in the secant), an O(ΔK·h²) per
    // impact: 1e-4 (measured 2.5e-5 at most).
    let n = 64;
    let row: Vec<f64> = (0..n)
        .map(|j| k * (1.0 + 0.2 * (2.0 * std::f64::consts::PI * j as f64 / n as f64).cos()))
        .collect();
    let values: Vec<f64> = torques
        .iter()
        .flat_map(|t| row.iter().map(move |kj| t / rb / kj))
        .collect();
    let table = crate::table::PhaseTable::new(torques.to_vec(), n, values).unwrap();
    lin.stiffness = MeshStiffness::Table(crate::table::PhaseTable::single(row.clone()).unwrap());
    lin.torque = TorqueProfile::Constant(20.0);
    let mut fdf = lin.clone();
    fdf.law = MeshLaw::Fdf(ForceDeflection::new(&table, rb).unwrap());
    let w_n = lin.natural_frequency() * 2.0 * std::f64::consts::PI / 28.0;
    let speeds = [0.8 * w_n, 0.95 * w_n, w_n, 1.9 * w_n, 2.0 * w_n];
    let sa = steady(&lin, &speeds, 100, 20, 64, &Control::none()).unwrap();
    let sb = steady(&fdf, &speeds, 100, 20, 64, &Control::none()).unwrap();
    println!(
        "steady: dynamic factor {:?}, contact loss {:?}",
        sa.dynamic_factor, sa.contact_loss_share
    );
    assert!(
        sa.dynamic_factor.iter().any(|d| *d > 1.1),
        "{:?}",
        sa.dynamic_factor
    );
    for ((x, y), open) in sa
        .force_max
        .iter()
        .zip(&sb.force_max)
        .zip(&sa.contact_loss_share)
    {
        let tol = if *open == 0.0 { 1e-9 } else { 1e-4 };
        assert!(
            (x - y).abs() < tol * x.abs(),
            "{x} vs {y} (contact loss {open})"
        );
    }
}

#[test]
fn fdf_models_refuse_what_they_cannot_do_and_warn_beyond_the_table() {
    let pair = paper_pair(50e-6).unwrap();
    let m = paper_oned_fdf(&pair, 100.0, &[50.0, 100.0], 0.0).unwrap();
    // A torque outside the rows: refused with the range.
    let mut bad = m.clone();
    bad.torque = TorqueProfile::Constant(120.0);
    let e = bad.validate().unwrap_err().to_string();
    assert!(
        e.contains("outside the STE table's rows [50, 100] N·m"),
        "{e}"
    );
    // An STE displacement excitation on top of the FDF: refused.
    let mut bad = m.clone();
    bad.excitation = Excitation::Ste;
    bad.ste = Some(crate::table::PhaseTable::new(vec![1.0], 2, vec![0.0, 0.0]).unwrap());
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("use excitation \"parametric\""), "{e}");
    // At the table's top torque near the mesh resonance the dynamic force passes the last
    // row: the run extrapolates and says so, naming the table's range.
    let f_n = m.natural_frequency();
    let sp = SpeedProfile::Constant {
        speed: f_n * 2.0 * std::f64::consts::PI / 28.0,
        duration: 0.02,
    };
    let r = run(&m, &sp, None, Record::none());
    let w = r.run.warnings.join("\n");
    assert!(
        w.contains("passed the STE table's largest row") && w.contains("50–100 N·m"),
        "{w}"
    );
    // The mean stiffness of an FDF model is its mean tangent at the operating torque.
    let law = match &m.law {
        MeshLaw::Fdf(l) => l.clone(),
        _ => unreachable!(),
    };
    let row = law.tangent_row(100.0).unwrap();
    let kt = row.iter().sum::<f64>() / row.len() as f64;
    assert!((m.mean_stiffness() - kt).abs() < 1e-12 * kt);
}

/// The spur pair of the friction tests (z 20/40, m 3 mm, b 20 mm) with the FDF law of its LTCA
/// STE table at 25–200 N·m under a 20 µm mesh misalignment (a load-dependent law: the contact
/// spreads across the face with load), 100 N·m, ζ = `zeta`, inertias `i1`, `i2` (kg·m²) and
/// tooth friction μ = `mu` (none for `None`).
fn spur_fdf(mu: Option<f64>, zeta: f64, i1: f64, i2: f64) -> (crate::geometry::Pair, OnedModel) {
    let pair = super::friction::spur_pair();
    let opts = SteOptions {
        misalignment: 20e-6,
        ..Default::default()
    };
    let table = crate::stiffness::ste_table(&pair, &[25.0, 50.0, 100.0, 200.0], &opts).unwrap();
    let law = ForceDeflection::new(&table.ste, pair.pinion.base_radius).unwrap();
    let m = OnedModel {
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
        law: MeshLaw::Fdf(law),
        friction: mu.map(|mu| crate::solve::friction::ToothFriction::of_pair(&pair, mu)),
    };
    (pair, m)
}

#[test]
fn fdf_with_friction_loses_iso_s_mu_h_v_p_and_closes_its_audit() {
    // ISO/TR 14179-2: P_V = μ·H_V·P under the nominal normal force shared equally in double
    // contact (the model's share, THEORY.md §A.11). The FDF changes how the normal force
    // follows the deflection, not the force the mesh carries on average, so the steady run's
    // mean loss is μ·H_V·P up to the friction's own change of the normal force
    // (N = F/(1 + Λ), first order in μ: ≈ −0.4 % at μ = 0.05 in the linear test) and the
    // correlation of the dynamic force with L(φ) (1500 rpm: the mesh frequency is ~0.1 of the
    // contact mode, ζ = 0.05): 2 % is the bound. The audit closes to roundoff with the
    // friction's work booked (1e-9, issue 13's bound; the linear friction run measures ~1e-12).
    let (pair, m) = spur_fdf(Some(0.05), 0.05, 0.0, 0.0);
    let (i1, i2) = (pair.pinion.polar_inertia(), pair.wheel.polar_inertia());
    let m = OnedModel {
        inertia1: i1,
        inertia2: i2,
        ..m
    };
    let hv = crate::solve::friction::ContactPath::of_pair(&pair).iso_loss_factor();
    let w = 1500.0 * RPM;
    let r = run(&m, &super::run_for(&m, w, 400.0), None, Record::none());
    let p = 100.0 * w;
    let dev = r.mesh_power_loss / (0.05 * hv * p) - 1.0;
    println!(
        "FDF + friction: loss {:.3} W vs μH_VP {:.3} W ({:+.3} %), dynamic factor {:.4}, energy error {:.2e}, friction work {:.3e} J",
        r.mesh_power_loss,
        0.05 * hv * p,
        100.0 * dev,
        r.dynamic_factor,
        r.run.energy.energy_error,
        r.run.energy.friction_work
    );
    assert!(r.run.warnings.is_empty(), "{:?}", r.run.warnings);
    assert!(dev.abs() < 0.02, "{dev}");
    assert!(r.run.energy.energy_error < 1e-9, "{:?}", r.run.energy);
    assert!(r.run.energy.friction_work != 0.0);
}

#[test]
fn fdf_friction_at_mu_zero_is_the_fdf_run() {
    // μ = 0 through the friction path: the factor 1 + Λ is exactly 1, so the solve takes the
    // same arithmetic and the forces and deflections are the frictionless FDF run's bit for
    // bit, through impacts and rows passed (the rattle of `energy_balances_through_backlash_
    // impacts`). Only the physical potential of a crossing step is re-evaluated from the
    // segment rather than the chord (equal to roundoff), so the energy terms agree to 1e-12 of
    // the swing and the friction's work is roundoff (1e-12 of the swing).
    let pair = paper_pair(50e-6).unwrap();
    let mut m = paper_oned_fdf(&pair, 100.0, &[10.0, 25.0, 50.0, 100.0, 200.0], 0.0).unwrap();
    m.damping = Damping::Constant(0.0);
    m.torque = TorqueProfile::Ramp {
        from: 100.0,
        to: 10.0,
        duration: 0.0,
    };
    let sp = SpeedProfile::Constant {
        speed: 3000.0 * RPM,
        duration: 0.1,
    };
    let a = run(&m, &sp, None, Record::forces_and_dte());
    m.friction = Some(crate::solve::friction::ToothFriction::of_pair(&pair, 0.0));
    let b = run(&m, &sp, None, Record::forces_and_dte());
    assert!(a.contact_loss_share > 0.3, "{}", a.contact_loss_share);
    assert_eq!(a.mesh_force, b.mesh_force);
    assert_eq!(a.dte, b.dte);
    assert_eq!(b.mesh_power_loss, 0.0);
    let (ea, eb) = (&a.run.energy, &b.run.energy);
    assert!(
        (ea.elastic - eb.elastic).abs() < 1e-12 * ea.swing
            && (ea.excitation_work - eb.excitation_work).abs() < 1e-12 * ea.swing
            && eb.friction_work.abs() < 1e-12 * ea.swing,
        "{ea:?} vs {eb:?}"
    );
    assert!(eb.energy_error < 1e-6, "{eb:?}");
}

#[test]
fn fdf_friction_through_impacts_keeps_the_audit_closed() {
    // The rattle with μ = 0.08: impacts, separations and rows passed, each crossing step
    // splitting the equation's discrete gradient into the physical law's and the friction's
    // part: the balance closes to roundoff (issue 13's bound 1e-6 of the swing, as without
    // friction).
    let pair = paper_pair(50e-6).unwrap();
    let mut m = paper_oned_fdf(&pair, 100.0, &[10.0, 25.0, 50.0, 100.0, 200.0], 0.0).unwrap();
    m.damping = Damping::Constant(0.0);
    m.torque = TorqueProfile::Ramp {
        from: 100.0,
        to: 10.0,
        duration: 0.0,
    };
    m.friction = Some(crate::solve::friction::ToothFriction::of_pair(&pair, 0.08));
    let sp = SpeedProfile::Constant {
        speed: 3000.0 * RPM,
        duration: 0.5,
    };
    let r = run(&m, &sp, None, Record::none());
    println!(
        "FDF rattle with friction: free {:.3}, energy error {:.2e}, friction work {:.3e} J, loss {:.2} W",
        r.contact_loss_share, r.run.energy.energy_error, r.run.energy.friction_work, r.mesh_power_loss
    );
    assert!(r.contact_loss_share > 0.3, "{}", r.contact_loss_share);
    assert!(r.run.energy.energy_error < 1e-6, "{:?}", r.run.energy);
    assert!(r.run.energy.friction_work != 0.0 && r.mesh_power_loss > 0.0);
}

#[test]
fn fdf_single_pair_carries_the_pinion_s_friction_torque_balance() {
    // A heavy wheel (I2 = 1e4·I1): the DTE equation is the pinion's balance
    // T1 = N·(r_b1 + σμℓ1) (§A.11), whatever the law that relates N to the deflection; in single
    // contact the quasi-static normal force is N = T1/(r_b1 + σμℓ1). At 20 rpm (1e-3 of the
    // contact mode) with ζ = 0.7 the dynamic part is below 1e-5 of N, the light pinion's share
    // 1e-4: tolerance 2e-4, as the linear law's test.
    let (pair, m) = spur_fdf(Some(0.1), 0.7, 1e-3, 10.0);
    let path = crate::solve::friction::ContactPath::of_pair(&pair);
    let r = run(
        &m,
        &super::run_for(&m, 20.0 * RPM, 3.0),
        None,
        Record::all(),
    );
    let eps = path.contact_ratio();
    let mut checked = 0;
    for (i, (&ph, &n)) in r.phase.iter().zip(&r.elastic_force).enumerate() {
        if i < r.phase.len() / 3 || ph < eps - 1.0 + 0.02 || ph > 0.98 {
            continue;
        }
        let l1 = path.start + ph * path.base_pitch;
        let x = l1 - path.pitch_point;
        if x.abs() < 0.05 * path.base_pitch {
            continue; // inside the smoothed band σ is not ±1
        }
        let expect = 100.0 / (pair.pinion.base_radius + x.signum() * 0.1 * l1);
        assert!((n / expect - 1.0).abs() < 2e-4, "φ {ph}: N {n} vs {expect}");
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
}
