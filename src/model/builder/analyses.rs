//! Analyses of a built gearbox that need more than its spec: statics scaled to an input
//! torque, the misalignment and STE of a pair with flexible shafts, the default probes of a 3D
//! run, and the numbers a 1D model of one mesh takes from the gearbox.

use super::{BuildError, Gearbox, ShaftModel};
use crate::fe::System;
use crate::geometry::Pair;
use crate::solve::dynamics::probes::{Dof, MotionKind, Probe, SectionComponent};
use crate::solve::statics::{self, StaticResults};
use crate::stiffness::{SteOptions, SteResult, StiffnessError};

impl Gearbox {
    /// Index of the mesh of `pair` (named "pinion/wheel" by its gears, or connected with that pair).
    pub fn mesh_of(&self, pair: &Pair) -> Result<usize, BuildError> {
        let want = format!("{}/{}", pair.pinion.spec.name, pair.wheel.spec.name);
        let by_gears = self
            .spec
            .meshes
            .iter()
            .position(|m| m.gear1 == pair.pinion.spec.name && m.gear2 == pair.wheel.spec.name);
        by_gears.ok_or_else(|| {
            let names: Vec<&str> = self.spec.meshes.iter().map(|m| m.name.as_str()).collect();
            BuildError::new(format!(
                "mesh `{want}` is not connected in this gearbox; meshes: {}",
                names.join(", ")
            ))
        })
    }

    /// The static solution of an assembled system at the model's own loads, scaled so the
    /// input torque is `input_torque` (N·m) when given.
    pub fn statics_of(
        &self,
        sys: &System,
        input_torque: Option<f64>,
    ) -> Result<StaticResults, BuildError> {
        let mut f = sys.force.clone();
        if let Some(t) = input_torque {
            let given: f64 = self.spec.torques.iter().map(|x| x.torque).sum();
            if given == 0.0 {
                return Err(BuildError::new(
                    "static: the gearbox has no input torque to scale; add box.torque(shaft, at, T)",
                ));
            }
            f.iter_mut().for_each(|v| *v *= t / given);
        }
        statics::statics_with_force(sys, &f).map_err(|e| self.located(&e))
    }

    /// Mesh misalignment f (m) of mesh `mesh` when its pinion carries `pinion_torque` (N·m):
    /// the static solution at unit input torque gives the pinion torque per input torque
    /// F_n·r_b1·cos β_b, and the statics at the scaled input torque give f.
    pub fn flexible_misalignment(
        &self,
        sys: &System,
        mesh: usize,
        pinion_torque: f64,
    ) -> Result<f64, BuildError> {
        let unit = self.statics_of(sys, Some(1.0))?;
        let m = &self.spec.meshes[mesh];
        let cb = m.base_helix_angle.cos();
        let per_unit = unit.meshes[mesh].force * m.base_radius1 * cb;
        if per_unit.abs() < 1e-12 {
            return Err(BuildError::new(
                "ste: the static solution carries no load through this mesh",
            ));
        }
        let st = self.statics_of(sys, Some(pinion_torque / per_unit))?;
        Ok(st.meshes[mesh].misalignment)
    }

    /// The STE of the pair of mesh `mesh` with rigid or flexible shafts (misalignment from the
    /// static deflection at `opts.torque`); returns the STE and the misalignment used (m).
    pub fn ste(
        &self,
        mesh: usize,
        shafts: ShaftModel,
        opts: &SteOptions,
    ) -> Result<(SteResult, f64), BuildError> {
        let c = self
            .connections
            .iter()
            .find(|c| c.mesh == mesh)
            .ok_or_else(|| {
                BuildError::new(format!(
                    "ste: mesh `{}` has no pair geometry (loaded from a spec)",
                    self.spec.meshes.get(mesh).map_or("?", |m| m.name.as_str())
                ))
            })?;
        let mut o = opts.clone();
        if shafts == ShaftModel::Flexible {
            let sys = self.assemble()?;
            o.misalignment = self.flexible_misalignment(&sys, mesh, opts.torque)?;
        }
        let r = crate::stiffness::ste(&c.pair, &o)
            .map_err(|e: StiffnessError| BuildError::new(e.to_string()))?;
        Ok((r, o.misalignment))
    }

