//! The 1D nonlinear gear-pair model (the paper's eq. 3 and Table 1; THEORY.md §F.1).
//!
//! # The equation integrated
//!
//! The coordinate is the dynamic transmission error along the transverse line of action,
//! x = r_b1·θ1 + r_b2·θ2 (m), positive when the drive flanks are compressed (DESIGN.md §2). The
//! relative mesh deflection is δ = x − e(φ), where e is the STE excitation (zero for the
//! parametric form). With m_eq = I1·I2/(I1·r_b2² + I2·r_b1²) and F(t) = T(t)/r_b1:
//!
//! ```text
//! m_eq·ẍ + c·(ẋ − ė) + k(φ, T)·h(x − e) = F(t)
//! h(δ) = δ − b (δ > b, drive contact), 0 (|δ| ≤ b, no contact), δ + b (δ < −b, back contact)
//! ```
//!
//! This is THEORY.md §F.1's m·p̈ + c·ṗ + k·h(p) = F − m·ë written for x = p + e, so that the
//! piecewise-linear interpolated STE only enters through e and ė (ë of an interpolated table
//! would be a train of impulses). ė = (de/dφ)·φ̇ uses the slope of the interpolated table,
//! averaged over one table spacing (unbiased when steps land on table nodes), and the mesh-phase
//! rate φ̇ = z1·ω1/(2π); the change of e with a varying torque (∂e/∂T·Ṫ) is neglected.
//!
//! * **Backlash.** `backlash` is the total circumferential play along the line of action (m);
//!   the dead zone of h has half-width b = backlash/2 on each side of the centred position.
//! * **Stiffness.** The drive flank uses `stiffness` k(φ, T); the back flank uses
//!   `back_stiffness` when given, else the drive one. A table is interpolated in torque at the
//!   current torque; when the torque is constant the row is sliced once before the run.
//! * **Excitation.** `Parametric`: k(φ, T), e = 0 (Parker et al.; the paper's form).
//!   `Ste`: the mean stiffness k̄(T) (mean over a mesh period of `stiffness`, and of
//!   `back_stiffness` on the back flank) with e(φ, T) = STE(φ, T) − mean_φ STE(φ, T)
//!   (Özgüven–Houser). Only the fluctuating part of the STE excites: its mean is the load
//!   deflection, which the spring already carries (F/k̄), so including it would count the load
//!   twice. At low speed the DTE is then x = F/k̄ + e(φ), i.e. the STE shifted by
//!   F/k̄ − mean(STE); the shift vanishes when k̄ = F/mean(STE). A stiffness obtained from the
//!   same STE by eq. 4 (k = T/(STE·r_b1)) has a mean slightly above F/mean(STE) (Jensen), so
//!   the DTE mean then sits slightly below the STE mean. `Both`: k(φ, T) and e(φ, T) together
//!   (a user's choice: if k came from the same STE, its variation is counted twice).
//! * **Mesh law** (`law`, THEORY.md §A.9). `Secant` (the default, the paper's eq. 4): the
//!   linear springs `stiffness`/`back_stiffness` above. `Tangent`: the same linear springs,
//!   holding the tangent stiffness dF/dδ at the operating torque ([`MeshLaw::tangent_stiffness`]).
//!   `Fdf`: the drive-flank force is the force–deflection law F(h, φ) of an STE table over
//!   torques, h = δ − b ([`crate::stiffness::ForceDeflection`]); the back flank mirrors it, or
//!   uses `back_stiffness` (linear) when given. The FDF carries the STE in its force law, so it
//!   takes the parametric excitation only; its operating torques must lie inside the table's
//!   rows, and a run whose mesh force passes the largest row extrapolates the last segment and
//!   says so in its warnings.
//! * **Damping.** Viscous, on the relative velocity δ̇ = ẋ − ė, active in every contact state
//!   (the paper's eq. 3 and Kahraman–Singh keep it on in the gap). `Ratio(ζ)` gives
//!   c = 2ζ·√(k̄·m_eq) with k̄ the mean drive stiffness at the initial torque (with the FDF law
//!   the mean tangent stiffness there: the stiffness of small motions about the operating load).
//! * **Forces.** The elastic force is k·h(δ) (N, along the line of action); the total mesh force
//!   is the elastic plus the damping force c·δ̇.
//!
//! The integrator (Newmark average acceleration with the exact branch solve) is in
//! [`newmark`], results in [`results`], steady-state speed points in [`mod@steady`].

