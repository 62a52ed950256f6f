//! System-level tests: modes, convergence, damping, Campbell and gyroscopics.
#![allow(clippy::needless_range_loop)]

use super::examples::*;
use super::tests_system::rigid_pair;
use super::*;
use crate::material::Material;
use crate::model::*;
use crate::solve::campbell::*;
use crate::solve::modal::*;
use crate::solve::statics::*;

#[test]
fn torsional_mesh_mode_equals_1d_model_with_rigid_shafts() {
    for helix in [0.0, -18.75f64.to_radians()] {
        let (spec, i1, i2) = rigid_pair(helix);
        let m = &spec.meshes[0];
        let k = m.mesh_stiffness;
        let (rb1, rb2) = (m.base_radius1, m.base_radius2);
        let sys = assemble(&spec).unwrap();
        assert_eq!(sys.rigid_modes.len(), 1);
        let modes = modes(&sys, &ModalParams::lowest(3)).unwrap();
        assert!(modes.modes[0].rigid && modes.modes[0].frequency < 1e-3);
        // 1D: m_eq = I1 I2/(I1 rb2² + I2 rb1²), torsional arms rb cos β_b, so k_t = k_n cos² β_b
        let meq = i1 * i2 / (i1 * rb2 * rb2 + i2 * rb1 * rb1);
        let kt = k * helix.cos().powi(2);
        let f1d = (kt / meq).sqrt() / (2.0 * std::f64::consts::PI);
        let f = modes.modes[1].frequency;
        // residual flexibility in series with the mesh: shaft bending (E 1e19: ~2e15 N/m) and
        // bearings (1e16 N/m) vs the mesh 5.6e8 N/m, i.e. < 3e-7 relative; the dense eigensolver's
        // round-off is eps·λmax/λ ≈ 1e-7
        assert!(
            (f / f1d - 1.0).abs() < 1e-6,
            "helix {helix}: {f} vs 1D {f1d}"
        );
        assert!(modes.modes[1].energy.meshes[0] > 0.999999);
        assert!(
            modes.modes[1].label.starts_with("mesh `pair`"),
            "{}",
            modes.modes[1].label
        );
    }
}

fn sorted_freqs(spec: &GearboxSpec, n: usize) -> Vec<f64> {
    let sys = assemble(spec).unwrap();
    modes(&sys, &ModalParams::lowest(n)).unwrap().frequencies()
}

#[test]
fn two_stage_train_assembles_and_converges() {
    let spec = fixture_two_stage(0.02);
    let sys = assemble(&spec).unwrap();
    assert_eq!(sys.meshes.len(), 2);
    // ψ = 60° of stage 2 places the output at a from the middle shaft in that direction
    let (_, r1, r2) = fixture_mesh("x", "a", "b", 0.0);
    let (pm, po) = (sys.shafts[1].placement, sys.shafts[2].placement);
    let a = r1 + r2;
    assert!(
        ((po.x - pm.x) - a * 0.5).abs() < 1e-12
            && ((po.y - pm.y) - a * 0.75f64.sqrt()).abs() < 1e-12
    );
    // axial placement: gear planes coincide (w1 at 50 mm on middle, p1 at 40 mm on input)
    assert!((pm.z0 - (0.04 - 0.05)).abs() < 1e-15);
    // the section change of the middle shaft at 80 mm is an element boundary
    let mid = &sys.shafts[1];
    assert!(mid
        .nodes
        .iter()
        .any(|&n| (sys.nodes[n].position - 0.08).abs() < 1e-15));
    for &e in &mid.elements {
        let el = &sys.elements[e];
        let centre = 0.5 * (sys.nodes[el.nodes[0]].position + sys.nodes[el.nodes[1]].position);
        let want = if centre < 0.08 { 0.025 } else { 0.03 };
        assert_eq!(el.section.outer_diameter, want);
        assert!(el.length <= 0.02 * (1.0 + 1e-12));
    }
    let st = statics(&sys).unwrap();
    // stage 2 is set to drive about −z (the middle shaft turns backwards): both drive flanks loaded
    assert!(st.meshes.iter().all(|m| m.drive_flank));
    // each external stage flips the torque sign: the output is driven by +T r², the brake reacts −T r²
    let t_out = -100.0 * (r2 / r1) * (r2 / r1);
    assert!((st.brake_torques[0] / t_out - 1.0).abs() < 1e-9);
    // modes converge with refinement: per halving of h the change shrinks by 0.22–0.52
    // (observed; the non-nested grids around gears and section changes keep some modes from
    // the asymptotic ratio 1/4 of THEORY.md §C-1), so demand at least 0.6
    let f: Vec<Vec<f64>> = [0.04, 0.02, 0.01]
        .iter()
        .map(|&h| sorted_freqs(&fixture_two_stage(h), 10))
        .collect();
    for j in 0..10 {
        let d1 = (f[0][j] - f[1][j]).abs();
        let d2 = (f[1][j] - f[2][j]).abs();
        assert!(
            d2 <= 0.6 * d1 + 1e-9 * f[2][j],
            "mode {j}: {} {} {}",
            f[0][j],
            f[1][j],
            f[2][j]
        );
        assert!(d2 < 1e-3 * f[2][j], "mode {j} not converged: {d2}");
    }
}

