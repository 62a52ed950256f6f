//! A mesh across the face (THEORY.md §D.6): stiffness of the slices against the closed forms,
//! slices = 1 against today's single spring, the energy audit with many slices, the convex
//! branch-solve fallback against enumeration, and the sliced statics against the LTCA.

use super::laws::{classify, MeshRt, MeshStep};
use super::slices::{expand, tilt_stiffness, tilt_vector};
use super::space::apply;
use super::*;
use crate::control::Control;
use crate::examples::{paper_gearbox, paper_pair, PaperOptions};
use crate::fe::System;
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::{MM, RPM};

fn paper_system() -> (crate::model::Gearbox, System) {
    let pair = paper_pair(50e-6).unwrap();
    let o = PaperOptions {
        element_length: 10.0 * MM,
        ..Default::default()
    };
    let b = paper_gearbox(&pair, &o).unwrap();
    let sys = b.assemble().unwrap();
    (b, sys)
}

fn sliced(n: usize) -> DynamicsParams {
    DynamicsParams {
        meshes: vec![MeshLaw {
            slices: Some(FaceSlices::new(n)),
            ..MeshLaw::default()
        }],
        ..DynamicsParams::default()
    }
}

#[test]
fn uniform_slices_keep_the_translational_stiffness_and_give_the_tilt_stiffness_k_b2_over_12() {
    // The slices carry the tooth pairs' stiffness k_p = k/(1 − c_hub·k) and the hub twist c_hub
    // is in series with all of them (THEORY.md §D.6). Their energy at a state q, minimised over
    // the common twist t (t* = c Σk_jδ_j/(1 + cΣk_j)), is 2U = Σk_jδ_j² − c(Σk_jδ_j)²/(1 + cΣk_j)
    // and must equal k (gᵀq)² + K_τ (hᵀq)² with K_τ = k_p b²/12 (1 − 1/n²) for every q (the
    // cross term vanishes because Σ ζ_j = 0): the single spring's translational stiffness k
    // and the closed-form tilt stiffness, on random states. Sums of n ≤ 50 products and one
    // division: roundoff, 1e-12. n = 1 is the single spring itself (no split, c = 0).
    let (_, sys) = paper_system();
    let m = &sys.meshes[0];
    let h = tilt_vector(m);
    let k = m.mesh_stiffness;
    let b = m.face_width;
    assert!(m.hub_compliance * k > 0.5, "the paper's bores twist");
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for n in [1usize, 2, 5, 10, 50] {
        let prep = setup::prepare(&sys, &sliced(n)).unwrap();
        assert_eq!(prep.meshes.len(), n);
        let c = if n > 1 { m.hub_compliance } else { 0.0 };
        assert_eq!(prep.meshes[0].twist, c);
        let kp = super::slices::pair_stiffness(k, c);
        let kt: f64 = prep.meshes.iter().map(|p| p.k_mean).sum();
        assert!(
            (kt / kp - 1.0).abs() < 1e-12,
            "n {n}: Σk_j {kt} vs k_p {kp}"
        );
        assert!(
            (1.0 / (1.0 / kt + c) / k - 1.0).abs() < 1e-12,
            "n {n}: series vs k {k}"
        );
        let ktau: f64 = prep.meshes.iter().map(|p| p.k_mean * p.zeta * p.zeta).sum();
        let closed = tilt_stiffness(kp, b, n);
        if n > 1 {
            assert!(
                (ktau / closed - 1.0).abs() < 1e-12,
                "n {n}: {ktau} vs {closed}"
            );
        }
        for _ in 0..5 {
            let q: Vec<f64> = (0..sys.n_dof).map(|_| rnd() * 1e-5).collect();
            let sum: f64 = prep
                .meshes
                .iter()
                .map(|p| p.k_mean * apply(&p.g, &q).powi(2))
                .sum();
            let kd: f64 = prep.meshes.iter().map(|p| p.k_mean * apply(&p.g, &q)).sum();
            let sliced = sum - c * kd * kd / (1.0 + c * kt);
            let (dg, dh) = (apply(&m.g, &q), apply(&h, &q));
            let want = k * dg * dg + closed * dh * dh;
            assert!(
                (sliced / want - 1.0).abs() < 1e-12,
                "n {n}: {sliced} vs {want}"
            );
        }
    }
    // The limit n → ∞ is k b²/12: at 50 slices the discrete value is 0.04 % below it.
    assert!((tilt_stiffness(k, b, 50) / (k * b * b / 12.0) - 0.9996).abs() < 1e-12);
}

