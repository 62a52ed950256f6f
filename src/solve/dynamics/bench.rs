//! The 3D run-up benchmarks on the crate's paper gearbox (`crate::examples`): its 28/53 pair
//! on two 120-mm shafts, input torque 100 N·m, brake at the output's end, the mesh stiffness
//! k(φ) of the loaded tooth contact analysis at 100 N·m with mesh damping ζ = 0.05, over the
//! paper's run-up 1000 → 15000 rpm in 10 s.

use super::{simulate, DynamicsParams, MeshDamping, MeshLaw, Probe, Reduction, SectionComponent};
use crate::examples::{paper_gearbox, paper_pair, paper_sweep, PaperOptions};
use crate::fe::System;
use crate::sweep::SpeedProfile;
use crate::table::PhaseTable;
use crate::units::{MM, RPM};
use std::sync::OnceLock;

/// The paper gearbox assembled with shaft elements of at most `element_length` (m), and the
/// LTCA stiffness table of its pair at 100 N·m.
fn paper_system(element_length: f64) -> Result<(System, PhaseTable), String> {
    let pair = paper_pair(0.0).map_err(|e| e.to_string())?;
    let o = PaperOptions {
        element_length,
        ..Default::default()
    };
    let sys = paper_gearbox(&pair, &o)
        .and_then(|b| b.assemble())
        .map_err(|e| e.to_string())?;
    let opts = crate::stiffness::SteOptions {
        torque: o.torque,
        ..Default::default()
    };
    let k = crate::stiffness::ste(&pair, &opts)
        .map_err(|e| e.to_string())?
        .to_table()
        .map_err(|e| e.to_string())?
        .k;
    Ok((sys, k))
}

/// The paper gearbox at 10 mm elements (computed once per process).
pub(super) fn paper_system_10mm() -> &'static Result<(System, PhaseTable), String> {
    static SYS: OnceLock<Result<(System, PhaseTable), String>> = OnceLock::new();
    SYS.get_or_init(|| paper_system(10.0 * MM))
}

/// Run parameters: the LTCA table, mesh damping ζ = 0.05, the mesh probes plus the input
/// shaft's torque between input and pinion (5 probes), 32 steps per mesh period.
pub(crate) fn paper_params(sys: &System, k: &PhaseTable, reduction: Reduction) -> DynamicsParams {
    let mut law = MeshLaw::table(k.clone());
    law.damping = Some(MeshDamping::Ratio(0.05));
    let mut probes = super::probes::default_probes(sys);
    probes.push(Probe::Section {
        shaft: "input".into(),
        position: 20.0 * MM,
        component: SectionComponent::Torque,
    });
    DynamicsParams {
        meshes: vec![law],
        probes,
        reduction,
        steps_per_mesh: Some(32.0),
        ..DynamicsParams::default()
    }
}

/// The full model's mesh force of the paper case (computed once per process, for comparisons).
fn full_reference() -> &'static Result<Vec<f64>, String> {
    static REF: OnceLock<Result<Vec<f64>, String>> = OnceLock::new();
    REF.get_or_init(|| {
        let (sys, k) = paper_system_10mm().as_ref().map_err(Clone::clone)?;
        simulate(
            sys,
            &paper_sweep(),
            &paper_params(sys, k, Reduction::Full),
            &crate::control::Control::none(),
        )
        .map(|r| r.probes[0].values.clone())
        .map_err(|e| e.to_string())
    })
}

fn note(sys: &System, r: &super::DynamicsResults) -> String {
    let t = &r.timings;
    format!(
        "{} DOFs → {} coords, {} steps, {:.2} µs/step; setup {:.3} s, reduction {:.3} s, factorisation {:.4} s, stepping {:.2} s (probes ≈ {:.2} s); {:.0} MB recorded; dynamic factor {:.4}",
        sys.n_dof,
        r.reduction.kept,
        r.run.steps,
        1e6 * t.stepping / r.run.steps.max(1) as f64,
        t.setup,
        t.reduction,
        t.factorisation,
        t.stepping,
        t.probes,
        r.recorded_bytes() as f64 / 1e6,
        r.meshes[0].dynamic_factor
    )
}

