//! Element-level tests: Timoshenko element (THEORY.md §C) and mesh vector (§D.3).
#![allow(clippy::needless_range_loop)]

use super::eigen::dense_modes;
use super::mesh::*;
use super::sparse::{add_element, from_triplets, to_dense};
use super::timoshenko::*;
use crate::material::Material;
use faer::Mat;

fn steel210() -> Material {
    Material {
        name: "steel".into(),
        e: 210e9,
        nu: 0.3,
        rho: 7850.0,
    }
}

/// Global dense K, M of a uniform beam of `ne` elements over `len` (m).
fn beam(ne: usize, len: f64, sec: &Section, mat: &Material) -> (Mat<f64>, Mat<f64>) {
    let n = 6 * (ne + 1);
    let (mut kt, mut mt) = (Vec::new(), Vec::new());
    let l = len / ne as f64;
    for e in 0..ne {
        add_element(&mut kt, [e, e + 1], &stiffness(sec, mat, l), 1.0);
        add_element(&mut mt, [e, e + 1], &mass(sec, mat, l), 1.0);
    }
    (
        to_dense(&from_triplets(n, &kt)),
        to_dense(&from_triplets(n, &mt)),
    )
}

fn sub(a: &Mat<f64>, idx: &[usize]) -> Mat<f64> {
    Mat::from_fn(idx.len(), idx.len(), |i, j| a[(idx[i], idx[j])])
}

/// Analytic Timoshenko simply-supported frequency (Hz) of mode `n` (THEORY.md §C-1).
fn timoshenko_ss(n: usize, len: f64, sec: &Section, mat: &Material) -> f64 {
    let (e, rho, a, i) = (mat.e, mat.rho, sec.area(), sec.second_moment());
    let kg = sec.shear_coefficient(mat.nu) * mat.shear_modulus();
    let k = n as f64 * std::f64::consts::PI / len;
    let qa = rho * rho * i / kg;
    let qb = -(rho * a + rho * i * k * k * (1.0 + e / kg));
    let qc = e * i * k.powi(4);
    let w2 = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    w2.sqrt() / (2.0 * std::f64::consts::PI)
}

#[test]
fn tim1_simply_supported_beam_matches_tabulated_fe_error() {
    let mat = steel210();
    let sec = Section {
        outer_diameter: 0.05,
        inner_diameter: 0.0,
    };
    // THEORY.md §C-1 analytic values, to check our frequency equation first.
    let exact = [101.250, 401.404, 890.257, 1552.509];
    for (n, &f) in exact.iter().enumerate() {
        let ours = timoshenko_ss(n + 1, 1.0, &sec, &mat);
        // the table gives 3 decimals: half a unit of the last digit
        assert!(
            (ours - f).abs() <= 5e-4 + 1e-9,
            "mode {}: {ours} vs {f}",
            n + 1
        );
    }
    // FE error (%) per element count; tolerance: half a unit of the table's last digit.
    let table: [(usize, [(f64, f64); 4]); 2] = [
        (
            8,
            [(0.0045, 5e-5), (0.070, 5e-4), (0.337, 5e-4), (1.00, 5e-3)],
        ),
        (
            16,
            [(0.0008, 5e-5), (0.013, 5e-4), (0.063, 5e-4), (0.189, 5e-4)],
        ),
    ];
    for (ne, errs) in table {
        let (k, m) = beam(ne, 1.0, &sec, &mat);
        // x–z plane: ux (0) and θy (4) per node; pin ux at both ends.
        let mut idx = Vec::new();
        for nd in 0..=ne {
            if nd != 0 && nd != ne {
                idx.push(6 * nd);
            }
            idx.push(6 * nd + 4);
        }
        let p = dense_modes(&sub(&k, &idx), &sub(&m, &idx), 4).unwrap();
        for (j, &(tab, tol)) in errs.iter().enumerate() {
            let f = p.values[j].sqrt() / (2.0 * std::f64::consts::PI);
            let err = 100.0 * (f / timoshenko_ss(j + 1, 1.0, &sec, &mat) - 1.0);
            assert!(
                (err - tab).abs() <= tol,
                "ne {ne} mode {}: FE error {err:.5} % vs table {tab} %",
                j + 1
            );
        }
    }
}

