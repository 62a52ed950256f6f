//! The paper's 3D gearbox (its Fig. 6 and Table 2) and the 3D run-up benchmarks.
//!
//! The gearbox is the fe stage's `crate::fe::examples::paper_gearbox` (120-mm shafts of 20 mm
//! diameter on end bearings, gears 40 mm from the nearest bearing, the paper pair 28/53, input
//! torque 100 N·m, rigid brake at the output's end) with one change: both gears get the
//! paper's polar inertia I1 = I2 = 0.0115 kg·m² (its Table 2; diametral inertia half of it), so
//! that the 3D runs compare with the 1D benchmark `crate::solve::oned::paper_model`, which uses
//! the same inertias. The mesh is named `pair`.
//!
//! The stiffness table stands in until the TVMS stage is available: the transverse mesh
//! stiffness of a helical pair by the slice method (THEORY.md §A.6), each tooth pair's
//! stiffness a parabola over its path of contact (0.55 at the ends, 1 at mid-path, the usual
//! shape of a potential-energy single-pair stiffness), summed over the pairs in contact for
//! ε_α = 1.45 and averaged over the face with the overlap ε_β = b·sin β/(π m_n), scaled to a
//! mean of 5e8 N/m (the 1D benchmark's and the System's mean).

use super::{simulate, DynamicsParams, MeshDamping, MeshLaw, Probe, Reduction, SectionComponent};
use crate::fe::{assemble, System};
use crate::model::GearboxSpec;
use crate::sweep::SpeedProfile;
use crate::table::PhaseTable;
use crate::units::{DEG, MM, RPM};
use std::sync::OnceLock;

/// The paper's sweep: 1000 → 15000 rpm in 10 s (input shaft).
pub fn paper_sweep() -> SpeedProfile {
    SpeedProfile::Runup {
        from: 1000.0 * RPM,
        to: 15000.0 * RPM,
        duration: 10.0,
    }
}

/// The paper's gearbox (module doc) with shaft elements no longer than `element_length` (m).
pub fn paper_gearbox_spec(element_length: f64) -> GearboxSpec {
    let mut s = crate::fe::examples::paper_gearbox(element_length);
    for g in &mut s.gears {
        g.polar_inertia = 0.0115;
        g.diametral_inertia = 0.00575;
    }
    s
}

/// The paper's gearbox assembled with 10 mm shaft elements.
pub fn paper_gearbox_system() -> System {
    // The spec is fixed and valid; assembly cannot fail.
    assemble(&paper_gearbox_spec(10.0 * MM)).expect("the paper gearbox assembles")
}

/// The stand-in transverse stiffness table of the paper pair (module doc), 64 phases, 100 N·m.
pub fn paper_stiffness_table() -> PhaseTable {
    let n = 64;
    let (eps_a, slices) = (1.45, 50);
    let eps_b = 26.0 * (20.0 * DEG).sin() / (std::f64::consts::PI * 3.175);
    let pair = |xi: f64| {
        if (0.0..=1.0).contains(&xi) {
            0.55 + 0.45 * (1.0 - (2.0 * xi - 1.0).powi(2))
        } else {
            0.0
        }
    };
    let mut row: Vec<f64> = (0..n)
        .map(|i| {
            let phi = i as f64 / n as f64;
            (0..slices)
                .map(|s| {
                    let shift = eps_b * (s as f64 + 0.5) / slices as f64;
                    (-3..3)
                        .map(|p| pair((phi + p as f64 + shift) / eps_a))
                        .sum::<f64>()
                })
                .sum::<f64>()
        })
        .collect();
    let mean = row.iter().sum::<f64>() / n as f64;
    row.iter_mut().for_each(|v| *v *= 5e8 / mean);
    PhaseTable::new(vec![100.0], n, row).expect("a finite 64-sample row is a valid table")
}

/// Run parameters of the paper case: the stand-in table, mesh damping ζ = 0.05, default probes
/// plus the input shaft's torque between input and pinion.
pub fn paper_params(reduction: Reduction) -> DynamicsParams {
    let mut law = MeshLaw::table(paper_stiffness_table());
    law.damping = Some(MeshDamping::Ratio(0.05));
    let mut probes = super::probes::default_probes(&paper_gearbox_system());
    probes.push(Probe::Section {
        shaft: "input".into(),
        position: 20.0 * MM,
        component: SectionComponent::Torque,
    });
    DynamicsParams {
        meshes: vec![law],
        probes,
        reduction,
        ..DynamicsParams::default()
    }
}

/// The full model's mesh force of the paper case (computed once per process, for comparisons).
fn full_reference() -> &'static Result<Vec<f64>, String> {
    static REF: OnceLock<Result<Vec<f64>, String>> = OnceLock::new();
    REF.get_or_init(|| {
        simulate(
            &paper_gearbox_system(),
            &paper_sweep(),
            &paper_params(Reduction::Full),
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

/// Benchmark cases: the paper's 3D run-up, full and reduced, and the growth with DOF count.
pub fn bench_cases() -> Vec<crate::bench::Case> {
    use crate::bench::Case;
    vec![
        Case {
            name: "dyn3d-runup-paper-full",
            what: "3D run-up 1000→15000 rpm in 10 s, paper gearbox (10 mm elements), 32 steps/mesh, 5 probes",
            target: Some(10.0),
            run: Box::new(|| {
                let sys = paper_gearbox_system();
                match simulate(&sys, &paper_sweep(), &paper_params(Reduction::Full), &crate::control::Control::none()) {
                    Ok(r) => note(&sys, &r),
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "dyn3d-runup-paper-reduced",
            what: "the same run-up, pseudo-modal reduction (modes below 20 kHz + static corrections)",
            target: Some(1.0),
            run: Box::new(|| {
                let sys = paper_gearbox_system();
                match simulate(&sys, &paper_sweep(), &paper_params(Reduction::Cutoff(20_000.0)), &crate::control::Control::none()) {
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
                        format!("{}; {}{cmp}", note(&sys, &r), r.reduction.description)
                    }
                    Err(e) => format!("error: {e}"),
                }
            }),
        },
        Case {
            name: "dyn3d-dof-scaling",
            what: "µs per step, full and reduced (modes < 20 kHz), for 10, 5, 2.5, 1.25 mm elements (first 0.5 s of the run-up at the paper's step)",
            target: None,
            run: Box::new(|| {
                let mut out = Vec::new();
                for el in [10.0, 5.0, 2.5, 1.25] {
                    let sys = match assemble(&paper_gearbox_spec(el * MM)) {
                        Ok(s) => s,
                        Err(e) => return format!("error: {e}"),
                    };
                    let sweep = SpeedProfile::Runup { from: 1000.0 * RPM, to: 1700.0 * RPM, duration: 0.5 };
                    let mut cells = Vec::new();
                    for red in [Reduction::Full, Reduction::Cutoff(20_000.0)] {
                        let mut p = paper_params(red);
                        p.steps_per_mesh = 32.0 * 15000.0 / 1700.0;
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