mod bench;
mod checks;
pub(crate) mod fdf;
mod floor;
pub mod newmark;
mod params;
mod prepare;
pub mod results;
pub mod steady;

pub use bench::bench_cases;
#[cfg(test)]
pub(crate) use fixtures::{paper_base_radii, paper_model};

pub use newmark::{simulate, InitialState, OnedParams};
pub use results::{Divergence, MeshEnvelopes, OnedResults, Quantity, Record, RunRecord};
pub use steady::{steady, SteadyResults};

use crate::solve::friction::{FrictionError, ToothFriction};
use crate::stiffness::{FdfError, ForceDeflection};
use crate::sweep::{SweepError, TorqueProfile};
use crate::table::PhaseTable;

/// Error in a 1D model, its run parameters or a steady-state request.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum OnedError {
    /// A positive quantity (inertia, radius, stiffness) is zero, negative or not finite.
    #[error("1D model: `{what}` {value} {unit} is outside the allowed range; it must be positive and finite (> 0 {unit})")]
    NotPositive {
        /// Field name.
        what: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A table value of a stiffness is not positive.
    #[error("1D model: `{what}` table value {index} is {value} N/m; every mesh stiffness must be positive (> 0 N/m)")]
    StiffnessTable {
        /// Field name.
        what: &'static str,
        /// Index of the value in the table.
        index: usize,
        /// The value (N/m).
        value: f64,
    },
    /// The pinion has no teeth.
    #[error("1D model: `teeth1` {value} is outside the allowed range; the pinion needs at least 1 tooth")]
    Teeth {
        /// The value given.
        value: u32,
    },
    /// A non-negative quantity is negative or not finite.
    #[error("1D model: `{what}` {value} {unit} is outside the allowed range; it must be finite and ≥ 0 {unit}")]
    Negative {
        /// Field name.
        what: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A damping ratio outside 0–1.
    #[error("1D model: damping ratio {value} is outside the allowed range 0–1")]
    DampingRatio {
        /// The value given.
        value: f64,
    },
    /// STE excitation without an STE table.
    #[error("1D model: excitation `{excitation}` needs an STE table (`ste`, m over mesh phase), but none is given")]
    MissingSte {
        /// The excitation asked for.
        excitation: &'static str,
    },
    /// A run parameter is out of range.
    #[error("1D run: `{what}` {value} is outside the allowed range {range}")]
    Param {
        /// Parameter name.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, with unit.
        range: &'static str,
    },
    /// The run would need more memory than the budget (`--max-memory`).
    #[error("{0}")]
    Budget(String),
    /// The run would record more samples than memory allows.
    #[error(
        "1D run: {samples} {what} would be recorded ({steps} steps); the limit is {limit}; {hint}"
    )]
    TooManySamples {
        /// What would be recorded ("samples per series", "mesh-cycle envelopes").
        what: &'static str,
        /// Number that would be recorded.
        samples: u64,
        /// Time steps of the run.
        steps: u64,
        /// Largest number allowed.
        limit: u64,
        /// How to record less.
        hint: &'static str,
    },
    /// A steady-state speed is not positive.
    #[error("steady: speed {index} is {value} rad/s; every speed must be positive and finite (> 0 rad/s)")]
    SteadySpeed {
        /// Index in the speed list.
        index: usize,
        /// The value given (rad/s).
        value: f64,
    },
    /// Steady-state points need a constant torque.
    #[error("steady: the model's torque varies from {min} N·m to {max} N·m; steady-state points need a constant torque")]
    SteadyTorque {
        /// Smallest torque (N·m).
        min: f64,
        /// Largest torque (N·m).
        max: f64,
    },
    /// A speed or torque profile is invalid.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The tooth friction is invalid.
    #[error("1D model: {0}")]
    Friction(#[from] FrictionError),
    /// A force–deflection law that cannot be built or used.
    #[error("1D model: {0}")]
    Fdf(#[from] FdfError),
    /// The FDF law with an STE displacement excitation.
    #[error("1D model: law \"fdf\" carries the STE in its force law; excitation `{excitation}` would count it twice: use excitation \"parametric\" (the default)")]
    FdfExcitation {
        /// The excitation asked for.
        excitation: &'static str,
    },
}

/// The mesh law: how the mesh force follows the deflection (THEORY.md §A.9).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshLaw {
    /// Linear springs with `stiffness`, e.g. the secant k = T/(STE·r_b1) of eq. 4 (the default).
    #[default]
    Secant,
    /// Linear springs whose `stiffness` is the tangent dF/dδ at the operating torque.
    Tangent,
    /// The force–deflection law F(δ, φ) of an STE table over torques.
    Fdf(ForceDeflection),
}

