//! Assembly of a [`GearboxSpec`] into a [`System`].
//!
//! [`assemble`] validates the spec, places the shafts, cuts each shaft into elements
//! ([`grid`]), then runs one adder per item type, in a fixed order (the order of the triplets
//! fixes the rounding of the summed matrices): shaft elements, gears, point masses, load
//! inertias, input torques, bearings, brakes, meshes, Rayleigh damping. Last it refuses free
//! motions and keeps the allowed rigid modes ([`free`]).

mod free;
mod grid;

use super::bearing::{add_node_diagonal, disk_mass, torsional};
use super::mesh::{mesh_geometry, MeshLayout};
use super::placement::{place_shafts, ShaftPlacement};
use super::sparse::{add_element, from_triplets, Entry};
use super::timoshenko;
use super::*;
use crate::model::GearboxSpec;
use faer::sparse::Triplet;

/// Assemble a spec into a [`System`]: validates, places shafts, builds sparse M, K0, C0, the
/// mesh vectors and the force vector, and refuses models with free motions (module doc of
/// [`crate::fe`]).
pub fn assemble(spec: &GearboxSpec) -> Result<System, FeError> {
    spec.validate()?;
    let placement = place_shafts(spec)?;
    let mut a = Assembly::new(spec, &placement);
    a.add_elements();
    a.add_gears();
    a.add_masses();
    a.add_loads();
    a.add_torques();
    a.add_bearings();
    a.add_brakes();
    a.add_meshes();
    a.add_damping();
    a.finish()
}

/// A system under assembly: the mesh of nodes and elements, the triplets of M, K0 and C0, the
/// force vector and the items added so far.
struct Assembly<'a> {
    spec: &'a GearboxSpec,
    n_dof: usize,
    nodes: Vec<Node>,
    shafts: Vec<ShaftInfo>,
    elements: Vec<BeamElement>,
    /// Stiffness triplets (N/m, N·m/rad, …).
    kt: Vec<Entry>,
    /// Mass triplets (kg, kg·m²).
    mt: Vec<Entry>,
    /// Damping triplets (N·s/m, N·m·s/rad, …).
    ct: Vec<Entry>,
    /// Series torsional compliance of each shaft (rad/(N·m)).
    shaft_compliance: Vec<f64>,
    /// External force (N, N·m).
    force: Vec<f64>,
    gears: Vec<GearNode>,
    disks: Vec<Disk>,
    load_dofs: Vec<usize>,
    input_dofs: Vec<usize>,
    bearings: Vec<GroundSpring>,
    brakes: Vec<Brake>,
    meshes: Vec<MeshCoupling>,
}

impl<'a> Assembly<'a> {
    /// Nodes and elements of every shaft at its placement; no matrix terms yet.
    fn new(spec: &'a GearboxSpec, placement: &[ShaftPlacement]) -> Self {
        let mut nodes: Vec<Node> = Vec::new();
        let mut shafts: Vec<ShaftInfo> = Vec::new();
        let mut elements: Vec<BeamElement> = Vec::new();
        for (s, sh) in spec.shafts.iter().enumerate() {
            let grid = grid::shaft_grid(spec, s);
            let pl = placement[s];
            let first = nodes.len();
            nodes.extend(grid.iter().map(|&z| Node {
                shaft: s,
                position: z,
                point: [pl.x, pl.y, pl.z0 + z],
            }));
            let els = elements.len()..elements.len() + grid.len() - 1;
            elements.extend(grid.windows(2).enumerate().map(|(k, w)| BeamElement {
                shaft: s,
                nodes: [first + k, first + k + 1],
                length: w[1] - w[0],
                section: grid::section_at(spec, s, 0.5 * (w[0] + w[1])),
                material: sh.material.clone(),
            }));
            shafts.push(ShaftInfo {
                name: sh.name.clone(),
                nodes: (first..nodes.len()).collect(),
                elements: els.collect(),
                placement: pl,
            });
        }
        let n_dof = NODE_DOFS * nodes.len();
        Assembly {
            spec,
            n_dof,
            shaft_compliance: vec![0.0; shafts.len()],
            nodes,
            shafts,
            elements,
            kt: Vec::new(),
            mt: Vec::new(),
            ct: Vec::new(),
            force: vec![0.0; n_dof],
            gears: Vec::new(),
            disks: Vec::new(),
            load_dofs: Vec::new(),
            input_dofs: Vec::new(),
            bearings: Vec::new(),
            brakes: Vec::new(),
            meshes: Vec::new(),
        }
    }

