//! The model builder: a gearbox assembled from shafts, gears mounted on shafts, bearings, point
//! masses, torques, brakes and load inertias, with gear pairs connected by
//! [`Gearbox::connect`].
//!
//! The builder keeps the gear geometry ([`Gear`], [`Pair`]) beside the numbers-only
//! [`GearboxSpec`] and resolves, when the model is assembled, what a spec alone cannot say:
//!
//! - **driving senses** through the whole train: the input shafts (those with a torque) turn
//!   about +z for a positive torque, and each external mesh reverses the sense
//!   (docs/THEORY.md §D);
//! - **each mesh's stiffness**: the transverse mean stiffness k_t of the pair — given, or from a
//!   loaded tooth contact analysis at the pinion's share of the input torque — is put along the
//!   contact normal as k_n = k_t / cos²β_b;
//! - **the sign of the base helix angle** in the FE convention (the axial component of the
//!   contact normal when the pinion drives about +z: negative for a right-hand pinion) and
//!   **half the backlash** along the normal, k_n's companion in the backlash law.
//!
//! Every named item may carry an *origin* (for scripts, `file:line`), and an assembly error
//! that names the item says where it was added.

use crate::fe::{FeError, System};
use crate::geometry::{Gear, Pair};
use crate::model::{
    BearingSpec, BrakeSpec, DampingSpec, GearMount, GearboxSpec, LoadInertia, MeshCouplingSpec,
    PointMass, ShaftSpec, TorqueInput,
};
use crate::stiffness::SteOptions;
use std::collections::BTreeMap;

mod analyses;

/// Where the mean stiffness of a connected pair comes from.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum PairStiffness {
    /// A loaded tooth contact analysis of the pair at the pinion's share of the input torque
    /// (at least 1 N·m), default options.
    #[default]
    Ltca,
    /// A transverse mean mesh stiffness k_t (N/m), e.g. `SteResult::k_mean`.
    Transverse(f64),
}

/// Options of [`Gearbox::connect`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConnectOptions {
    /// Mesh name; default "pinion/wheel" from the gear names.
    pub name: Option<String>,
    /// Line-of-centres angle ψ (rad): direction from the pinion's shaft to the wheel's, in the
    /// xy-plane (0 = the wheel's shaft along +x).
    pub psi: f64,
    /// The pair's mean stiffness.
    pub stiffness: PairStiffness,
    /// Mesh damping along the contact normal (N·s/m).
    pub damping: f64,
}

/// A pair connected in the gearbox.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    /// Index of its mesh in `spec.meshes`.
    pub mesh: usize,
    /// The pair's geometry.
    pub pair: Pair,
    /// Where its mean stiffness comes from.
    pub stiffness: PairStiffness,
}

/// A gearbox that cannot be built or analysed, with where its items were added when known.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{message}")]
pub struct BuildError {
    /// The message, with "(`item` was added at …)" notes for the items it names.
    pub message: String,
}

impl BuildError {
    fn new(message: impl Into<String>) -> Self {
        BuildError {
            message: message.into(),
        }
    }
}

/// Shafts of the STE computed with [`Gearbox::ste`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaftModel {
    /// Rigid shafts and bearings: no misalignment.
    Rigid,
    /// The misalignment is the static deflection of the gearbox at the STE's torque (the
    /// paper's STE with flexible shafts).
    Flexible,
}

/// A gearbox under construction: the numbers-only spec, the geometry of its gears and pairs,
/// and where each named item came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Gearbox {
    /// The model description (mesh stiffness and driving senses are resolved by
    /// [`Gearbox::resolved_spec`]).
    pub spec: GearboxSpec,
    /// Geometry of every mounted gear, by name.
    pub gears: BTreeMap<String, Gear>,
    /// Connected pairs in the order they were connected.
    pub connections: Vec<Connection>,
    /// Where each named item was added (e.g. "study.rhai:12"), by name.
    pub origins: BTreeMap<String, String>,
}

impl Gearbox {
    /// An empty gearbox.
    pub fn new() -> Self {
        Self::default()
    }

