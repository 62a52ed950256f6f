//! Gearbox spec structs and their validation.
//!
//! Conventions (DESIGN.md §2): shafts lie along global z; a position on a shaft is the axial
//! distance (m) from the shaft's start; torques are about +z. Angles are in radians.
//!
//! **Helix sign.** [`MeshCouplingSpec::base_helix_angle`] is signed: its sign is the sign of the
//! axial (z) component of the contact normal n (pointing from the pinion flank into the wheel)
//! when the pinion drives in +z. For a pinion whose helix advances like a right-hand screw
//! along +z (a right-hand pinion) that sign is negative, for a left-hand pinion positive
//! (the flank normal is perpendicular to the helix tangent r·e_θ ± c·e_z). The binding converts a
//! gear's hand to this sign.
//!
//! **Normal mesh stiffness.** [`MeshCouplingSpec::mesh_stiffness`] acts along the normal n. An
//! STE gives a transverse stiffness k_t; the binding converts with k_n = k_t / cos² β_b
//! (THEORY.md §A.6), so that k_n (r_b cos β_b)² = k_t r_b².

use crate::material::Material;
use serde::{Deserialize, Serialize};

/// One cylindrical section of a stepped shaft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Section length along the shaft (m).
    pub length: f64,
    /// Outer diameter (m).
    pub outer_diameter: f64,
    /// Inner (bore) diameter (m); 0 for a solid section.
    #[serde(default)]
    pub inner_diameter: f64,
}

/// A shaft: stepped sections in order from its start, a material and a mesh size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpec {
    /// Shaft name, unique in the gearbox.
    pub name: String,
    /// Sections from the shaft's start (position 0) to its end.
    pub sections: Vec<SectionSpec>,
    /// Shaft material.
    #[serde(default)]
    pub material: Material,
    /// Maximum finite-element length (m).
    pub element_length: f64,
}

impl ShaftSpec {
    /// A uniform solid shaft of `length` (m) and `diameter` (m), elements at most `element_length` (m).
    pub fn uniform(
        name: &str,
        length: f64,
        diameter: f64,
        material: Material,
        element_length: f64,
    ) -> Self {
        ShaftSpec {
            name: name.to_string(),
            sections: vec![SectionSpec {
                length,
                outer_diameter: diameter,
                inner_diameter: 0.0,
            }],
            material,
            element_length,
        }
    }

    /// Total shaft length (m).
    pub fn length(&self) -> f64 {
        self.sections.iter().map(|s| s.length).sum()
    }
}

/// A gear mounted on a shaft as a rigid disk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearMount {
    /// Gear name, unique in the gearbox (meshes refer to it).
    pub gear: String,
    /// Name of the shaft carrying the gear.
    pub shaft: String,
    /// Axial position of the gear's mid-face on the shaft (m).
    pub position: f64,
    /// Gear mass (kg).
    pub mass: f64,
    /// Polar mass moment of inertia about the shaft axis (kg·m²).
    pub polar_inertia: f64,
    /// Diametral mass moment of inertia about a transverse axis (kg·m²).
    pub diametral_inertia: f64,
    /// Face width (m).
    pub face_width: f64,
}

/// A bearing: linear springs and dampers from a shaft node to ground.
///
/// `radial`, `axial`, `tilt` set both directions; `kx`, `ky`, `tilt_x`, `tilt_y` (and the
/// damping counterparts `cx`, `cy`) override one direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    /// Bearing name (for reactions and messages).
    pub name: String,
    /// Name of the shaft.
    pub shaft: String,
    /// Axial position on the shaft (m).
    pub position: f64,
    /// Radial stiffness in x and y (N/m).
    #[serde(default)]
    pub radial: f64,
    /// Radial stiffness in x, overriding `radial` (N/m).
    #[serde(default)]
    pub kx: Option<f64>,
    /// Radial stiffness in y, overriding `radial` (N/m).
    #[serde(default)]
    pub ky: Option<f64>,
    /// Axial stiffness (N/m).
    #[serde(default)]
    pub axial: f64,
    /// Tilting stiffness about x and y (N·m/rad).
    #[serde(default)]
    pub tilt: f64,
    /// Tilting stiffness about x, overriding `tilt` (N·m/rad).
    #[serde(default)]
    pub tilt_x: Option<f64>,
    /// Tilting stiffness about y, overriding `tilt` (N·m/rad).
    #[serde(default)]
    pub tilt_y: Option<f64>,
    /// Radial damping in x and y (N·s/m).
    #[serde(default)]
    pub radial_damping: f64,
    /// Radial damping in x, overriding `radial_damping` (N·s/m).
    #[serde(default)]
    pub cx: Option<f64>,
    /// Radial damping in y, overriding `radial_damping` (N·s/m).
    #[serde(default)]
    pub cy: Option<f64>,
    /// Axial damping (N·s/m).
    #[serde(default)]
    pub axial_damping: f64,
    /// Tilting damping about x and y (N·m·s/rad).
    #[serde(default)]
    pub tilt_damping: f64,
}