    /// The node of the shaft named `shaft` nearest to `position` (m). Names were validated and
    /// every item position is a grid point.
    fn node_at(&self, shaft: &str, position: f64) -> usize {
        let s = self.spec.shaft_index(shaft).unwrap_or(0);
        nearest_node(&self.nodes, &self.shafts[s].nodes, position)
    }

    /// Timoshenko stiffness and mass of every shaft element; the shafts' torsional compliance.
    fn add_elements(&mut self) {
        for e in &self.elements {
            let k = timoshenko::stiffness(&e.section, &e.material, e.length);
            add_element(&mut self.kt, e.nodes, &k, 1.0);
            let m = timoshenko::mass(&e.section, &e.material, e.length);
            add_element(&mut self.mt, e.nodes, &m, 1.0);
            let gj = e.material.shear_modulus() * 2.0 * e.section.second_moment() / e.length;
            self.shaft_compliance[e.shaft] += 1.0 / gj;
        }
    }

    /// Gears: rigid-disk mass on their node; a gear node and a disk each.
    fn add_gears(&mut self) {
        for g in &self.spec.gears {
            let n = self.node_at(&g.shaft, g.position);
            let d = disk_mass(g.mass, g.diametral_inertia, g.polar_inertia);
            add_node_diagonal(&mut self.mt, n, &d);
            self.gears.push(GearNode {
                name: g.gear.clone(),
                node: n,
            });
            self.disks.push(Disk {
                node: n,
                polar_inertia: g.polar_inertia,
                diametral_inertia: g.diametral_inertia,
            });
        }
    }

    /// Point masses: rigid-disk mass on their node; a disk each.
    fn add_masses(&mut self) {
        for m in &self.spec.masses {
            let n = self.node_at(&m.shaft, m.position);
            let d = disk_mass(m.mass, m.diametral_inertia, m.polar_inertia);
            add_node_diagonal(&mut self.mt, n, &d);
            self.disks.push(Disk {
                node: n,
                polar_inertia: m.polar_inertia,
                diametral_inertia: m.diametral_inertia,
            });
        }
    }

    /// Load inertias: polar inertia on θz and the load torque in the force vector.
    fn add_loads(&mut self) {
        for l in &self.spec.loads {
            let n = self.node_at(&l.shaft, l.position);
            add_node_diagonal(&mut self.mt, n, &torsional(l.inertia));
            self.force[6 * n + 5] += l.torque;
            self.load_dofs.push(6 * n + 5);
        }
    }

    /// Input torques on θz.
    fn add_torques(&mut self) {
        for t in &self.spec.torques {
            let n = self.node_at(&t.shaft, t.position);
            self.force[6 * n + 5] += t.torque;
            self.input_dofs.push(6 * n + 5);
        }
    }

    /// Bearings: diagonal springs and dampers to ground.
    fn add_bearings(&mut self) {
        for b in &self.spec.bearings {
            let n = self.node_at(&b.shaft, b.position);
            let (k, c) = (b.stiffness(), b.damping());
            add_node_diagonal(&mut self.kt, n, &k);
            add_node_diagonal(&mut self.ct, n, &c);
            self.bearings.push(GroundSpring {
                name: b.name.clone(),
                node: n,
                stiffness: k,
                damping: c,
            });
        }
    }