    /// A gearbox from a spec (e.g. loaded from JSON), validated; its meshes keep their stiffness
    /// and driving senses, and no pair can be re-analysed.
    pub fn from_spec(spec: GearboxSpec) -> Result<Self, BuildError> {
        spec.validate()
            .map_err(|e| BuildError::new(e.to_string()))?;
        Ok(Gearbox {
            spec,
            ..Default::default()
        })
    }

    /// Record where the item named `name` was added (shown in errors that name it).
    pub fn set_origin(&mut self, name: &str, origin: impl Into<String>) {
        self.origins.insert(name.to_string(), origin.into());
    }

    /// Add a shaft (the first one is placed at the origin; meshes place the others).
    pub fn add_shaft(&mut self, shaft: ShaftSpec) -> Result<&mut Self, BuildError> {
        if self.spec.shafts.iter().any(|x| x.name == shaft.name) {
            return Err(BuildError::new(format!(
                "gearbox: a shaft named `{}` is already there; shaft names must be unique",
                shaft.name
            )));
        }
        self.spec.shafts.push(shaft);
        Ok(self)
    }

    /// Mount a gear (a rigid disk with the blank's mass and inertias) with its mid-face at
    /// axial position `position` (m) on shaft `shaft`; the seat is checked and gives the gear's
    /// hub radius (m) unless it has one ([`crate::model::consistency::check_seat`]).
    pub fn mount(
        &mut self,
        gear: &Gear,
        shaft: &str,
        position: f64,
    ) -> Result<&mut Self, BuildError> {
        let name = gear.spec.name.clone();
        if self.gears.contains_key(&name) {
            return Err(BuildError::new(format!("gearbox: a gear named `{name}` is already mounted; give each gear its own name (gear option `name`)")));
        }
        let mut gear = gear.clone();
        if let Some(s) = self.spec.shafts.iter().find(|s| s.name == shaft) {
            if let Some(d) = crate::model::consistency::diameter_at(s, position) {
                // The seat: bore against shaft, and the hub radius of the body (THEORY §A.10).
                let hub = crate::model::consistency::check_seat(&gear, shaft, d, position)
                    .map_err(BuildError::new)?;
                gear.spec.hub_radius = Some(hub);
            }
        }
        for c in &mut self.connections {
            for g in [&mut c.pair.pinion, &mut c.pair.wheel] {
                if g.spec.name == name && g.spec.hub_radius.is_none() {
                    g.spec.hub_radius = gear.spec.hub_radius;
                }
            }
        }
        self.spec.gears.push(GearMount {
            gear: name.clone(),
            shaft: shaft.into(),
            position,
            mass: gear.blank_mass(),
            polar_inertia: gear.polar_inertia(),
            diametral_inertia: gear.diametral_inertia(),
            face_width: gear.spec.face_width,
        });
        self.gears.insert(name, gear);
        Ok(self)
    }

    /// Add a point mass with inertias (coupling, rotor).
    pub fn add_mass(&mut self, mass: PointMass) -> &mut Self {
        self.spec.masses.push(mass);
        self
    }

    /// Add a bearing to ground.
    pub fn add_bearing(&mut self, bearing: BearingSpec) -> &mut Self {
        self.spec.bearings.push(bearing);
        self
    }

    /// An input torque about +z (N·m) at `position` (m) on `shaft`; its shaft is an input,
    /// turning about +z for a positive torque.
    pub fn add_torque(&mut self, shaft: &str, position: f64, torque: f64) -> &mut Self {
        self.spec.torques.push(TorqueInput {
            shaft: shaft.into(),
            position,
            torque,
        });
        self
    }

    /// Add a torsional brake (θz held, rigid or elastic).
    pub fn add_brake(&mut self, brake: BrakeSpec) -> &mut Self {
        self.spec.brakes.push(brake);
        self
    }

    /// Add a load inertia with its load torque (the train may then roll freely).
    pub fn add_load(&mut self, load: LoadInertia) -> &mut Self {
        self.spec.loads.push(load);
        self
    }

    /// Set the structural damping model.
    pub fn set_damping(&mut self, damping: DampingSpec) -> &mut Self {
        self.spec.damping = damping;
        self
    }