impl BearingSpec {
    /// A bearing with radial stiffness (N/m) only.
    pub fn radial(name: &str, shaft: &str, position: f64, radial: f64) -> Self {
        BearingSpec {
            name: name.to_string(),
            shaft: shaft.to_string(),
            position,
            radial,
            kx: None,
            ky: None,
            axial: 0.0,
            tilt: 0.0,
            tilt_x: None,
            tilt_y: None,
            radial_damping: 0.0,
            cx: None,
            cy: None,
            axial_damping: 0.0,
            tilt_damping: 0.0,
        }
    }

    /// Stiffness per node DOF [ux, uy, uz, θx, θy, θz] (N/m, N·m/rad); θz is always 0.
    pub fn stiffness(&self) -> [f64; 6] {
        let t = self.tilt;
        [
            self.kx.unwrap_or(self.radial),
            self.ky.unwrap_or(self.radial),
            self.axial,
            self.tilt_x.unwrap_or(t),
            self.tilt_y.unwrap_or(t),
            0.0,
        ]
    }

    /// Damping per node DOF [ux, uy, uz, θx, θy, θz] (N·s/m, N·m·s/rad); θz is always 0.
    pub fn damping(&self) -> [f64; 6] {
        [
            self.cx.unwrap_or(self.radial_damping),
            self.cy.unwrap_or(self.radial_damping),
            self.axial_damping,
            self.tilt_damping,
            self.tilt_damping,
            0.0,
        ]
    }
}

/// A point mass with inertias on a shaft (coupling, rotor, hub).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    /// Name (for messages).
    pub name: String,
    /// Name of the shaft.
    pub shaft: String,
    /// Axial position on the shaft (m).
    pub position: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Polar moment of inertia (kg·m²).
    #[serde(default)]
    pub polar_inertia: f64,
    /// Diametral moment of inertia (kg·m²).
    #[serde(default)]
    pub diametral_inertia: f64,
}

/// The mesh between two gears, as plain numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshCouplingSpec {
    /// Mesh name (for results and messages).
    pub name: String,
    /// Driving gear (pinion) name.
    pub gear1: String,
    /// Driven gear (wheel) name.
    pub gear2: String,
    /// Number of teeth of gear1 (–), for mesh-order lines.
    pub pinion_teeth: u32,
    /// Base radius of gear1 (m).
    pub base_radius1: f64,
    /// Base radius of gear2 (m).
    pub base_radius2: f64,
    /// Transverse working pressure angle α_tw (rad).
    pub pressure_angle: f64,
    /// Signed base helix angle β_b (rad): sign of the axial component of n (module doc); 0 for spur.
    #[serde(default)]
    pub base_helix_angle: f64,
    /// Working centre distance a (m); must equal (r_b1 + r_b2)/cos α_tw.
    pub center_distance: f64,
    /// Line-of-centres angle ψ (rad): direction from the gear1 shaft to the gear2 shaft in the xy-plane.
    #[serde(default)]
    pub line_of_centers_angle: f64,
    /// Mean mesh stiffness along the contact normal (N/m).
    pub mesh_stiffness: f64,
    /// Mesh damping along the contact normal (N·s/m).
    #[serde(default)]
    pub mesh_damping: f64,
    /// Backlash half-width along the normal (m), used by the time integrator.
    #[serde(default)]
    pub backlash: f64,
    /// Driving direction: +1 when the pinion drives about +z, −1 about −z.
    #[serde(default = "plus_one")]
    pub driving: f64,
    /// Axial offset of the contact point from both gear nodes (m); 0 when nodes sit at mid-face.
    #[serde(default)]
    pub contact_offset: f64,
    /// Hub-twist compliance of both gear bodies along the normal (m/N; THEORY.md §A.10): the
    /// part of 1/mesh_stiffness the whole face shares (a mesh in slices puts it in series with
    /// them, §D.6); set from the pair when the stiffness comes from the LTCA, else 0.
    #[serde(default)]
    pub hub_compliance: f64,
}

