//! Each slice of a sliced mesh with its own phase-dependent stiffness from the LTCA, the slice
//! count bounded by the LTCA's face resolution, and the sliced mesh's tilt stiffness in the
//! modal model (THEORY.md §D.6).

use super::slices::{pair_stiffness, slice_laws, tilt_vector};
use super::*;
use crate::examples::{paper_gearbox, paper_pair, PaperOptions};
use crate::fe::System;
use crate::geometry::{Gear, GearSpec, Pair, PairSpec};
use crate::solve::modal::{modes, ModalParams};
use crate::stiffness::{ste, FaceBasis, SteOptions, SteResult};
use crate::units::MM;

fn paper_system() -> System {
    let pair = paper_pair(50e-6).unwrap();
    let o = PaperOptions {
        element_length: 10.0 * MM,
        ..Default::default()
    };
    paper_gearbox(&pair, &o).unwrap().assemble().unwrap()
}

/// The paper pair's LTCA at 100 N·m with `positions` per period and `slices` across the face.
fn paper_ste(positions: usize, slices: usize) -> SteResult {
    let opts = SteOptions {
        torque: 100.0,
        positions,
        slices: Some(slices),
        ..Default::default()
    };
    ste(&paper_pair(50e-6).unwrap(), &opts).unwrap()
}

/// The secant law of `r` with its load share and `n` slices.
fn law_of(r: &SteResult, n: usize) -> DynamicsParams {
    let k = crate::table::PhaseTable::new(vec![r.torque], r.k.len(), r.k.clone()).unwrap();
    DynamicsParams {
        meshes: vec![MeshLaw {
            stiffness: Some(crate::solve::oned::MeshStiffness::Table(k)),
            slices: Some(FaceSlices::new(n)),
            face: Some(r.face_share_row(FaceBasis::Load)),
            ..MeshLaw::default()
        }],
        ..DynamicsParams::default()
    }
}

/// 1/cos² β_b of the System's mesh: the transverse-to-normal factor of its stiffness.
fn normal_factor(sys: &System) -> f64 {
    let nz = sys.meshes[0].geometry.normal[2];
    1.0 / (1.0 - nz * nz)
}

#[test]
fn the_slice_stiffnesses_sum_to_the_pairs_k_at_every_phase() {
    // Slice j takes k(φ)·w_j(φ) at the law's phases (THEORY.md §D.6); linear interpolation
    // commutes with the sum and Σ_j w_j = 1, so Σ_j k_j(φ) = k_p(φ) (the tooth pairs' normal
    // stiffness, the hub twist being in series, taken at the law's nodes and interpolated like
    // it) at every phase, nodes or not: roundoff of a sum of ≤ 50 terms, 1e-12. (k_p of the
    // interpolated k differs by the curvature of k ↦ k/(1 − c k) between nodes: 1.5e-5 at most
    // here.) n = 7 does not divide the LTCA's 50 slices (straddled slices).
    let sys = paper_system();
    let c = sys.meshes[0].hub_compliance;
    let conv = normal_factor(&sys);
    let r = paper_ste(64, 50);
    let pairs: Vec<f64> = r.k.iter().map(|k| pair_stiffness(conv * k, c)).collect();
    for n in [2usize, 7, 10, 50] {
        let prep = setup::prepare(&sys, &law_of(&r, n)).unwrap();
        assert_eq!(prep.meshes.len(), n);
        let mut worst = 0.0f64;
        for i in 0..997 {
            let phi = i as f64 / 997.0;
            let sum: f64 = prep.meshes.iter().map(|p| p.k.eval(phi, 100.0)).sum();
            let kp = crate::table::periodic_lerp(&pairs, phi);
            worst = worst.max((sum / kp - 1.0).abs());
        }
        assert!(worst < 1e-12, "n {n}: Σ k_j vs k_p: {worst:.2e}");
        // The slices differ from one another (the helical contact lines): not k/n.
        let (lo, hi) = prep
            .meshes
            .iter()
            .map(|p| p.k.eval(0.3, 100.0))
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        assert!(hi > 1.05 * lo, "n {n}: slices {lo:.3e}–{hi:.3e} at φ = 0.3");
    }
}

