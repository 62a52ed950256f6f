//! 12×12 Timoshenko beam element (Przemieniecki form) exactly as THEORY.md §C.
//!
//! DOF order per node [ux, uy, uz, θx, θy, θz]; node 1 DOFs 0–5, node 2 DOFs 6–11. The shaft
//! axis is z; in the x–z plane the slope is dx/dz = +θy, in the y–z plane dy/dz = −θx.
//! Cowper's shear coefficient for a hollow or solid circle; J = 2I; consistent mass with
//! rotary inertia. The element axis is global z, so local and global frames coincide.

use crate::material::Material;
use nalgebra::SMatrix;

/// A 12×12 element matrix over [node 1 DOFs 0–5, node 2 DOFs 0–5] (units per entry).
pub type Matrix12 = SMatrix<f64, 12, 12>;

/// Cross-section properties of a circular (hollow or solid) section.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Section {
    /// Outer diameter (m).
    pub outer_diameter: f64,
    /// Inner diameter (m).
    pub inner_diameter: f64,
}

impl Section {
    /// Area A = π(d_o² − d_i²)/4 (m²).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2)) / 4.0
    }

    /// Second moment of area I = π(d_o⁴ − d_i⁴)/64 (m⁴).
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4)) / 64.0
    }

    /// Cowper shear coefficient κ (–) for Poisson's ratio `nu` (–).
    pub fn shear_coefficient(&self, nu: f64) -> f64 {
        let m = self.inner_diameter / self.outer_diameter;
        let m2 = m * m;
        let a = (1.0 + m2) * (1.0 + m2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
    }
}

/// Shear parameter Φ = 12EI/(κGAL²) (–) of an element of length `l` (m).
pub fn shear_parameter(section: &Section, material: &Material, l: f64) -> f64 {
    let kappa = section.shear_coefficient(material.nu);
    12.0 * material.e * section.second_moment()
        / (kappa * material.shear_modulus() * section.area() * l * l)
}

/// Element stiffness matrix (N/m, N, N·m/rad) of length `l` (m).
pub fn stiffness(section: &Section, material: &Material, l: f64) -> Matrix12 {
    let e = material.e;
    let i = section.second_moment();
    let phi = shear_parameter(section, material, l);
    let d = 1.0 + phi;
    let k1 = 12.0 * e * i / (d * l.powi(3));
    let k2 = 6.0 * e * i / (d * l * l);
    let k4 = (4.0 + phi) * e * i / (d * l);
    let k5 = (2.0 - phi) * e * i / (d * l);
    let ea = e * section.area() / l;
    let gj = material.shear_modulus() * 2.0 * i / l;
    let mut k = Matrix12::zeros();
    // x–z bending
    k[(0, 0)] = k1;
    k[(6, 6)] = k1;
    k[(0, 6)] = -k1;
    k[(0, 4)] = k2;
    k[(0, 10)] = k2;
    k[(4, 6)] = -k2;
    k[(6, 10)] = -k2;
    k[(4, 4)] = k4;
    k[(10, 10)] = k4;
    k[(4, 10)] = k5;
    // y–z bending
    k[(1, 1)] = k1;
    k[(7, 7)] = k1;
    k[(1, 7)] = -k1;
    k[(1, 3)] = -k2;
    k[(1, 9)] = -k2;
    k[(3, 7)] = k2;
    k[(7, 9)] = k2;
    k[(3, 3)] = k4;
    k[(9, 9)] = k4;
    k[(3, 9)] = k5;
    // axial, torsion
    k[(2, 2)] = ea;
    k[(8, 8)] = ea;
    k[(2, 8)] = -ea;
    k[(5, 5)] = gj;
    k[(11, 11)] = gj;
    k[(5, 11)] = -gj;
    k.fill_lower_triangle_with_upper_triangle();
    k
}

/// Consistent element mass matrix (kg, kg·m, kg·m²) of length `l` (m), rotary inertia included.
pub fn mass(section: &Section, material: &Material, l: f64) -> Matrix12 {
    let rho = material.rho;
    let a = section.area();
    let i = section.second_moment();
    let phi = shear_parameter(section, material, l);
    let p2 = phi * phi;
    let d2 = (1.0 + phi) * (1.0 + phi);
    let ft = rho * a * l / d2;
    let m1 = ft * (13.0 / 35.0 + 7.0 * phi / 10.0 + p2 / 3.0);
    let m2 = ft * (11.0 / 210.0 + 11.0 * phi / 120.0 + p2 / 24.0) * l;
    let m3 = ft * (9.0 / 70.0 + 3.0 * phi / 10.0 + p2 / 6.0);
    let m4 = ft * (13.0 / 420.0 + 3.0 * phi / 40.0 + p2 / 24.0) * l;
    let m5 = ft * (1.0 / 105.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let m7 = ft * (1.0 / 140.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let fr = rho * i / (d2 * l);
    let r1 = fr * 6.0 / 5.0;
    let r2 = fr * (1.0 / 10.0 - phi / 2.0) * l;
    let r3 = fr * (2.0 / 15.0 + phi / 6.0 + p2 / 3.0) * l * l;
    let r4 = fr * (1.0 / 30.0 + phi / 6.0 - p2 / 6.0) * l * l;
    let mut m = Matrix12::zeros();
    // x–z translational + rotary
    m[(0, 0)] = m1 + r1;
    m[(6, 6)] = m1 + r1;
    m[(0, 4)] = m2 + r2;
    m[(0, 6)] = m3 - r1;
    m[(0, 10)] = -m4 + r2;
    m[(4, 4)] = m5 + r3;
    m[(10, 10)] = m5 + r3;
    m[(4, 6)] = m4 - r2;
    m[(4, 10)] = -m7 - r4;
    m[(6, 10)] = -m2 - r2;
    // y–z translational + rotary
    m[(1, 1)] = m1 + r1;
    m[(7, 7)] = m1 + r1;
    m[(1, 3)] = -m2 - r2;
    m[(1, 7)] = m3 - r1;
    m[(1, 9)] = m4 - r2;
    m[(3, 3)] = m5 + r3;
    m[(9, 9)] = m5 + r3;
    m[(3, 7)] = -m4 + r2;
    m[(3, 9)] = -m7 - r4;
    m[(7, 9)] = m2 + r2;
    // axial, torsion
    let ma = rho * a * l;
    m[(2, 2)] = ma / 3.0;
    m[(8, 8)] = ma / 3.0;
    m[(2, 8)] = ma / 6.0;
    let mj = rho * 2.0 * i * l;
    m[(5, 5)] = mj / 3.0;
    m[(11, 11)] = mj / 3.0;
    m[(5, 11)] = mj / 6.0;
    m.fill_lower_triangle_with_upper_triangle();
    m
}

/// Which physical part an element DOF pair belongs to, for strain-energy shares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Bending in either plane (ux, uy, θx, θy).
    Bending,
    /// Axial (uz).
    Axial,
    /// Torsion (θz).
    Torsion,
}

/// The part of local DOF `d` (0..12).
pub fn part_of(d: usize) -> Part {
    match d % 6 {
        2 => Part::Axial,
        5 => Part::Torsion,
        _ => Part::Bending,
    }
}
