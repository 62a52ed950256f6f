//! The force–deflection law in the 3D model (issue 12, THEORY.md §A.9, 3D paragraph).

use super::fixtures::paper_gearbox_system;
use super::*;
use crate::control::Control;
use crate::fe::System;
use crate::stiffness::ForceDeflection;
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::{MM, RPM};

/// A hardening STE table over `torques` (N·m), 64 phases: STE(φ, T) = 6.7 µm·(T/100)^0.8·
/// (1 + 0.1·cos 2πφ), the shape of a contact that spreads with load (tangent = 1.25 × secant).
fn hardening(torques: &[f64]) -> PhaseTable {
    let n = 64;
    let mut v = Vec::with_capacity(n * torques.len());
    for &t in torques {
        for k in 0..n {
            let phi = k as f64 / n as f64;
            v.push(6.7e-6 * (t / 100.0).powf(0.8) * (1.0 + 0.1 * (2.0 * PI * phi).cos()));
        }
    }
    PhaseTable::new(torques.to_vec(), n, v).unwrap()
}

/// A linear STE table (STE ∝ T, the same at every phase) of transverse stiffness `k` (N/m) for
/// a pinion of base radius `rb` (m), rows at `torques`.
fn linear(torques: &[f64], k: f64, rb: f64) -> PhaseTable {
    let n = 16;
    let v = torques
        .iter()
        .flat_map(|&t| std::iter::repeat_n(t / rb / k, n))
        .collect();
    PhaseTable::new(torques.to_vec(), n, v).unwrap()
}

fn fdf_law(sys: &System, mesh: usize, t: &PhaseTable) -> MeshLaw {
    MeshLaw {
        fdf: Some(ForceDeflection::new(t, sys.meshes[mesh].base_radius1).unwrap()),
        ..MeshLaw::default()
    }
}

use std::f64::consts::PI;

fn constant(rpm: f64, duration: f64) -> SpeedProfile {
    SpeedProfile::Constant {
        speed: rpm * RPM,
        duration,
    }
}

#[test]
fn a_slow_fdf_run_at_constant_torque_holds_the_tables_static_approach_at_every_phase() {
    // At 30 rpm the mesh frequency (14 Hz) is 1/300 of the mesh mode: the run is quasi-static,
    // its dynamic part (f_mesh/f_n)² ≈ 1e-5 of the approach plus the ringing of the kinks of
    // the piecewise-linear law, damped by ζ = 0.05. The mesh deflection must be b + cos β_b ·
    // STE(φ, T) along the normal (the FDF reproduces the table's statics, §A.9) at a tabulated
    // torque (100 N·m) and between rows (150 N·m, the table's linear interpolation in torque):
    // 1e-3 of the mean approach bounds that dynamic part with margin (measured in the message).
    let sys = paper_gearbox_system();
    let t = hardening(&[25.0, 50.0, 100.0, 200.0, 400.0]);
    let m = &sys.meshes[0];
    let cb = (1.0 - m.geometry.normal[2].powi(2)).sqrt();
    for torque in [100.0, 150.0] {
        let mut law = fdf_law(&sys, 0, &t);
        law.damping = Some(MeshDamping::Ratio(0.05));
        let p = DynamicsParams {
            meshes: vec![law],
            torque: Some(TorqueProfile::Constant(torque)),
            probes: vec![
                Probe::mesh("pair", MeshQuantity::Deflection),
                Probe::mesh("pair", MeshQuantity::Phase),
                Probe::mesh("pair", MeshQuantity::ElasticForce),
            ],
            envelopes: false,
            ..DynamicsParams::default()
        };
        let r = simulate(&sys, &constant(30.0, 0.08), &p, &Control::none()).unwrap();
        let (d, ph, f) = (
            &r.probes[0].values,
            &r.probes[1].values,
            &r.probes[2].values,
        );
        let mean = cb * t.mean_at(torque);
        let mut worst = 0.0f64;
        for i in 0..d.len() {
            let want = m.backlash + cb * t.eval(ph[i], torque);
            worst = worst.max((d[i] - want).abs() / mean);
        }
        let fs = torque / (m.base_radius1 * cb);
        let ferr = f.iter().fold(0.0f64, |a, x| a.max((x - fs).abs())) / fs;
        eprintln!(
            "{torque} N·m: max |δ − b − STE·cos β_b| / mean approach = {worst:.2e}, max |F − F_static|/F_static = {ferr:.2e}, {} steps",
            r.run.steps
        );
        assert!(worst < 1e-3, "{torque} N·m: {worst:.3e}");
        assert!(r.run.warnings.iter().all(|w| !w.contains("fdf")));
    }
}