    /// Connect a mounted pinion and wheel; returns the mesh index. The wheel's shaft is placed
    /// at the centre distance along ψ when the model is assembled; the mean stiffness, driving
    /// sense and backlash are resolved by [`Gearbox::resolved_spec`].
    pub fn connect(&mut self, pair: &Pair, opts: ConnectOptions) -> Result<usize, BuildError> {
        let name = opts
            .name
            .unwrap_or_else(|| format!("{}/{}", pair.pinion.spec.name, pair.wheel.spec.name));
        if let PairStiffness::Transverse(k) = opts.stiffness {
            if !(k.is_finite() && k > 0.0) {
                return Err(BuildError::new(format!(
                    "connect: mesh `{name}`: stiffness {k} N/m must be positive and finite"
                )));
            }
        }
        // Mounted gears carry the hub radius of their seat (THEORY §A.10).
        let mut pair = pair.clone();
        for g in [&mut pair.pinion, &mut pair.wheel] {
            if g.spec.hub_radius.is_none() {
                if let Some(m) = self.gears.get(&g.spec.name) {
                    g.spec.hub_radius = m.spec.hub_radius;
                }
            }
        }
        let pair = &pair;
        let mesh = self.spec.meshes.len();
        self.spec.meshes.push(MeshCouplingSpec {
            name,
            gear1: pair.pinion.spec.name.clone(),
            gear2: pair.wheel.spec.name.clone(),
            pinion_teeth: pair.pinion.teeth,
            base_radius1: pair.pinion.base_radius,
            base_radius2: pair.wheel.base_radius,
            pressure_angle: pair.working_pressure_angle,
            // The FE convention: β_b carries the sign of the normal's axial component when the
            // pinion drives about +z, negative for a right-hand pinion (crate::model doc).
            base_helix_angle: -pair.base_helix_angle,
            center_distance: pair.center_distance,
            line_of_centers_angle: opts.psi,
            mesh_stiffness: 0.0,
            mesh_damping: opts.damping,
            // The pair's backlash is along the transverse line of action; the mesh spring
            // acts along the normal, and the law's gap is half the backlash each side.
            backlash: 0.5 * pair.backlash * pair.base_helix_angle.cos(),
            driving: 1.0,
            contact_offset: 0.0,
            hub_compliance: 0.0,
        });
        self.connections.push(Connection {
            mesh,
            pair: pair.clone(),
            stiffness: opts.stiffness,
        });
        Ok(mesh)
    }

    fn shaft_of_gear(&self, gear: &str) -> Option<&str> {
        self.spec
            .gears
            .iter()
            .find(|m| m.gear == gear)
            .map(|m| m.shaft.as_str())
    }

    /// The shafts of each connected pair's pinion and wheel, where both are mounted.
    fn connected_shafts(&self) -> Vec<(&Connection, &str, &str)> {
        self.connections
            .iter()
            .filter_map(|c| {
                let a = self.shaft_of_gear(&c.pair.pinion.spec.name)?;
                let b = self.shaft_of_gear(&c.pair.wheel.spec.name)?;
                Some((c, a, b))
            })
            .collect()
    }

    /// Signed rotation sense of every shaft reached from the inputs (+1 about +z): input shafts
    /// turn with the sign of their torque (the first shaft +1 when there is no torque), and
    /// each external mesh reverses the sense.
    pub fn senses(&self) -> BTreeMap<String, f64> {
        let mut sense: BTreeMap<String, f64> = self
            .spec
            .torques
            .iter()
            .map(|t| (t.shaft.clone(), if t.torque >= 0.0 { 1.0 } else { -1.0 }))
            .collect();
        if sense.is_empty() {
            if let Some(s) = self.spec.shafts.first() {
                sense.insert(s.name.clone(), 1.0);
            }
        }
        let links = self.connected_shafts();
        for _ in 0..links.len() + 1 {
            for (_, a, b) in &links {
                match (sense.get(*a).copied(), sense.get(*b).copied()) {
                    (Some(s), None) => {
                        sense.insert(b.to_string(), -s);
                    }
                    (None, Some(s)) => {
                        sense.insert(a.to_string(), -s);
                    }
                    _ => {}
                }
            }
        }
        sense
    }

