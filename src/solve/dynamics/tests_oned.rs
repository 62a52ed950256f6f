//! The 3D model against the 1D model (`crate::solve::oned`) on very stiff shafts and bearings.

use super::tests::sys_of;
use super::*;
use crate::control::Control;
use crate::fe::sparse::to_dense;
use crate::fe::System;
use crate::material::Material;
use crate::model::{GearboxSpec, LoadInertia};
use crate::solve::oned::{self, MeshStiffness, OnedModel, OnedParams};
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::{DEG, MM, RPM};

/// Polar inertia of shaft `s` turning rigidly: 1ᵀM_θzθz1 over its θz DOFs (kg·m²).
pub(super) fn shaft_inertia(sys: &System, s: usize) -> f64 {
    let m = to_dense(&sys.mass);
    let dofs: Vec<usize> = sys.shafts[s].nodes.iter().map(|&n| 6 * n + 5).collect();
    dofs.iter()
        .map(|&i| dofs.iter().map(|&j| m[(i, j)]).sum::<f64>())
        .sum()
}

/// A spur version of the paper pair (α = 20°, m = 3.175 mm) on shafts and bearings made `stiff`
/// times stiffer than steel and 1e9 N/m, the wheel carrying a load inertia with the balancing
/// load torque: the 1D model's assumptions (rigid shafts, free pinion and wheel).
pub(super) fn stiff_spur_spec(stiff: f64) -> (GearboxSpec, f64, f64) {
    let mut s = paper_gearbox_spec(20.0 * MM);
    let (m, a) = (3.175 * MM, 20.0 * DEG);
    let (r1, r2) = (28.0 * m / 2.0 * a.cos(), 53.0 * m / 2.0 * a.cos());
    let me = &mut s.meshes[0];
    me.base_helix_angle = 0.0;
    me.pressure_angle = a;
    me.base_radius1 = r1;
    me.base_radius2 = r2;
    me.center_distance = (r1 + r2) / a.cos();
    me.mesh_stiffness = 5e8;
    for sh in &mut s.shafts {
        sh.material = Material {
            e: 2e11 * stiff,
            ..Material::steel()
        };
    }
    for b in &mut s.bearings {
        b.radial = 1e9 * stiff;
        b.axial = 1e9 * stiff;
    }
    s.brakes.clear();
    s.loads.push(LoadInertia {
        shaft: "output".into(),
        position: 40.0 * MM,
        inertia: 0.002,
        torque: 100.0 * r2 / r1,
    });
    (s, r1, r2)
}

/// The paper's helical pair on shafts and bearings made `stiff` times stiffer, the wheel with a
/// load inertia and the balancing load torque.
pub(super) fn stiff_helical_spec(stiff: f64) -> (GearboxSpec, f64, f64) {
    let mut s = paper_gearbox_spec(20.0 * MM);
    for sh in &mut s.shafts {
        sh.material = Material {
            e: 2e11 * stiff,
            ..Material::steel()
        };
    }
    for b in &mut s.bearings {
        b.radial = 1e9 * stiff;
        b.axial = 1e9 * stiff;
    }
    let (r1, r2) = (s.meshes[0].base_radius1, s.meshes[0].base_radius2);
    s.brakes.clear();
    s.loads.push(LoadInertia {
        shaft: "output".into(),
        position: 40.0 * MM,
        inertia: 0.002,
        torque: 100.0 * r2 / r1,
    });
    (s, r1, r2)
}

/// Run the 1D model and the 3D model of `spec` through `sweep` with the same transverse table,
/// inertias, damping, step and initial state; returns (max |F_1D − F_n,3D·cos β_b|/F_static,
/// max |DTE_1D − DTE_3D|/DTE_static, 1D dynamic factor).
fn compare(spec: &GearboxSpec, r1: f64, r2: f64, sweep: &SpeedProfile) -> (f64, f64, f64) {
    compare_with(spec, r1, r2, sweep, 0.05, 0.0, 32.0).0
}

