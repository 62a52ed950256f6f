//! Mesh stiffness and static transmission error (STE).
//!
//! * [`tooth`]: potential-energy tooth compliance (bending, shear, axial, Sainsot foundation)
//!   and Hertzian contact (THEORY §A.1–A.5).
//! * [`ltca`]: loaded tooth contact over all pairs and face slices in contact, with flank
//!   modifications ([`modify`]) and misalignment: STE(φ, T) and the TVMS k(φ, T) (THEORY.md §A.6–A.7).
//! * [`import`]: STE tables from CSV text.
//! * [`fdf`]: the force–deflection mesh law F(δ, φ) from an STE table over torques (THEORY.md §A.9).
//! * [`mod@iso6336`]: ISO 6336-1 method B single and mesh stiffness c′, c_γα, c_γβ (THEORY.md §B).
//!
//! Directions: every stiffness here is along the **transverse** line of action (the approach
//! δ = r_b1 × pinion rotation, force F = T / r_b1). A 3D mesh spring acting along the contact
//! normal, inclined by the base helix angle β_b, has k_n = k / cos² β_b (THEORY §A.6).

pub mod face;
pub mod fdf;
pub mod import;
pub mod iso6336;
pub mod ltca;
pub mod modify;
pub mod tooth;

pub use face::{FaceBasis, FaceShare, FaceShares};
pub use fdf::{FdfError, ForceDeflection};
pub use import::{import_ste, import_ste_rows, AngleUnit, ImportError, ImportOptions, LengthUnit};
pub use iso6336::{iso6336, Iso6336, Iso6336Options};
pub use ltca::{ste, ste_table, SteOptions, SteResult, SteTable, STE_PARTS};
pub use modify::{FlankModification, Modifications, ReliefShape, ReliefStart, TipRelief};
pub use tooth::{
    hertz_stiffness, hub_compliance, tooth_components, Convention, ToothCompliance, ToothComponents,
};

/// An invalid stiffness or STE request.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StiffnessError {
    /// Torque not positive.
    #[error("ste: torque {value} N·m must be positive and finite")]
    Torque {
        /// Value given (N·m).
        value: f64,
    },
    /// Torques of a table not strictly ascending or empty.
    #[error("ste table: torques must be a non-empty, strictly ascending list of positive values (N·m); got {given:?}")]
    Torques {
        /// Values given (N·m).
        given: Vec<f64>,
    },
    /// Positions per mesh period out of range.
    #[error("ste: positions per mesh period is {value}; allowed 4–100000")]
    Positions {
        /// Value given.
        value: usize,
    },
    /// Slices out of range.
    #[error("ste: slices across the face is {value}; allowed 1–10000")]
    Slices {
        /// Value given.
        value: usize,
    },
    /// Misalignment not finite.
    #[error("ste: misalignment {value_um} µm must be finite")]
    Misalignment {
        /// Value given (µm).
        value_um: f64,
    },
    /// A tooth has no usable section.
    #[error("gear `{gear}`: tooth stiffness is undefined because {reason}")]
    Tooth {
        /// Gear name.
        gear: String,
        /// Why.
        reason: String,
    },
    /// Contact radius outside the flank.
    #[error("gear `{gear}`: contact radius {radius_mm} mm is outside the involute flank [{min_mm}, {max_mm}] mm")]
    ContactRadius {
        /// Gear name.
        gear: String,
        /// Value given (mm).
        radius_mm: f64,
        /// Form radius (mm).
        min_mm: f64,
        /// Tip radius (mm).
        max_mm: f64,
    },
    /// A flank modification is out of range.
    #[error("gear `{gear}`: {what} is {value}; allowed {allowed}")]
    Modification {
        /// Gear name.
        gear: String,
        /// Which modification parameter.
        what: &'static str,
        /// Value given (unit in `allowed`).
        value: f64,
        /// Allowed range with unit.
        allowed: String,
    },
    /// A phase table could not be built.
    #[error("ste: {0}")]
    Table(#[from] crate::table::TableError),
}

/// Benchmark cases of this module (DESIGN.md §6).
pub fn bench_cases() -> Vec<crate::bench::Case> {
    vec![crate::bench::Case {
        name: "ste-table-paper",
        what: "STE + TVMS table of the paper pair, 64 positions × 50 slices × 5 torques",
        target: Some(0.2),
        run: Box::new(|| {
            let pair = paper_pair();
            let opts = SteOptions::default();
            let torques = [25.0, 50.0, 100.0, 200.0, 400.0];
            match ste_table(&pair, &torques, &opts) {
                Ok(t) => format!("k_mean(100 N·m) = {:.4e} N/m", t.k.mean_at(100.0)),
                Err(e) => format!("error: {e}"),
            }
        }),
    }]
}

/// The paper's pair (DESIGN.md, reference README): 28/53 teeth, m_n 3.175 mm, α_n 20°,
/// β = ±20° (pinion right hand), b = 26 mm, ISO 53 rack A, steel E = 2e11 Pa, ν = 0.3, solid.
pub fn paper_pair() -> crate::geometry::Pair {
    use crate::geometry::{Gear, GearSpec, Pair, PairSpec};
    let base = GearSpec {
        normal_module: 3.175e-3,
        face_width: 26e-3,
        ..GearSpec::default()
    };
    let pinion = GearSpec {
        name: "pinion".into(),
        teeth: 28,
        helix_angle: 20f64.to_radians(),
        ..base.clone()
    };
    let wheel = GearSpec {
        name: "wheel".into(),
        teeth: 53,
        helix_angle: -20f64.to_radians(),
        ..base
    };
    // The specs are constants known to be valid; the expect documents that invariant.
    Pair::new(
        Gear::new(&pinion).expect("paper pinion is valid"),
        Gear::new(&wheel).expect("paper wheel is valid"),
        &PairSpec::default(),
    )
    .expect("paper pair is valid")
}
