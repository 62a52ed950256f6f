//! Tests against the 1D model, the statics solver and the full model, and of multi-mesh trains.

use super::tests::{all_dofs, dense_solve, matvec, small_spec, sys_of};
use super::*;
use crate::control::Control;
use crate::fe::sparse::to_dense;
use crate::material::Material;
use crate::model::{
    BearingSpec, BrakeSpec, GearMount, GearboxSpec, MeshCouplingSpec, ShaftSpec, TorqueInput,
};
use crate::solve::oned::MeshStiffness;
use crate::sweep::SpeedProfile;
use crate::table::PhaseTable;
use crate::units::{DEG, MM, RPM};
use faer::Mat;

/// A very slow run-up (at most 7 Hz mesh frequency against a 3 kHz mesh mode) is quasi-static:
/// the elastic mesh force follows the static solution with the stiffness at the current phase.
/// The reference is `crate::solve::statics` with the mesh stiffness set to the table value at
/// φ(t) = z·θ(t)/(2π) from the speed profile. Dynamic errors scale as (ω_exc/ω_n)² (≈ 1e-4 for
/// the tenth harmonic of the table) and the damping lag 2ζ·ω_exc/ω_n; after 0.1 s the start
/// transient (k(0) ≠ k̄) has decayed by e^(−ζω_n t) < 1e-40. Tolerance 2e-3 of the static force.
#[test]
fn very_slow_runup_follows_the_static_solution() {
    let mut spec = small_spec();
    spec.damping = crate::model::DampingSpec::Rayleigh {
        alpha: 0.0,
        beta: 5e-6,
    };
    let sys = sys_of(&spec);
    let table = paper_stiffness_table();
    let sweep = SpeedProfile::Runup {
        from: 5.0 * RPM,
        to: 15.0 * RPM,
        duration: 0.5,
    };
    let params = DynamicsParams {
        meshes: vec![MeshLaw {
            damping: Some(MeshDamping::Ratio(0.1)),
            ..MeshLaw::table(table.clone())
        }],
        steps_per_mesh: Some(2000.0),
        probes: vec![
            Probe::mesh("pair", MeshQuantity::ElasticForce),
            Probe::mesh("pair", MeshQuantity::Stiffness),
        ],
        every: 50,
        ..DynamicsParams::default()
    };
    let r = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    let cos2 = 1.0 - sys.meshes[0].geometry.normal[2].powi(2);
    let times = r.time();
    let mut worst = 0.0f64;
    let mut checked = 0;
    for (i, &t) in times
        .iter()
        .enumerate()
        .filter(|(_, &t)| t > 0.1)
        .step_by(4)
    {
        let phase = crate::sweep::mesh_phase(28, sweep.angle(t));
        let kn = table.eval(phase, 100.0) / cos2;
        assert!(
            (r.probes[1].values[i] - kn).abs() < 1e-6 * kn,
            "stiffness at t = {t}"
        );
        let mut s2 = sys.clone();
        s2.meshes[0].mesh_stiffness = kn;
        let fs = crate::solve::statics::statics(&s2).unwrap().meshes[0].force;
        worst = worst.max((r.probes[0].values[i] - fs).abs() / fs);
        checked += 1;
    }
    eprintln!("slow run-up: {checked} points, max |F − F_static|/F_static = {worst:.3e}");
    assert!(checked > 20);
    assert!(worst < 2e-3, "{worst}");
}

