//! Tests of the 3D integrator against independent references (dense solves, Newmark theory,
//! the statics solver, the 1D model, the full model).

use super::*;
use crate::control::Control;
use crate::fe::sparse::to_dense;
use crate::fe::{assemble, System};
use crate::model::{DampingSpec, GearboxSpec};
use crate::units::{MM, RPM};
use faer::Mat;

/// The paper gearbox with coarse (40 mm) elements: a small model for exact comparisons.
pub(super) fn small_spec() -> GearboxSpec {
    paper_gearbox_spec(40.0 * MM)
}

pub(super) fn sys_of(spec: &GearboxSpec) -> System {
    assemble(spec).unwrap()
}

/// Probes of every DOF's displacement (node by node) of `sys`.
pub(super) fn all_dofs(sys: &System) -> Vec<Probe> {
    let dofs = [
        Dof::Ux,
        Dof::Uy,
        Dof::Uz,
        Dof::ThetaX,
        Dof::ThetaY,
        Dof::ThetaZ,
    ];
    let mut p = Vec::new();
    for nd in &sys.nodes {
        for d in dofs {
            p.push(Probe::Node {
                shaft: sys.shafts[nd.shaft].name.clone(),
                position: nd.position,
                dof: d,
                kind: MotionKind::Displacement,
            });
        }
    }
    p
}

/// Dense solve of A x = b.
pub(super) fn dense_solve(a: &Mat<f64>, b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let lu = a.partial_piv_lu();
    let mut x = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
    use faer::linalg::solvers::SolveCore;
    lu.solve_in_place_with_conj(faer::Conj::No, x.as_mut());
    (0..n).map(|i| x[(i, 0)]).collect()
}

pub(super) fn matvec(a: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum())
        .collect()
}

/// One Newmark step of the full model from a given state equals the direct dense solve of the
/// full effective matrix (K0 + a0 M + a1 C + k g gᵀ + a1 c_m g gᵀ) — the Sherman–Morrison
/// correction and the branch solve are exact algebra, so they agree to roundoff; 1e-10
/// relative leaves room for the conditioning of the penalty brake (≈1e9 stiffness spread).
#[test]
fn sherman_morrison_step_equals_direct_dense_solve() {
    let mut spec = small_spec();
    spec.damping = DampingSpec::Rayleigh {
        alpha: 5.0,
        beta: 1e-6,
    };
    spec.meshes[0].backlash = 5e-6;
    let sys = sys_of(&spec);
    let n = sys.n_dof;
    // A state with the mesh compressed well beyond the backlash and moving.
    let stat = crate::solve::statics::statics(&sys).unwrap().displacement;
    let q0: Vec<f64> = stat.iter().map(|v| 3.0 * v).collect();
    let v0: Vec<f64> = stat
        .iter()
        .enumerate()
        .map(|(i, v)| v * (50.0 + (i % 7) as f64))
        .collect();
    let (k, c) = (4.2e8, 1500.0);
    let params = DynamicsParams {
        meshes: vec![MeshLaw {
            stiffness: Some(crate::solve::oned::MeshStiffness::Constant(k)),
            frame: StiffnessFrame::Normal,
            backlash: None,
            damping: Some(MeshDamping::Constant(c)),
            ste: None,
            slices: None,
            fdf: None,
            friction: None,
        }],
        steps_per_mesh: Some(1.0),
        probes: all_dofs(&sys),
        initial: InitialState::Given {
            displacement: q0.clone(),
            velocity: v0.clone(),
        },
        ..DynamicsParams::default()
    };
    let sweep = crate::sweep::SpeedProfile::Constant {
        speed: 100.0 * RPM,
        duration: 1e-5,
    };
    let r = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    assert_eq!(r.run.steps, 1);
    let dt = r.run.step;
    let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
    let kd = to_dense(&sys.stiffness);
    let md = to_dense(&sys.mass);
    let cd = to_dense(&sys.damping);
    let g = sys.mesh_vector(0);
    let b = 5e-6;
    let f = &sys.force;
    // Initial acceleration from the equation of motion (drive contact).
    let d0: f64 = g.iter().zip(&q0).map(|(a, b)| a * b).sum();
    let dv0: f64 = g.iter().zip(&v0).map(|(a, b)| a * b).sum();
    assert!(d0 > b);
    let fm0 = k * (d0 - b) + c * dv0;
    let kq = matvec(&kd, &q0);
    let cv = matvec(&cd, &v0);
    let rhs0: Vec<f64> = (0..n).map(|i| f[i] - kq[i] - cv[i] - g[i] * fm0).collect();
    let acc0 = dense_solve(&md, &rhs0);
    // Direct: (K + a0 M + a1 C + (k + a1 c) g gᵀ) x = F + M(a0 x + 4/Δt v + a) + C(a1 x + v) + (k b + c a1 d0 + c dv0) g.
    let keff = Mat::<f64>::from_fn(n, n, |i, j| {
        kd[(i, j)] + a0 * md[(i, j)] + a1 * cd[(i, j)] + (k + a1 * c) * g[i] * g[j]
    });
    let mx: Vec<f64> = (0..n)
        .map(|i| a0 * q0[i] + 4.0 / dt * v0[i] + acc0[i])
        .collect();
    let cx: Vec<f64> = (0..n).map(|i| a1 * q0[i] + v0[i]).collect();
    let m1 = matvec(&md, &mx);
    let c1 = matvec(&cd, &cx);
    let gc = k * b + c * (a1 * d0 + dv0);
    let rhs: Vec<f64> = (0..n).map(|i| f[i] + m1[i] + c1[i] + gc * g[i]).collect();
    let x1 = dense_solve(&keff, &rhs);
    let got: Vec<f64> = r.probes.iter().map(|p| p.values[1]).collect();
    let scale = x1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = x1
        .iter()
        .zip(&got)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    eprintln!(
        "sherman-morrison step: max error {:.2e} relative",
        err / scale
    );
    assert!(err <= 1e-10 * scale, "max error {err:e} vs scale {scale:e}");
}