#[test]
fn krylov_agrees_with_dense() {
    // with an allowed rigid rolling mode (λ = 0; the shift σ < 0 keeps K − σM definite)
    let (spec, _, _) = rigid_pair(-0.3);
    let sys = assemble(&spec).unwrap();
    let d = modes(
        &sys,
        &ModalParams {
            count: 8,
            method: EigenMethod::Dense,
            tolerance: 1e-8,
        },
    )
    .unwrap();
    let k = modes(
        &sys,
        &ModalParams {
            count: 8,
            method: EigenMethod::Krylov,
            tolerance: 1e-10,
        },
    )
    .unwrap();
    assert!(d.modes[0].rigid && k.modes[0].rigid);
    for (a, b) in d.modes.iter().zip(&k.modes).skip(1) {
        // the stiff modes of this model sit at 3–7 MHz; shift-inverted reductions resolve them to
        // ~eps·λ_j/(2π·100 Hz)² ≈ 1e-7 in λ (observed differences ≤ 1.4e-8 in f)
        assert!(
            (a.frequency / b.frequency - 1.0).abs() < 1e-7,
            "{} vs {}",
            a.frequency,
            b.frequency
        );
    }
    let sys = assemble(&fixture_gearbox(0.004)).unwrap();
    let d = modes(
        &sys,
        &ModalParams {
            count: 20,
            method: EigenMethod::Dense,
            tolerance: 1e-8,
        },
    )
    .unwrap();
    let k = modes(
        &sys,
        &ModalParams {
            count: 20,
            method: EigenMethod::Krylov,
            tolerance: 1e-10,
        },
    )
    .unwrap();
    for (a, b) in d.modes.iter().zip(&k.modes) {
        // Krylov residual tolerance 1e-10 bounds the eigenvalue error to ~1e-10 relative
        assert!(
            (a.frequency / b.frequency - 1.0).abs() < 1e-8,
            "{} vs {}",
            a.frequency,
            b.frequency
        );
        let sum: f64 = b
            .energy
            .meshes
            .iter()
            .chain(&b.energy.shaft_bending)
            .chain(&b.energy.shaft_torsion)
            .chain(&b.energy.shaft_axial)
            .chain(&b.energy.bearings)
            .chain(&b.energy.brakes)
            .sum();
        assert!((sum - 1.0).abs() < 1e-12);
    }
}

