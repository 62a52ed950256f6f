//! System-level tests: assembly, free motions, statics.
#![allow(clippy::needless_range_loop)]

use super::examples::*;
use super::sparse::to_dense;
use super::*;
use crate::material::Material;
use crate::model::*;
use crate::solve::statics::*;

pub(super) fn rigid_material() -> Material {
    // torsionally and laterally very stiff shafts (E 1e19 Pa) of real steel density
    Material {
        name: "rigid".into(),
        e: 1e19,
        nu: 0.3,
        rho: 7850.0,
    }
}

/// Polar inertia (kg·m²) of a whole 120-mm, 20-mm shaft: ρ J L.
pub(super) fn shaft_polar_inertia() -> f64 {
    7850.0 * std::f64::consts::PI * 0.02f64.powi(4) / 32.0 * 0.12
}

#[test]
fn assembled_matrices_are_symmetric_and_json_round_trips() {
    let spec = fixture_gearbox(0.01);
    let text = spec.to_json().unwrap();
    assert_eq!(GearboxSpec::from_json(&text).unwrap(), spec);
    let sys = assemble(&spec).unwrap();
    for a in [&sys.mass, &sys.stiffness_with_mean_mesh()] {
        let d = to_dense(a);
        let mut worst = 0.0f64;
        let mut big = 0.0f64;
        for i in 0..sys.n_dof {
            for j in 0..sys.n_dof {
                worst = worst.max((d[(i, j)] - d[(j, i)]).abs());
                big = big.max(d[(i, j)].abs());
            }
        }
        // element, disk and rank-1 terms are each exactly symmetric; summation order may differ
        assert!(worst <= 1e-15 * big, "asymmetry {worst} of {big}");
    }
    // the gears sit on nodes at 40 mm; placement puts the output at the centre distance
    let (mesh, r1, r2) = fixture_mesh("pair", "pinion", "wheel", 0.0);
    assert!((sys.shafts[1].placement.x - (r1 + r2)).abs() < 1e-15);
    assert!((sys.nodes[sys.gears[0].node].position - 0.04).abs() < 1e-15);
    assert!((mesh.center_distance - (r1 + r2)).abs() < 1e-15);
}

#[test]
fn free_shaft_has_six_rigid_modes_and_is_refused_by_name() {
    let mut spec = GearboxSpec {
        shafts: vec![ShaftSpec {
            name: "input".into(),
            sections: vec![
                SectionSpec {
                    length: 0.05,
                    outer_diameter: 0.03,
                    inner_diameter: 0.0,
                },
                SectionSpec {
                    length: 0.07,
                    outer_diameter: 0.02,
                    inner_diameter: 0.008,
                },
            ],
            material: Material::steel(),
            element_length: 0.01,
        }],
        ..Default::default()
    };
    let err = assemble(&spec).unwrap_err().to_string();
    for motion in [
        "move along x",
        "move along y",
        "move along z",
        "tilt about x",
        "tilt about y",
        "turn about z",
    ] {
        assert!(
            err.contains(&format!("shaft `input` can {motion} freely")),
            "{err}"
        );
    }
    // six zero eigenvalues of the free shaft's K (dense, via the element assembly)
    spec.bearings.push(BearingSpec {
        axial: 1.0,
        tilt: 1.0,
        ..BearingSpec::radial("b", "input", 0.0, 1.0)
    });
    spec.brakes.push(BrakeSpec {
        shaft: "input".into(),
        position: 0.0,
        stiffness: Some(1.0),
        damping: 0.0,
    });
    let sys = assemble(&spec).unwrap();
    let mut k = to_dense(&sys.stiffness);
    let b = sys.bearings[0].node;
    for d in 0..6 {
        // remove the 1-N/m springs again
        k[(6 * b + d, 6 * b + d)] -= 1.0;
    }
    let p = super::eigen::dense_modes(&k, &to_dense(&sys.mass), 8).unwrap();
    let top = p.values[7];
    for v in &p.values[..6] {
        // zero to round-off relative to the first elastic mode
        assert!(v.abs() < 1e-9 * top, "{v} vs {top}");
    }
}