#[test]
fn tim2_cantilever_tip_deflection_is_exact_with_one_element() {
    let mat = steel210();
    let sec = Section {
        outer_diameter: 0.05,
        inner_diameter: 0.0,
    };
    let (l, p) = (0.5, 1000.0);
    let k = stiffness(&sec, &mat, l);
    // clamp node 1: solve the 6×6 node-2 block for a tip load in x
    let kb = Mat::<f64>::from_fn(6, 6, |i, j| k[(6 + i, 6 + j)]);
    let mut f = Mat::<f64>::zeros(6, 1);
    f[(0, 0)] = p;
    let u = faer::linalg::solvers::DenseSolveCore::inverse(&kb.partial_piv_lu()) * &f;
    let kappa = sec.shear_coefficient(mat.nu);
    let closed = p * l.powi(3) / (3.0 * mat.e * sec.second_moment())
        + p * l / (kappa * mat.shear_modulus() * sec.area());
    // one element is exact for a tip load: only round-off of a 6×6 solve
    assert!(
        (u[(0, 0)] / closed - 1.0).abs() < 1e-9,
        "{} vs {closed}",
        u[(0, 0)]
    );
    // THEORY.md value printed to 7 digits: half a unit of the last digit is 5e-11 m
    assert!(
        (u[(0, 0)] - 6.502818e-4).abs() <= 5e-11 + 1e-15,
        "{}",
        u[(0, 0)]
    );
    // Φ = 12EI/(κGAL²) = 12 E d²/(16 κ G L²) for a solid section (THEORY.md prints 0.022005,
    // which does not follow from its own inputs; the deflection above does)
    let phi = 12.0 * mat.e * 0.05f64.powi(2) / (16.0 * kappa * mat.shear_modulus() * l * l);
    assert!((shear_parameter(&sec, &mat, l) / phi - 1.0).abs() < 1e-14);
    assert!((phi - 0.022000).abs() < 5e-7);
    // axial and torsion entries
    assert!((k[(2, 2)] - mat.e * sec.area() / l).abs() < 1e-6 * k[(2, 2)]);
    assert!(
        (k[(5, 5)] - mat.shear_modulus() * 2.0 * sec.second_moment() / l).abs() < 1e-9 * k[(5, 5)]
    );
}

#[test]
fn element_is_symmetric_and_has_six_rigid_modes() {
    let mat = steel210();
    for sec in [
        Section {
            outer_diameter: 0.05,
            inner_diameter: 0.0,
        },
        Section {
            outer_diameter: 0.04,
            inner_diameter: 0.025,
        },
    ] {
        let (k, m) = (stiffness(&sec, &mat, 0.03), mass(&sec, &mat, 0.03));
        for i in 0..12 {
            for j in 0..12 {
                assert_eq!(k[(i, j)], k[(j, i)]);
                assert_eq!(m[(i, j)], m[(j, i)]);
            }
        }
        let km = Mat::<f64>::from_fn(12, 12, |i, j| k[(i, j)]);
        let mm = Mat::<f64>::from_fn(12, 12, |i, j| m[(i, j)]);
        let p = dense_modes(&km, &mm, 12).unwrap();
        let top = p.values[11];
        // zero modes are zero to round-off (1e-12 of the largest eigenvalue)
        for v in &p.values[..6] {
            assert!(v.abs() < 1e-12 * top, "{v} vs {top}");
        }
        assert!(p.values[6] > 1e-6 * top);
    }
}

#[test]
fn cowper_coefficient_matches_theory() {
    let s = Section {
        outer_diameter: 1.0,
        inner_diameter: 0.0,
    };
    assert!((s.shear_coefficient(0.3) - 0.886364).abs() < 5e-7);
    // thin tube limit m → 1: κ → 2(1+ν)/(4+3ν) (Cowper 1966)
    let t = Section {
        outer_diameter: 1.0,
        inner_diameter: 0.999999,
    };
    assert!((t.shear_coefficient(0.3) - 2.6 / 4.9).abs() < 1e-5);
}