/// The rattle case of `sys` (undamped, backlash 25 µm, the input torque stepped 100 → 10 N·m
/// at 3000 rpm) with laws `laws` and `reduction`.
fn rattle(
    sys: &System,
    laws: Vec<MeshLaw>,
    reduction: Reduction,
    duration: f64,
) -> DynamicsResults {
    let laws = laws
        .into_iter()
        .map(|l| MeshLaw {
            backlash: Some(25e-6),
            damping: Some(MeshDamping::Constant(0.0)),
            ..l
        })
        .collect();
    let p = DynamicsParams {
        meshes: laws,
        torque: Some(TorqueProfile::Ramp {
            from: 100.0,
            to: 10.0,
            duration: 0.0,
        }),
        reduction,
        envelopes: false,
        ..DynamicsParams::default()
    };
    simulate(sys, &constant(3000.0, duration), &p, &Control::none()).unwrap()
}

#[test]
fn the_fdf_of_a_linear_table_is_the_linear_3d_run() {
    // STE ∝ T at every phase: the FDF is the linear spring k_t = 5e8 N/m through the origin,
    // so the run through contact loss (the rattle case) must be the linear law's (the same
    // Newmark step, the same discrete gradient at impacts, the normal conversion k_n = k_t/cos²
    // β_b on both) up to roundoff: two different closed forms of the same roots (1e-12 each
    // step) that the rattle's impacts amplify over 5 ms; 1e-7 of the static force holds it.
    let sys = paper_gearbox_system();
    let rb = sys.meshes[0].base_radius1;
    let t = linear(&[5.0, 200.0], 5e8, rb);
    for red in [Reduction::Full, Reduction::Cutoff(20_000.0)] {
        let lin = MeshLaw {
            stiffness: Some(MeshStiffness::Constant(5e8)),
            ..MeshLaw::default()
        };
        let a = rattle(&sys, vec![lin], red, 0.005);
        let b = rattle(&sys, vec![fdf_law(&sys, 0, &t)], red, 0.005);
        assert!(a.meshes[0].contact_loss_share > 0.05, "{:?}", a.meshes[0]);
        let fs = a.meshes[0].static_force.abs();
        let err = a.probes[0]
            .values
            .iter()
            .zip(&b.probes[0].values)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / fs;
        eprintln!(
            "{red:?}: linear vs FDF of a linear table: max |ΔF|/F_static = {err:.2e}, contact loss {:.3}",
            b.meshes[0].contact_loss_share
        );
        assert!(err < 1e-7, "{red:?}: {err:.3e}");
        assert_eq!(
            a.meshes[0].contact_loss_share,
            b.meshes[0].contact_loss_share
        );
    }
}

#[test]
fn an_undamped_fdf_run_through_contact_loss_keeps_the_energy_balance() {
    // The hardening law, no damping, the torque stepped to 10 % (inside the rows): the mesh
    // separates and hits both flanks; the exact segment solve with the discrete gradient
    // across segments and the parametric work of the moving knots booked (§A.9, §E.4) closes
    // the audit to roundoff (1e-9 of the energy swing; the linear law's bound in
    // tests_energy is 1e-3, its measured residual ~1e-13).
    let sys = paper_gearbox_system();
    let t = hardening(&[5.0, 25.0, 50.0, 100.0, 200.0, 400.0]);
    for red in [Reduction::Full, Reduction::Cutoff(20_000.0)] {
        let r = rattle(&sys, vec![fdf_law(&sys, 0, &t)], red, 0.02);
        let e = &r.run.energy;
        eprintln!(
            "{red:?}: FDF rattle: contact loss {:.3}, back contact {:.4}, {e:?}",
            r.meshes[0].contact_loss_share, r.meshes[0].back_contact_share
        );
        assert!(r.meshes[0].contact_loss_share > 0.05, "{:?}", r.meshes[0]);
        assert!(e.energy_error < 1e-9, "{red:?}: {e:?}");
    }
}