fn plus_one() -> f64 {
    1.0
}

/// An external torque about +z at a shaft position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueInput {
    /// Name of the shaft.
    pub shaft: String,
    /// Axial position (m).
    pub position: f64,
    /// Torque about +z (N·m).
    pub torque: f64,
}

impl TorqueInput {
    /// A torque `torque` (N·m) about +z at `position` (m) on `shaft`.
    pub fn new(shaft: &str, position: f64, torque: f64) -> Self {
        TorqueInput {
            shaft: shaft.into(),
            position,
            torque,
        }
    }
}

/// A torsional brake: θz of a node tied to ground.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeSpec {
    /// Name of the shaft.
    pub shaft: String,
    /// Axial position (m).
    pub position: f64,
    /// Torsional stiffness (N·m/rad); `None` means rigid (a penalty, see `crate::fe`).
    #[serde(default)]
    pub stiffness: Option<f64>,
    /// Torsional damping (N·m·s/rad).
    #[serde(default)]
    pub damping: f64,
}

impl BrakeSpec {
    /// A rigid, undamped brake at `position` (m) on `shaft`.
    pub fn rigid(shaft: &str, position: f64) -> Self {
        BrakeSpec {
            shaft: shaft.into(),
            position,
            stiffness: None,
            damping: 0.0,
        }
    }
}

/// A load inertia with an optional load torque; the train it sits on may roll freely.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadInertia {
    /// Name of the shaft.
    pub shaft: String,
    /// Axial position (m).
    pub position: f64,
    /// Polar moment of inertia added to θz (kg·m²).
    pub inertia: f64,
    /// Load torque about +z applied at the node (N·m); it opposes the shaft's driven rotation.
    #[serde(default)]
    pub torque: f64,
}

/// Damping model of the assembled system.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum DampingSpec {
    /// Only the bearing, brake and mesh dampers.
    #[default]
    None,
    /// C = α M + β K0 (K0 without the mesh) plus the discrete dampers; α (1/s), β (s).
    Rayleigh {
        /// Mass-proportional coefficient α (1/s).
        alpha: f64,
        /// Stiffness-proportional coefficient β (s).
        beta: f64,
    },
    /// Modal damping ratio ζ (–) per mode, built from the modes by `crate::solve::modal::modal_damping`.
    Modal {
        /// Damping ratio ζ of every mode (–).
        ratio: f64,
    },
}

/// A complete gearbox model.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxSpec {
    /// Shafts; the first one is placed at the origin.
    #[serde(default)]
    pub shafts: Vec<ShaftSpec>,
    /// Gears mounted on shafts.
    #[serde(default)]
    pub gears: Vec<GearMount>,
    /// Bearings to ground.
    #[serde(default)]
    pub bearings: Vec<BearingSpec>,
    /// Point masses.
    #[serde(default)]
    pub masses: Vec<PointMass>,
    /// Gear meshes.
    #[serde(default)]
    pub meshes: Vec<MeshCouplingSpec>,
    /// External input torques.
    #[serde(default)]
    pub torques: Vec<TorqueInput>,
    /// Torsional brakes.
    #[serde(default)]
    pub brakes: Vec<BrakeSpec>,
    /// Load inertias.
    #[serde(default)]
    pub loads: Vec<LoadInertia>,
    /// Damping model.
    #[serde(default)]
    pub damping: DampingSpec,
}