#[test]
fn the_slice_stiffness_converges_with_the_ltca_positions() {
    // The interpolation error of a slice's law k_j(φ) = lerp(k·w_j) between the LTCA's
    // positions, against an LTCA at 1024 positions evaluated at its own nodes (the finer grid
    // holds every coarse node and the points between). A slice's stiffness has kinks where a
    // contact line enters or leaves its width, so the error falls between first and second
    // order. Measured (10 slices, paper pair): relative RMS 1.6e-2 at 64 positions, 5.9e-3 at
    // 128, 2.0e-3 at 256; asserted: each doubling divides it by ≥ 1.8, and 64 positions (the
    // default) stay below 3 % RMS.
    let sys = paper_system();
    let n = 10;
    let fine = paper_ste(1024, 50);
    let fine_prep = setup::prepare(&sys, &law_of(&fine, n)).unwrap();
    let rms = |positions: usize| -> f64 {
        let prep = setup::prepare(&sys, &law_of(&paper_ste(positions, 50), n)).unwrap();
        let (mut e2, mut r2) = (0.0, 0.0);
        for i in 0..1024 {
            let phi = i as f64 / 1024.0;
            for (a, b) in prep.meshes.iter().zip(&fine_prep.meshes) {
                let (x, y) = (a.k.eval(phi, 100.0), b.k.eval(phi, 100.0));
                e2 += (x - y).powi(2);
                r2 += y * y;
            }
        }
        (e2 / r2).sqrt()
    };
    let e: Vec<f64> = [64, 128, 256].iter().map(|&p| rms(p)).collect();
    eprintln!("slice stiffness relative RMS error at 64/128/256 positions: {e:?}");
    assert!(e[0] < 0.03, "{e:?}");
    assert!(e[0] / e[1] > 1.8 && e[1] / e[2] > 1.8, "{e:?}");
}

#[test]
fn the_slice_stiffness_lags_across_the_face_by_the_helix_stagger() {
    // A slice's contact lines are those of its neighbour shifted by its width along the helix:
    // k_{j+1}(φ) = k_j(φ + Δ), Δ = (b/n)·tan β_b / p_bt mesh cycles (the LTCA's stagger; for the
    // paper's right-hand pinion the higher-z slices lead). The first harmonic of slice j then has
    // the phase ψ_j + 2πΔ per slice; over the face the stagger is b·tan β_b/p_bt = ε_β. The
    // phase of a sampled harmonic carries the aliasing of the higher ones (the slice stiffness
    // has kinks): measured 256 positions, 10 slices: worst |Δ_measured − Δ| 4e-5 cycles of
    // Δ = 0.089; tolerance 1e-3 cycles (1 % of Δ).
    let sys = paper_system();
    let pair = paper_pair(50e-6).unwrap();
    let n = 10;
    let positions = 256;
    let r = paper_ste(positions, 50);
    let prep = setup::prepare(&sys, &law_of(&r, n)).unwrap();
    let stagger = pair.face_width * pair.base_helix_angle.abs().tan() / pair.base_pitch;
    assert!((stagger - pair.overlap_ratio).abs() < 1e-9 * stagger, "ε_β");
    let delta = stagger / n as f64;
    let psi: Vec<f64> = prep
        .meshes
        .iter()
        .map(|p| {
            let row: Vec<f64> = (0..positions)
                .map(|i| p.k.eval(i as f64 / positions as f64, 100.0))
                .collect();
            crate::stiffness::ltca::harmonics_of(&row, 1)[0].1
        })
        .collect();
    let mut worst = 0.0f64;
    for w in psi.windows(2) {
        let d = (w[1] - w[0]) / (2.0 * std::f64::consts::PI);
        let d = d - d.round();
        worst = worst.max((d - delta).abs());
    }
    eprintln!("stagger per slice {delta:.5} cycles, worst error {worst:.2e}");
    assert!(worst < 1e-3, "{worst} vs Δ {delta}");
}

fn spur_pair() -> Pair {
    let g = |name: &str, z: i64| {
        Gear::new(&GearSpec {
            name: name.into(),
            teeth: z,
            normal_module: 3.175e-3,
            face_width: 26e-3,
            ..GearSpec::default()
        })
        .unwrap()
    };
    Pair::new(g("pinion", 28), g("wheel", 53), &PairSpec::default()).unwrap()
}

