//! The paper's test case as an engine example: its 28/53 helical pair and two-shaft gearbox
//! (shared/reference, Table 2 and Fig. 6), built with the model builder. It is the one paper
//! gearbox of the crate: `std/paper` in scripts, the Rust tests, the benchmarks and
//! `examples/paper_gearbox.rs` all build it here.
//!
//! The paper gives the pair (z 28/53, m_n 3.175 mm, α_n 20°, β 20°, b 26 mm), 20 mm solid shafts
//! and the gear 40 mm from the near bearing. What it leaves open is an option of
//! [`PaperOptions`], with these defaults: 120 mm shafts with bearings at both ends (radial
//! 5e8 N/m, the bearing at 0 also axial 1e8 N/m), 20 mm gear bores (ISO 53 rack A), input torque
//! 100 N·m at the input shaft's start, a rigid brake at the output shaft's end, the mean mesh
//! stiffness from a loaded tooth contact analysis at that torque, 5 mm shaft elements, no drive
//! or load inertia, E = 2·10^5 MPa. The paper study (`scripts/paper_case.rhai`) adds the
//! paper's rotor inertias as drive and load inertias and reacts the load through a compliant
//! coupling (THEORY §I.1).
//!
//! ```
//! use geardyn::examples::{paper_gearbox, paper_pair, PaperOptions};
//! let pair = paper_pair(50e-6).unwrap();
//! let mut opts = PaperOptions::default();
//! opts.element_length = 20e-3; // coarse: a quick doc test
//! let sys = paper_gearbox(&pair, &opts).unwrap().assemble().unwrap();
//! // two shafts of 6 elements, 6 DOFs per node
//! assert_eq!(sys.n_dof, 2 * 7 * 6);
//! ```

use crate::geometry::{Gear, GearSpec, GeometryError, Pair, PairSpec, Rack};
use crate::material::Material;
use crate::model::{
    BearingSpec, BrakeSpec, BuildError, ConnectOptions, Gearbox, LoadInertia, ShaftSpec,
};
use crate::solve::oned::{Damping, Excitation, MeshStiffness, OnedModel};
use crate::stiffness::{SteOptions, StiffnessError};
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::{DEG, MM, RPM};

/// The paper's sweep: the input shaft from 1000 to 15000 rpm in 10 s.
pub fn paper_sweep() -> SpeedProfile {
    SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 15000.0 * RPM,
        duration: 10.0,
    }
}

/// The paper's polar inertia of each rotor, I1 = I2 (kg·m², Table 2 "shaft inertia"), which its
/// 1D model takes from the 3D model's matrices.
pub const PAPER_ROTOR_INERTIA: f64 = 0.0115;

/// Gear data of Table 2 shared by both gears: normal module 3.175 mm, α_n 20°, face 26 mm,
/// ISO 53 rack A, 20 mm bore, steel; `teeth` and the signed helix angle `helix` (rad) differ.
fn paper_gear(name: &str, teeth: i64, helix: f64, hub_radius: Option<f64>) -> GearSpec {
    GearSpec {
        name: name.into(),
        teeth,
        normal_module: 3.175 * MM,
        pressure_angle: 20.0 * DEG,
        helix_angle: helix,
        face_width: 26.0 * MM,
        rack: Rack::ISO53_A,
        shift: 0.0,
        bore_diameter: 20.0 * MM,
        hub_radius,
        material: Material::steel(),
    }
}

/// The paper's pair: the 28-tooth right-hand pinion and the 53-tooth left-hand wheel
/// (β = 20°), tight centre distance, with `backlash` (m, along the transverse line of action).
pub fn paper_pair(backlash: f64) -> Result<Pair, GeometryError> {
    paper_pair_with_hub(backlash, None)
}

/// [`paper_pair`] with both gear bodies' hub radius `hub_radius` (m; `None`: the 10 mm shaft
/// radius), the radius from which the gear body twists in series with the mesh (THEORY §A.10):
/// the paper gives neither hub nor bore, so the study varies it.
pub fn paper_pair_with_hub(backlash: f64, hub_radius: Option<f64>) -> Result<Pair, GeometryError> {
    let pinion = Gear::new(&paper_gear("pinion", 28, 20.0 * DEG, hub_radius))?;
    let wheel = Gear::new(&paper_gear("wheel", 53, -20.0 * DEG, hub_radius))?;
    Pair::new(
        pinion,
        wheel,
        &PairSpec {
            center_distance: None,
            backlash,
        },
    )
}