#[test]
fn one_slice_reproduces_the_single_spring_run_to_roundoff() {
    // The paper 3D run-up (the benchmarks' reduced case, shortened to 0.05 s) with `slices: 1`
    // and with no slice option: the same arithmetic (a zero gap and crowning add exact zeros),
    // so every probe agrees to roundoff; 1e-12 of the largest value.
    let (_, sys) = paper_system();
    let k = paper_table();
    let sweep = SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 15000.0 * RPM,
        duration: 0.05,
    };
    let base = bench::paper_params(&sys, &k, Reduction::Cutoff(20_000.0));
    let mut one = base.clone();
    one.meshes[0].slices = Some(FaceSlices::new(1));
    let a = simulate(&sys, &sweep, &base, &Control::none()).unwrap();
    let b = simulate(&sys, &sweep, &one, &Control::none()).unwrap();
    assert_eq!(a.probes.len(), b.probes.len());
    for (pa, pb) in a.probes.iter().zip(&b.probes) {
        let scale = pa.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (x, y) in pa.values.iter().zip(&pb.values) {
            assert!((x - y).abs() <= 1e-12 * scale, "{}: {x} vs {y}", pa.name);
        }
    }
    assert_eq!(a.meshes[0].max_force, b.meshes[0].max_force);
    assert_eq!(a.meshes[0].static_force, b.meshes[0].static_force);
}

fn paper_table() -> crate::table::PhaseTable {
    let pair = paper_pair(50e-6).unwrap();
    let opts = crate::stiffness::SteOptions {
        torque: 100.0,
        ..Default::default()
    };
    crate::stiffness::ste(&pair, &opts)
        .unwrap()
        .to_table()
        .unwrap()
        .k
}

#[test]
fn twelve_slices_rattle_without_creating_energy() {
    // The undamped rattle of tests_energy (torque stepped 100 → 10 N·m at 3000 rpm, 50 µm
    // backlash, no damping) with the mesh cut into 12 slices (m = 12 > 8: the enumeration is out
    // of reach, the convex fallback is armed) and a 20 µm misalignment, so the slices separate
    // at different times. Discrete-gradient contact changes conserve the discrete energy: the
    // audit must close to the bound 1e-3 of the swing, with nothing dissipated.
    let (_, sys) = paper_system();
    let k = paper_table();
    let mut law = MeshLaw::table(k);
    law.damping = Some(MeshDamping::Constant(0.0));
    law.slices = Some(FaceSlices {
        count: 12,
        crowning: 0.0,
        misalignment: 20e-6,
    });
    let probes: Vec<Probe> = (0..12)
        .map(|j| Probe::mesh("pinion/wheel", MeshQuantity::SliceLoad(j)))
        .collect();
    for red in [Reduction::Full, Reduction::Cutoff(20_000.0)] {
        let p = DynamicsParams {
            meshes: vec![law.clone()],
            torque: Some(TorqueProfile::Ramp {
                from: 100.0,
                to: 10.0,
                duration: 0.0,
            }),
            reduction: red,
            every: 16,
            envelopes: false,
            probes: probes.clone(),
            ..DynamicsParams::default()
        };
        let sweep = SpeedProfile::Constant {
            speed: 3000.0 * RPM,
            duration: 0.03,
        };
        let r = simulate(&sys, &sweep, &p, &Control::none()).unwrap();
        let e = &r.run.energy;
        eprintln!("{red:?}: loss {:.3}, {e:?}", r.meshes[0].contact_loss_share);
        assert!(r.meshes[0].contact_loss_share > 0.05);
        assert!(e.energy_error < 1e-3, "{red:?}: {e:?}");
        assert!(e.dissipated.abs() < 1e-9 * e.swing, "{red:?}: {e:?}");
        // The slices separate one after the other: at some sample one end is loaded and the
        // other free.
        let first = &r.probes[0].values;
        let last = &r.probes[11].values;
        assert!(first
            .iter()
            .zip(last)
            .any(|(a, b)| (*a == 0.0) != (*b == 0.0)));
    }
}