/// Structural damping variants of the damped-step benchmark.
#[derive(Clone, Copy, PartialEq)]
enum Damping {
    /// The System's own C (the bearings' dampers only: none in these models).
    None,
    /// Modal ζ = 0.02 on the modes below 1/(10Δt) (the low-rank term of the full model).
    Modal,
    /// Rayleigh C = αM + βK0 (α = 10 1/s, β = 1e-7 s), banded: inside the factored matrix.
    Rayleigh,
}

/// Time per step (s) and the count of damped modes of a full-model run of `sys` over `sweep`
/// at the paper's step of 32 per mesh period at 15000 rpm.
fn damped_step(
    sys: &System,
    k: &PhaseTable,
    sweep: &SpeedProfile,
    top_rpm: f64,
    damping: Damping,
) -> Result<(f64, String), String> {
    let mut sys = sys.clone();
    let mut p = paper_params(&sys, k, Reduction::Full);
    p.meshes = vec![p.meshes[0].clone(); sys.meshes.len()];
    p.probes = super::probes::default_probes(&sys);
    p.steps_per_mesh = Some(32.0 * 15000.0 / top_rpm);
    match damping {
        Damping::None => {}
        Damping::Modal => p.damping = super::DampingModel::Modal { ratio: 0.02 },
        Damping::Rayleigh => {
            sys.damping = super::setup::combine(
                sys.n_dof,
                &[
                    (&sys.damping, 1.0),
                    (&sys.mass, 10.0),
                    (&sys.stiffness, 1e-7),
                ],
            )
        }
    }
    let r =
        simulate(&sys, sweep, &p, &crate::control::Control::none()).map_err(|e| e.to_string())?;
    Ok((
        r.timings.stepping / r.run.steps.max(1) as f64,
        r.reduction.description,
    ))
}

/// A benchmark model: the assembled System and its mesh stiffness table, or why not.
type Model = Result<(System, PhaseTable), String>;

/// Interleaved pairs per figure of the damped-step and probe-cost cases (their median is quoted).
const PAIRS: usize = 5;

/// The damped-step benchmark note: per model, the medians of 5 interleaved per-step ratios
/// modal/undamped and Rayleigh/undamped (issue 19: ≤ 1.3×), with the load before and after.
fn damped_note() -> String {
    let load0 = crate::fe::examples::load_average();
    let mut out = Vec::new();
    let two_stage = |el: f64| -> Model {
        let (_, k) = paper_system(el)?;
        let sys = crate::fe::assemble(&crate::fe::examples::fixture_two_stage(el))
            .map_err(|e| e.to_string())?;
        Ok((sys, k))
    };
    let models: [(&str, Model); 3] = [
        ("paper 10 mm", paper_system(10.0 * MM)),
        ("paper 1.25 mm", paper_system(1.25 * MM)),
        ("two-stage 10 mm (2 meshes)", two_stage(10.0 * MM)),
    ];
    let sweep = SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 1070.0 * RPM,
        duration: 0.05,
    };
    for (name, model) in models {
        let (sys, k) = match model {
            Ok(m) => m,
            Err(e) => return format!("error: {e}"),
        };
        let (mut modal, mut rayleigh) = (Vec::new(), Vec::new());
        let (mut last, mut what) = ((0.0, 0.0, 0.0), String::new());
        for _ in 0..PAIRS {
            let mut t = [0.0; 3];
            for (ti, d) in t
                .iter_mut()
                .zip([Damping::None, Damping::Modal, Damping::Rayleigh])
            {
                match damped_step(&sys, &k, &sweep, 1070.0, d) {
                    Ok((s, desc)) => {
                        *ti = s;
                        if d == Damping::Modal {
                            what = desc;
                        }
                    }
                    Err(e) => return format!("error: {e}"),
                }
            }
            modal.push(t[1] / t[0]);
            rayleigh.push(t[2] / t[0]);
            last = (t[0], t[1], t[2]);
        }
        modal.sort_by(f64::total_cmp);
        rayleigh.sort_by(f64::total_cmp);
        out.push(format!(
            "{name}: modal/undamped {:.2}× ({:.2}–{:.2}), Rayleigh/undamped {:.2}× ({:.2}–{:.2}); last {:.2} / {:.2} / {:.2} µs/step ({what})",
            modal[PAIRS / 2], modal[0], modal[PAIRS - 1], rayleigh[PAIRS / 2], rayleigh[0], rayleigh[PAIRS - 1],
            1e6 * last.0, 1e6 * last.1, 1e6 * last.2
        ));
    }
    format!(
        "{}; load {load0} → {}",
        out.join("; "),
        crate::fe::examples::load_average()
    )
}