#[test]
fn campbell_crossings_lie_on_order_lines() {
    let sys = assemble(&fixture_gearbox(0.01)).unwrap();
    let md = modes(&sys, &ModalParams::lowest(8)).unwrap();
    let rpm = 2.0 * std::f64::consts::PI / 60.0;
    let p = CampbellParams {
        reference_shaft: 0,
        speed_min: 1000.0 * rpm,
        speed_max: 15000.0 * rpm,
        points: 11,
        mesh_harmonics: 3,
        shaft_harmonics: 2,
        gyroscopic: false,
    };
    let c = campbell(&sys, &md, &p).unwrap();
    assert_eq!(c.lines[0].order, 28.0);
    let (_, r1, r2) = fixture_mesh("x", "a", "b", 0.0);
    let out = c
        .lines
        .iter()
        .find(|l| l.name == "shaft `output` ×1")
        .unwrap();
    // ratio of pitch radii = ratio of base radii = 28/53 to round-off
    assert!((out.order - r1 / r2).abs() < 1e-12 && (out.order - 28.0 / 53.0).abs() < 1e-12);
    assert!(!c.crossings.is_empty());
    for x in &c.crossings {
        assert!(
            (x.order * x.speed / (2.0 * std::f64::consts::PI) / x.frequency - 1.0).abs() < 1e-12
        );
        assert!(x.speed >= p.speed_min && x.speed <= p.speed_max);
    }
    // every mesh-order crossing in range is listed: count them independently
    let mut expected = 0;
    for l in &c.lines {
        for m in &md.modes {
            let w = 2.0 * std::f64::consts::PI * m.frequency / l.order;
            if w >= p.speed_min && w <= p.speed_max {
                expected += 1;
            }
        }
    }
    assert_eq!(c.crossings.len(), expected);
}

#[test]
fn gyroscopic_disk_whirl_matches_euler_equations() {
    // a disk at the middle of a short stiff shaft; one bearing at the disk: stiff radially and
    // axially, tilting stiffness k_t. The rigid rotor's tilt pair splits into backward/forward
    // whirl I_d ω² ∓ I_p Ω ω − k_t = 0, with the shaft's share of the inertias included:
    // I_d = I_d,disk + ρAL³/12 + ρIL, I_p = I_p,disk + 2ρIL.
    let (rho, l, d) = (7.85, 0.1, 0.02);
    let stiff = Material {
        name: "stiff".into(),
        e: 2e13,
        nu: 0.3,
        rho,
    };
    let (m, ip_disk, id_disk) = disk_blank(0.06, 0.01, 0.02, 7850.0);
    let kt = 1e4;
    let mut b = BearingSpec::radial("b", "rotor", 0.05, 1e11);
    b.axial = 1e11;
    b.tilt = kt;
    let spec = GearboxSpec {
        shafts: vec![ShaftSpec::uniform("rotor", l, d, stiff, 0.025)],
        gears: vec![GearMount {
            gear: "disk".into(),
            shaft: "rotor".into(),
            position: 0.05,
            mass: m,
            polar_inertia: ip_disk,
            diametral_inertia: id_disk,
            face_width: 0.02,
        }],
        bearings: vec![b],
        brakes: vec![BrakeSpec {
            shaft: "rotor".into(),
            position: 0.05,
            stiffness: Some(1e9),
            damping: 0.0,
        }],
        ..Default::default()
    };
    let (a, i) = (
        std::f64::consts::PI * d * d / 4.0,
        std::f64::consts::PI * d.powi(4) / 64.0,
    );
    let id = id_disk + rho * a * l.powi(3) / 12.0 + rho * i * l;
    let ip = ip_disk + 2.0 * rho * i * l;
    let sys = assemble(&spec).unwrap();
    let md = modes(&sys, &ModalParams::lowest(6)).unwrap();
    let p = CampbellParams {
        reference_shaft: 0,
        speed_min: 0.0,
        speed_max: 3000.0,
        points: 7,
        mesh_harmonics: 0,
        shaft_harmonics: 1,
        gyroscopic: true,
    };
    let c = campbell(&sys, &md, &p).unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    for (k, &w) in c.speeds.iter().enumerate() {
        let disc = (ip * ip * w * w + 4.0 * id * kt).sqrt();
        let (wb, wf) = ((-ip * w + disc) / (2.0 * id), (ip * w + disc) / (2.0 * id));
        // shaft bending (~3 MHz) and the next modes (≥ 90 kHz) are far above the 400-Hz tilt
        // pair; round-off of the reduction ~1e-8: 1e-6 leaves a margin
        assert!(
            (c.frequencies[0][k] / (wb / two_pi) - 1.0).abs() < 1e-6,
            "Ω {w}: {} vs {}",
            c.frequencies[0][k],
            wb / two_pi
        );
        assert!(
            (c.frequencies[1][k] / (wf / two_pi) - 1.0).abs() < 1e-6,
            "Ω {w}: {} vs {}",
            c.frequencies[1][k],
            wf / two_pi
        );
    }
    // the 1× shaft-order line crosses the forward branch where ω_f = Ω: Ω = √(k_t/(I_d − I_p))
    // only if I_d > I_p; this disk has I_p > I_d, so only the backward branch crosses it
    let ones: Vec<&Crossing> = c
        .crossings
        .iter()
        .filter(|x| x.line == "shaft `rotor` ×1")
        .collect();
    assert_eq!(ones.len(), 1);
    let wc = (kt / (id + ip)).sqrt();
    // linear interpolation on a 500-rad/s grid of a curved branch: 1 % is its chord error
    assert!(
        (ones[0].speed / wc - 1.0).abs() < 1e-2,
        "{} vs {wc}",
        ones[0].speed
    );
}