/// Meshes and steps of a synthetic m-spring branch problem: C = LLᵀ + I·c0 (SPD), random d0,
/// stiffness, backlash and damping.
fn synthetic(m: usize, seed: u64) -> (Vec<MeshRt>, Vec<MeshStep>, Vec<f64>) {
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let l: Vec<f64> = (0..m * m).map(|_| rnd() - 0.5).collect();
    let mut cap = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            let v: f64 = (0..m).map(|k| l[i * m + k] * l[j * m + k]).sum();
            cap[i * m + j] = 1e-9 * (v + if i == j { 0.2 } else { 0.0 });
        }
    }
    let meshes: Vec<MeshRt> = (0..m)
        .map(|i| MeshRt {
            name: format!("s{i}"),
            k: laws::KLaw::Const(1e8),
            b: 5e-6 * rnd(),
            c: 100.0 * rnd(),
            kappa: 0.0,
            cycles_per_rad: 1.0,
            torque_ratio: 1.0,
            g: vec![],
            w: vec![],
            dte: vec![],
            limit: 1.0,
            e: laws::ELaw::None,
            gap: 0.0,
            zeta: 0.0,
            twist: 0.0,
            minv_g: vec![],
        })
        .collect();
    let steps: Vec<MeshStep> = (0..m)
        .map(|_| MeshStep {
            k: 1e8 * (0.5 + rnd()),
            d0: 4e-5 * (rnd() - 0.3),
            dt: 1e-5 * (rnd() - 0.5),
            vt: 1e-3 * (rnd() - 0.5),
            ..MeshStep::default()
        })
        .collect();
    (meshes, steps, cap)
}

#[test]
fn the_convex_fallback_finds_the_root_that_enumeration_finds() {
    // The damped semismooth Newton of `convex` from a poor start (δ = 0, every spring free)
    // against the enumeration of all 3^m branch sets (m = 7: 2187 linear solves), whose
    // consistent set is the unique root (strictly convex potential, §E.1). Both solve the same
    // linear system on the same branch set, so they agree to roundoff: 1e-12 of the largest |δ|.
    let a1 = 2.0 / 1e-5;
    for seed in 1..20u64 {
        let m = 7;
        let (meshes, steps, cap) = synthetic(m, seed);
        let cinv = convex::inverse(m, &cap).unwrap();
        let mut state = vec![0i8; m];
        let mut delta = vec![0.0; m];
        let (mut a, mut rhs, mut dx, mut tr, mut gr) = (
            vec![0.0; m * m],
            vec![0.0; m],
            vec![0.0; m],
            vec![0.0; m],
            vec![0.0; m],
        );
        let ok = convex::solve(
            &meshes,
            &steps,
            &cap,
            &cinv,
            a1,
            &mut state,
            &mut delta,
            convex::Work {
                a: &mut a,
                rhs: &mut rhs,
                dx: &mut dx,
                trial: &mut tr,
                grad: &mut gr,
            },
        );
        assert!(ok, "seed {seed}");
        // Enumeration.
        let mut found = None;
        for code in 0..3usize.pow(m as u32) {
            let mut c = code;
            let trial: Vec<i8> = (0..m)
                .map(|_| {
                    let t = (c % 3) as i8 - 1;
                    c /= 3;
                    t
                })
                .collect();
            let mut aa = vec![0.0; m * m];
            let mut r = vec![0.0; m];
            for i in 0..m {
                r[i] = steps[i].d0;
                for j in 0..m {
                    let (al, be) = laws::alpha_beta(&meshes[j], &steps[j], trial[j], a1);
                    r[i] -= cap[i * m + j] * be;
                    aa[i * m + j] = cap[i * m + j] * al + f64::from(i == j);
                }
            }
            let mut d = vec![0.0; m];
            if crossing::gauss(m, &mut aa, &mut r, &mut d)
                && (0..m).all(|i| classify(d[i] - steps[i].e, meshes[i].b) == trial[i])
            {
                found = Some((trial, d));
                break;
            }
        }
        let (st, d) = found.expect("enumeration finds the unique root");
        assert_eq!(st, state, "seed {seed}");
        let scale = d.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        for i in 0..m {
            assert!((d[i] - delta[i]).abs() <= 1e-12 * scale, "seed {seed}");
        }
    }
}