/// [`compare`] with damping ratio `zeta`, dead-zone half-width `b` (m, along the normal) and
/// `spm` steps per mesh period; also returns the 1D and 3D contact-loss shares.
fn compare_with(
    spec: &GearboxSpec,
    r1: f64,
    r2: f64,
    sweep: &SpeedProfile,
    zeta: f64,
    b: f64,
    spm: f64,
) -> ((f64, f64, f64), (f64, f64)) {
    let table = paper_stiffness_table();
    let sys = sys_of(spec);
    assert_eq!(sys.rigid_modes.len(), 1);
    let cos2 = 1.0 - sys.meshes[0].geometry.normal[2].powi(2);
    let model = OnedModel {
        inertia1: shaft_inertia(&sys, 0),
        inertia2: shaft_inertia(&sys, 1),
        base_radius1: r1,
        base_radius2: r2,
        teeth1: 28,
        stiffness: MeshStiffness::Table(table.clone()),
        back_stiffness: None,
        excitation: oned::Excitation::Parametric,
        ste: None,
        damping: oned::Damping::Ratio(zeta),
        backlash: 2.0 * b / cos2.sqrt(),
        torque: TorqueProfile::Constant(100.0),
        law: crate::solve::oned::MeshLaw::Secant,
        friction: None,
    };
    // The same damping force along the transverse line: c_n = c_t / cos² β_b.
    let c = model.damping_coefficient() / cos2;
    let p1 = OnedParams {
        record: oned::Record {
            speed: true,
            ..oned::Record::forces_and_dte()
        },
        steps_per_mesh: Some(spm),
        ..OnedParams::default()
    };
    let r1d = oned::simulate(&model, sweep, &p1, &Control::none()).unwrap();
    // 3D initial state: static with the phase-0 stiffness (the 1D model's start).
    let mut s0 = sys.clone();
    s0.meshes[0].mesh_stiffness = table.eval(0.0, 100.0) / cos2;
    let mut q0 = crate::solve::statics::statics(&s0).unwrap().displacement;
    // Backlash: the drive flank closes the gap b first, by rolling the pinion (the input shaft
    // turns freely against the mesh only).
    let g0 = sys.mesh_vector(0);
    let pin = &sys.shafts[0].nodes;
    let roll: f64 = pin.iter().map(|&nd| g0[6 * nd + 5]).sum();
    for &nd in pin {
        q0[6 * nd + 5] += b / roll;
    }
    let params = DynamicsParams {
        steps_per_mesh: Some(spm),
        meshes: vec![MeshLaw {
            backlash: Some(b),
            damping: Some(MeshDamping::Constant(c)),
            ..MeshLaw::table(table.clone())
        }],
        probes: vec![
            Probe::mesh("pair", MeshQuantity::Force),
            Probe::mesh("pair", MeshQuantity::Dte),
        ],
        initial: InitialState::Given {
            displacement: q0,
            velocity: vec![0.0; sys.n_dof],
        },
        ..DynamicsParams::default()
    };
    let r3d = simulate(&sys, sweep, &params, &Control::none()).unwrap();
    assert_eq!(r3d.run.steps, r1d.run.steps);
    assert!((r3d.run.step - r1d.run.step).abs() < 1e-15);
    let fs = 100.0 / r1;
    let cb = cos2.sqrt();
    let ferr = force_error(&r1d.mesh_force, &r3d.probes[0].values, cb, fs);
    let ds = fs / table.mean_at(100.0);
    let derr = r1d
        .dte
        .iter()
        .zip(&r3d.probes[1].values)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
        / ds;
    let df = r1d.mesh_force.iter().fold(0.0f64, |a, b| a.max(*b)) / fs;
    // The side-by-side summary: same dynamic factor, same peak speed.
    let cmp = compare_with_oned(&r1d, &r3d, "pair").unwrap();
    assert!(cmp.difference.abs() < 0.01, "{cmp:?}");
    let (w1, w3) = (cmp.peak_speed_1d.unwrap(), cmp.peak_speed_3d.unwrap());
    assert!((w1 - w3).abs() < 0.01 * w1, "{cmp:?}");
    eprintln!(
        "1D vs 3D (β_b = {:.2}°): {} steps, m_eq = {:.4} kg, max |ΔF|/F_static = {ferr:.3e}, max |ΔDTE|/DTE_static = {derr:.3e}, 1D dynamic factor {df:.5}",
        cos2.sqrt().acos() / DEG,
        r3d.run.steps,
        model.equivalent_mass()
    );
    (
        (ferr, derr, df),
        (r1d.contact_loss_share, r3d.meshes[0].contact_loss_share),
    )
}