/// The pseudo-modal model (modes below 20 kHz plus static corrections) against the full model
/// on the paper gearbox through the mesh resonance. The kept modes cover the mesh frequency
/// (≤ 3.7 kHz here) and its harmonics up to 5×; the static corrections make the mean mesh
/// compliance exact, so the remaining error is the dynamics of the dropped modes above 20 kHz:
/// 1 % of the static force.
#[test]
fn reduced_model_matches_the_full_model_on_mesh_force() {
    let sys = paper_gearbox_system();
    let sweep = SpeedProfile::Runup {
        from: 5000.0 * RPM,
        to: 8000.0 * RPM,
        duration: 0.1,
    };
    let (full, red) = full_and_reduced(&sys, &sweep, Reduction::Cutoff(20_000.0));
    let fs = full.meshes[0].static_force;
    let (a, b) = (&full.probes[0].values, &red.probes[0].values);
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / fs;
    let (ta, tb) = (&full.probes[4].values, &red.probes[4].values);
    let terr = ta
        .iter()
        .zip(tb)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / 100.0;
    eprintln!(
        "reduced vs full: {}; max |ΔF|/F_static = {err:.3e}; shaft torque max |ΔT|/T = {terr:.3e}; dynamic factor {:.5} vs {:.5}",
        red.reduction.description, full.meshes[0].dynamic_factor, red.meshes[0].dynamic_factor
    );
    assert!(red.reduction.kept < sys.n_dof / 4);
    assert_eq!(red.reduction.static_vectors, 2);
    assert!(err < 0.01, "{err}");
    assert!(terr < 0.01, "{terr}");
}

/// Spur gear blank mass and polar inertia (kg, kg·m²) of z teeth, module 3 mm, 20 mm face.
fn blank(z: f64) -> (f64, f64) {
    let r = z * 3.0 * MM / 2.0;
    let m = std::f64::consts::PI * r * r * 0.02 * 7850.0;
    (m, 0.5 * m * r * r)
}

/// A two-stage spur train: input (28) → mid (53 | 20) → output (41), module 3 mm, α = 20°;
/// a brake on the output.
fn train_spec() -> GearboxSpec {
    let a = 20.0 * DEG;
    let rb = |z: f64| z * 3.0 * MM / 2.0 * a.cos();
    let gear = |name: &str, shaft: &str, at: f64, z: f64| {
        let (m, ip) = blank(z);
        GearMount {
            gear: name.into(),
            shaft: shaft.into(),
            position: at,
            mass: m,
            polar_inertia: ip,
            diametral_inertia: ip / 2.0,
            face_width: 0.02,
        }
    };
    let mesh = |name: &str, g1: &str, g2: &str, z1: f64, z2: f64, psi: f64, driving: f64| {
        MeshCouplingSpec {
            name: name.into(),
            gear1: g1.into(),
            gear2: g2.into(),
            pinion_teeth: z1 as u32,
            base_radius1: rb(z1),
            base_radius2: rb(z2),
            pressure_angle: a,
            base_helix_angle: 0.0,
            center_distance: (rb(z1) + rb(z2)) / a.cos(),
            line_of_centers_angle: psi,
            mesh_stiffness: 4e8,
            mesh_damping: 0.0,
            backlash: 0.0,
            driving,
            contact_offset: 0.0,
            hub_compliance: 0.0,
        }
    };
    let brg = |name: &str, shaft: &str, at: f64| BearingSpec {
        axial: 1e9,
        ..BearingSpec::radial(name, shaft, at, 1e9)
    };
    let steel = Material::steel();
    GearboxSpec {
        shafts: vec![
            ShaftSpec::uniform("input", 0.12, 0.025, steel.clone(), 0.02),
            ShaftSpec::uniform("mid", 0.16, 0.025, steel.clone(), 0.02),
            ShaftSpec::uniform("output", 0.12, 0.025, steel, 0.02),
        ],
        gears: vec![
            gear("p1", "input", 0.04, 28.0),
            gear("w1", "mid", 0.04, 53.0),
            gear("p2", "mid", 0.11, 20.0),
            gear("w2", "output", 0.05, 41.0),
        ],
        bearings: vec![
            brg("i0", "input", 0.0),
            brg("i1", "input", 0.12),
            brg("m0", "mid", 0.0),
            brg("pair", "mid", 0.16),
            brg("o0", "output", 0.0),
            brg("o1", "output", 0.12),
        ],
        // The mid shaft turns about −z, so its pinion p2 drives about −z.
        meshes: vec![
            mesh("s1", "p1", "w1", 28.0, 53.0, 0.0, 1.0),
            mesh("s2", "p2", "w2", 20.0, 41.0, 90.0 * DEG, -1.0),
        ],
        torques: vec![TorqueInput::new("input", 0.0, 100.0)],
        brakes: vec![BrakeSpec::rigid("output", 0.12)],
        ..GearboxSpec::default()
    }
}