#[test]
fn two_coupled_fdf_meshes_match_the_linear_law_and_rattle_without_creating_energy() {
    // The two-stage train (THEORY.md §E.1's coupled solve, here the damped Newton on the
    // discrete-gradient laws of `fdf`): (1) the FDF of linear tables in steady contact (no
    // torque step) equals the linear law's run: on one segment with a constant slope the
    // discrete gradient is the trapezoidal force, so only Newton's stopping test (1e-15 of the
    // deflection scale) separates them: 1e-9 of the static force; (2) the hardening law
    // through rattle closes the energy audit to the Newton tolerance (1e-6 bound; measured in
    // the message).
    let sys = super::tests::sys_of(&crate::fe::examples::fixture_two_stage(10.0 * MM));
    let lin = |j: usize| linear(&[1.0, 5000.0], 5e8, sys.meshes[j].base_radius1);
    let steady = |laws: Vec<MeshLaw>| {
        let p = DynamicsParams {
            meshes: laws,
            envelopes: false,
            every: 8,
            ..DynamicsParams::default()
        };
        simulate(&sys, &constant(3000.0, 0.005), &p, &Control::none()).unwrap()
    };
    let k = |_| MeshLaw {
        stiffness: Some(MeshStiffness::Constant(5e8)),
        ..MeshLaw::default()
    };
    let a = steady(vec![k(0), k(1)]);
    let b = steady(vec![fdf_law(&sys, 0, &lin(0)), fdf_law(&sys, 1, &lin(1))]);
    for j in 0..2 {
        let fs = a.meshes[j].static_force.abs();
        let err = a.probes[4 * j]
            .values
            .iter()
            .zip(&b.probes[4 * j].values)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / fs;
        eprintln!("two-stage mesh {j}: linear vs FDF max |ΔF|/F_static = {err:.2e}");
        assert!(err < 1e-9, "mesh {j}: {err:.3e}");
    }
    let h = hardening(&[2.0, 10.0, 50.0, 100.0, 200.0, 400.0, 800.0, 1600.0, 3200.0]);
    let r = rattle(
        &sys,
        vec![fdf_law(&sys, 0, &h), fdf_law(&sys, 1, &h)],
        Reduction::Full,
        0.02,
    );
    let lost: Vec<f64> = r.meshes.iter().map(|m| m.contact_loss_share).collect();
    eprintln!(
        "two-stage FDF rattle: contact loss {lost:?}, {:?}",
        r.run.energy
    );
    assert!(lost.iter().any(|&s| s > 0.05), "{lost:?}");
    assert!(r.run.energy.energy_error < 1e-6, "{:?}", r.run.energy);
}

#[test]
fn fdf_options_outside_their_range_are_refused_with_the_allowed_range() {
    // A run torque outside the rows, slices > 1 and an STE excitation are refused (§A.9);
    // a force beyond the last row is warned about with the table's range.
    let sys = paper_gearbox_system();
    let t = hardening(&[25.0, 50.0]);
    let run = |law: MeshLaw| {
        let p = DynamicsParams {
            meshes: vec![law],
            envelopes: false,
            ..DynamicsParams::default()
        };
        simulate(&sys, &constant(3000.0, 0.002), &p, &Control::none())
    };
    let e = run(fdf_law(&sys, 0, &t)).unwrap_err().to_string();
    assert!(
        e.contains("outside the STE table's rows [25, 50] N·m"),
        "{e}"
    );
    let t = hardening(&[25.0, 50.0, 100.0, 200.0]);
    let mut law = fdf_law(&sys, 0, &t);
    law.slices = Some(FaceSlices::new(4));
    let e = run(law).unwrap_err().to_string();
    assert!(e.contains("allowed: slices 1"), "{e}");
    let mut law = fdf_law(&sys, 0, &t);
    law.ste = Some(t.clone());
    assert!(run(law).unwrap_err().to_string().contains("twice"));
    // Rows up to 100 N·m only at 100 N·m: the dynamic force passes the last row.
    let t = hardening(&[25.0, 50.0, 100.0]);
    let r = run(fdf_law(&sys, 0, &t)).unwrap();
    assert!(
        r.run
            .warnings
            .iter()
            .any(|w| w.contains("above the STE table's largest row (100 N·m")),
        "{:?}",
        r.run.warnings
    );
}