#[test]
fn unconstrained_messages_name_the_free_motion() {
    let mut spec = fixture_gearbox(0.02);
    spec.brakes.clear();
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("shafts `input`, `output` can turn freely about z together"),
        "{err}"
    );
    assert!(err.contains("add a brake or a load inertia"), "{err}");
    let mut spec = fixture_gearbox(0.02);
    spec.meshes[0].base_helix_angle = 0.0;
    spec.bearings[2].axial = 0.0;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("shaft `output` can move along z freely: add axial bearing stiffness"),
        "{err}"
    );
    // a gear outside its shaft, a negative stiffness, a placement conflict
    let mut spec = fixture_gearbox(0.02);
    spec.gears[1].position = 0.2;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("gear `wheel` on shaft `output`: position = 0.2 m is outside 0–0.12 m"),
        "{err}"
    );
    let mut spec = fixture_gearbox(0.02);
    spec.meshes[0].mesh_stiffness = -1.0;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("mesh `pair`: mesh stiffness = -1 N/m must be positive"),
        "{err}"
    );
    let mut spec = fixture_two_stage(0.02);
    // close the loop input–output with a third mesh that cannot fit
    let (mut m3, r1, _) = fixture_mesh("loop", "p3", "w2", 0.0);
    m3.gear1 = "p3".into();
    spec.gears.push(GearMount {
        gear: "p3".into(),
        position: 0.1,
        ..spec.gears[0].clone()
    });
    spec.meshes.push(m3);
    let _ = r1;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(err.contains("mesh `loop` places shaft `output`"), "{err}");
    let mut spec = fixture_gearbox(0.02);
    spec.shafts[0].sections[0].inner_diameter = 0.02;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("shaft `input` section 1: inner diameter = 0.02 m is outside 0–0.02 m"),
        "{err}"
    );
    let mut spec = fixture_gearbox(0.02);
    spec.shafts[1].sections[0].length = 0.0;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("shaft `output` section 1: length = 0 m must be positive"),
        "{err}"
    );
    let mut spec = fixture_gearbox(0.02);
    spec.bearings[3].position = -0.01;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains(
            "bearing `output-B` on shaft `output`: position = -0.01 m is outside 0–0.12 m"
        ),
        "{err}"
    );
    let mut spec = fixture_gearbox(0.02);
    spec.meshes[0].center_distance *= 1.01;
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(err.contains("mesh `pair`: centre distance"), "{err}");
    let mut spec = fixture_gearbox(0.02);
    let mut twice = spec.meshes[0].clone();
    twice.name = "again".into();
    spec.meshes.push(twice);
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("mesh `again`: gears `pinion` and `wheel` are already meshed by mesh `pair`"),
        "{err}"
    );
    let mut spec = fixture_gearbox(0.02);
    spec.meshes.clear();
    let err = assemble(&spec).unwrap_err().to_string();
    assert!(
        err.contains("shaft `output` is not connected to shaft `input`"),
        "{err}"
    );
}

/// Two shafts with rigid shafts and bearings, free to roll (load inertia at the wheel).
/// Returns the spec and the total polar inertias (kg·m²) of the two rigid rotors.
pub(super) fn rigid_pair(helix: f64) -> (GearboxSpec, f64, f64) {
    let (mut mesh, _, _) = fixture_mesh("pair", "pinion", "wheel", 0.7);
    mesh.base_helix_angle = helix;
    let mut spec = fixture_gearbox(0.04);
    for s in &mut spec.shafts {
        s.material = rigid_material();
    }
    for b in &mut spec.bearings {
        b.radial = 1e16;
        b.axial = 1e16;
        b.tilt = 1e12;
    }
    spec.brakes.clear();
    spec.meshes = vec![mesh];
    spec.loads.push(LoadInertia {
        shaft: "output".into(),
        position: 0.04,
        inertia: 1e-3,
        torque: 0.0,
    });
    let i1 = spec.gears[0].polar_inertia + shaft_polar_inertia();
    let i2 = spec.gears[1].polar_inertia + shaft_polar_inertia() + 1e-3;
    (spec, i1, i2)
}