fn wave_table(mean: f64, amp: f64, shift: f64) -> PhaseTable {
    let n = 48;
    let row = (0..n)
        .map(|i| {
            mean * (1.0 + amp * (2.0 * std::f64::consts::PI * (i as f64 / n as f64 + shift)).cos())
        })
        .collect();
    PhaseTable::new(vec![100.0], n, row).unwrap()
}

/// A two-mesh train runs, and each mesh's phase advances at its own rate: mesh s2's pinion
/// turns at r_b1/r_b2 = 28/53 of the input, so its phase advances 20/53 as fast as s1's
/// (kinematics, exact up to the roundoff of the unwrapped phase); each recorded stiffness is its
/// own table at its own phase (1e-9 relative: linear interpolation, same arithmetic).
#[test]
fn two_mesh_train_phases_advance_at_their_own_rates() {
    let sys = sys_of(&train_spec());
    let (t1, t2) = (wave_table(4e8, 0.1, 0.0), wave_table(3e8, 0.15, 0.3));
    let sweep = SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 3000.0 * RPM,
        duration: 0.05,
    };
    let q = |m: &str, x| Probe::mesh(m, x);
    let params = DynamicsParams {
        meshes: vec![MeshLaw::table(t1.clone()), MeshLaw::table(t2.clone())],
        probes: vec![
            q("s1", MeshQuantity::Phase),
            q("s2", MeshQuantity::Phase),
            q("s1", MeshQuantity::Stiffness),
            q("s2", MeshQuantity::Stiffness),
            q("s1", MeshQuantity::Force),
            q("s2", MeshQuantity::Force),
        ],
        ..DynamicsParams::default()
    };
    let r = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    assert!(r.run.divergence.is_none() && !r.run.interrupted);
    let unwrap = |p: &[f64]| {
        let mut turns = 0.0;
        let mut out = vec![p[0]];
        for w in p.windows(2) {
            if w[1] < w[0] {
                turns += 1.0;
            }
            out.push(w[1] + turns);
        }
        out
    };
    let (c1, c2) = (unwrap(&r.probes[0].values), unwrap(&r.probes[1].values));
    let rate = c2.last().unwrap() / c1.last().unwrap();
    eprintln!(
        "two-mesh train: {} steps, cycles {:.3} and {:.3}, ratio {rate:.12} (20/53 = {:.12})",
        r.run.steps,
        c1.last().unwrap(),
        c2.last().unwrap(),
        20.0 / 53.0
    );
    assert!((rate - 20.0 / 53.0).abs() < 1e-9);
    assert!((r.meshes[1].speed_ratio + 28.0 / 53.0).abs() < 1e-12);
    // Envelopes: one entry per completed cycle of each mesh, covering every step's extremes.
    for j in 0..2 {
        let env = &r.envelopes[j];
        assert_eq!(env.len(), r.meshes[j].cycles.floor() as usize, "mesh {j}");
        let top = env.force_max.iter().fold(f64::MIN, |a, b| a.max(*b));
        assert!(
            top <= r.meshes[j].max_force
                && env.force_min.iter().all(|&v| v >= r.meshes[j].min_force)
        );
        assert!(env
            .force_rms
            .iter()
            .zip(&env.force_max)
            .all(|(a, b)| a <= b));
    }
    for i in (0..r.samples()).step_by(97) {
        let k1 = t1.eval(r.probes[0].values[i], 100.0);
        let k2 = t2.eval(r.probes[1].values[i], 100.0 * 53.0 / 28.0);
        assert!((r.probes[2].values[i] - k1).abs() < 1e-9 * k1);
        assert!((r.probes[3].values[i] - k2).abs() < 1e-9 * k2);
    }
    // Both meshes carry their static loads on average: F2/F1 = (T·53/28 / r_b2')/(T / r_b1).
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let f_ratio = mean(&r.probes[5].values) / mean(&r.probes[4].values);
    let expect = (53.0 / 28.0) * (28.0 / 20.0);
    assert!(
        (f_ratio - expect).abs() < 0.02 * expect,
        "{f_ratio} vs {expect}"
    );
}