#[test]
fn rayleigh_and_modal_damping() {
    let mut spec = fixture_gearbox(0.01);
    let (alpha, beta) = (3.0, 2e-6);
    spec.damping = DampingSpec::Rayleigh { alpha, beta };
    spec.bearings[0].radial_damping = 50.0;
    let sys = assemble(&spec).unwrap();
    let md = modes(&sys, &ModalParams::lowest(6)).unwrap();
    let b = sys.bearings[0].node;
    for m in &md.modes {
        let phi = &m.shape;
        // φᵀCφ = α + β φᵀK0φ + c_b (φx² + φy²) at the damped bearing (exact assembly identity)
        let k0 = super::sparse::quad_form(&sys.stiffness, phi, phi);
        let want = alpha + beta * k0 + 50.0 * (phi[6 * b].powi(2) + phi[6 * b + 1].powi(2));
        let got = super::sparse::quad_form(&sys.damping, phi, phi);
        assert!((got / want - 1.0).abs() < 1e-10, "{got} vs {want}");
    }
    // modal damping: Φᵀ C Φ = diag(2ζω) on the computed modes
    let c = modal_damping(&sys, &md, 0.02);
    for (i, mi) in md.modes.iter().enumerate() {
        for (j, mj) in md.modes.iter().enumerate() {
            let v: f64 = (0..sys.n_dof)
                .map(|r| mi.shape[r] * (0..sys.n_dof).map(|q| c[(r, q)] * mj.shape[q]).sum::<f64>())
                .sum();
            let want = if i == j { 2.0 * 0.02 * mi.omega } else { 0.0 };
            // M-orthonormality of the dense modes holds to ~1e-12 of ω
            assert!(
                (v - want).abs() < 1e-9 * mi.omega.max(mj.omega),
                "({i},{j}): {v} vs {want}"
            );
        }
    }
}

/// M-inner product φᵀMψ.
fn m_dot(sys: &System, a: &[f64], b: &[f64]) -> f64 {
    super::sparse::quad_form(&sys.mass, a, b)
}

/// Sylvester's law of inertia (the Sturm sequence check of FE eigensolvers): the number of
/// eigenvalues of K φ = λ M φ below `mu` (rad²/s²) is the number of negative pivots of the
/// unpivoted LDLᵀ of K − μM (dense, right-looking).
fn eigenvalues_below(k: &faer::Mat<f64>, m: &faer::Mat<f64>, mu: f64) -> usize {
    let n = k.nrows();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|j| (0..n).map(|i| k[(i, j)] - mu * m[(i, j)]).collect())
        .collect();
    let mut negative = 0;
    for c in 0..n {
        let d = a[c][c];
        if d < 0.0 {
            negative += 1;
        }
        let (done, rest) = a.split_at_mut(c + 1);
        let col = &done[c];
        for (jj, colj) in rest.iter_mut().enumerate() {
            let j = c + 1 + jj;
            let f = col[j] / d;
            if f == 0.0 {
                continue;
            }
            for i in j..n {
                colj[i] -= f * col[i];
            }
        }
    }
    negative
}