    /// Brakes: torsional spring and damper to ground; a rigid brake is the penalty spring
    /// 1e4 / (its shaft's torsional compliance) of the module doc of [`crate::fe`].
    fn add_brakes(&mut self) {
        for b in &self.spec.brakes {
            let n = self.node_at(&b.shaft, b.position);
            let s = self.nodes[n].shaft;
            let k = b.stiffness.unwrap_or(1e4 / self.shaft_compliance[s]);
            add_node_diagonal(&mut self.kt, n, &torsional(k));
            add_node_diagonal(&mut self.ct, n, &torsional(b.damping));
            self.brakes.push(Brake {
                node: n,
                dof: 6 * n + 5,
                stiffness: k,
                damping: b.damping,
            });
        }
    }

    /// Meshes: geometry and the mesh vector g on the two gear nodes (no matrix terms; the
    /// mesh stiffness and damping are added by the solvers).
    fn add_meshes(&mut self) {
        for m in &self.spec.meshes {
            // Gear names were validated.
            let g1 = &self.spec.gears[self.spec.gear_index(&m.gear1).unwrap_or(0)];
            let g2 = &self.spec.gears[self.spec.gear_index(&m.gear2).unwrap_or(0)];
            let n1 = self.node_at(&g1.shaft, g1.position);
            let n2 = self.node_at(&g2.shaft, g2.position);
            let geometry = mesh_geometry(&MeshLayout {
                pinion_center: self.nodes[n1].point,
                base_radius1: m.base_radius1,
                base_radius2: m.base_radius2,
                pressure_angle: m.pressure_angle,
                base_helix_angle: m.base_helix_angle,
                line_of_centers_angle: m.line_of_centers_angle,
                driving: m.driving,
                contact_offset: m.contact_offset,
            });
            let g12 = geometry.g();
            let g = (0..12)
                .map(|i| (NODE_DOFS * [n1, n2][i / 6] + i % 6, g12[i]))
                .collect();
            self.meshes.push(MeshCoupling {
                name: m.name.clone(),
                gear1: m.gear1.clone(),
                gear2: m.gear2.clone(),
                nodes: [n1, n2],
                geometry,
                g,
                mesh_stiffness: m.mesh_stiffness,
                mesh_damping: m.mesh_damping,
                backlash: m.backlash,
                pinion_teeth: m.pinion_teeth,
                base_radius1: m.base_radius1,
                base_radius2: m.base_radius2,
                face_width: g1.face_width.min(g2.face_width),
                driving: m.driving,
                hub_compliance: m.hub_compliance,
                face: None,
            });
        }
    }

    /// Rayleigh damping α M + β K0 added to C0 (modal damping is applied by the solvers).
    fn add_damping(&mut self) {
        if let DampingSpec::Rayleigh { alpha, beta } = self.spec.damping {
            let scaled = |t: &Entry, f: f64| Triplet::new(t.row, t.col, f * t.val);
            self.ct.extend(self.mt.iter().map(|t| scaled(t, alpha)));
            self.ct.extend(self.kt.iter().map(|t| scaled(t, beta)));
        }
    }

    /// Sum the triplets, check free motions and build the [`System`].
    fn finish(self) -> Result<System, FeError> {
        let mass = from_triplets(self.n_dof, &self.mt);
        let stiffness = from_triplets(self.n_dof, &self.kt);
        let damping = from_triplets(self.n_dof, &self.ct);
        let supports = free::Supports {
            nodes: &self.nodes,
            shafts: &self.shafts,
            bearings: &self.bearings,
            brakes: &self.brakes,
            meshes: &self.meshes,
        };
        let rigid_modes = free::rigid_modes(self.spec, &supports, &mass)?;
        let brake_dofs = self.brakes.iter().map(|b| b.dof).collect();
        Ok(System {
            n_dof: self.n_dof,
            nodes: self.nodes,
            shafts: self.shafts,
            elements: self.elements,
            gears: self.gears,
            disks: self.disks,
            meshes: self.meshes,
            bearings: self.bearings,
            brakes: self.brakes,
            mass,
            stiffness,
            damping,
            force: self.force,
            input_dofs: self.input_dofs,
            brake_dofs,
            load_dofs: self.load_dofs,
            rigid_modes,
            damping_spec: self.spec.damping.clone(),
        })
    }
}