/// One step of the two-mesh train from a state where mesh s2 is just inside its backlash and
/// closing: the Woodbury correction with the coupled active-set branch solve and the Newton
/// discrete-gradient refinement (§E.4) equals the direct dense solve of the full effective matrix
/// with the branches the engine chose and s2's secant stiffness iterated to its fixed point — and
/// those branches are consistent with the dense solution's deflections. 1e-10 relative as in
/// the single-mesh test.
#[test]
fn woodbury_step_with_branch_change_equals_direct_dense_solve() {
    let mut spec = train_spec();
    spec.damping = crate::model::DampingSpec::Rayleigh {
        alpha: 2.0,
        beta: 1e-6,
    };
    let sys0 = sys_of(&spec);
    let q0: Vec<f64> = crate::solve::statics::statics(&sys0)
        .unwrap()
        .displacement
        .iter()
        .map(|v| 2.0 * v)
        .collect();
    let v0: Vec<f64> = q0
        .iter()
        .enumerate()
        .map(|(i, v)| v * (300.0 + 10.0 * (i % 5) as f64))
        .collect();
    let dt_target = 2e-6;
    let d2: f64 = sys0.mesh_deflection(1, &q0);
    let dv2: f64 = sys0.mesh_deflection(1, &v0);
    assert!(dv2 > 0.0);
    let b2 = d2 + 0.5 * dv2 * dt_target;
    let (k, c) = ([4.1e8, 2.9e8], [800.0, 600.0]);
    let b = [0.0, b2];
    let n = sys0.n_dof;
    let laws = (0..2)
        .map(|j| MeshLaw {
            stiffness: Some(MeshStiffness::Constant(k[j])),
            frame: StiffnessFrame::Normal,
            backlash: Some(b[j]),
            damping: Some(MeshDamping::Constant(c[j])),
            ste: None,
            slices: None,
            fdf: None,
            friction: None,
            face: None,
        })
        .collect();
    let mut probes = all_dofs(&sys0);
    probes.push(Probe::mesh("s1", MeshQuantity::Contact));
    probes.push(Probe::mesh("s2", MeshQuantity::Contact));
    let params = DynamicsParams {
        meshes: laws,
        steps_per_mesh: Some(1.0),
        probes,
        initial: InitialState::Given {
            displacement: q0.clone(),
            velocity: v0.clone(),
        },
        ..DynamicsParams::default()
    };
    // One step of Δt: 28·ω/(2π)·Δt·1 < 1 step per mesh period.
    let sweep = SpeedProfile::Constant {
        speed: 100.0 * RPM,
        duration: dt_target,
    };
    let r = simulate(&sys0, &sweep, &params, &Control::none()).unwrap();
    assert_eq!(r.run.steps, 1);
    let st0: Vec<f64> = r.probes[n..].iter().map(|p| p.values[0]).collect();
    let st1: Vec<f64> = r.probes[n..].iter().map(|p| p.values[1]).collect();
    assert_eq!(st0, vec![1.0, 0.0]);
    assert_eq!(st1, vec![1.0, 1.0], "mesh s2 closes its gap in the step");
    let dt = r.run.step;
    let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
    let (kd, md, cd) = (
        to_dense(&sys0.stiffness),
        to_dense(&sys0.mass),
        to_dense(&sys0.damping),
    );
    let g: Vec<Vec<f64>> = (0..2).map(|j| sys0.mesh_vector(j)).collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let f_mesh = |j: usize, s: f64, d: f64, dv: f64| s.abs() * k[j] * (d - s * b[j]) + c[j] * dv;
    let kq = matvec(&kd, &q0);
    let cv = matvec(&cd, &v0);
    let mut rhs0: Vec<f64> = (0..n).map(|i| sys0.force[i] - kq[i] - cv[i]).collect();
    for j in 0..2 {
        let fj = f_mesh(j, st0[j], dot(&g[j], &q0), dot(&g[j], &v0));
        rhs0.iter_mut().zip(&g[j]).for_each(|(r, gv)| *r -= gv * fj);
    }
    let acc0 = dense_solve(&md, &rhs0);
    // Mesh s2 closes its gap inside the step, so it carries the discrete gradient of §E.4:
    // from the dead zone (no force, no energy) 2f̄ = k·h₊²/(δ₊ − δₙ), i.e. a secant stiffness
    // k·h₊/(δ₊ − δₙ) on h₊ = δ₊ − b. The dense reference iterates that stiffness to its fixed
    // point (an independent solve of the same nonlinear step).
    let dense_step = |k2: f64| {
        let kk = [k[0], k2];
        let keff = Mat::<f64>::from_fn(n, n, |i, jj| {
            let mut v = kd[(i, jj)] + a0 * md[(i, jj)] + a1 * cd[(i, jj)];
            for j in 0..2 {
                v += (st1[j].abs() * kk[j] + a1 * c[j]) * g[j][i] * g[j][jj];
            }
            v
        });
        let mx: Vec<f64> = (0..n)
            .map(|i| a0 * q0[i] + 4.0 / dt * v0[i] + acc0[i])
            .collect();
        let cx: Vec<f64> = (0..n).map(|i| a1 * q0[i] + v0[i]).collect();
        let (m1, c1) = (matvec(&md, &mx), matvec(&cd, &cx));
        let mut rhs: Vec<f64> = (0..n).map(|i| sys0.force[i] + m1[i] + c1[i]).collect();
        for j in 0..2 {
            let gc = st1[j] * kk[j] * b[j] + c[j] * (a1 * dot(&g[j], &q0) + dot(&g[j], &v0));
            rhs.iter_mut().zip(&g[j]).for_each(|(r, gv)| *r += gc * gv);
        }
        dense_solve(&keff, &rhs)
    };
    let mut k2 = k[1];
    let mut x1 = dense_step(k2);
    for _ in 0..60 {
        let d1 = dot(&g[1], &x1);
        k2 = k[1] * (d1 - b2) / (d1 - d2);
        x1 = dense_step(k2);
    }
    assert!(
        dot(&g[1], &x1) > b2,
        "the dense solution is consistent with contact in s2"
    );
    let got: Vec<f64> = r.probes[..n].iter().map(|p| p.values[1]).collect();
    let scale = x1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = x1
        .iter()
        .zip(&got)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    eprintln!("woodbury step: max error {:.2e} relative", err / scale);
    assert!(err <= 1e-10 * scale, "max error {err:e} vs scale {scale:e}");
}