/// Frequencies, shapes and completeness of `kr` (ascending modes of `sys`) checked without
/// another eigensolver: M-orthonormality, Rayleigh quotients, and the Sturm count at the cut
/// after each of `cuts` modes.
fn check_modes_independently(sys: &System, kr: &ModalResults, cuts: &[usize]) {
    let kbar = sys.stiffness_with_mean_mesh();
    let two_pi = 2.0 * std::f64::consts::PI;
    for (i, a) in kr.modes.iter().enumerate() {
        // M-orthonormality: the Ritz vectors of an M-orthonormal basis, to round-off ~1e-14;
        // 1e-10 would still catch a ghost copy (overlap ~1)
        for (j, b) in kr.modes.iter().enumerate().take(i + 1) {
            let o = m_dot(sys, &a.shape, &b.shape);
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((o - want).abs() < 1e-10, "modes {i}, {j}: φᵀMφ = {o}");
        }
        // the Rayleigh quotient is stationary at an eigenvector: a shape error ε moves it by
        // ε²; round-off of φᵀKφ with the brake penalty is ~1e-12 relative
        let rq = super::sparse::quad_form(&kbar, &a.shape, &a.shape);
        let f = rq.max(0.0).sqrt() / two_pi;
        assert!(
            (f / a.frequency - 1.0).abs() < 1e-9,
            "mode {i}: RQ {f} vs {}",
            a.frequency
        );
    }
    let (kd, md) = (
        super::sparse::to_dense(&kbar),
        super::sparse::to_dense(&sys.mass),
    );
    for &n in cuts {
        let (lo, hi) = (kr.modes[n - 1].omega.powi(2), kr.modes[n].omega.powi(2));
        // a cut inside a degenerate pair (closer than the Sturm count's resolution, about
        // eps·‖K‖/λ ≈ 1e-6 relative with the 1e20 brake penalty) cannot be checked
        if hi / lo - 1.0 < 1e-5 {
            continue;
        }
        let count = eigenvalues_below(&kd, &md, (lo * hi).sqrt());
        assert_eq!(count, n, "Sturm count between modes {} and {}", n - 1, n);
    }
}

#[test]
fn krylov_finds_every_mode_up_to_80_on_a_fine_paper_gearbox() {
    // The paper gearbox at 2.5-mm elements (588 DOF). n crosses the old cliff at 39/40
    // (THEORY.md §G). The dense solver is not the reference here: at this size it returns
    // 18660.447 Hz twice and misses 18660.365 Hz (faer's dense self-adjoint EVD; scipy's eigh
    // and the Sturm count below agree with the Krylov solver), so the check is independent.
    let sys = super::examples::paper_system(2.5e-3).unwrap();
    assert!(sys.n_dof > 400, "{} DOF", sys.n_dof);
    let all = modes(&sys, &ModalParams::lowest(81)).unwrap();
    check_modes_independently(&sys, &all, &[6, 20, 39, 40, 60, 80]);
    for n in [6, 20, 39, 40, 60, 80] {
        let kr = modes(&sys, &ModalParams::lowest(n)).unwrap();
        assert_eq!(kr.modes.len(), n);
        let mut worst: f64 = 0.0;
        for (j, mk) in kr.modes.iter().enumerate() {
            // each count converges on its own basis: the residual test bounds the eigenvalue
            // error by ‖r‖²/gap ≤ (1e-12·θ₁)²/gap, far below 1e-9
            let e = (mk.frequency / all.modes[j].frequency - 1.0).abs();
            worst = worst.max(e);
            assert!(
                e < 1e-9,
                "n = {n}, mode {j}: {} vs {}",
                mk.frequency,
                all.modes[j].frequency
            );
        }
        eprintln!("n = {n}: worst frequency difference to the 81-mode solve {worst:.2e}");
    }
}