#[test]
fn a_spur_face_split_by_the_ltca_is_k_over_n_and_one_slice_is_the_single_spring() {
    // A spur pair's contact lines cover the face at every phase: the LTCA with 10 face slices
    // gives each the share 1/10, so a slice's law is k/n to roundoff (1e-13, sums of 10 shares).
    // And n = 1 leaves the law untouched whatever the share (the single spring): bit for bit.
    let r = ste(
        &spur_pair(),
        &SteOptions {
            torque: 100.0,
            slices: Some(10),
            ..Default::default()
        },
    )
    .unwrap();
    let share = r.face_share_row(FaceBasis::Load);
    let law = laws::KLaw::Row(r.k.clone());
    for n in [2usize, 5, 10] {
        let laws = slice_laws(&law, n, Some(&share), 100.0);
        for l in &laws {
            for i in 0..64 {
                let phi = (i as f64 + 0.37) / 64.0;
                let want = law.eval(phi, 100.0) / n as f64;
                assert!((l.eval(phi, 100.0) / want - 1.0).abs() < 1e-13);
            }
        }
    }
    let sys = paper_system();
    let helical = paper_ste(64, 50);
    let with = setup::prepare(&sys, &law_of(&helical, 1)).unwrap();
    let mut p = law_of(&helical, 1);
    p.meshes[0].face = None;
    p.meshes[0].slices = None;
    let without = setup::prepare(&sys, &p).unwrap();
    assert_eq!(with.meshes.len(), 1);
    for i in 0..200 {
        let phi = i as f64 / 200.0;
        assert_eq!(
            with.meshes[0].k.eval(phi, 100.0),
            without.meshes[0].k.eval(phi, 100.0)
        );
    }
    assert_eq!(with.meshes[0].k_mean, without.meshes[0].k_mean);
    assert_eq!(with.meshes[0].g, without.meshes[0].g);
}

#[test]
fn slices_beyond_the_ltca_face_resolution_are_refused_with_its_range() {
    let sys = paper_system();
    let r = paper_ste(64, 20);
    let e = setup::prepare(&sys, &law_of(&r, 21))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`slices` 21") && e.contains("1–20") && e.contains("pinion/wheel"),
        "{e}"
    );
    assert_eq!(
        setup::prepare(&sys, &law_of(&r, 20)).unwrap().meshes.len(),
        20
    );
    // A finer LTCA allows more than the default 50.
    let fine = paper_ste(64, 80);
    assert_eq!(
        setup::prepare(&sys, &law_of(&fine, 80))
            .unwrap()
            .meshes
            .len(),
        80
    );
    let e = setup::prepare(&sys, &law_of(&fine, 81))
        .unwrap_err()
        .to_string();
    assert!(e.contains("1–80"), "{e}");
}

/// q' K q for a sparse symmetric K and a dense q.
fn quad(k: &faer::sparse::SparseColMat<usize, f64>, q: &[f64]) -> f64 {
    let mut kq = vec![0.0; q.len()];
    crate::fe::sparse::mul_vec(k, q, &mut kq);
    q.iter().zip(&kq).map(|(a, b)| a * b).sum()
}

#[test]
fn the_sliced_modal_stiffness_has_the_tilt_stiffness_k_b2_over_12() {
    // `at_face_slices` puts the slices at their mean stiffness into the modal stiffness matrix
    // (THEORY.md §D.6). Uniform slices (no LTCA share: k/n each) give, with the hub twist in
    // series, qᵀ(K − K0)q = k δ² + K_τ τ² on every state q (δ = gᵀq, τ = hᵀq; no cross term,
    // Σ ζ_j = 0), k the single spring's stiffness and K_τ = k_p b²/12 (1 − 1/n²), k_p the tooth
    // pairs' stiffness k/(1 − c_hub k): the closed form k b²/12 of a uniform face of the pairs'
    // stiffness, less the midpoint rule's 1/n². Sums of ≤ 50 terms: 1e-10 (the quadratic
    // forms of the assembled matrix cancel K0's part, ~1e3 larger).
    let sys = paper_system();
    let m = &sys.meshes[0];
    let (k, b, c) = (m.mesh_stiffness, m.face_width, m.hub_compliance);
    let kp = pair_stiffness(k, c);
    let h = tilt_vector(m);
    let k0 = sys.stiffness.clone();
    let mut seed = 777u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let q: Vec<Vec<f64>> = (0..4)
        .map(|_| (0..sys.n_dof).map(|_| 1e-5 * rnd()).collect())
        .collect();
    for n in [2usize, 10, 50] {
        let p = DynamicsParams {
            meshes: vec![MeshLaw {
                slices: Some(FaceSlices::new(n)),
                ..MeshLaw::default()
            }],
            ..DynamicsParams::default()
        };
        let s = at_face_slices(&sys, &p).unwrap();
        let face = s.meshes[0].face.as_ref().unwrap();
        let closed = kp * b * b / 12.0 * (1.0 - 1.0 / (n * n) as f64);
        assert!(
            (face.k_hh / closed - 1.0).abs() < 1e-12,
            "n {n}: {} vs {closed}",
            face.k_hh
        );
        assert!((s.meshes[0].mesh_stiffness / k - 1.0).abs() < 1e-12);
        assert!(face.k_gh.abs() < 1e-12 * k * b);
        let ks = s.stiffness_with_mean_mesh();
        for q in &q {
            let d = super::space::apply(&m.g, q);
            let t = super::space::apply(&h, q);
            let want = k * d * d + closed * t * t;
            let got = quad(&ks, q) - quad(&k0, q);
            assert!((got / want - 1.0).abs() < 1e-10, "n {n}: {got} vs {want}");
        }
    }
    // n = 50 against the continuous k_p b²/12: the midpoint rule's 1/n² = 4e-4.
}