/// The choices the paper leaves open (module doc), with its defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperOptions {
    /// Input torque on the input shaft at 0 (N·m).
    pub torque: f64,
    /// Shaft length between the end bearings (m).
    pub span: f64,
    /// Distance of each gear from its shaft's bearing at 0 (m).
    pub gear_at: f64,
    /// Radial stiffness of every bearing (N/m).
    pub k_radial: f64,
    /// Axial stiffness of the bearing at 0 of each shaft (N/m).
    pub k_axial: f64,
    /// Largest shaft element length (m).
    pub element_length: f64,
    /// Polar inertia of the drive rotor at the input shaft's start, where the torque acts (kg·m²;
    /// 0: none).
    pub drive_inertia: f64,
    /// Polar inertia of the load rotor at the output shaft's far end, where the brake reacts the
    /// torque (kg·m²; 0: none).
    pub load_inertia: f64,
    /// Torsional stiffness of the coupling between the load and ground at the output's far end
    /// (N·m/rad; `None`: a rigid brake, which holds the load inertia still).
    pub coupling: Option<f64>,
    /// Torsional damping of that coupling (N·m·s/rad).
    pub coupling_damping: f64,
    /// Young's modulus of the shafts (Pa; Table 2: 2·10^5 MPa); a large value makes the shafts
    /// near-rigid for the study's model checks.
    pub shaft_modulus: f64,
}

impl Default for PaperOptions {
    fn default() -> Self {
        PaperOptions {
            torque: 100.0,
            span: 120.0 * MM,
            gear_at: 40.0 * MM,
            k_radial: 5e8,
            k_axial: 1e8,
            element_length: 5.0 * MM,
            drive_inertia: 0.0,
            load_inertia: 0.0,
            coupling: None,
            coupling_damping: 0.0,
            shaft_modulus: Material::steel().e,
        }
    }
}

/// The paper's two-shaft gearbox around `pair` (module doc): shafts `input` and `output`,
/// bearings `input A`/`input B`/`output A`/`output B`, the mesh `pinion/wheel` with the
/// LTCA mean stiffness at the input torque; the drive rotor at the input's start and the load
/// rotor at the output's end (load inertias, θz only) when their inertias are given (THEORY §I.1).
pub fn paper_gearbox(pair: &Pair, o: &PaperOptions) -> Result<Gearbox, BuildError> {
    let mut b = Gearbox::new();
    let steel = Material {
        e: o.shaft_modulus,
        ..Material::steel()
    };
    for shaft in ["input", "output"] {
        b.add_shaft(ShaftSpec::uniform(
            shaft,
            o.span,
            20.0 * MM,
            steel.clone(),
            o.element_length,
        ))?;
    }
    b.mount(&pair.pinion, "input", o.gear_at)?;
    b.mount(&pair.wheel, "output", o.gear_at)?;
    for shaft in ["input", "output"] {
        let mut a = BearingSpec::radial(&format!("{shaft} A"), shaft, 0.0, o.k_radial);
        a.axial = o.k_axial;
        b.add_bearing(a);
        b.add_bearing(BearingSpec::radial(
            &format!("{shaft} B"),
            shaft,
            o.span,
            o.k_radial,
        ));
    }
    b.connect(pair, ConnectOptions::default())?;
    b.add_torque("input", 0.0, o.torque);
    // Rotors as θz inertias only: their mass and diametral inertia the paper does not give.
    for (shaft, at, inertia) in [
        ("input", 0.0, o.drive_inertia),
        ("output", o.span, o.load_inertia),
    ] {
        if inertia > 0.0 {
            b.add_load(LoadInertia {
                shaft: shaft.into(),
                position: at,
                inertia,
                torque: 0.0,
            });
        }
    }
    b.add_brake(BrakeSpec {
        stiffness: o.coupling,
        damping: o.coupling_damping,
        ..BrakeSpec::rigid("output", o.span)
    });
    Ok(b)
}

/// The paper's gearbox with every default and 50 µm backlash (the paper study's value).
pub fn paper() -> Result<Gearbox, BuildError> {
    let pair = paper_pair(50.0e-6).map_err(|e| BuildError {
        message: e.to_string(),
    })?;
    paper_gearbox(&pair, &PaperOptions::default())
}

/// The paper's 1D model of `pair` (its eq. 3) at the constant pinion torque `torque` (N·m):
/// I1 = I2 = [`PAPER_ROTOR_INERTIA`], the pair's base radii and backlash, the mesh stiffness
/// k(φ) of the loaded tooth contact analysis at `torque` (64 positions per mesh period) as a
/// parametric excitation, mesh damping ζ = 0.05. For the STE excitation set `excitation` and
/// `ste` (the same analysis's `to_table()?.ste`).
pub fn paper_oned(pair: &Pair, torque: f64) -> Result<OnedModel, StiffnessError> {
    let ste = crate::stiffness::ste(
        pair,
        &SteOptions {
            torque,
            ..Default::default()
        },
    )?;
    let table = ste.to_table()?;
    Ok(OnedModel {
        inertia1: PAPER_ROTOR_INERTIA,
        inertia2: PAPER_ROTOR_INERTIA,
        base_radius1: pair.pinion.base_radius,
        base_radius2: pair.wheel.base_radius,
        teeth1: pair.pinion.teeth,
        stiffness: MeshStiffness::Table(table.k),
        back_stiffness: None,
        excitation: Excitation::Parametric,
        ste: None,
        damping: Damping::Ratio(0.05),
        backlash: pair.backlash,
        torque: TorqueProfile::Constant(torque),
        law: crate::solve::oned::MeshLaw::Secant,
        friction: None,
    })
}