    /// Torque ratio |T_shaft / T_input| from the input shafts to the shaft carrying `gear`
    /// (the product of r_b,wheel / r_b,pinion along the train; 1 when not reached).
    pub fn torque_ratio_to(&self, gear: &str) -> f64 {
        let Some(target) = self.shaft_of_gear(gear) else {
            return 1.0;
        };
        let mut ratio: BTreeMap<&str, f64> = self
            .spec
            .torques
            .iter()
            .map(|t| (t.shaft.as_str(), 1.0))
            .collect();
        let links = self.connected_shafts();
        for _ in 0..links.len() + 1 {
            for (c, a, b) in &links {
                let u = c.pair.wheel.base_radius / c.pair.pinion.base_radius;
                if let (Some(r), None) = (ratio.get(a).copied(), ratio.get(b)) {
                    ratio.insert(b, r * u);
                }
            }
        }
        ratio.get(target).copied().unwrap_or(1.0)
    }

    /// Sum of |input torques| (N·m), at least 1 N·m (the torque the default LTCA loads at).
    fn input_torque_for_ltca(&self) -> f64 {
        self.spec
            .torques
            .iter()
            .map(|t| t.torque.abs())
            .sum::<f64>()
            .max(1.0)
    }

    /// The transverse mean stiffness k_t of a connection (N/m).
    pub fn transverse_stiffness(&self, c: &Connection) -> Result<f64, BuildError> {
        match c.stiffness {
            PairStiffness::Transverse(k) => Ok(k),
            PairStiffness::Ltca => {
                let ratio = self.torque_ratio_to(&c.pair.pinion.spec.name);
                let opts = SteOptions {
                    torque: self.input_torque_for_ltca() * ratio,
                    ..Default::default()
                };
                crate::stiffness::ste(&c.pair, &opts)
                    .map(|r| r.k_mean())
                    .map_err(|e| BuildError::new(e.to_string()))
            }
        }
    }

    /// The complete model description: each connected mesh's normal stiffness
    /// k_n = k_t / cos²β_b and driving sense from the train.
    pub fn resolved_spec(&self) -> Result<GearboxSpec, BuildError> {
        let mut spec = self.spec.clone();
        let sense = self.senses();
        for c in &self.connections {
            let k_t = self.transverse_stiffness(c)?;
            let cb = c.pair.base_helix_angle.cos();
            let driving = self
                .shaft_of_gear(&c.pair.pinion.spec.name)
                .and_then(|s| sense.get(s).copied())
                .unwrap_or(1.0);
            let m = &mut spec.meshes[c.mesh];
            m.mesh_stiffness = k_t / (cb * cb);
            m.driving = driving;
            // The LTCA's k_mean holds the bodies' hub twist in series with the tooth pairs
            // (THEORY.md §A.10); along the normal c_n = c_t·cos²β_b (F_n = F_t/cos β_b,
            // δ_n = δ_t·cos β_b). A given stiffness says nothing about it: 0.
            m.hub_compliance = match c.stiffness {
                PairStiffness::Ltca => {
                    use crate::stiffness::{hub_compliance, Convention};
                    (hub_compliance(&c.pair.pinion, Convention::Exact)
                        + hub_compliance(&c.pair.wheel, Convention::Exact))
                        * cb
                        * cb
                }
                PairStiffness::Transverse(_) => 0.0,
            };
        }
        Ok(spec)
    }

    /// Assemble the 3D system; an error names the item and where it was added.
    pub fn assemble(&self) -> Result<System, BuildError> {
        let spec = self.resolved_spec()?;
        crate::fe::assemble(&spec).map_err(|e| self.located(&e))
    }

    /// An error whose message gets a note saying where each item it names (in backticks) was
    /// added.
    pub fn located(&self, err: &dyn std::fmt::Display) -> BuildError {
        let msg = err.to_string();
        let notes: Vec<String> = self
            .origins
            .iter()
            .filter(|(tag, _)| msg.contains(&format!("`{tag}`")))
            .map(|(tag, at)| format!("`{tag}` was added at {at}"))
            .collect();
        if notes.is_empty() {
            BuildError::new(msg)
        } else {
            BuildError::new(format!("{msg} ({})", notes.join("; ")))
        }
    }
}

impl From<FeError> for BuildError {
    fn from(e: FeError) -> Self {
        BuildError::new(e.to_string())
    }
}

#[cfg(test)]
mod tests;