/// The probe-cost benchmark note: stepping time of the reduced run-up with the bench's 5 probes
/// recorded at every step and with one sample per run, 5 interleaved pairs.
fn probes_note() -> String {
    let load0 = crate::fe::examples::load_average();
    let (sys, k) = match paper_system_10mm() {
        Ok(s) => s,
        Err(e) => return format!("error: {e}"),
    };
    let sweep = SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 3800.0 * RPM,
        duration: 2.0,
    };
    let mut with = paper_params(sys, k, Reduction::Cutoff(20_000.0));
    with.steps_per_mesh = Some(32.0 * 15000.0 / 3800.0);
    let mut without = with.clone();
    let run = |p: &DynamicsParams| -> Result<(f64, usize), String> {
        let r = simulate(sys, &sweep, p, &crate::control::Control::none())
            .map_err(|e| e.to_string())?;
        Ok((r.timings.stepping, r.run.steps))
    };
    let steps = match run(&with) {
        Ok(r) => r.1,
        Err(e) => return format!("error: {e}"),
    };
    without.every = steps;
    let mut shares = Vec::new();
    let mut last = (0.0, 0.0);
    for _ in 0..PAIRS {
        let (a, b) = match (run(&with), run(&without)) {
            (Ok(a), Ok(b)) => (a.0, b.0),
            (Err(e), _) | (_, Err(e)) => return format!("error: {e}"),
        };
        shares.push((a - b) / a);
        last = (a, b);
    }
    shares.sort_by(f64::total_cmp);
    format!(
        "{steps} steps; probes' share of the stepping {:.1} % (median; {:.1}–{:.1} %); last pair {:.3} s with, {:.3} s without ({:.3} / {:.3} µs/step); load {load0} → {}",
        100.0 * shares[PAIRS / 2], 100.0 * shares[0], 100.0 * shares[PAIRS - 1], last.0, last.1,
        1e6 * last.0 / steps as f64, 1e6 * last.1 / steps as f64,
        crate::fe::examples::load_average()
    )
}

/// Three interleaved pairs of runs of `a` and `b` on `sweep`: the per-step stepping-time ratios
/// b/a sorted (the middle one is the median), the last pair's per-step times (s) and the figure
/// `pick` reads from each run of that pair.
fn per_step_ratios(
    sys: &System,
    sweep: &SpeedProfile,
    a: &DynamicsParams,
    b: &DynamicsParams,
    pick: impl Fn(&super::results::DynamicsResults) -> f64,
) -> Result<([f64; 3], [f64; 4]), String> {
    let per_step = |p: &DynamicsParams| -> Result<(f64, f64), String> {
        let r =
            simulate(sys, sweep, p, &crate::control::Control::none()).map_err(|e| e.to_string())?;
        Ok((r.timings.stepping / r.run.steps.max(1) as f64, pick(&r)))
    };
    let mut ratios = [0.0; 3];
    let mut last = [0.0; 4];
    for r in &mut ratios {
        let (ta, fa) = per_step(a)?;
        let (tb, fb) = per_step(b)?;
        *r = tb / ta;
        last = [ta, tb, fa, fb];
    }
    ratios.sort_by(f64::total_cmp);
    Ok((ratios, last))
}