/// With very stiff shafts and bearings the 3D model is the 1D model: same m_eq (from the shafts'
/// rigid polar inertias), same transverse k table, same damping, same step, same initial state
/// (static with the phase-0 stiffness). What remains is the compliance of shafts and bearings in
/// series with the mesh (it shifts the mesh resonance); it must fall in proportion when they are
/// made 100× stiffer (checked: at least 20×), and stay within the 1 % of the static force
/// over a run-up through the mesh resonance. Spur pair here; the helical pair below.
#[test]
fn stiff_3d_mesh_force_equals_the_1d_model_over_a_runup() {
    let sweep = SpeedProfile::Runup {
        from: 5000.0 * RPM,
        to: 8000.0 * RPM,
        duration: 0.2,
    };
    let (s4, r1, r2) = stiff_spur_spec(1e4);
    let (e4, _, df) = compare(&s4, r1, r2, &sweep);
    let (s6, r1, r2) = stiff_spur_spec(1e6);
    let (e6, d6, _) = compare(&s6, r1, r2, &sweep);
    // The run crosses the mesh resonance: the force is really dynamic.
    assert!(df > 1.2, "{df}");
    assert!(e4 < 0.01, "{e4}");
    assert!(e6 < e4 / 20.0, "{e6} vs {e4}");
    assert!(d6 < 1e-3, "{d6}");
}

/// The helical pair: the table is the transverse stiffness (eq. 4), converted to the normal
/// spring by k_n = k_t/cos² β_b; the normal force times cos β_b and the transverse DTE must equal
/// the 1D model's force and DTE. Shafts and bearings 1e6× stiffer (as the converged spur case):
/// 1e-3 of the static force.
#[test]
fn stiff_helical_3d_equals_the_1d_model_in_the_transverse_frame() {
    let sweep = SpeedProfile::Runup {
        from: 5000.0 * RPM,
        to: 8000.0 * RPM,
        duration: 0.2,
    };
    let (s, r1, r2) = stiff_helical_spec(1e6);
    let (ferr, derr, df) = compare(&s, r1, r2, &sweep);
    assert!(df > 1.2, "{df}");
    assert!(ferr < 1e-3, "{ferr}");
    assert!(derr < 1e-3, "{derr}");
}

/// Backlash: a lightly damped (ζ = 0.01) stiff spur pair through its resonance loses contact
/// (the parametric response exceeds the static deflection), so the dead zone and the branch
/// solve are exercised (about 250 steps in the gap); 3D and 1D must agree on the force within the
/// issue's 1 % of the static force and on the share of steps without contact within 0.05
/// points (≈ 45 of 89 600 steps: impacts make the contact instants sensitive), at 128 steps
/// per mesh period (THEORY.md §E.1).
#[test]
fn stiff_3d_with_backlash_loses_contact_like_the_1d_model() {
    let sweep = SpeedProfile::Runup {
        from: 6000.0 * RPM,
        to: 7500.0 * RPM,
        duration: 0.2,
    };
    let (s, r1, r2) = stiff_spur_spec(1e6);
    let ((ferr, _, df), (l1, l3)) = compare_with(&s, r1, r2, &sweep, 0.01, 10e-6, 128.0);
    eprintln!("backlash: contact-loss share 1D {l1:.4}, 3D {l3:.4}");
    assert!(l1 > 1e-3, "the 1D run loses contact: {l1}");
    assert!((l1 - l3).abs() < 5e-4, "{l1} vs {l3}");
    assert!(ferr < 0.01, "{ferr}");
    assert!(df > 1.5, "{df}");
}