#[test]
fn sliced_statics_carry_the_torque_and_balance_the_moment_with_the_tilt() {
    // The paper gearbox at 100 N·m with 10 slices, no gaps: (1) the slice loads sum to the
    // normal force T/(r_b1 cos β_b) (torque balance; 1e-6 covers the brake's penalty
    // compliance, as tutorial 8); (2) the hub twist is in series (THEORY.md §D.6): the pair
    // compression of the face centre s̄ = δ − c_hub·F − b (b the backlash half-width, the
    // drive flanks' dead zone) from the deflection equals the one the
    // loads give on the slices in contact A, F = k_j(|A| s̄ + τ Σ_A ζ_j); (3) the mesh moment
    // equals k_j(s̄ Σ_A ζ_j + τ Σ_A ζ_j²), the closed form of the loaded slices (K_τ of §D.6
    // when all are loaded), and the unloaded slices have s̄ + ζ_j τ ≤ 0. The slices are linear:
    // roundoff (1e-9; s̄ is a difference of two 10 µm terms, 1e-7).
    let (b, sys) = paper_system();
    let f = face_statics(&sys, &sliced(10), 1.0).unwrap();
    let f = &f[0];
    let pair = &b.connections[0].pair;
    let fnorm = 100.0 / (pair.pinion.base_radius * pair.base_helix_angle.cos());
    let total: f64 = f.loads.iter().sum();
    assert!((total / fnorm - 1.0).abs() < 1e-6, "{total} vs {fnorm}");
    let m = &sys.meshes[0];
    let kj = super::slices::pair_stiffness(m.mesh_stiffness, m.hub_compliance) / 10.0;
    let zeta: Vec<f64> = f.positions.iter().map(|z| z - 0.5 * m.face_width).collect();
    let loaded: Vec<usize> = (0..10).filter(|&j| f.loads[j] > 0.0).collect();
    assert_eq!(loaded.len(), f.in_contact);
    assert!(f.in_contact >= 5, "{}", f.in_contact);
    let s1: f64 = loaded.iter().map(|&j| zeta[j]).sum();
    let s2: f64 = loaded.iter().map(|&j| zeta[j] * zeta[j]).sum();
    let sbar = f.deflection - m.hub_compliance * total - m.backlash;
    let from_loads = (total / kj - f.tilt * s1) / loaded.len() as f64;
    assert!(
        (sbar / from_loads - 1.0).abs() < 1e-7,
        "s̄ {sbar} vs {from_loads}"
    );
    let moment = kj * (from_loads * s1 + f.tilt * s2);
    assert!(
        (f.moment / moment - 1.0).abs() < 1e-9,
        "{} vs {moment}",
        f.moment
    );
    for j in (0..10).filter(|j| !loaded.contains(j)) {
        assert!(from_loads + zeta[j] * f.tilt <= 1e-12, "slice {j}");
    }
}

/// The LTCA's face load of the paper pair at 100 N·m with misalignment `mis` (m), averaged over
/// the mesh period and gathered into `n` slices, as shares of the total.
fn ltca_shares(r: &crate::stiffness::SteResult, n: usize) -> Vec<f64> {
    assert_eq!(r.slices % n, 0);
    let per = r.slices / n;
    let mut out = vec![0.0; n];
    for i in 0..r.phase.len() {
        for (q, v) in r.face_load(i).iter().enumerate() {
            out[q / per] += v;
        }
    }
    let t: f64 = out.iter().sum();
    out.iter().map(|v| v / t).collect()
}