#[test]
fn one_slice_leaves_the_modes_unchanged_and_slices_stiffen_the_tilt_modes() {
    // slices = 1: the System is the single spring's, so the modes are bit for bit today's.
    // slices = 10: the mesh gains its tilt stiffness; no mode softens (a stiffness added, PSD:
    // Rayleigh), and the modes move (printed for the record).
    let sys = paper_system();
    let mp = ModalParams::lowest(12);
    let base = modes(&sys, &mp).unwrap().frequencies();
    let one = DynamicsParams {
        meshes: vec![MeshLaw {
            slices: Some(FaceSlices::new(1)),
            ..MeshLaw::default()
        }],
        ..DynamicsParams::default()
    };
    let s1 = at_face_slices(&sys, &one).unwrap();
    assert!(s1.meshes[0].face.is_none());
    assert_eq!(modes(&s1, &mp).unwrap().frequencies(), base);
    let mut ten = one.clone();
    ten.meshes[0].slices = Some(FaceSlices::new(10));
    let f10 = modes(&at_face_slices(&sys, &ten).unwrap(), &mp)
        .unwrap()
        .frequencies();
    eprintln!("modes (Hz) single spring {base:.1?}\n          10 slices     {f10:.1?}");
    for (a, b) in base.iter().zip(&f10) {
        // Eigenvalue interlacing under an added PSD stiffness: f10 ≥ f1 (roundoff 1e-9).
        assert!(*b >= a * (1.0 - 1e-9), "{a} → {b}");
    }
    assert!(
        base.iter().zip(&f10).any(|(a, b)| b > &(a * 1.001)),
        "the tilt moves a mode"
    );
}

#[test]
#[ignore = "open (issue 12): with the LTCA share and the hub twist in series the energy balance misses by 7.8e-3 (6e-14 without the twist, 2.9e-5 with k/n and the twist)"]
fn a_sliced_run_with_the_ltca_share_balances_its_energy() {
    // The paper gearbox (reduced < 20 kHz, 1500 rpm, 0.2 s, 10 slices, no friction). With k/n
    // per slice the energy audit closes to 2.9e-5 (the hub twist's root-search tolerance,
    // §D.6); each slice at k(φ)·w_j(φ) must close as well: the audit is exact for any k(t).
    // The hub twist is switched off in a second run to locate a miss (printed). Measured:
    // 5.98e-14 without the twist, 7.84e-3 with it: the twist's per-step solve or its ledger
    // entry (`slices::TwistSolve`, `audit`) is inexact when the slices' stiffnesses differ
    // from one another; open.
    let (sys, k) = super::bench::paper_system_10mm().as_ref().unwrap();
    let r = ste(
        &paper_pair(0.0).unwrap(),
        &SteOptions {
            torque: 100.0,
            ..Default::default()
        },
    )
    .unwrap();
    let sweep = crate::sweep::SpeedProfile::Constant {
        speed: 1500.0 * crate::units::RPM,
        duration: 0.2,
    };
    let mut rigid_hub = sys.clone();
    rigid_hub.meshes[0].hub_compliance = 0.0;
    let mut worst = 0.0f64;
    for (what, s) in [("hub twist in series", sys), ("no hub twist", &rigid_hub)] {
        let mut p = super::bench::paper_params(s, k, Reduction::Cutoff(20_000.0));
        p.meshes[0].slices = Some(FaceSlices::new(10));
        p.meshes[0].face = Some(r.face_share_row(FaceBasis::Load));
        let run = simulate(s, &sweep, &p, &crate::control::Control::none()).unwrap();
        eprintln!(
            "10 slices with the LTCA share, {what}: energy error {:.2e}, peak force {:.1} N",
            run.run.energy.energy_error, run.meshes[0].max_force
        );
        worst = worst.max(run.run.energy.energy_error);
    }
    assert!(worst < 1e-4, "{worst}");
}