/// Benchmark cases: the paper's 3D run-up, full and reduced, and the growth with DOF count.
pub fn bench_cases() -> Vec<crate::bench::Case> {
    use crate::bench::Case;
    vec![
        Case {
            name: "dyn3d-probes-reduced",
            what: "the reduced paper run-up's first 2 s (1000→3800 rpm, the paper's step) with its 5 probes at every step against one sample per run: the probes' share of the stepping, the middle value of 5 interleaved pairs (issue 19: ≤ 10 %)",
            target: None,
            run: Box::new(probes_note),
        },
        Case {
            name: "dyn3d-damped-full",
            what: "full-model step with modal damping (ζ = 0.02 on the modes below 1/(10Δt), low-rank) and with Rayleigh damping (banded) against the undamped step: paper gearbox at 10 and 1.25 mm elements (156, 1164 DOFs) and the two-stage train (2 meshes), 0.05 s of run-up at the paper's step, the middle of 5 interleaved per-step ratios (issue 19: ≤ 1.3×)",
            target: None,
            run: Box::new(damped_note),
        },
        Case {
            name: "dyn3d-runup-paper-full",
            what: "3D run-up 1000→15000 rpm in 10 s, paper gearbox (crate::examples, 10 mm elements), LTCA k(φ), 32 steps/mesh, 5 probes",
            target: Some(10.0),
            run: Box::new(|| {
                let (sys, k) = match paper_system_10mm() {
                    Ok(s) => s,
                    Err(e) => return format!("error: {e}"),
                };
                match simulate(sys, &paper_sweep(), &paper_params(sys, k, Reduction::Full), &crate::control::Control::none()) {
                    Ok(r) => note(sys, &r),
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "dyn3d-runup-paper-reduced",
            what: "the same run-up, pseudo-modal reduction (modes below 20 kHz + static corrections)",
            target: Some(1.0),
            run: Box::new(|| {
                let (sys, k) = match paper_system_10mm() {
                    Ok(s) => s,
                    Err(e) => return format!("error: {e}"),
                };
                match simulate(sys, &paper_sweep(), &paper_params(sys, k, Reduction::Cutoff(20_000.0)), &crate::control::Control::none()) {
                    Ok(r) => {
                        let cmp = match full_reference() {
                            Ok(f) => {
                                let red = &r.probes[0].values;
                                let fmax = f.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                                let d = f.iter().zip(red).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                                format!("; max |ΔF| vs full {:.3} % of max |F|", 100.0 * d / fmax)
                            }
                            Err(e) => format!("; no full reference: {e}"),
                        };
                        format!("{}; {}{cmp}", note(sys, &r), r.reduction.description)
                    }
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "dyn3d-runup-paper-slices10",
            what: "the reduced run-up's first 1 s (1000→2400 rpm, same step) with the mesh cut into 10 slices (THEORY.md §D.6) against the single spring: the per-step time ratio, the middle value of 3 interleaved pairs",
            target: None,
            run: Box::new(|| {
                let (sys, k) = match paper_system_10mm() {
                    Ok(s) => s,
                    Err(e) => return format!("error: {e}"),
                };
                let sweep = SpeedProfile::Runup { from: 1000.0 * RPM, to: 2400.0 * RPM, duration: 1.0 };
                let single = paper_params(sys, k, Reduction::Cutoff(20_000.0));
                let mut sliced = single.clone();
                sliced.meshes[0].slices = Some(super::FaceSlices::new(10));
                let (ratios, last) = match per_step_ratios(sys, &sweep, &single, &sliced, |r| r.meshes[0].dynamic_factor) {
                    Ok(v) => v,
                    Err(e) => return format!("error: {e}"),
                };
                format!(
                    "10 slices / single spring per step: median {:.2}× (ratios {:.2}, {:.2}, {:.2}); last pair {:.2} vs {:.2} µs/step; dynamic factor {:.4} (single) vs {:.4} (10 slices)",
                    ratios[1], ratios[0], ratios[1], ratios[2], 1e6 * last[0], 1e6 * last[1], last[2], last[3]
                )
            }),
        },
        Case {
            name: "dyn3d-runup-paper-fdf",
            what: "the reduced run-up (modes below 20 kHz) with the force–deflection law (THEORY.md §A.9) of the pair's LTCA STE table at 25–400 N·m against the secant law at 100 N·m (the aligned pair's STE is proportional to the load: the same physics, a timing case): the per-step time ratio FDF/secant, the middle value of 3 interleaved pairs",
            target: None,
            run: Box::new(|| {
                let (sys, k) = match paper_system_10mm() {
                    Ok(s) => s,
                    Err(e) => return format!("error: {e}"),
                };
                let pair = match paper_pair(0.0) {
                    Ok(p) => p,
                    Err(e) => return format!("error: {e}"),
                };
                let table = match crate::stiffness::ste_table(&pair, &[25.0, 50.0, 75.0, 100.0, 150.0, 200.0, 300.0, 400.0], &crate::stiffness::SteOptions::default()) {
                    Ok(t) => t,
                    Err(e) => return format!("error: {e}"),
                };
                let law = match crate::stiffness::ForceDeflection::new(&table.ste, sys.meshes[0].base_radius1) {
                    Ok(l) => l,
                    Err(e) => return format!("error: {e}"),
                };
                let secant = paper_params(sys, k, Reduction::Cutoff(20_000.0));
                let mut fdf = secant.clone();
                fdf.meshes[0].stiffness = None;
                fdf.meshes[0].fdf = Some(law);
                let (ratios, last) = match per_step_ratios(sys, &paper_sweep(), &secant, &fdf, |r| r.meshes[0].max_force) {
                    Ok(v) => v,
                    Err(e) => return format!("error: {e}"),
                };
                format!(
                    "FDF / secant per step: median {:.2}× (ratios {:.2}, {:.2}, {:.2}); last pair {:.2} vs {:.2} µs/step; peak mesh force {:.0} N (secant) vs {:.0} N (FDF)",
                    ratios[1], ratios[0], ratios[1], ratios[2], 1e6 * last[0], 1e6 * last[1], last[2], last[3]
                )
            }),
        },
        Case {
            name: "dyn3d-runup-paper-slices10-friction",
            what: "the reduced run-up's first 1 s (1000→2400 rpm, same step) with 10 slices and tooth friction μ = 0.05 (THEORY.md §A.11) against the single spring without friction: the per-step time ratio, the middle value of 3 interleaved pairs (the issue's bound 3×)",
            target: None,
            run: Box::new(|| {
                let (sys, k) = match paper_system_10mm() {
                    Ok(s) => s,
                    Err(e) => return format!("error: {e}"),
                };
                let pair = match paper_pair(0.0) {
                    Ok(p) => p,
                    Err(e) => return format!("error: {e}"),
                };
                let sweep = SpeedProfile::Runup { from: 1000.0 * RPM, to: 2400.0 * RPM, duration: 1.0 };
                let single = paper_params(sys, k, Reduction::Cutoff(20_000.0));
                let mut sliced = single.clone();
                sliced.meshes[0].slices = Some(super::FaceSlices::new(10));
                sliced.meshes[0].friction = Some(crate::solve::friction::ToothFriction::of_pair(&pair, 0.05));
                let (ratios, last) = match per_step_ratios(sys, &sweep, &single, &sliced, |r| r.mesh_power_loss) {
                    Ok(v) => v,
                    Err(e) => return format!("error: {e}"),
                };
                format!(
                    "10 slices + friction / single spring per step: median {:.2}× (ratios {:.2}, {:.2}, {:.2}); last pair {:.2} vs {:.2} µs/step; mean mesh power loss {:.2} W",
                    ratios[1], ratios[0], ratios[1], ratios[2], 1e6 * last[0], 1e6 * last[1], last[3]
                )
            }),
        },
        Case {
            name: "dyn3d-dof-scaling",
            what: "µs per step, full and reduced (modes < 20 kHz), for 10, 5, 2.5, 1.25 mm elements (first 0.5 s of the run-up at the paper's step)",
            target: None,
            run: Box::new(|| {
                let mut out = Vec::new();
                for el in [10.0, 5.0, 2.5, 1.25] {
                    let (sys, k) = match paper_system(el * MM) {
                        Ok(s) => s,
                        Err(e) => return format!("error: {e}"),
                    };
                    let sweep = SpeedProfile::Runup { from: 1000.0 * RPM, to: 1700.0 * RPM, duration: 0.5 };
                    let mut cells = Vec::new();
                    for red in [Reduction::Full, Reduction::Cutoff(20_000.0)] {
                        let mut p = paper_params(&sys, &k, red);
                        p.steps_per_mesh = Some(32.0 * 15000.0 / 1700.0);
                        match simulate(&sys, &sweep, &p, &crate::control::Control::none()) {
                            Ok(r) => cells.push(format!(
                                "{} coords {:.2} µs/step (factor {:.4} s, modes {:.3} s)",
                                r.reduction.kept,
                                1e6 * r.timings.stepping / r.run.steps.max(1) as f64,
                                r.timings.factorisation,
                                r.timings.reduction
                            )),
                            Err(e) => return format!("error: {e}"),
                        }
                    }
                    out.push(format!("{} DOFs: {}", sys.n_dof, cells.join(", ")));
                }
                out.join("; ")
            }),
        },
    ]
}