/// A constant-speed run of `steps` steps of length ≈ `dt` (s) on a pinion with 28 teeth.
pub(super) fn run_of(dt: f64, steps: usize) -> (crate::sweep::SpeedProfile, f64) {
    // 32 steps per mesh period: f_mesh = 1/(32 dt) = 28 ω/(2π).
    let speed = 2.0 * std::f64::consts::PI / (28.0 * 32.0 * dt);
    (
        crate::sweep::SpeedProfile::Constant {
            speed,
            duration: steps as f64 * dt,
        },
        32.0,
    )
}

/// Undamped, constant stiffness, no load: the average-acceleration scheme conserves the discrete
/// energy ½vᵀMv + ½xᵀK0x + ½kδ² exactly in exact arithmetic (it is the trapezoidal rule, which
/// conserves quadratic invariants). Over 1e5 steps roundoff accumulates as a random walk of
/// ~1e-16 per step relative (≈ 3e-14); 1e-10 leaves room for the 1e9 spread of stiffnesses
/// (penalty brake vs. mesh) in the per-step roundoff.
#[test]
fn energy_is_conserved_over_1e5_steps() {
    let mut spec = small_spec();
    let loaded = sys_of(&spec);
    let q0 = crate::solve::statics::statics(&loaded)
        .unwrap()
        .displacement;
    spec.torques[0].torque = 0.0;
    let sys = sys_of(&spec);
    let n = sys.n_dof;
    let (sweep, spm) = run_of(2e-6, 100_000);
    let params = DynamicsParams {
        steps_per_mesh: Some(spm),
        probes: vec![Probe::Energy, Probe::mesh("pair", MeshQuantity::Contact)],
        initial: InitialState::Given {
            displacement: q0.iter().map(|v| 2.0 * v).collect(),
            velocity: vec![0.0; n],
        },
        every: 10,
        ..DynamicsParams::default()
    };
    let r = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    assert!(r.run.steps >= 100_000, "{}", r.run.steps);
    let e = &r.probes[0].values;
    let e0 = e[0];
    let drift = e.iter().fold(0.0f64, |a, v| a.max((v - e0).abs())) / e0;
    eprintln!(
        "energy: {} steps, E0 = {e0:.6e} J, max relative drift {drift:.2e}",
        r.run.steps
    );
    assert!(drift < 1e-10, "drift {drift:e}");
    // The run is not trivial: the mesh oscillates through zero deflection into back contact.
    assert!(r.probes[1].values.iter().any(|&c| c < 0.0));
}