fn helical_layout(zc: f64) -> MeshLayout {
    MeshLayout {
        pinion_center: [0.01, -0.02, 0.05],
        base_radius1: 0.0339,
        base_radius2: 0.0509,
        pressure_angle: 20.6469f64.to_radians(),
        base_helix_angle: 14.0761f64.to_radians(),
        line_of_centers_angle: 30f64.to_radians(),
        driving: 1.0,
        contact_offset: zc,
    }
}

fn delta(g: &[f64; 12], q: &[f64; 12]) -> f64 {
    g.iter().zip(q).map(|(a, b)| a * b).sum()
}

#[test]
fn mesh_vector_null_space_and_pinion_twist() {
    for zc in [0.0, 0.012] {
        for driving in [1.0, -1.0] {
            for hand in [1.0, -1.0] {
                let mut l = helical_layout(zc);
                l.driving = driving;
                l.base_helix_angle *= hand;
                let geo = mesh_geometry(&l);
                let g = geo.g();
                let a = center_distance(&l);
                let o1 = l.pinion_center;
                let psi = l.line_of_centers_angle;
                let o2 = [o1[0] + a * psi.cos(), o1[1] + a * psi.sin(), o1[2]];
                let gscale = g.iter().map(|x| x.abs()).fold(0.0, f64::max);
                let mut motions: Vec<[f64; 12]> = Vec::new();
                for d in 0..3 {
                    let mut q = [0.0; 12];
                    q[d] = 1.0;
                    q[6 + d] = 1.0;
                    motions.push(q);
                }
                // common rigid rotation about x, y, z through an arbitrary point p0
                let p0 = [0.3, -0.1, 0.2];
                for d in 0..3 {
                    let mut th = [0.0; 3];
                    th[d] = 1.0;
                    let u1 = cross(th, [o1[0] - p0[0], o1[1] - p0[1], o1[2] - p0[2]]);
                    let u2 = cross(th, [o2[0] - p0[0], o2[1] - p0[1], o2[2] - p0[2]]);
                    let mut q = [0.0; 12];
                    q[..3].copy_from_slice(&u1);
                    q[3..6].copy_from_slice(&th);
                    q[6..9].copy_from_slice(&u2);
                    q[9..12].copy_from_slice(&th);
                    motions.push(q);
                }
                let mut roll = [0.0; 12];
                roll[5] = 1.0;
                roll[11] = -l.base_radius1 / l.base_radius2;
                motions.push(roll);
                for q in &motions {
                    // round-off of O(1) products with |g| ≤ 1: 1e-15 relative
                    assert!(
                        delta(&g, q).abs() < 1e-15 * gscale.max(1.0),
                        "zc {zc} drive {driving}: {}",
                        delta(&g, q)
                    );
                }
                // the seven motions are independent; with g ≠ 0, g gᵀ has an 11-dim null space
                let mm = Mat::<f64>::from_fn(12, 7, |i, j| motions[j][i]);
                let sv = mm.singular_values().unwrap();
                assert!(sv[6] > 1e-3, "motions not independent: {sv:?}");
                let ggt = Mat::<f64>::from_fn(12, 12, |i, j| g[i] * g[j]);
                let ev = ggt.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
                let zero = ev.iter().filter(|v| v.abs() < 1e-14 * ev[11]).count();
                assert_eq!(zero, 11);
                // |n| = 1, pinion twist value (THEORY.md §D.3)
                assert!((dot(geo.normal, geo.normal) - 1.0).abs() < 1e-15);
                let mut tw = [0.0; 12];
                tw[5] = 1e-4;
                let d = delta(&g, &tw);
                // the drive flank is compressed by a pinion twist in the driving direction
                assert!((driving * d - 3.28821e-6).abs() < 5e-12, "{d}");
                // helix sign: axial component of n = sign(β_b) for +z drive, reversed for −z
                assert_eq!(geo.normal[2].signum(), hand * driving);
            }
        }
    }
    // z_c changes only tilt entries
    let g0 = mesh_geometry(&helical_layout(0.0)).g();
    let g1 = mesh_geometry(&helical_layout(0.012)).g();
    for i in [0, 1, 2, 5, 6, 7, 8, 11] {
        assert!((g0[i] - g1[i]).abs() < 1e-15);
    }
    assert!((g0[3] - g1[3]).abs() > 1e-3 && (g0[4] - g1[4]).abs() > 1e-3);
}

