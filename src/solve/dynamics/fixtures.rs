//! Test fixtures of the 3D dynamics tests (test builds only): a numbers-only two-shaft gearbox
//! and a stand-in stiffness table, independent of the geometry and contact stages.
//!
//! The gearbox is `crate::fe::examples::fixture_gearbox` (120-mm shafts of 20 mm diameter on
//! end bearings, gears 40 mm from the nearest bearing, the paper pair's base radii, input
//! torque 100 N·m, rigid brake at the output's end) with both gears given the paper's polar
//! inertia I1 = I2 = 0.0115 kg·m² (its Table 2; diametral inertia half of it), so that the 3D
//! runs compare with the 1D fixture of `crate::solve::oned`'s tests, which uses the same
//! inertias. The mesh is named `pair`.
//!
//! The stiffness table is a smooth stand-in with known content: the transverse mesh stiffness
//! of a helical pair by the slice method (THEORY.md §A.6), each tooth pair's stiffness a
//! parabola over its path of contact (0.55 at the ends, 1 at mid-path), summed over the pairs
//! in contact for ε_α = 1.45 and averaged over the face with the overlap
//! ε_β = b·sin β/(π m_n), scaled to a mean of 5e8 N/m. The crate's real paper gearbox, with
//! the LTCA stiffness, is `crate::examples` (used by the benchmarks).

use super::{DynamicsParams, Reduction};
use crate::fe::{assemble, System};
use crate::model::GearboxSpec;
use crate::table::PhaseTable;
use crate::units::{DEG, MM};

/// The paper's gearbox (module doc) with shaft elements no longer than `element_length` (m).
pub fn paper_gearbox_spec(element_length: f64) -> GearboxSpec {
    let mut s = crate::fe::examples::fixture_gearbox(element_length);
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
/// plus the input shaft's torque between input and pinion (the benchmarks' parameters with the
/// stand-in table).
pub fn paper_params(reduction: Reduction) -> DynamicsParams {
    super::bench::paper_params(&paper_gearbox_system(), &paper_stiffness_table(), reduction)
}

/// The paper case (`paper_params`) over `sweep` with the full model and with `reduction`, for
/// comparisons of a reduction against the full model.
pub fn full_and_reduced(
    sys: &System,
    sweep: &crate::sweep::SpeedProfile,
    reduction: Reduction,
) -> (super::DynamicsResults, super::DynamicsResults) {
    let run = |r| {
        super::simulate(
            sys,
            sweep,
            &paper_params(r),
            &crate::control::Control::none(),
        )
        .expect("the paper case runs")
    };
    (run(Reduction::Full), run(reduction))
}