#[test]
fn sliced_statics_and_the_flexible_shaft_ltca_agree_on_the_face_load() {
    // The paper gearbox at 100 N·m, 10 slices, against the LTCA (50 slices, 64 positions)
    // averaged over the mesh period and gathered into the same 10 slices, as load shares. The
    // slices carry the tooth pairs' stiffness with the bodies' hub twist in series (THEORY.md
    // §D.6), as the LTCA does (§A.10).
    //
    // (1) The LTCA fed by the sliced statics' own tilt (f = −b·τ): the same gear bodies and
    //     the same relative tilt, so what is left is the LTCA's phase-dependent slice stiffness
    //     against the uniform k_p/n of the dynamic slices (helical contact lines crossing the
    //     face). Measured worst difference 0.0051; tolerance 0.01 (a tenth of a slice's share).
    // (2) The LTCA fed by the shafts' deflection of the single-spring statics
    //     (`Gearbox::ste` with ShaftModel::Flexible, measured 17.9 µm): that statics has no
    //     mesh tilt stiffness, so the shafts take more tilt than with the sliced mesh (measured
    //     b·τ = 10.5 µm) and its face load is more skewed (worst share difference 0.061). That
    //     difference must be the one the larger misalignment itself makes in the LTCA (the two
    //     LTCA runs against each other) within the allowance of (1), 0.01.
    let (b, sys) = paper_system();
    let n = 10;
    let f = &face_statics(&sys, &sliced(n), 1.0).unwrap()[0];
    let st: f64 = f.loads.iter().sum();
    let sliced_share: Vec<f64> = f.loads.iter().map(|v| v / st).collect();
    let opts = crate::stiffness::SteOptions {
        torque: 100.0,
        slices: Some(50),
        ..Default::default()
    };
    let (flex, mis) = b.ste(0, crate::model::ShaftModel::Flexible, &opts).unwrap();
    let width = sys.meshes[0].face_width;
    let own = crate::stiffness::ste(
        &b.connections[0].pair,
        &crate::stiffness::SteOptions {
            misalignment: -f.tilt * width,
            ..opts.clone()
        },
    )
    .unwrap();
    let (a, c) = (ltca_shares(&flex, n), ltca_shares(&own, n));
    let worst = |x: &[f64]| {
        x.iter()
            .zip(&sliced_share)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
    };
    for j in 0..n {
        eprintln!(
            "slice {j}: sliced statics {:.4}, LTCA flexible {:.4}, LTCA at the sliced tilt {:.4}",
            sliced_share[j], a[j], c[j]
        );
    }
    eprintln!(
        "misalignment {:.3} µm, sliced −τ·b {:.3} µm; worst share difference {:.4} (flexible), {:.4} (own tilt)",
        mis / 1e-6,
        -f.tilt * width / 1e-6,
        worst(&a),
        worst(&c)
    );
    assert!(worst(&c) < 0.01, "{}", worst(&c));
    let between = a
        .iter()
        .zip(&c)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(
        (worst(&a) - between).abs() < 0.01,
        "{} vs {between}",
        worst(&a)
    );
    // The mesh's tilt stiffness reduces the tilt the single-spring statics gives, and both put
    // the load on the same end.
    assert!((f.tilt * width).abs() < mis.abs());
    assert_eq!(a[n - 1] > a[0], sliced_share[n - 1] > sliced_share[0]);
}

#[test]
fn slice_counts_outside_1_to_50_and_bad_gaps_are_refused() {
    let (_, sys) = paper_system();
    for n in [0usize, 51] {
        let e = setup::prepare(&sys, &sliced(n)).unwrap_err().to_string();
        assert!(e.contains("slices") && e.contains("1–50"), "{e}");
    }
    let mut p = sliced(4);
    p.meshes[0].slices.as_mut().unwrap().crowning = -1e-6;
    let e = setup::prepare(&sys, &p).unwrap_err().to_string();
    assert!(e.contains("crowning") && e.contains("≥ 0 m"), "{e}");
    // A slice probe beyond the mesh's slices names the range.
    let mut p = sliced(4);
    p.probes = vec![Probe::mesh("pinion/wheel", MeshQuantity::SliceLoad(4))];
    let sweep = SpeedProfile::Constant {
        speed: 3000.0 * RPM,
        duration: 1e-3,
    };
    let e = simulate(&sys, &sweep, &p, &Control::none())
        .unwrap_err()
        .to_string();
    assert!(e.contains("4 slice(s)") && e.contains("0–3"), "{e}");
}