/// A free vibration started in a mode of the model (with the mesh at its mean stiffness) stays
/// in that mode, and Newmark's average acceleration turns cos(ωt) into cos(Ω̄nΔt) with
/// tan(Ω̄Δt/2) = ωΔt/2, i.e. the period elongation T̄/T = (ωΔt/2)/atan(ωΔt/2) of THEORY.md §E.1.
/// The discrete frequency is read exactly from the recurrence x_{n+1} + x_{n−1} = 2cos(Ω̄Δt)x_n
/// (least squares over all samples), so the tolerance 1e-6 only covers roundoff and the
/// eigensolver; the elongation itself is 0.75 % at ωΔt = 0.3, far above it.
#[test]
fn free_mode_period_matches_eigenfrequency_with_newmark_elongation() {
    let mut spec = small_spec();
    spec.torques[0].torque = 0.0;
    let sys = sys_of(&spec);
    let modal =
        crate::solve::modal::modes(&sys, &crate::solve::modal::ModalParams::lowest(12)).unwrap();
    let mode = modal
        .modes
        .iter()
        .max_by(|a, b| a.energy.meshes[0].total_cmp(&b.energy.meshes[0]))
        .unwrap();
    let omega = mode.omega;
    let (sweep, spm) = run_of(0.3 / omega, 2000);
    let params = DynamicsParams {
        steps_per_mesh: Some(spm),
        probes: vec![Probe::mesh("pair", MeshQuantity::Deflection)],
        initial: InitialState::Given {
            displacement: mode.shape.iter().map(|v| 1e-4 * v).collect(),
            velocity: vec![0.0; sys.n_dof],
        },
        ..DynamicsParams::default()
    };
    let r = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
    let x = &r.probes[0].values;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 1..x.len() - 1 {
        num += x[k] * (x[k + 1] + x[k - 1]);
        den += 2.0 * x[k] * x[k];
    }
    let big_omega = (num / den).acos() / r.run.step;
    let measured = omega / big_omega;
    let wdt = omega * r.run.step;
    let theory = (wdt / 2.0) / (wdt / 2.0).atan();
    eprintln!(
        "mode {:.2} Hz ({}), ωΔt = {wdt:.4}: T̄/T measured {measured:.9}, theory {theory:.9}",
        mode.frequency, mode.label
    );
    assert!((measured - theory).abs() < 1e-6 * theory);
    assert!(theory - 1.0 > 7e-3);
}

