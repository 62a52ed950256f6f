//! Placing shafts in space from their meshes.
//!
//! The first shaft sits at the origin with its start at z = 0. Each mesh places the other
//! shaft at the centre distance a in direction ψ from the pinion's shaft (or −ψ direction from the
//! wheel's shaft when the wheel's shaft is placed first), and shifts it axially so that the two
//! gear nodes lie in one transverse plane. A shaft reached twice at different places is a
//! conflict; a shaft no chain of meshes reaches is disconnected. Both are errors.

use crate::model::{GearboxSpec, ModelError};
use nalgebra::Vector3;

/// Where a shaft sits: its axis passes through (x, y) and its start is at global z = z0.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShaftPlacement {
    /// Axis x coordinate (m).
    pub x: f64,
    /// Axis y coordinate (m).
    pub y: f64,
    /// Global z of the shaft's start (m).
    pub z0: f64,
}

impl ShaftPlacement {
    /// The shaft's start point (x, y, z0) (m, global).
    pub fn origin(&self) -> Vector3<f64> {
        Vector3::new(self.x, self.y, self.z0)
    }
}

/// Place every shaft of a validated spec; errors on conflicts and disconnected shafts.
pub fn place_shafts(spec: &GearboxSpec) -> Result<Vec<ShaftPlacement>, ModelError> {
    let ns = spec.shafts.len();
    let mut place: Vec<Option<ShaftPlacement>> = vec![None; ns];
    if ns == 0 {
        return Err(ModelError::Empty);
    }
    place[0] = Some(ShaftPlacement {
        x: 0.0,
        y: 0.0,
        z0: 0.0,
    });
    let shaft_of = |gear: &str| -> Result<(usize, f64), ModelError> {
        let gi = spec
            .gear_index(gear)
            .ok_or_else(|| ModelError::UnknownGear {
                mesh: String::new(),
                gear: gear.into(),
            })?;
        let g = &spec.gears[gi];
        let si = spec
            .shaft_index(&g.shaft)
            .ok_or_else(|| ModelError::UnknownShaft {
                item: format!("gear `{gear}`"),
                shaft: g.shaft.clone(),
            })?;
        Ok((si, g.position))
    };
    // Breadth-first over meshes until no new shaft is placed; then check every mesh.
    let mut changed = true;
    while changed {
        changed = false;
        for m in &spec.meshes {
            let (s1, p1) = shaft_of(&m.gear1)?;
            let (s2, p2) = shaft_of(&m.gear2)?;
            let a = m.center_distance;
            let (sn, cs) = m.line_of_centers_angle.sin_cos();
            match (place[s1], place[s2]) {
                (Some(q), None) => {
                    place[s2] = Some(ShaftPlacement {
                        x: q.x + a * cs,
                        y: q.y + a * sn,
                        z0: q.z0 + p1 - p2,
                    });
                    changed = true;
                }
                (None, Some(q)) => {
                    place[s1] = Some(ShaftPlacement {
                        x: q.x - a * cs,
                        y: q.y - a * sn,
                        z0: q.z0 + p2 - p1,
                    });
                    changed = true;
                }
                _ => {}
            }
        }
    }
    for (i, p) in place.iter().enumerate() {
        if p.is_none() {
            return Err(ModelError::Disconnected {
                shaft: spec.shafts[i].name.clone(),
                first: spec.shafts[0].name.clone(),
            });
        }
    }
    let place: Vec<ShaftPlacement> = place.into_iter().flatten().collect();
    for m in &spec.meshes {
        let (s1, p1) = shaft_of(&m.gear1)?;
        let (s2, p2) = shaft_of(&m.gear2)?;
        let q = place[s1];
        let a = m.center_distance;
        let (sn, cs) = m.line_of_centers_angle.sin_cos();
        let want = ShaftPlacement {
            x: q.x + a * cs,
            y: q.y + a * sn,
            z0: q.z0 + p1 - p2,
        };
        let have = place[s2];
        let scale = a.max(1e-3);
        let off = (want.origin() - have.origin()).norm();
        if off > 1e-9 * scale {
            return Err(ModelError::PlacementConflict {
                mesh: m.name.clone(),
                shaft: spec.shafts[s2].name.clone(),
                x: want.x,
                y: want.y,
                z: want.z0,
                x0: have.x,
                y0: have.y,
                z0: have.z0,
            });
        }
    }
    Ok(place)
}