#[test]
fn the_modes_system_at_the_tangent_carries_the_closed_form_tangent_along_the_normal() {
    // For STE ∝ T^0.8 the tangent is closed-form: dF/dδ = F/(0.8·δ) at every phase. The FDF's
    // tangent at the 100 N·m row is the slope of the parabola through the rows at 80, 100 and
    // 125 N·m, whose error for this power law is 0.1 % (0.93 % at rows 50/100/200, falling with
    // the square of the log spacing): 3e-3 bounds it. `at_tangent_stiffness` must put the mean
    // tangent over the normal, k_n = k̄_t/cos² β_b, into the System's mesh spring read back by
    // the modes (THEORY.md §A.6).
    let sys = paper_gearbox_system();
    let m = &sys.meshes[0];
    let rb = m.base_radius1;
    let t = hardening(&[50.0, 80.0, 100.0, 125.0, 200.0]);
    let law = ForceDeflection::new(&t, rb).unwrap();
    let row = law.tangent_row(100.0).unwrap();
    let kt = row.iter().sum::<f64>() / row.len() as f64;
    let closed: f64 = (0..t.n)
        .map(|k| (100.0 / rb) / (0.8 * t.row(2)[k]))
        .sum::<f64>()
        / t.n as f64;
    eprintln!(
        "mean tangent {kt:.5e} N/m vs closed form {closed:.5e} ({:+.2e})",
        kt / closed - 1.0
    );
    assert!((kt / closed - 1.0).abs() < 3e-3);
    let (s2, kn) = at_tangent_stiffness(&sys, &[(0, kt)]);
    let cos2 = 1.0 - m.geometry.normal[2].powi(2);
    assert!((s2.meshes[0].mesh_stiffness - kt / cos2).abs() < 1e-9 * kt);
    assert_eq!(kn, vec![s2.meshes[0].mesh_stiffness]);
    // The mesh mode is stiffer at the tangent than at the connect stiffness the fixture has
    // when that is below it (a check that the modes see the new spring).
    let f = |s: &System| {
        let r =
            crate::solve::modal::modes(s, &crate::solve::modal::ModalParams::lowest(12)).unwrap();
        r.frequencies().into_iter().fold(0.0f64, f64::max)
    };
    let (f0, f1) = (f(&sys), f(&s2));
    eprintln!(
        "highest of 12 modes: connect {f0:.1} Hz, tangent {f1:.1} Hz (k {:.3e} → {:.3e})",
        m.mesh_stiffness,
        kt / cos2
    );
    assert!((f1 > f0) == (kt / cos2 > m.mesh_stiffness));
}