impl MeshLaw {
    /// The law's name as the script spells it: "secant", "tangent" or "fdf".
    pub fn name(&self) -> &'static str {
        match self {
            MeshLaw::Secant => "secant",
            MeshLaw::Tangent => "tangent",
            MeshLaw::Fdf(_) => "fdf",
        }
    }

    /// The tangent stiffness over the phases of `ste` (m over phase and N·m) at `torque` (N·m)
    /// for a pinion of base radius `base_radius` (m), for the `Tangent` law (N/m).
    pub fn tangent_stiffness(
        ste: &PhaseTable,
        base_radius: f64,
        torque: f64,
    ) -> Result<MeshStiffness, FdfError> {
        let law = ForceDeflection::new(ste, base_radius)?;
        let row = law.tangent_row(torque)?;
        Ok(MeshStiffness::Table(
            PhaseTable::new(vec![torque], row.len(), row)
                .expect("a finite row of the table's size"),
        ))
    }
}

/// Mesh stiffness along the line of action: a constant or a table k(φ, T).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshStiffness {
    /// The same stiffness at every phase and torque (N/m).
    Constant(f64),
    /// k(φ, T) over mesh phase and torque (N/m), e.g. from eq. 4 k = T/(STE·r_b1).
    Table(PhaseTable),
}

impl MeshStiffness {
    fn validate(&self, what: &'static str) -> Result<(), OnedError> {
        match self {
            MeshStiffness::Constant(k) => positive(what, *k, "N/m"),
            MeshStiffness::Table(t) => {
                match t.values.iter().position(|v| v.is_nan() || *v <= 0.0) {
                    Some(index) => Err(OnedError::StiffnessTable {
                        what,
                        index,
                        value: t.values[index],
                    }),
                    None => Ok(()),
                }
            }
        }
    }

    /// Mean over one mesh period at `torque` (N·m) (N/m).
    pub fn mean_at(&self, torque: f64) -> f64 {
        match self {
            MeshStiffness::Constant(k) => *k,
            MeshStiffness::Table(t) => t.mean_at(torque),
        }
    }

    /// Largest and smallest value over the whole table `(min, max)` (N/m).
    pub fn range(&self) -> (f64, f64) {
        match self {
            MeshStiffness::Constant(k) => (*k, *k),
            MeshStiffness::Table(t) => t
                .values
                .iter()
                .fold((f64::INFINITY, 0.0), |(lo, hi), v| (lo.min(*v), hi.max(*v))),
        }
    }
}

/// Which excitation drives the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Excitation {
    /// Time-varying mesh stiffness k(φ, T), no displacement excitation (the paper's form).
    Parametric,
    /// Mean stiffness with the fluctuating STE as displacement excitation e(φ, T).
    Ste,
    /// Time-varying stiffness and STE displacement excitation together.
    Both,
}

impl Excitation {
    fn name(self) -> &'static str {
        match self {
            Excitation::Parametric => "parametric",
            Excitation::Ste => "ste",
            Excitation::Both => "both",
        }
    }
}

/// Viscous mesh damping.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Damping {
    /// Damping coefficient c (N·s/m), ≥ 0.
    Constant(f64),
    /// Damping ratio ζ (0–1) on the mean drive stiffness at the initial torque: c = 2ζ√(k̄·m_eq).
    Ratio(f64),
}

/// The 1D gear-pair model of the paper's eq. 3 (see the module documentation for the equation).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OnedModel {
    /// Pinion polar inertia I1 (kg·m²).
    pub inertia1: f64,
    /// Wheel polar inertia I2 (kg·m²).
    pub inertia2: f64,
    /// Pinion base radius r_b1 (m).
    pub base_radius1: f64,
    /// Wheel base radius r_b2 (m).
    pub base_radius2: f64,
    /// Pinion teeth z1 (sets the mesh phase φ = z1·θ1/(2π) mod 1).
    pub teeth1: u32,
    /// Drive-flank mesh stiffness (N/m).
    pub stiffness: MeshStiffness,
    /// Back-flank mesh stiffness (N/m); the drive one when `None`.
    pub back_stiffness: Option<MeshStiffness>,
    /// Which excitation drives the model.
    pub excitation: Excitation,
    /// STE over mesh phase and torque (m along the transverse line of action); needed by
    /// `Ste` and `Both`, ignored (with a warning) by `Parametric`.
    pub ste: Option<PhaseTable>,
    /// Mesh damping.
    pub damping: Damping,
    /// Total backlash along the line of action (m); the dead zone half-width is b = backlash/2.
    pub backlash: f64,
    /// Input torque on the pinion over time (N·m).
    pub torque: TorqueProfile,
    /// The mesh law (secant by default; THEORY.md §A.9).
    #[serde(default)]
    pub law: MeshLaw,
    /// Coulomb tooth friction on the drive flanks (THEORY.md §A.11); none when `None`.
    #[serde(default)]
    pub friction: Option<ToothFriction>,
}