#[test]
fn expand_puts_the_slices_symmetrically_about_the_face_centre() {
    // ζ_j = (j + ½)b/n − b/2: symmetric, summing to zero (the condition for the translational
    // stiffness to stay k); exact in binary for n = 4 (b/8 multiples of a representable b).
    let (_, sys) = paper_system();
    let prep = setup::prepare(&sys, &sliced(4)).unwrap();
    let whole = setup::prepare(&sys, &DynamicsParams::default()).unwrap();
    let b = sys.meshes[0].face_width;
    let z: Vec<f64> = prep.meshes.iter().map(|p| p.zeta).collect();
    for j in 0..4 {
        assert!((z[j] + z[3 - j]).abs() < 1e-15 * b);
    }
    let again = expand(
        &sys.meshes[0],
        0,
        whole.meshes[0].clone(),
        &FaceSlices::new(4),
        100.0,
        None,
    )
    .unwrap();
    assert_eq!(again.len(), 4);
    assert_eq!(again[2].g, prep.meshes[2].g);
}

#[test]
fn a_damped_steady_run_of_twisting_slices_settles_on_the_face_statics() {
    // The paper gearbox at 100 N·m (20 mm bores: the hub twist is 67 % of the mesh compliance),
    // 10 slices at the mean stiffness, mesh damping ratio 0.2, 300 rpm for 0.3 s. The run's
    // branch solve with the twist in series (`TwistSolve`, THEORY.md §D.6) and the static
    // active-set solve (`face_statics`, `twisted_statics`) are separate codes; with a constant
    // load and stiffness the run must settle on the static face load. It starts from the
    // static parts with every slice in contact while two are unloaded in the statics; the mesh
    // modes' transient decays with ζ = 0.2, but slow, lightly damped modes of the shafts
    // (period ≈ 0.15 s) keep swinging the total by ±0.5 % and the tilt a little. The contact
    // set does not change, so the statics are linear in the load and the load *shares* do not
    // depend on the total: the shares of the last sample must equal the static shares. Worst
    // share difference measured 7.3e-4 at 0.1 s and 9.5e-5 at 0.3 s (falling); tolerance
    // 5e-4, against the 0.06 that the slices without the twist in series (k/n) would move them.
    let (_, sys) = paper_system();
    let n = 10;
    let stat = &face_statics(&sys, &sliced(n), 1.0).unwrap()[0];
    let total: f64 = stat.loads.iter().sum();
    let mut p = sliced(n);
    p.meshes[0].damping = Some(MeshDamping::Ratio(0.2));
    p.probes = (0..n)
        .map(|j| Probe::mesh("pinion/wheel", MeshQuantity::SliceLoad(j)))
        .collect();
    let sweep = SpeedProfile::Constant {
        speed: 300.0 * RPM,
        duration: 0.3,
    };
    let r = simulate(&sys, &sweep, &p, &Control::none()).unwrap();
    let loads: Vec<f64> = (0..n)
        .map(|j| {
            *r.probe(&format!("slice load {j} `pinion/wheel`"))
                .unwrap()
                .y
                .last()
                .unwrap()
        })
        .collect();
    let run_total: f64 = loads.iter().sum();
    let worst = (0..n).fold(0.0f64, |w, j| {
        w.max((loads[j] / run_total - stat.loads[j] / total).abs())
    });
    eprintln!(
        "worst share difference {worst:.2e}; total {run_total:.2} N in the run, {total:.2} N static; energy error {:.2e}",
        r.run.energy.energy_error
    );
    assert!(worst < 5e-4, "{worst}");
    for j in (0..n).filter(|&j| stat.loads[j] == 0.0) {
        assert_eq!(loads[j], 0.0, "slice {j} stays open");
    }
}