/// The fe stage's two-stage helical train (the paper pair twice, ψ = 0 and 60°): the reduced
/// model's coupled two-mesh branch solve (κ = k̄ for both meshes, Woodbury in modal space)
/// against the full model, both meshes, over a run-up through the first mesh's resonance band;
/// 1 % of each mesh's static force, as the single-mesh case.
#[test]
fn two_stage_helical_train_reduced_matches_full() {
    let sys = sys_of(&crate::fe::examples::fixture_two_stage(10.0 * MM));
    let sweep = SpeedProfile::Runup {
        from: 5000.0 * RPM,
        to: 8000.0 * RPM,
        duration: 0.05,
    };
    let run = |reduction| {
        let law = MeshLaw {
            damping: Some(MeshDamping::Ratio(0.05)),
            ..MeshLaw::table(paper_stiffness_table())
        };
        let probes = vec![
            Probe::mesh("stage1", MeshQuantity::Force),
            Probe::mesh("stage2", MeshQuantity::Force),
        ];
        let p = DynamicsParams {
            meshes: vec![law.clone(), law],
            probes,
            reduction,
            ..DynamicsParams::default()
        };
        simulate(&sys, &sweep, &p, &Control::none()).unwrap()
    };
    let (full, red) = (run(Reduction::Full), run(Reduction::Cutoff(20_000.0)));
    for j in 0..2 {
        let fs = full.meshes[j].static_force;
        let err = full.probes[j]
            .values
            .iter()
            .zip(&red.probes[j].values)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / fs;
        eprintln!(
            "two-stage, mesh {j}: static force {fs:.1} N, max |ΔF|/F_static = {err:.3e}; {}",
            red.reduction.description
        );
        assert!(fs > 0.0 && err < 0.01, "{err}");
    }
    assert!(
        full.run.warnings.iter().all(|w| !w.contains("back flanks")),
        "{:?}",
        full.run.warnings
    );
}