#[test]
fn a_stiff_3d_fdf_runup_equals_the_1d_fdf_runup() {
    // The paper's helical pair on shafts and bearings 1e6× stiffer, the wheel with a load
    // inertia (the 1D model's assumptions, `tests_oned`), the hardening FDF in both models
    // (transverse in 1D, converted to the normal in 3D), the same damping coefficient along the
    // transverse line (c_n = c_t/cos² β_b), the same step, each started in its own FDF
    // equilibrium at phase 0. Through the mesh resonance the normal force times cos β_b must be
    // the 1D force within 2e-3 of the static force (the linear law's comparison holds 1e-3 at
    // this stiffness; what remains is the shafts' compliance in series), the dynamic factor
    // within 1e-3 and the peak speed within 1 % (measured in the message).
    use crate::solve::oned::{self, OnedModel, OnedParams};
    let (spec, r1, r2) = super::tests_oned::stiff_helical_spec(1e6);
    let sys = super::tests::sys_of(&spec);
    let t = hardening(&[25.0, 50.0, 75.0, 100.0, 150.0, 200.0, 300.0, 400.0]);
    let law = ForceDeflection::new(&t, r1).unwrap();
    let cos2 = 1.0 - sys.meshes[0].geometry.normal[2].powi(2);
    let sweep = SpeedProfile::Runup {
        from: 4500.0 * RPM,
        to: 7500.0 * RPM,
        duration: 0.2,
    };
    let secant = PhaseTable::new(
        vec![100.0],
        t.n,
        t.row(3).iter().map(|d| 100.0 / (r1 * d)).collect(),
    )
    .unwrap();
    let model = OnedModel {
        inertia1: super::tests_oned::shaft_inertia(&sys, 0),
        inertia2: super::tests_oned::shaft_inertia(&sys, 1),
        base_radius1: r1,
        base_radius2: r2,
        teeth1: 28,
        stiffness: MeshStiffness::Table(secant),
        back_stiffness: None,
        excitation: oned::Excitation::Parametric,
        ste: None,
        damping: oned::Damping::Ratio(0.05),
        backlash: 0.0,
        torque: TorqueProfile::Constant(100.0),
        law: oned::MeshLaw::Fdf(law.clone()),
        friction: None,
    };
    let c = model.damping_coefficient() / cos2;
    let p1 = OnedParams {
        record: oned::Record {
            speed: true,
            ..oned::Record::forces_and_dte()
        },
        steps_per_mesh: Some(32.0),
        ..OnedParams::default()
    };
    let r1d = oned::simulate(&model, &sweep, &p1, &Control::none()).unwrap();
    let params = DynamicsParams {
        steps_per_mesh: Some(32.0),
        meshes: vec![MeshLaw {
            backlash: Some(0.0),
            damping: Some(MeshDamping::Constant(c)),
            fdf: Some(law),
            ..MeshLaw::default()
        }],
        probes: vec![Probe::mesh("pair", MeshQuantity::Force)],
        ..DynamicsParams::default()
    };
    let r3d = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    assert_eq!(r3d.run.steps, r1d.run.steps);
    let fs = 100.0 / r1;
    let cb = cos2.sqrt();
    let ferr = super::tests_oned::force_error(&r1d.mesh_force, &r3d.probes[0].values, cb, fs);
    let cmp = compare_with_oned(&r1d, &r3d, "pair").unwrap();
    let (w1, w3) = (cmp.peak_speed_1d.unwrap(), cmp.peak_speed_3d.unwrap());
    eprintln!(
        "stiff FDF 1D vs 3D: max |ΔF|/F_static = {ferr:.2e}; {cmp:?}; peak {:.0} vs {:.0} rpm",
        w1 / RPM,
        w3 / RPM
    );
    assert!(cmp.dynamic_factor_1d > 1.2, "{cmp:?}");
    assert!(ferr < 2e-3, "{ferr:.3e}");
    assert!(cmp.difference.abs() < 1e-3, "{cmp:?}");
    assert!((w1 - w3).abs() < 0.01 * w1, "{cmp:?}");
}