#[test]
fn the_twisted_branch_solve_equals_the_nested_root_search_on_synthetic_steps() {
    // `synthetic`'s 10 springs as the slices of one mesh with a hub twist c = 1e-9 m/N in
    // series (c·Σk ≈ 1; the paper's 20 mm bores give 2 for the pair springs), each spring
    // starting the step on a random branch, so every step has contact changes (§E.4's discrete
    // gradient) — far more than a run has. `TwistedBranch` solves δ and t together;
    // `TwistSolve` searches t around the twist-free solve (`solve_many`). (1) The new root
    // solves the step's equations — δ + C f̃(δ, t) = d0 and t = c·Σ f_el — to roundoff, 1e-12 of
    // the largest |δ|, at every seed. (2) It equals the nested search's root to the search's
    // tolerance (1e-12 of the twist equation, times the step system's condition ≤ 10): 1e-10 of
    // the largest |δ| and |f|. With contact changes the twist's end-point law t = c·F_el is not
    // the gradient of the discrete potential, so such a step can have a second root: where the
    // nested search takes its branches at the final t and the joint solve at its trapezoidal
    // root, one slice at a dead-zone edge may land on the other side (measured: 1 of 59 steps,
    // seed 8, one slice drive against free, twist 0.18 % apart). At most 2 of 59 may differ.
    use crate::solve::contact::Prev;
    let a1 = 2.0 / 1e-5;
    let m = 10;
    let c = 1e-9;
    let (mut crossed, mut differ) = (0, 0);
    for seed in 1..60u64 {
        let (mut meshes, mut steps, cap) = synthetic(m, seed);
        meshes[0].twist = c;
        let mut s = seed.wrapping_mul(977);
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for (mm, st) in meshes.iter().zip(steps.iter_mut()) {
            let side = (3.0 * rnd()).floor() as i8 - 1;
            let r = match side {
                0 => mm.b * (2.0 * rnd() - 1.0),
                sd => f64::from(sd) * (mm.b + 2e-6 * rnd()),
            };
            let f = if side == 0 {
                0.0
            } else {
                st.k * (r - f64::from(side) * mm.b)
            };
            st.prev = Prev { r, f, s: side };
            st.state = side;
            st.twist = 1e-6 * rnd();
        }
        let groups = vec![(0usize, m)];
        let mut a = steps.clone();
        let mut tb = slices::TwistedBranch::new(&meshes, &groups).unwrap();
        assert!(tb.solve(&meshes, &mut a, &cap, a1), "seed {seed}");
        let mut b = steps.clone();
        let mut sc = laws::MultiScratch::new(m, &cap);
        let mut ts = slices::TwistSolve::new(&meshes, &groups).unwrap();
        assert!(
            ts.solve(&mut b, |st| laws::solve_many(
                &meshes, st, &cap, a1, &mut sc
            )),
            "seed {seed}"
        );
        let dmax = b.iter().fold(0.0f64, |x, s| x.max(s.delta.abs()));
        let fmax = b.iter().fold(0.0f64, |x, s| x.max(s.total.abs()));
        // (1) The step's equations at the new root (the crossing law of each slice with its
        // offset e_j + t).
        let f: Vec<f64> = (0..m)
            .map(|j| {
                let e = steps[j].e + a[j].twist;
                crossing::law_at(&meshes[j], &steps[j], a[j].state, a[j].delta, e, a1).0
            })
            .collect();
        for i in 0..m {
            let cf: f64 = (0..m).map(|j| cap[i * m + j] * f[j]).sum();
            let r = a[i].delta + cf - steps[i].d0;
            assert!(r.abs() <= 1e-12 * dmax, "seed {seed}: {r}");
            assert_eq!(a[i].twist, a[0].twist, "one twist per mesh");
        }
        let fel: f64 = a.iter().map(|s| s.elastic).sum();
        assert!((a[0].twist - c * fel).abs() <= 1e-12 * dmax, "seed {seed}");
        // (2) Against the nested search.
        let same = a.iter().zip(&b).all(|(x, y)| {
            x.state == y.state
                && (x.delta - y.delta).abs() <= 1e-10 * dmax
                && (x.twist - y.twist).abs() <= 1e-10 * dmax
                && (x.total - y.total).abs() <= 1e-10 * fmax
                && (x.corr - y.corr).abs() <= 1e-10 * fmax
        });
        differ += usize::from(!same);
        crossed += usize::from(steps.iter().zip(&a).any(|(s0, s1)| s1.state != s0.prev.s));
    }
    eprintln!("{crossed} of 59 steps change contact; {differ} differ from the nested search");
    assert!(crossed > 50, "{crossed}");
    assert!(differ <= 2, "{differ}");
}