fn positive(what: &'static str, value: f64, unit: &'static str) -> Result<(), OnedError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(OnedError::NotPositive { what, value, unit })
    }
}

fn non_negative(what: &'static str, value: f64, unit: &'static str) -> Result<(), OnedError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(OnedError::Negative { what, value, unit })
    }
}

impl OnedModel {
    /// Check every field: positive inertias, radii, stiffnesses; backlash and damping ≥ 0;
    /// ζ in 0–1; an STE table for STE excitation; a valid torque profile.
    pub fn validate(&self) -> Result<(), OnedError> {
        positive("inertia1", self.inertia1, "kg·m²")?;
        positive("inertia2", self.inertia2, "kg·m²")?;
        positive("base_radius1", self.base_radius1, "m")?;
        positive("base_radius2", self.base_radius2, "m")?;
        if self.teeth1 == 0 {
            return Err(OnedError::Teeth { value: 0 });
        }
        self.stiffness.validate("stiffness")?;
        if let Some(k) = &self.back_stiffness {
            k.validate("back_stiffness")?;
        }
        non_negative("backlash", self.backlash, "m")?;
        match self.damping {
            Damping::Constant(c) => non_negative("damping", c, "N·s/m")?,
            Damping::Ratio(z) => {
                if !(z.is_finite() && (0.0..=1.0).contains(&z)) {
                    return Err(OnedError::DampingRatio { value: z });
                }
            }
        }
        if self.excitation != Excitation::Parametric && self.ste.is_none() {
            return Err(OnedError::MissingSte {
                excitation: self.excitation.name(),
            });
        }
        self.torque.validate()?;
        if let MeshLaw::Fdf(law) = &self.law {
            if self.excitation != Excitation::Parametric {
                return Err(OnedError::FdfExcitation {
                    excitation: self.excitation.name(),
                });
            }
            let (lo, hi) = self.torque.range();
            let (t_lo, t_hi) = law.torque_range();
            for t in [lo, hi] {
                if !(t >= t_lo && t <= t_hi) {
                    return Err(FdfError::OutOfRange {
                        law: "fdf",
                        torque: t,
                        lo: t_lo,
                        hi: t_hi,
                    }
                    .into());
                }
            }
        }
        if let Some(f) = &self.friction {
            f.validate()?;
        }
        Ok(())
    }

    /// Equivalent mass along the line of action m_eq = I1·I2/(I1·r_b2² + I2·r_b1²) (kg).
    pub fn equivalent_mass(&self) -> f64 {
        let (i1, i2) = (self.inertia1, self.inertia2);
        i1 * i2 / (i1 * self.base_radius2.powi(2) + i2 * self.base_radius1.powi(2))
    }

    /// Static mesh force F = T/r_b1 at torque `torque` (N·m) (N).
    pub fn static_force(&self, torque: f64) -> f64 {
        torque / self.base_radius1
    }

    /// Mean drive stiffness over a mesh period at the initial torque (N/m); with the FDF law
    /// the mean tangent stiffness dF/dδ there (NaN when that torque is outside the table).
    pub fn mean_stiffness(&self) -> f64 {
        let t0 = self.torque.torque(0.0);
        match &self.law {
            MeshLaw::Fdf(law) => match law.tangent_row(t0) {
                Ok(row) => row.iter().sum::<f64>() / row.len() as f64,
                Err(_) => f64::NAN,
            },
            _ => self.stiffness.mean_at(t0),
        }
    }

    /// Viscous damping coefficient c (N·s/m).
    pub fn damping_coefficient(&self) -> f64 {
        match self.damping {
            Damping::Constant(c) => c,
            Damping::Ratio(z) => 2.0 * z * (self.mean_stiffness() * self.equivalent_mass()).sqrt(),
        }
    }

    /// Undamped mesh natural frequency √(k̄/m_eq)/(2π) with the mean stiffness (Hz).
    pub fn natural_frequency(&self) -> f64 {
        (self.mean_stiffness() / self.equivalent_mass()).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod tests;