#[test]
fn static_equilibrium_bearings_balance_mesh_force_and_torques_through_ratio() {
    let spec = fixture_gearbox(0.01);
    let sys = assemble(&spec).unwrap();
    let st = statics(&sys).unwrap();
    let m = &spec.meshes[0];
    let t = 100.0;
    let bb = m.base_helix_angle.abs();
    let mesh = &st.meshes[0];
    // pinion torque balance: F r_b1 cos β_b = T (the only torsional path); round-off only
    assert!(
        (mesh.force * m.base_radius1 * bb.cos() / t - 1.0).abs() < 1e-9,
        "{}",
        mesh.force
    );
    // brake reacts T r_b2/r_b1 (relative 1e-9: solve round-off, the penalty carries it exactly)
    assert!((st.brake_torques[0] / (t * m.base_radius2 / m.base_radius1) - 1.0).abs() < 1e-9);
    // bearing reactions on each shaft balance the mesh force ∓F n (forces and moments)
    let n = sys.meshes[0].geometry.normal;
    for (shaft, sign) in [(0usize, 1.0), (1usize, -1.0)] {
        let mut sum = [0.0; 3];
        for (b, r) in sys.bearings.iter().zip(&st.bearings) {
            if sys.nodes[b.node].shaft == shaft {
                for d in 0..3 {
                    sum[d] += r.force[d];
                }
            }
        }
        for d in 0..3 {
            assert!(
                (sum[d] - sign * mesh.force * n[d]).abs() < 1e-9 * mesh.force,
                "shaft {shaft} dir {d}: {sum:?}"
            );
        }
    }
    // torque along the input shaft: −T (positive-face convention) up to the pinion, 0 beyond
    let s0 = &st.shafts[0];
    for s in &s0.stations {
        let want = if s.position < 0.04 - 1e-12
            || (s.position - 0.04).abs() < 1e-12 && s.torque.abs() > 1.0
        {
            -t
        } else {
            0.0
        };
        assert!(
            (s.torque - want).abs() < 1e-7 * t,
            "at {}: {}",
            s.position,
            s.torque
        );
    }
}

#[test]
fn static_misalignment_matches_beam_slope() {
    // spur pair, simply supported shafts (radial only, very stiff), gear at a = 40 mm of L = 120 mm
    let mut spec = fixture_gearbox(0.01);
    let mesh = &mut spec.meshes[0];
    mesh.base_helix_angle = 0.0;
    mesh.pressure_angle = 20f64.to_radians();
    mesh.center_distance = (mesh.base_radius1 + mesh.base_radius2) / mesh.pressure_angle.cos();
    for b in &mut spec.bearings {
        b.radial = 1e15;
    }
    let sys = assemble(&spec).unwrap();
    let st = statics(&sys).unwrap();
    let ms = &st.meshes[0];
    let mat = Material::steel();
    let i = std::f64::consts::PI * 0.02f64.powi(4) / 64.0;
    let (a, l) = (0.04, 0.12);
    let b = l - a;
    // section rotation at the load point of a simply supported Timoshenko beam equals the
    // Euler–Bernoulli slope P a b (b − a)/(3 E I L); each shaft tilts the same way relative to
    // its own load, and the two loads are opposite, so Δθ is twice one shaft's.
    let slope = ms.force * a * b * (b - a) / (3.0 * mat.e * i * l);
    let want = 0.026 * 2.0 * slope;
    // FE nodal rotations are exact for point loads; bearing compliance (1e15 N/m vs a shaft
    // stiffness ~4e7 N/m) leaves a rigid tilt of order 1e-7 relative
    assert!(
        (ms.misalignment / want - 1.0).abs() < 1e-6,
        "{} vs {want}",
        ms.misalignment
    );
    assert!(ms.misalignment > 0.0);
}

#[test]
fn inertia_relief_with_a_load_inertia() {
    let (mut spec, i1, i2) = rigid_pair(0.0);
    let m = spec.meshes[0].clone();
    let ratio = m.base_radius2 / m.base_radius1;
    spec.torques = vec![TorqueInput::new("input", 0.0, 50.0)];
    // balanced: the wheel turns −z, so a load torque +T r_b2/r_b1 holds the train; F = T/r_b1
    spec.loads[0].torque = 50.0 * ratio;
    let sys = assemble(&spec).unwrap();
    let st = statics(&sys).unwrap();
    assert!(st.rigid_accelerations[0].abs() < 1e-9);
    assert!((st.meshes[0].force * m.base_radius1 / 50.0 - 1.0).abs() < 1e-9);
    // unbalanced: T alone accelerates both gears; the mesh force accelerates the output side,
    // F r_b2 = I2 α2 with α2 = α1 r_b1/r_b2 and α1 = T/(I1 + I2 (r_b1/r_b2)²)
    spec.loads[0].torque = 0.0;
    let sys = assemble(&spec).unwrap();
    let st = statics(&sys).unwrap();
    let a1 = 50.0 / (i1 + i2 / (ratio * ratio));
    let f = i2 * a1 / ratio / m.base_radius2;
    // rigid rotors: only the shafts' residual flexibility (< 1e-6) separates FE from the formula
    assert!(
        (st.meshes[0].force / f - 1.0).abs() < 1e-6,
        "{} vs {f}",
        st.meshes[0].force
    );
}