#[test]
fn ten_twisting_slices_run_as_the_nested_root_search_did_and_never_need_it() {
    // The twelve-slice rattle's set-up (torque stepped 100 → 10 N·m at 3000 rpm, no damping)
    // with 10 slices, a 20 µm misalignment and the hub twist in series, and the paper run-up's
    // first 0.05 s with 10 slices: run once with the twist solved as an unknown of the branch
    // solve (`TwistedBranch`) and once with the nested root search of before (`TwistSolve`).
    // Same equations, so every slice load agrees to the search's tolerance (1e-12 of the twist
    // equation): 1e-10 of the largest load. No step of the new run may take the nested search.
    let (_, sys) = paper_system();
    let k = paper_table();
    let n = 10;
    let probes: Vec<Probe> = (0..n)
        .map(|j| Probe::mesh("pinion/wheel", MeshQuantity::SliceLoad(j)))
        .collect();
    let mut law = MeshLaw::table(k.clone());
    law.damping = Some(MeshDamping::Constant(0.0));
    law.slices = Some(FaceSlices {
        count: n,
        crowning: 0.0,
        misalignment: 20e-6,
    });
    let rattle = DynamicsParams {
        meshes: vec![law],
        torque: Some(TorqueProfile::Ramp {
            from: 100.0,
            to: 10.0,
            duration: 0.0,
        }),
        reduction: Reduction::Cutoff(20_000.0),
        envelopes: false,
        probes: probes.clone(),
        ..DynamicsParams::default()
    };
    let mut runup = bench::paper_params(&sys, &k, Reduction::Cutoff(20_000.0));
    runup.meshes[0].slices = Some(FaceSlices::new(n));
    runup.probes = probes;
    let cases = [
        (
            "rattle",
            rattle,
            SpeedProfile::Constant {
                speed: 3000.0 * RPM,
                duration: 0.02,
            },
        ),
        (
            "run-up",
            runup,
            SpeedProfile::Runup {
                from: 1000.0 * RPM,
                to: 15000.0 * RPM,
                duration: 0.05,
            },
        ),
    ];
    for (name, p, sweep) in cases {
        slices::TWIST_STEPS.with(|c| c.set([0; 2]));
        let new = simulate(&sys, &sweep, &p, &Control::none()).unwrap();
        let counts = slices::TWIST_STEPS.with(|c| c.get());
        slices::NESTED_TWIST.with(|c| c.set(true));
        let old = simulate(&sys, &sweep, &p, &Control::none());
        slices::NESTED_TWIST.with(|c| c.set(false));
        let old = old.unwrap();
        let scale = old
            .probes
            .iter()
            .flat_map(|p| &p.values)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for (pa, pb) in new.probes.iter().zip(&old.probes) {
            for (x, y) in pa.values.iter().zip(&pb.values) {
                worst = worst.max((x - y).abs() / scale);
            }
        }
        eprintln!(
            "{name}: {} steps, {} by TwistedBranch, {} nested; worst load difference {worst:.2e} of the largest; energy error {:.2e} (new) vs {:.2e} (nested); loss share {:.3}",
            new.run.steps,
            counts[1],
            counts[0],
            new.run.energy.energy_error,
            old.run.energy.energy_error,
            new.meshes[0].contact_loss_share
        );
        assert!(worst <= 1e-9, "{name}: {worst}");
        assert_eq!(counts[0], 0, "{name}: no step takes the nested search");
        assert!(counts[1] > 0, "{name}: some steps change contact");
    }
}