/// The paper's 1D model of `pair` ([`paper_oned`] at the constant torque `torque`, N·m) with the
/// force–deflection law (THEORY.md §A.9) of the LTCA's STE table at `torques` (N·m, ascending,
/// bracketing `torque`) with the mesh misalignment `misalignment` (m) at every row.
pub fn paper_oned_fdf(
    pair: &Pair,
    torque: f64,
    torques: &[f64],
    misalignment: f64,
) -> Result<OnedModel, String> {
    let opts = SteOptions {
        misalignment,
        ..Default::default()
    };
    let table = crate::stiffness::ste_table(pair, torques, &opts).map_err(|e| e.to_string())?;
    let law = crate::stiffness::ForceDeflection::new(&table.ste, pair.pinion.base_radius)
        .map_err(|e| e.to_string())?;
    let mut m = paper_oned(pair, torque).map_err(|e| e.to_string())?;
    m.law = crate::solve::oned::MeshLaw::Fdf(law);
    m.validate().map_err(|e| e.to_string())?;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::statics::statics;

    #[test]
    fn the_paper_gearbox_carries_the_torque_by_its_ratio() {
        // Statics of the free-standing example: the brake reacts T·r_b2/r_b1 and the normal
        // mesh force is T/(r_b1 cos β_b) (closed forms of a rigid-body balance; the solver is
        // linear, so only rounding separates them: 1e-6 relative).
        let pair = paper_pair(0.0).unwrap();
        let o = PaperOptions {
            element_length: 10.0 * MM,
            ..Default::default()
        };
        let sys = paper_gearbox(&pair, &o).unwrap().assemble().unwrap();
        let st = statics(&sys).unwrap();
        let u = pair.wheel.base_radius / pair.pinion.base_radius;
        let brake = st.brake_torques[0].abs();
        assert!((brake - 100.0 * u).abs() < 1e-6 * 100.0 * u, "{brake}");
        let f = 100.0 / (pair.pinion.base_radius * pair.base_helix_angle.cos());
        assert!(
            (st.meshes[0].force - f).abs() < 1e-6 * f,
            "{}",
            st.meshes[0].force
        );
    }

    #[test]
    fn the_1d_model_has_the_paper_inertias_and_the_ltca_mean_stiffness() {
        // m_eq = 1/(r_b1²/I1 + r_b2²/I2) with the paper's I1 = I2 (its eq. 2), and the model's
        // mean stiffness is the LTCA mean at the same torque (same numbers, 1e-12).
        let pair = paper_pair(50e-6).unwrap();
        let m = paper_oned(&pair, 100.0).unwrap();
        let (r1, r2) = (pair.pinion.base_radius, pair.wheel.base_radius);
        let meq = 1.0 / (r1 * r1 / PAPER_ROTOR_INERTIA + r2 * r2 / PAPER_ROTOR_INERTIA);
        assert!((m.equivalent_mass() - meq).abs() < 1e-12 * meq);
        let k = crate::stiffness::ste(
            &pair,
            &SteOptions {
                torque: 100.0,
                ..Default::default()
            },
        )
        .unwrap()
        .k_mean();
        assert!((m.mean_stiffness() - k).abs() < 1e-9 * k);
        assert_eq!(m.backlash, 50e-6);
        m.validate().unwrap();
    }

    #[test]
    fn the_mesh_stiffness_is_the_ltca_mean_along_the_normal() {
        // k_n = k_t / cos²β_b with k_t the LTCA mean at the pinion torque (100 N·m): the same
        // numbers computed independently here.
        let pair = paper_pair(0.0).unwrap();
        let b = paper_gearbox(&pair, &PaperOptions::default()).unwrap();
        let spec = b.resolved_spec().unwrap();
        let kt = crate::stiffness::ste(
            &pair,
            &crate::stiffness::SteOptions {
                torque: 100.0,
                ..Default::default()
            },
        )
        .unwrap()
        .k_mean();
        let cb = pair.base_helix_angle.cos();
        assert!((spec.meshes[0].mesh_stiffness - kt / (cb * cb)).abs() < 1e-9 * kt);
        // the pinion is right-hand: the FE base helix angle is negative (crate::model doc)
        assert!(spec.meshes[0].base_helix_angle < 0.0);
        assert_eq!(spec.meshes[0].driving, 1.0);
    }
}
