//! Gear-mesh coupling vector g of THEORY.md §D, built from vectors.
//!
//! Rigid links join each gear node O_i to a point P on the 3D line of action; one spring acts
//! along the unit contact normal n (from the pinion flank into the wheel). The mesh compression
//! is δ = n·(u1 + θ1×r1) − n·(u2 + θ2×r2) = gᵀq with r_i = P − O_i and
//! g = [n; r1×n; −n; −(r2×n)] over the 12 DOFs of the two gear nodes.
//!
//! Local mesh frame (ψ = 0): pinion centre at 0, wheel centre at (a, 0, 0). For the pinion
//! driving about +z (driving = +1) the transverse line of action has direction
//! t = (sin α, cos α, 0) and touches the pinion base circle at T1 = r_b1 (cos α, −sin α, 0);
//! n = (cos β_b t, s sin β_b) with s the helix sign. For the pinion driving about −z the other
//! flanks touch: the line of action is mirrored about the line of centres (t → (sin α, −cos α, 0),
//! T1 → r_b1 (cos α, sin α, 0)) and the axial component reverses with the tangential one
//! (n_z → −s sin β_b), so the separating (radial) component stays and the torsional entry of g
//! becomes −r_b1 cos β_b: δ stays positive when the drive flanks are compressed. P = T1 + z_c e_z.
//! Everything is then rotated by R_z(ψ) and translated to the pinion shaft's place.
//!
//! The vector algebra is nalgebra's (`Vector3`, `Rotation3`); the public fields stay plain
//! `[f64; 3]` arrays (serde, and the solvers index them).

use nalgebra::{Rotation2, Vector3};

/// Geometry of one mesh in global coordinates.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshGeometry {
    /// Unit contact normal n (–), from the pinion flank into the wheel.
    pub normal: [f64; 3],
    /// Contact point P on the line of action (m, global).
    pub contact_point: [f64; 3],
    /// r1 × n (m): moment arm entries of the pinion node.
    pub r1_cross_n: [f64; 3],
    /// r2 × n (m): moment arm entries of the wheel node.
    pub r2_cross_n: [f64; 3],
    /// Contact-line direction in the plane of action, scaled to unit z component (–).
    pub contact_line: [f64; 3],
}

impl MeshGeometry {
    /// The 12 entries of g = [n; r1×n; −n; −(r2×n)] over [pinion node DOFs 0–5, wheel node
    /// DOFs 0–5] (–, m).
    pub fn g(&self) -> [f64; 12] {
        let n = self.normal;
        let a = self.r1_cross_n;
        let b = self.r2_cross_n;
        [
            n[0], n[1], n[2], a[0], a[1], a[2], -n[0], -n[1], -n[2], -b[0], -b[1], -b[2],
        ]
    }
}

/// Cross product a × b (units of a times units of b).
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    Vector3::from(a).cross(&Vector3::from(b)).into()
}

/// Dot product a · b (units of a times units of b).
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    Vector3::from(a).dot(&Vector3::from(b))
}

/// R_z(ψ) v: the plane rotation `rot` of (x, y); z is left as it is (bit for bit, where a 3×3
/// product would add 0·z terms and could flip the sign of a zero).
fn rot_z(rot: &Rotation2<f64>, v: Vector3<f64>) -> Vector3<f64> {
    let xy = rot * v.xy();
    Vector3::new(xy.x, xy.y, v.z)
}

/// Inputs of [`mesh_geometry`], all SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshLayout {
    /// Pinion node position (m, global).
    pub pinion_center: [f64; 3],
    /// Base radius of the pinion (m).
    pub base_radius1: f64,
    /// Base radius of the wheel (m).
    pub base_radius2: f64,
    /// Transverse working pressure angle (rad).
    pub pressure_angle: f64,
    /// Signed base helix angle (rad), see `crate::model`.
    pub base_helix_angle: f64,
    /// Line-of-centres angle ψ (rad).
    pub line_of_centers_angle: f64,
    /// +1 or −1: pinion driving about ±z.
    pub driving: f64,
    /// Axial offset z_c of the contact point from both nodes (m).
    pub contact_offset: f64,
}

/// Mesh geometry (normal, arms) for a layout; the wheel centre is at distance
/// a = (r_b1 + r_b2)/cos α from the pinion centre in direction ψ.
pub fn mesh_geometry(l: &MeshLayout) -> MeshGeometry {
    let (sa, ca) = l.pressure_angle.sin_cos();
    let bb = l.base_helix_angle.abs();
    // helix sign s (0 for spur); f64::signum(0.0) would be 1
    let s = if l.base_helix_angle == 0.0 {
        0.0
    } else {
        l.base_helix_angle.signum()
    };
    let (sb, cb) = bb.sin_cos();
    let d = l.driving.signum();
    let a = (l.base_radius1 + l.base_radius2) / ca;
    // local frame: transverse line of action t, normal n, contact point P = r1, wheel centre O2
    let t = Vector3::new(sa, d * ca, 0.0);
    let n_loc = Vector3::new(cb * t.x, cb * t.y, d * s * sb);
    let r1_loc = Vector3::new(
        l.base_radius1 * ca,
        -d * l.base_radius1 * sa,
        l.contact_offset,
    );
    let r2_loc = r1_loc - Vector3::new(a, 0.0, 0.0);
    let rot = Rotation2::new(l.line_of_centers_angle);
    let n = rot_z(&rot, n_loc);
    let r1 = rot_z(&rot, r1_loc);
    let r2 = rot_z(&rot, r2_loc);
    let p = Vector3::from(l.pinion_center) + r1;
    // contact line: in the plane of action (t, e_z), perpendicular to n, unit z component
    let tg = rot_z(&rot, t);
    let slope = -n.z / cb.max(1e-300);
    let line = Vector3::new(slope * tg.x, slope * tg.y, 1.0);
    MeshGeometry {
        normal: n.into(),
        contact_point: p.into(),
        r1_cross_n: r1.cross(&n).into(),
        r2_cross_n: r2.cross(&n).into(),
        contact_line: line.into(),
    }
}

/// Centre distance a = (r_b1 + r_b2)/cos α (m) of a layout.
pub fn center_distance(l: &MeshLayout) -> f64 {
    (l.base_radius1 + l.base_radius2) / l.pressure_angle.cos()
}

/// Flank separation slope along the contact line per unit axial length (–) for relative
/// rotation Δθ = θ1 − θ2 (rad): d(separation)/dz = −Δθ·(ℓ × n). See `crate::solve::statics`.
pub fn separation_slope(geom: &MeshGeometry, dtheta: [f64; 3]) -> f64 {
    -dot(dtheta, cross(geom.contact_line, geom.normal))
}