#[test]
fn two_inertia_mesh_mode_is_the_closed_form_at_the_tangent_and_at_the_secant() {
    // The paper's helical pair on shafts and bearings 1e6× stiffer than the fixture's, no
    // brake, a load inertia on the wheel shaft (the 1D model's two free inertias, `tests_oned`):
    // torsionally a two-inertia system whose only soft spring is the mesh. Its mesh mode is
    // f = √(k_t/m_e)/2π with m_e = I1·I2/(I1·r_b2² + I2·r_b1²) (I the shafts' rigid polar
    // inertias, disks and load included) and k_t the transverse mesh stiffness, the System's
    // normal spring times cos² β_b (§A.6). The STE table is the LTCA's of the paper pair at
    // 50/100/200 N·m with the case-2 misalignment 17.93 µm held (a load-dependent law: tangent
    // ≈ 1.4 × secant at 100 N·m, FDF-3). At the tangent law (`at_tangent_stiffness`, the FDF's
    // mean tangent at 100 N·m) and at the secant (connect stiffness = the mean of eq. 4 at the
    // 100 N·m row, over cos² β_b) the engine's lowest elastic mode and its Campbell branch
    // (gyroscopic, 0–15000 rpm) must be the closed form within 1e-4. Why 1e-4: the shafts'
    // torsion and bending and the bearings are in series with the mesh at ≥ 1e4 × its
    // stiffness (the fixture's shaft torsion at the gears is ~1e7 N/m along the line of action,
    // 1e13 here, against 2e8: a shift ½·k_mesh/k_series ≈ 1e-5), the eigensolver converges to
    // 1e-8, and the gyroscopic coupling of the torsion mode to bending modes ~1e3 × higher is of
    // order (Ω/ω_bending)²; the tangent and secant modes differ by ~20 %, so the test tells them
    // apart by three orders of magnitude. The 1D model's natural frequency (law "fdf": the mean
    // tangent; law "secant": the mean secant) is the same closed form on the same inertias.
    use crate::solve::campbell::{campbell, CampbellParams};
    use crate::solve::modal::{modes, ModalParams};
    use crate::solve::oned::{MeshLaw as OnedLaw, MeshStiffness, OnedModel};
    let (mut spec, r1, r2) = super::tests_oned::stiff_helical_spec(1e6);
    let pair = crate::examples::paper_pair(0.0).unwrap();
    let opts = crate::stiffness::SteOptions {
        misalignment: 17.93e-6,
        ..Default::default()
    };
    let table = crate::stiffness::ste_table(&pair, &[50.0, 100.0, 200.0], &opts).unwrap();
    let rb = pair.pinion.base_radius;
    let law = ForceDeflection::new(&table.ste, rb).unwrap();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let k_tan = mean(&law.tangent_row(100.0).unwrap());
    let row = table.ste.row(1);
    let k_sec = mean(&row.iter().map(|d| 100.0 / (rb * d)).collect::<Vec<_>>());
    assert!(k_tan > 1.2 * k_sec, "{k_tan} vs {k_sec}");
    // The secant model: the connect stiffness is the secant along the normal.
    let sys0 = super::tests::sys_of(&spec);
    let cos2 = 1.0 - sys0.meshes[0].geometry.normal[2].powi(2);
    spec.meshes[0].mesh_stiffness = k_sec / cos2;
    let sys_sec = super::tests::sys_of(&spec);
    let (sys_tan, _) = at_tangent_stiffness(&sys_sec, &[(0, k_tan)]);
    let (i1, i2) = (
        super::tests_oned::shaft_inertia(&sys_sec, 0),
        super::tests_oned::shaft_inertia(&sys_sec, 1),
    );
    let m_e = i1 * i2 / (i1 * r2 * r2 + i2 * r1 * r1);
    let closed = |k: f64| (k / m_e).sqrt() / (2.0 * PI);
    let oned = |l: OnedLaw, k: f64| OnedModel {
        inertia1: i1,
        inertia2: i2,
        base_radius1: r1,
        base_radius2: r2,
        teeth1: 28,
        stiffness: MeshStiffness::Constant(k),
        back_stiffness: None,
        excitation: crate::solve::oned::Excitation::Parametric,
        ste: None,
        damping: crate::solve::oned::Damping::Ratio(0.05),
        backlash: 0.0,
        torque: TorqueProfile::Constant(100.0),
        law: l,
        friction: None,
    };
    for (name, sys, k, one) in [
        (
            "tangent",
            &sys_tan,
            k_tan,
            oned(OnedLaw::Fdf(law.clone()), 1.0),
        ),
        ("secant", &sys_sec, k_sec, oned(OnedLaw::Secant, k_sec)),
    ] {
        let modal = modes(sys, &ModalParams::lowest(4)).unwrap();
        let mesh_mode = modal.modes.iter().find(|m| !m.rigid).unwrap();
        let cp = CampbellParams {
            reference_shaft: 0,
            speed_min: 0.0,
            speed_max: 15000.0 * RPM,
            points: 4,
            mesh_harmonics: 1,
            shaft_harmonics: 1,
            gyroscopic: true,
        };
        let cb = campbell(sys, &modal, &cp).unwrap();
        let f_ref = closed(k);
        let worst_campbell = cb.frequencies[0]
            .iter()
            .map(|f| (f / f_ref - 1.0).abs())
            .fold(0.0f64, f64::max);
        println!(
            "{name}: k_t {k:.5e} N/m, closed form {f_ref:.3} Hz, mode {:.3} Hz ({:+.2e}, {}), Campbell worst {worst_campbell:.2e}, 1D {:.3} Hz",
            mesh_mode.frequency,
            mesh_mode.frequency / f_ref - 1.0,
            mesh_mode.label,
            one.natural_frequency()
        );
        assert!(mesh_mode.label.contains("mesh"), "{}", mesh_mode.label);
        assert!((mesh_mode.frequency / f_ref - 1.0).abs() < 1e-4, "{name}");
        assert!(worst_campbell < 1e-4, "{name}: {worst_campbell}");
        assert!(
            (one.natural_frequency() / f_ref - 1.0).abs() < 1e-12,
            "{name}"
        );
    }
}
