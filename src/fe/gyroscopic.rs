//! Gyroscopic matrices of spinning shafts and disks, per unit spin speed.
//!
//! A rotor spinning at Ω about +z adds G(Ω) q̇ to M q̈ + C q̇ + K q = f, G = Ω G₁ skew.
//! **Disk** (Euler's equations for small tilts, spin axis ≈ (θy, −θx, 1)):
//! I_d θ̈x + I_p Ω θ̇y = M_x, I_d θ̈y − I_p Ω θ̇x = M_y, so G₁[θx, θy] = +I_p, G₁[θy, θx] = −I_p
//! (THEORY.md §C, as ROSS's disk test).
//! **Shaft element**: the same spin term of the kinetic energy, Ω ρ I_p ∫ α̇ β dz with
//! I_p = 2I, α = θx and β = θy interpolated with the element's own rotation shape functions.
//! With the x–z rotary-inertia matrix R_xz = ρI ∫ N_βᵀN_β (THEORY.md §C, DOFs ux1, θy1, ux2,
//! θy2) and N_α = N_β D, D = diag(−1, 1, −1, 1) on (uy1, θx1, uy2, θx2) (because dy/dz = −α,
//! exactly the sign pattern of R_yz = D R_xz D in the table), the Lagrange equations give
//! G₁[yz, xz] = 2 D R_xz and G₁[xz, yz] = −2 R_xz D. For a rigid tilt of the element this
//! reproduces the disk law with I_p = 2ρI L (tested).

use super::sparse::{from_triplets, Entry};
use super::timoshenko;
use super::System;
use faer::sparse::{SparseColMat, Triplet};

const XZ: [usize; 4] = [0, 4, 6, 10];
const YZ: [usize; 4] = [1, 3, 7, 9];
const D: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];

/// Element gyroscopic matrix per unit spin speed (kg·m²-type units, G₁ with G = Ω G₁).
pub fn element_gyroscopic(
    section: &timoshenko::Section,
    material: &crate::material::Material,
    l: f64,
) -> timoshenko::Matrix12 {
    // R_xz from the rotary-inertia coefficients of THEORY.md §C
    let phi = timoshenko::shear_parameter(section, material, l);
    let fr = material.rho * section.second_moment() / ((1.0 + phi) * (1.0 + phi) * l);
    let r1 = fr * 6.0 / 5.0;
    let r2 = fr * (1.0 / 10.0 - phi / 2.0) * l;
    let r3 = fr * (2.0 / 15.0 + phi / 6.0 + phi * phi / 3.0) * l * l;
    let r4 = fr * (1.0 / 30.0 + phi / 6.0 - phi * phi / 6.0) * l * l;
    // R_xz over (ux1, θy1, ux2, θy2)
    let r = [
        [r1, r2, -r1, r2],
        [r2, r3, -r2, -r4],
        [-r1, -r2, r1, -r2],
        [r2, -r4, -r2, r3],
    ];
    let mut g = timoshenko::Matrix12::zeros();
    for i in 0..4 {
        for j in 0..4 {
            g[(YZ[i], XZ[j])] = 2.0 * D[i] * r[i][j];
            g[(XZ[i], YZ[j])] = -2.0 * r[i][j] * D[j];
        }
    }
    g
}

/// Gyroscopic matrix G₁ of each shaft (its elements and disks) per unit spin speed of that shaft.
pub fn shaft_gyroscopic(sys: &System) -> Vec<SparseColMat<usize, f64>> {
    let mut out = Vec::with_capacity(sys.shafts.len());
    for (s, sh) in sys.shafts.iter().enumerate() {
        let mut t: Vec<Entry> = Vec::new();
        for &e in &sh.elements {
            let el = &sys.elements[e];
            let g = element_gyroscopic(&el.section, &el.material, el.length);
            super::sparse::add_element(&mut t, el.nodes, &g, 1.0);
        }
        for d in sys.disks.iter().filter(|d| sys.nodes[d.node].shaft == s) {
            t.push(Triplet::new(
                6 * d.node + 3,
                6 * d.node + 4,
                d.polar_inertia,
            ));
            t.push(Triplet::new(
                6 * d.node + 4,
                6 * d.node + 3,
                -d.polar_inertia,
            ));
        }
        out.push(from_triplets(sys.n_dof, &t));
    }
    out
}