/// STE displacement excitation (Özgüven–Houser: mean stiffness, e = STE − mean): the stiff
/// helical 3D model with `ste` against the 1D model with `Excitation::Ste`, same STE table
/// (transverse, from the stand-in stiffness table by eq. 4), same mean stiffness, damping, step
/// and start (static with k̄, displaced and moving with e(0), ė(0)). Normal force × cos β_b and
/// transverse DTE must equal the 1D force and DTE within 1e-3 of their static values, as the
/// parametric helical case.
#[test]
fn ste_excitation_equals_the_1d_model() {
    let sweep = SpeedProfile::Runup {
        from: 5000.0 * RPM,
        to: 8000.0 * RPM,
        duration: 0.2,
    };
    let (spec, r1, r2) = stiff_helical_spec(1e6);
    let sys = sys_of(&spec);
    let k_table = paper_stiffness_table();
    let ste_row: Vec<f64> = k_table.row(0).iter().map(|k| 100.0 / (k * r1)).collect();
    let ste = crate::table::PhaseTable::new(vec![100.0], ste_row.len(), ste_row).unwrap();
    let k_t = k_table.mean_at(100.0);
    let model = OnedModel {
        inertia1: shaft_inertia(&sys, 0),
        inertia2: shaft_inertia(&sys, 1),
        base_radius1: r1,
        base_radius2: r2,
        teeth1: 28,
        stiffness: MeshStiffness::Constant(k_t),
        back_stiffness: None,
        excitation: oned::Excitation::Ste,
        ste: Some(ste.clone()),
        damping: oned::Damping::Ratio(0.05),
        backlash: 0.0,
        torque: TorqueProfile::Constant(100.0),
        law: crate::solve::oned::MeshLaw::Secant,
        friction: None,
    };
    let p1 = OnedParams {
        steps_per_mesh: Some(32.0),
        record: oned::Record::forces_and_dte(),
        ..OnedParams::default()
    };
    let r1d = oned::simulate(&model, &sweep, &p1, &Control::none()).unwrap();
    let cos2 = 1.0 - sys.meshes[0].geometry.normal[2].powi(2);
    let cb = cos2.sqrt();
    // Start: static with k̄, the pinion rolled by e(0) and turning at ė(0) (normal frame).
    let mean = ste.row(0).iter().sum::<f64>() / ste.n as f64;
    let n = ste.n as f64;
    let e0 = (ste.row(0)[0] - mean) * cb;
    let de0 = 0.5 * (ste.row(0)[1] - ste.row(0)[ste.n - 1]) * n * cb;
    let edot0 = de0 * 28.0 * sweep.speed(0.0) / (2.0 * std::f64::consts::PI);
    let mut q0 = crate::solve::statics::statics(&sys).unwrap().displacement;
    let mut v0 = vec![0.0; sys.n_dof];
    let g0 = sys.mesh_vector(0);
    let pin = &sys.shafts[0].nodes;
    let roll: f64 = pin.iter().map(|&nd| g0[6 * nd + 5]).sum();
    for &nd in pin {
        q0[6 * nd + 5] += e0 / roll;
        v0[6 * nd + 5] += edot0 / roll;
    }
    let c = model.damping_coefficient() / cos2;
    let law = MeshLaw {
        stiffness: Some(MeshStiffness::Constant(k_t)),
        damping: Some(MeshDamping::Constant(c)),
        ste: Some(ste),
        ..MeshLaw::default()
    };
    let params = DynamicsParams {
        steps_per_mesh: Some(32.0),
        meshes: vec![law],
        probes: vec![
            Probe::mesh("pair", MeshQuantity::Force),
            Probe::mesh("pair", MeshQuantity::Dte),
        ],
        initial: InitialState::Given {
            displacement: q0,
            velocity: v0,
        },
        ..DynamicsParams::default()
    };
    let r3d = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    assert_eq!(r3d.run.steps, r1d.run.steps);
    let fs = 100.0 / r1;
    let ferr = force_error(&r1d.mesh_force, &r3d.probes[0].values, cb, fs);
    let ds = fs / k_t;
    let derr = r1d
        .dte
        .iter()
        .zip(&r3d.probes[1].values)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
        / ds;
    let df = r1d.mesh_force.iter().fold(0.0f64, |a, b| a.max(*b)) / fs;
    eprintln!("STE excitation, 1D vs 3D: max |ΔF|/F_static = {ferr:.3e}, max |ΔDTE|/DTE_static = {derr:.3e}, 1D dynamic factor {df:.5}");
    assert!(df > 1.05, "{df}");
    assert!(ferr < 1e-3, "{ferr}");
    assert!(derr < 1e-3, "{derr}");
}

/// The largest difference between the 1D mesh force and the 3D normal force times cos β_b
/// (`cb`), over the static force `fs` (N): how the stiff 3D runs are compared with the 1D one.
pub(super) fn force_error(f1d: &[f64], f3d: &[f64], cb: f64, fs: f64) -> f64 {
    f1d.iter()
        .zip(f3d)
        .fold(0.0f64, |a, (x, y)| a.max((x - y * cb).abs()))
        / fs
}