    /// STE and secant tables of the pair of mesh `mesh` at ascending positive `torques` (N·m)
    /// with rigid or flexible shafts, for the force–deflection law (THEORY.md §A.9). With
    /// flexible shafts and `hold` = Some(T) every row takes the misalignment of the static
    /// deflection at the operating torque T: the mesh's own force–deflection at that
    /// misalignment. With `hold` = None each row takes the misalignment at its own torque (the
    /// shafts following the load); the misalignment then grows in proportion to the load, the
    /// LTCA's gaps and loads scale together, and the STE is proportional to the torque (the
    /// law is linear: the secant law). Returns the table and each row's misalignment (m).
    pub fn ste_table(
        &self,
        mesh: usize,
        shafts: ShaftModel,
        torques: &[f64],
        opts: &SteOptions,
        hold: Option<f64>,
    ) -> Result<(crate::stiffness::SteTable, Vec<f64>), BuildError> {
        let err = |e: StiffnessError| BuildError::new(e.to_string());
        if torques.is_empty()
            || torques.iter().any(|t| !(t.is_finite() && *t > 0.0))
            || torques.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(err(StiffnessError::Torques {
                given: torques.to_vec(),
            }));
        }
        let mut rows = Vec::with_capacity(torques.len());
        let mut misalignments = Vec::with_capacity(torques.len());
        let held = match (shafts, hold) {
            (ShaftModel::Flexible, Some(t)) => {
                let sys = self.assemble()?;
                Some(self.flexible_misalignment(&sys, mesh, t)?)
            }
            _ => None,
        };
        for &t in torques {
            let o = SteOptions {
                torque: t,
                misalignment: held.unwrap_or(opts.misalignment),
                ..opts.clone()
            };
            let (r, f) = match held {
                Some(f) => (self.ste(mesh, ShaftModel::Rigid, &o)?.0, f),
                None => self.ste(mesh, shafts, &o)?,
            };
            rows.push(r);
            misalignments.push(f);
        }
        let n = rows[0].ste.len();
        let table = |f: fn(&SteResult) -> &Vec<f64>| {
            crate::table::PhaseTable::new(
                torques.to_vec(),
                n,
                rows.iter().flat_map(|r| f(r).iter().copied()).collect(),
            )
            .map_err(|e| BuildError::new(e.to_string()))
        };
        Ok((
            crate::stiffness::SteTable {
                ste: table(|r| &r.ste)?,
                k: table(|r| &r.k)?,
                base_radius: rows[0].torque / rows[0].force,
                face: Some(crate::stiffness::FaceShares::from_rows(&rows)),
            },
            misalignments,
        ))
    }

    /// Index of the reference (input) shaft in `sys`: the shaft of the first input torque, else
    /// the first shaft.
    pub fn input_shaft(&self, sys: &System) -> usize {
        self.spec
            .torques
            .first()
            .and_then(|t| sys.shaft_index(&t.shaft))
            .unwrap_or(0)
    }

    /// Polar inertias (kg·m²) of the pinion and wheel of mesh `mesh`, where mounted.
    pub fn mesh_inertias(&self, mesh: usize) -> (Option<f64>, Option<f64>) {
        let m = &self.spec.meshes[mesh];
        let inertia = |g: &str| {
            self.spec
                .gears
                .iter()
                .find(|x| x.gear == g)
                .map(|x| x.polar_inertia)
        };
        (inertia(&m.gear1), inertia(&m.gear2))
    }

    /// Polar inertia of everything on shaft `shaft` (kg·m²): the shaft's own ρ·J_p·L per section,
    /// the mounted gear blanks, point masses and load inertias; the rigid-rotor inertia a 1D
    /// model lumps for that shaft (THEORY §I.1). `None` if there is no such shaft.
    pub fn shaft_polar_inertia(&self, shaft: &str) -> Option<f64> {
        let s = self.spec.shafts.iter().find(|s| s.name == shaft)?;
        let own: f64 = s
            .sections
            .iter()
            .map(|c| {
                let (d, di) = (c.outer_diameter, c.inner_diameter);
                s.material.rho * std::f64::consts::PI * (d.powi(4) - di.powi(4)) / 32.0 * c.length
            })
            .sum();
        let gears: f64 = self
            .spec
            .gears
            .iter()
            .filter(|g| g.shaft == shaft)
            .map(|g| g.polar_inertia)
            .sum();
        let masses: f64 = self
            .spec
            .masses
            .iter()
            .filter(|m| m.shaft == shaft)
            .map(|m| m.polar_inertia)
            .sum();
        let loads: f64 = self
            .spec
            .loads
            .iter()
            .filter(|l| l.shaft == shaft)
            .map(|l| l.inertia)
            .sum();
        Some(own + gears + masses + loads)
    }

    /// Sum of the input torques (N·m, signed).
    pub fn input_torque(&self) -> f64 {
        self.spec.torques.iter().map(|x| x.torque).sum()
    }

    /// The probes a 3D run records by default: each mesh's force, elastic force, deflection
    /// and DTE; θz of every gear; the torque in every shaft halfway between its gear and its
    /// torque input or brake (the paper's "dynamic torque").
    pub fn default_probes(&self, sys: &System) -> Vec<Probe> {
        let mut p = crate::solve::dynamics::probes::default_probes(sys);
        for g in &self.spec.gears {
            p.push(Probe::Node {
                shaft: g.shaft.clone(),
                position: g.position,
                dof: Dof::ThetaZ,
                kind: MotionKind::Displacement,
            });
        }
        for sh in &self.spec.shafts {
            let gear = self
                .spec
                .gears
                .iter()
                .find(|g| g.shaft == sh.name)
                .map(|g| g.position);
            let end = self
                .spec
                .torques
                .iter()
                .find(|t| t.shaft == sh.name)
                .map(|t| t.position)
                .or_else(|| {
                    self.spec
                        .brakes
                        .iter()
                        .find(|t| t.shaft == sh.name)
                        .map(|t| t.position)
                });
            if let (Some(g), Some(e)) = (gear, end) {
                p.push(Probe::Section {
                    shaft: sh.name.clone(),
                    position: 0.5 * (g + e),
                    component: SectionComponent::Torque,
                });
            }
        }
        p
    }
}