#[test]
fn spur_mesh_vector_matches_theory_d2() {
    let l = MeshLayout {
        pinion_center: [0.0; 3],
        base_radius1: 0.03,
        base_radius2: 0.05,
        pressure_angle: 20f64.to_radians(),
        base_helix_angle: 0.0,
        line_of_centers_angle: 0.0,
        driving: 1.0,
        contact_offset: 0.0,
    };
    let g = mesh_geometry(&l).g();
    let (s, c) = l.pressure_angle.sin_cos();
    let want = [s, c, 0.0, 0.0, 0.0, 0.03, -s, -c, 0.0, 0.0, 0.0, 0.05];
    for i in 0..12 {
        assert!(
            (g[i] - want[i]).abs() < 1e-15,
            "{i}: {} vs {}",
            g[i],
            want[i]
        );
    }
}

#[test]
fn misalignment_of_a_known_tilt() {
    // helical and spur; tilt the pinion by ε about the normal of the plane of action m = t̂ × e_z
    for bb in [0.0, 14.0761f64.to_radians(), -14.0761f64.to_radians()] {
        let mut l = helical_layout(0.0);
        l.base_helix_angle = bb;
        let geo = mesh_geometry(&l);
        let n = geo.normal;
        let nt = (n[0] * n[0] + n[1] * n[1]).sqrt();
        let m = cross([n[0] / nt, n[1] / nt, 0.0], [0.0, 0.0, 1.0]);
        let eps = 1e-4;
        let f = 0.026 * separation_slope(&geo, [eps * m[0], eps * m[1], eps * m[2]]);
        // f = b ε / cos β_b (statics module doc); exact up to round-off
        let want = 0.026 * eps / bb.cos();
        assert!((f - want).abs() < 1e-15, "{f} vs {want}");
        // independent check: separation at two points of the contact line from rigid-body
        // kinematics of the tilted pinion (δ(r) = n·(θ × r))
        let th = [eps * m[0], eps * m[1], eps * m[2]];
        let p0 = geo.contact_point;
        let o1 = l.pinion_center;
        let r0 = [p0[0] - o1[0], p0[1] - o1[1], p0[2] - o1[2]];
        let lz = geo.contact_line;
        let rb = [
            r0[0] + 0.026 * lz[0],
            r0[1] + 0.026 * lz[1],
            r0[2] + 0.026 * lz[2],
        ];
        let sep = -(dot(n, cross(th, rb)) - dot(n, cross(th, r0)));
        assert!((sep - want).abs() < 1e-15, "{sep} vs {want}");
        // a tilt about the transverse line of action leaves the flanks parallel
        let t = [n[0] / nt, n[1] / nt, 0.0];
        assert!(separation_slope(&geo, [eps * t[0], eps * t[1], 0.0]).abs() < 1e-18);
    }
}

#[test]
fn element_gyroscopic_is_skew_and_matches_disk_law_for_rigid_tilt() {
    let mat = steel210();
    let sec = Section {
        outer_diameter: 0.04,
        inner_diameter: 0.01,
    };
    let l = 0.03;
    let g = super::gyroscopic::element_gyroscopic(&sec, &mat, l);
    for i in 0..12 {
        for j in 0..12 {
            assert_eq!(g[(i, j)], -g[(j, i)]);
        }
    }
    // rigid tilts: about x (uy = −z α, θx = α), about y (ux = z β, θy = β)
    let mut qa = [0.0; 12];
    let mut qb = [0.0; 12];
    for (node, z) in [(0usize, 0.0), (1usize, l)] {
        qa[6 * node + 1] = -z;
        qa[6 * node + 3] = 1.0;
        qb[6 * node] = z;
        qb[6 * node + 4] = 1.0;
    }
    let v: f64 = (0..12)
        .map(|i| (0..12).map(|j| qa[i] * g[(i, j)] * qb[j]).sum::<f64>())
        .sum();
    // equals a disk of polar inertia ρ I_p L = 2ρIL (interpolation is exact for rigid motion)
    let want = 2.0 * mat.rho * sec.second_moment() * l;
    assert!((v / want - 1.0).abs() < 1e-12, "{v} vs {want}");
}