#[test]
fn krylov_matches_dense_frequencies_and_shapes_up_to_80_modes() {
    // The paper gearbox at 5-mm elements, small enough for the dense reference, solved with
    // the Krylov solver forced; n crosses the old cliff at 39/40.
    let sys = super::examples::paper_system(5e-3).unwrap();
    let dense = modes(
        &sys,
        &ModalParams {
            count: 80,
            method: EigenMethod::Dense,
            tolerance: 1e-8,
        },
    )
    .unwrap();
    check_modes_independently(&sys, &dense, &[6, 20, 39, 40, 60]);
    let fd = dense.frequencies();
    for n in [6, 20, 39, 40, 60, 80] {
        let kr = modes(
            &sys,
            &ModalParams {
                count: n,
                method: EigenMethod::Krylov,
                tolerance: 1e-8,
            },
        )
        .unwrap();
        assert_eq!(kr.modes.len(), n);
        let mut worst_f: f64 = 0.0;
        let mut worst_shape: f64 = 0.0;
        for (j, mk) in kr.modes.iter().enumerate() {
            // frequencies: the residual test bounds the error in θ by ‖r‖²/gap with
            // ‖r‖ ≤ max(1e-8·θ_j, 1e-12·θ₁); the dense
            // reduction's round-off is eps·θ₁/θ_j ≤ 1e-12 here. 1e-9 leaves room for both.
            let e = (mk.frequency / fd[j] - 1.0).abs();
            worst_f = worst_f.max(e);
            assert!(
                e < 1e-9,
                "n = {n}, mode {j}: {} vs dense {}",
                mk.frequency,
                fd[j]
            );
            // shapes: the share of the Krylov shape in the span of the dense modes of the same
            // frequency (within 1e-6: the x/y pairs of round shafts are degenerate, any basis of
            // the pair is right). A shape error ε gives 1 − share ≈ ε²; ε ≲ ‖r‖/gap_θ ≤ 1e-6
            let share: f64 = dense
                .modes
                .iter()
                .filter(|md| (md.frequency / mk.frequency - 1.0).abs() < 1e-6)
                .map(|md| m_dot(&sys, &md.shape, &mk.shape).powi(2))
                .sum();
            worst_shape = worst_shape.max((1.0 - share).abs());
            assert!(
                (1.0 - share).abs() < 1e-8,
                "n = {n}, mode {j} at {} Hz: share {share}",
                mk.frequency
            );
        }
        eprintln!(
            "n = {n}: worst frequency error {worst_f:.2e}, worst shape 1 − share {worst_shape:.2e}"
        );
    }
}

#[test]
fn krylov_every_count_from_6_to_80_converges_without_a_work_step() {
    // The paper gearbox at 2.5-mm elements (588 DOF), every count n = 6…80 solved on its own
    // with the Krylov solver. Reference: one 81-mode solve at tolerance 1e-10, itself checked
    // by the Sturm count in `krylov_finds_every_mode_up_to_80_on_a_fine_paper_gearbox`.
    let sys = super::examples::paper_system(2.5e-3).unwrap();
    let k = crate::solve::modal::lift_rigid(&sys, sys.stiffness_with_mean_mesh());
    let reference = super::eigen::krylov_modes(&k, &sys.mass, 81, 1e-10).unwrap();
    let mut previous: Option<(usize, super::eigen::KrylovStats)> = None;
    let mut worst_f: f64 = 0.0;
    let mut worst_step: f64 = 0.0;
    for n in 6..=80 {
        let (pairs, stats) = super::eigen::krylov_modes_with_stats(&k, &sys.mass, n, 1e-8).unwrap();
        assert_eq!(pairs.values.len(), n);
        for (j, (a, b)) in pairs.values.iter().zip(&reference.values).enumerate() {
            // residual ≤ max(1e-8·θ_j, 1e-12·θ₁) bounds the error in λ by ‖r‖²/gap, far below
            // 1e-9 relative (the same bound as the tests above)
            let e = (a / b - 1.0).abs();
            worst_f = worst_f.max(e);
            assert!(e < 1e-9, "n = {n}, mode {j}: λ {a} vs {b}");
        }
        // p_max = 2·count + 48 vectors hold the basis every count up to 80 of this model needs,
        // so none restarts (measured: largest OP-application step 1.40×)
        assert_eq!(stats.restarts, 0, "n = {n}: {stats:?}");
        if let Some((m, prev)) = previous {
            // The work is set by the basis size the wanted modes need, checked block by block
            // (THEORY.md §G.1). The old solver tested only at the end of a restart cycle, so one
            // more mode could cost a whole extra cycle (1.7–2× the OP applications and more
            // Gram–Schmidt). Issue 19 asks for ≤ 2× in time between neighbours; the OP
            // applications (each O(n·p) Gram–Schmidt as well) must stay within 1.5×.
            let step = stats.solves as f64 / prev.solves as f64;
            worst_step = worst_step.max(step);
            assert!(step <= 1.5, "{m} → {n} modes: {prev:?} → {stats:?}");
        }
        previous = Some((n, stats));
    }
    eprintln!(
        "worst eigenvalue difference to the 81-mode solve {worst_f:.2e}, largest step in OP \
         applications between neighbouring counts {worst_step:.2}×"
    );
}