/// Modal damping: a free vibration in one mode decays as Newmark's discrete damped oscillator.
/// Average acceleration is the trapezoidal rule, so x_{n+1} = s·x_n − p·x_{n−1} with
/// s = 2(1 − Ω²/4)/(1 + ζΩ + Ω²/4), p = (1 − ζΩ + Ω²/4)/(1 + ζΩ + Ω²/4), Ω = ωΔt. The two
/// coefficients are fitted by least squares over the samples (exact for a pure mode), for the
/// full model (low-rank Woodbury damping) and the pseudo-modal one; 1e-7 covers roundoff.
#[test]
fn modal_damping_decays_a_mode_as_the_discrete_damped_oscillator() {
    let mut spec = small_spec();
    spec.torques[0].torque = 0.0;
    let sys = sys_of(&spec);
    let modal =
        crate::solve::modal::modes(&sys, &crate::solve::modal::ModalParams::lowest(12)).unwrap();
    let mode = modal
        .modes
        .iter()
        .max_by(|a, b| a.energy.meshes[0].total_cmp(&b.energy.meshes[0]))
        .unwrap();
    let (omega, zeta) = (mode.omega, 0.03);
    let (sweep, spm) = run_of(0.2 / omega, 1500);
    for reduction in [Reduction::Full, Reduction::Cutoff(2.0 * mode.frequency)] {
        let params = DynamicsParams {
            steps_per_mesh: Some(spm),
            damping: DampingModel::Modal { ratio: zeta },
            reduction,
            probes: vec![Probe::mesh("pair", MeshQuantity::Deflection)],
            initial: InitialState::Given {
                displacement: mode.shape.iter().map(|v| 1e-4 * v).collect(),
                velocity: vec![0.0; sys.n_dof],
            },
            ..DynamicsParams::default()
        };
        let r = simulate(&sys, &sweep, &params, &Control::none()).unwrap();
        let x = &r.probes[0].values;
        // Normal equations of x_{k+1} = s x_k − p x_{k−1}.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 1..x.len() - 1 {
            let (u, w, y) = (x[k], -x[k - 1], x[k + 1]);
            a11 += u * u;
            a12 += u * w;
            a22 += w * w;
            b1 += u * y;
            b2 += w * y;
        }
        let det = a11 * a22 - a12 * a12;
        let s = (b1 * a22 - b2 * a12) / det;
        let p = (a11 * b2 - a12 * b1) / det;
        let om = omega * r.run.step;
        let den = 1.0 + zeta * om + om * om / 4.0;
        let (s_th, p_th) = (
            2.0 * (1.0 - om * om / 4.0) / den,
            (1.0 - zeta * om + om * om / 4.0) / den,
        );
        eprintln!(
            "modal damping, {}: s {s:.10} ({s_th:.10}), p {p:.10} ({p_th:.10})",
            r.reduction.description
        );
        assert!((s - s_th).abs() < 1e-7 && (p - p_th).abs() < 1e-7);
        assert!(1.0 - p > 1e-3, "the mode really decays");
    }
}

/// The skyline factor and its paired-column/row substitutions against a dense LU solve, on an
/// odd-order SPD matrix with an irregular (non-monotone) profile and a decoupled block: exact
/// algebra, so roundoff only (1e-12 relative; the matrix is diagonally dominant, κ < 10).
#[test]
fn skyline_solve_equals_dense_solve_on_an_irregular_profile() {
    let n = 37;
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut t = Vec::new();
    let mut dense = Mat::<f64>::zeros(n, n);
    for i in 0..n {
        // Row i couples back to a varying first column; rows 20..24 form a decoupled block.
        let reach = [1usize, 5, 2, 9, 0, 3][i % 6].min(i);
        for j in i - reach..i {
            if (20..24).contains(&i) != (20..24).contains(&j) {
                continue;
            }
            let v = 0.3 * rnd();
            for (a, b) in [(i, j), (j, i)] {
                t.push(faer::sparse::Triplet::new(a, b, v));
                dense[(a, b)] += v;
            }
        }
    }
    for i in 0..n {
        let d = 4.0 + rnd();
        t.push(faer::sparse::Triplet::new(i, i, d));
        dense[(i, i)] += d;
    }
    let a = crate::fe::sparse::from_triplets(n, &t);
    let sky = super::skyline::Skyline::factor(&a).unwrap();
    let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut x = b.clone();
    sky.solve_in_place(&mut x);
    let want = dense_solve(&dense, &b);
    let err = x
        .iter()
        .zip(&want)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    let scale = want.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    assert!(err < 1e-12 * scale, "{err:e}");
    // Not positive definite: refused.
    let bad = crate::fe::sparse::from_triplets(
        2,
        &[
            faer::sparse::Triplet::new(0, 0, 1.0),
            faer::sparse::Triplet::new(1, 1, -1.0),
        ],
    );
    assert!(super::skyline::Skyline::factor(&bad).is_none());
}
