//! Results of a 1D run: recorded series, summaries and per-mesh-cycle envelopes.
//!
//! Samples are recorded at steps 0, `every`, 2·`every`, … (step 0 is the initial state), so the
//! time of sample i is i·`every`·`step` and is not stored. Memory is O(recorded samples): 8 bytes
//! per sample per recorded `f64` series, 1 byte for the contact state. Summaries (extreme forces,
//! dynamic factor, time shares) and envelopes use every step, not only the recorded ones.

use super::newmark::{Out, State};
use crate::series::Series;

/// Which series to record and how often.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    /// Pinion speed (rad/s).
    pub speed: bool,
    /// Mesh phase φ (fraction of a mesh period).
    pub phase: bool,
    /// DTE x (m).
    pub dte: bool,
    /// DTE velocity ẋ (m/s).
    pub dte_velocity: bool,
    /// Relative mesh deflection δ = x − e (m).
    pub deflection: bool,
    /// Elastic mesh force k·h(δ) (N).
    pub elastic_force: bool,
    /// Total mesh force, elastic + damping (N).
    pub mesh_force: bool,
    /// Contact state: 1 drive, 0 none, −1 back.
    pub contact: bool,
    /// Per-mesh-cycle envelopes of force and DTE.
    pub envelopes: bool,
    /// Record every `every`-th step (≥ 1).
    pub every: usize,
}

impl Default for Record {
    /// Speed, DTE, elastic and total force, contact state and envelopes at every step.
    fn default() -> Self {
        Record {
            speed: true,
            phase: false,
            dte: true,
            dte_velocity: false,
            deflection: false,
            elastic_force: true,
            mesh_force: true,
            contact: true,
            envelopes: true,
            every: 1,
        }
    }
}

impl Record {
    /// Nothing but the summaries.
    pub fn none() -> Self {
        Record {
            speed: false,
            phase: false,
            dte: false,
            dte_velocity: false,
            deflection: false,
            elastic_force: false,
            mesh_force: false,
            contact: false,
            envelopes: false,
            every: 1,
        }
    }

    /// Every series, every step.
    pub fn all() -> Self {
        Record {
            speed: true,
            phase: true,
            dte: true,
            dte_velocity: true,
            deflection: true,
            elastic_force: true,
            mesh_force: true,
            contact: true,
            envelopes: true,
            every: 1,
        }
    }

    /// The total mesh force and the DTE, every step (the benchmark's recording).
    pub fn forces_and_dte() -> Self {
        Record {
            dte: true,
            mesh_force: true,
            ..Record::none()
        }
    }
}

/// A recorded quantity of a 1D run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Pinion speed (rad/s).
    Speed,
    /// Mesh phase (fraction of a mesh period).
    Phase,
    /// DTE (m).
    Dte,
    /// DTE velocity (m/s).
    DteVelocity,
    /// Mesh deflection δ = x − e (m).
    Deflection,
    /// Elastic mesh force (N).
    ElasticForce,
    /// Total mesh force (N).
    MeshForce,
    /// Contact state (1, 0, −1).
    Contact,
}

impl Quantity {
    /// Every quantity, in CSV column order.
    pub const ALL: [Quantity; 8] = [
        Quantity::Speed,
        Quantity::Phase,
        Quantity::Dte,
        Quantity::DteVelocity,
        Quantity::Deflection,
        Quantity::ElasticForce,
        Quantity::MeshForce,
        Quantity::Contact,
    ];

    /// Script name, e.g. "mesh_force".
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Speed => "speed",
            Quantity::Phase => "phase",
            Quantity::Dte => "dte",
            Quantity::DteVelocity => "dte_velocity",
            Quantity::Deflection => "deflection",
            Quantity::ElasticForce => "elastic_force",
            Quantity::MeshForce => "mesh_force",
            Quantity::Contact => "contact",
        }
    }

    /// SI unit, e.g. "N" ("" for phase and contact state).
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Speed => "rad/s",
            Quantity::Phase | Quantity::Contact => "",
            Quantity::Dte | Quantity::Deflection => "m",
            Quantity::DteVelocity => "m/s",
            Quantity::ElasticForce | Quantity::MeshForce => "N",
        }
    }

    /// The quantity with script name `name`, if any.
    pub fn from_name(name: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == name)
    }
}

pub use crate::solve::run::MeshEnvelopes;
pub use crate::solve::{Divergence, RunRecord};

/// Results of a 1D run ([`super::simulate`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OnedResults {
    /// Step, step counts, decimation, warnings and how the run stopped.
    #[serde(flatten)]
    pub run: RunRecord,
    /// Pinion speed (rad/s), if recorded.
    pub speed: Vec<f64>,
    /// Mesh phase (fraction of a mesh period), if recorded.
    pub phase: Vec<f64>,
    /// DTE x = r_b1θ1 + r_b2θ2 (m, positive when the drive flanks are compressed), if recorded.
    pub dte: Vec<f64>,
    /// DTE velocity ẋ (m/s), if recorded.
    pub dte_velocity: Vec<f64>,
    /// Mesh deflection δ = x − e (m), if recorded.
    pub deflection: Vec<f64>,
    /// Elastic mesh force k·h(δ) (N), if recorded.
    pub elastic_force: Vec<f64>,
    /// Total mesh force, elastic + damping (N), if recorded.
    pub mesh_force: Vec<f64>,
    /// Contact state (1 drive, 0 none, −1 back), if recorded.
    pub contact: Vec<i8>,
    /// Per-mesh-cycle envelopes of force, deflection and DTE, if recorded.
    pub envelopes: MeshEnvelopes,
    /// Static mesh force T/r_b1 at the largest |torque| of the run (N).
    pub static_force: f64,
    /// Largest total mesh force over every step (N).
    pub max_force: f64,
    /// Smallest total mesh force over every step (N).
    pub min_force: f64,
    /// Dynamic factor: largest total mesh force / static force; min/F when F < 0 (1; NaN at F = 0).
    pub dynamic_factor: f64,
    /// Share of steps without contact (0–1).
    pub contact_loss_share: f64,
    /// Share of steps in back-flank contact (0–1).
    pub back_contact_share: f64,
    /// Mesh natural frequency √(k̄/m_eq)/(2π) at the initial torque (Hz).
    pub natural_frequency: f64,
    /// Mean mesh power loss of the tooth friction μ·Σ N_j·|v_s,j| over the steps (W; 0
    /// without friction; THEORY.md §A.11).
    pub mesh_power_loss: f64,
    /// Mean input power T·ω1 over the steps (W; computed only with friction, else 0).
    pub input_power: f64,
}

impl OnedResults {
    /// Number of recorded samples per series.
    pub fn samples(&self) -> usize {
        self.run.samples()
    }

    /// Times of the recorded samples (s).
    pub fn time(&self) -> Vec<f64> {
        self.run.time()
    }

    /// Bytes of recorded data per sample (8 per `f64` series, 1 for the contact state).
    pub fn bytes_per_sample(&self) -> usize {
        let f = [
            &self.speed,
            &self.phase,
            &self.dte,
            &self.dte_velocity,
            &self.deflection,
            &self.elastic_force,
            &self.mesh_force,
        ]
        .iter()
        .filter(|v| !v.is_empty())
        .count();
        8 * f + usize::from(!self.contact.is_empty())
    }

    /// Bytes held by the recorded series and envelopes.
    pub fn recorded_bytes(&self) -> usize {
        self.bytes_per_sample() * self.samples() + self.envelopes.bytes()
    }

    /// Samples of `q` as `f64` (empty when not recorded).
    pub fn values(&self, q: Quantity) -> Vec<f64> {
        match q {
            Quantity::Speed => self.speed.clone(),
            Quantity::Phase => self.phase.clone(),
            Quantity::Dte => self.dte.clone(),
            Quantity::DteVelocity => self.dte_velocity.clone(),
            Quantity::Deflection => self.deflection.clone(),
            Quantity::ElasticForce => self.elastic_force.clone(),
            Quantity::MeshForce => self.mesh_force.clone(),
            Quantity::Contact => self.contact.iter().map(|&c| c as f64).collect(),
        }
    }

    /// Recorded samples of `q` (0 when not recorded).
    fn len_of(&self, q: Quantity) -> usize {
        match q {
            Quantity::Speed => self.speed.len(),
            Quantity::Phase => self.phase.len(),
            Quantity::Dte => self.dte.len(),
            Quantity::DteVelocity => self.dte_velocity.len(),
            Quantity::Deflection => self.deflection.len(),
            Quantity::ElasticForce => self.elastic_force.len(),
            Quantity::MeshForce => self.mesh_force.len(),
            Quantity::Contact => self.contact.len(),
        }
    }

    /// True when `q` was recorded.
    pub fn has(&self, q: Quantity) -> bool {
        self.len_of(q) > 0
    }

    /// `q` as a time series, or `None` when it was not recorded.
    pub fn series(&self, q: Quantity) -> Option<Series> {
        if !self.has(q) {
            return None;
        }
        let name = q.name().replace('_', " ");
        Series::time(&name, q.unit(), self.time(), self.values(q)).ok()
    }

    /// The recorded series as CSV: a `time_s` column, then one column per recorded quantity
    /// (header `name_unit`), one row per sample.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let cols: Vec<(Quantity, Vec<f64>)> = Quantity::ALL
            .into_iter()
            .filter(|q| self.has(*q))
            .map(|q| (q, self.values(q)))
            .collect();
        let mut out = String::with_capacity(self.samples() * (1 + cols.len()) * 14);
        out.push_str("time_s");
        for (q, _) in &cols {
            let unit = q.unit().replace('/', "_");
            if unit.is_empty() {
                let _ = write!(out, ",{}", q.name());
            } else {
                let _ = write!(out, ",{}_{}", q.name(), unit);
            }
        }
        out.push('\n');
        let h = self.run.step * self.run.every as f64;
        for i in 0..self.samples() {
            let _ = write!(out, "{:e}", i as f64 * h);
            for (_, v) in &cols {
                match v.get(i) {
                    Some(x) => {
                        let _ = write!(out, ",{x:e}");
                    }
                    None => out.push(','),
                }
            }
            out.push('\n');
        }
        out
    }
}

/// Recording buffers, allocated once before the loop at their full length (zeroed pages
/// from the allocator, written by the step loop at a cursor and cut to it by [`Rec::finish`]),
/// so that recording a step is a store and never a call (no `Vec::push` growth path in the
/// step loop: a call there spills the recursion's registers, docs/BENCHMARKS.md).
pub(crate) struct Rec {
    pub speed: Vec<f64>,
    pub phase: Vec<f64>,
    pub dte: Vec<f64>,
    pub dte_velocity: Vec<f64>,
    pub deflection: Vec<f64>,
    pub elastic: Vec<f64>,
    pub total: Vec<f64>,
    pub contact: Vec<i8>,
    /// Samples written so far.
    len: usize,
}

/// The recording buffers as slices and the cursor (samples written), for the step loop: a
/// series not recorded is an empty slice, so writing a sample needs no flag test.
pub(crate) struct Sink<'a> {
    speed: &'a mut [f64],
    phase: &'a mut [f64],
    dte: &'a mut [f64],
    dte_velocity: &'a mut [f64],
    deflection: &'a mut [f64],
    elastic: &'a mut [f64],
    total: &'a mut [f64],
    contact: &'a mut [i8],
    /// Samples written so far.
    pub len: usize,
}

impl Sink<'_> {
    /// The same buffers and cursor, borrowed for a loop that keeps the cursor in a local.
    pub(crate) fn reborrow(&mut self) -> Sink<'_> {
        Sink {
            speed: &mut *self.speed,
            phase: &mut *self.phase,
            dte: &mut *self.dte,
            dte_velocity: &mut *self.dte_velocity,
            deflection: &mut *self.deflection,
            elastic: &mut *self.elastic,
            total: &mut *self.total,
            contact: &mut *self.contact,
            len: self.len,
        }
    }

    /// Write the sample at speed `w` (rad/s), phase `phase` with DTE `x` (m), its velocity
    /// `v` (m/s) and the step's output `o` at the cursor; past the buffers' length (never:
    /// they hold every planned sample) nothing is written.
    #[inline(always)]
    pub(crate) fn write(&mut self, w: f64, phase: f64, x: f64, v: f64, o: &Out) {
        let k = self.len;
        let put = |s: &mut [f64], value: f64| {
            if let Some(slot) = s.get_mut(k) {
                *slot = value;
            }
        };
        put(self.speed, w);
        put(self.phase, phase);
        put(self.dte, x);
        put(self.dte_velocity, v);
        put(self.deflection, o.delta);
        put(self.elastic, o.elastic);
        put(self.total, o.total);
        if let Some(slot) = self.contact.get_mut(k) {
            *slot = o.contact;
        }
        self.len = k + 1;
    }
}

impl Rec {
    pub(crate) fn new(flags: &Record, samples: usize) -> Rec {
        // `vec![0.0; n]` takes zeroed pages from the allocator (no pass over the memory).
        let full = |on: bool| vec![0.0f64; if on { samples } else { 0 }];
        Rec {
            speed: full(flags.speed),
            phase: full(flags.phase),
            dte: full(flags.dte),
            dte_velocity: full(flags.dte_velocity),
            deflection: full(flags.deflection),
            elastic: full(flags.elastic_force),
            total: full(flags.mesh_force),
            contact: vec![0i8; if flags.contact { samples } else { 0 }],
            len: 0,
        }
    }

    /// The buffers for the step loop, the cursor where it stands; [`Rec::resume`] takes the
    /// cursor back.
    pub(crate) fn sink(&mut self) -> Sink<'_> {
        Sink {
            speed: &mut self.speed,
            phase: &mut self.phase,
            dte: &mut self.dte,
            dte_velocity: &mut self.dte_velocity,
            deflection: &mut self.deflection,
            elastic: &mut self.elastic,
            total: &mut self.total,
            contact: &mut self.contact,
            len: self.len,
        }
    }

    /// Take back the cursor `len` of a [`Sink`] of these buffers.
    pub(crate) fn resume(&mut self, len: usize) {
        self.len = len;
    }

    #[inline(always)]
    pub(crate) fn push(&mut self, w: f64, phase: f64, st: &State, o: &Out) {
        let mut sink = self.sink();
        sink.write(w, phase, st.x, st.v, o);
        let len = sink.len;
        self.resume(len);
    }

    /// The buffers cut to the samples written.
    pub(crate) fn finish(mut self) -> Rec {
        let n = self.len;
        for s in [
            &mut self.speed,
            &mut self.phase,
            &mut self.dte,
            &mut self.dte_velocity,
            &mut self.deflection,
            &mut self.elastic,
            &mut self.total,
        ] {
            s.truncate(n);
        }
        self.contact.truncate(n);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{linear_model, params, run_for};
    use super::super::{simulate, OnedParams};
    use super::*;
    use crate::control::Control;

    #[test]
    fn csv_and_series_hold_every_recorded_sample() {
        // 20 mesh cycles at 32 steps = 640 steps; every 10th step recorded: 65 samples, one
        // CSV row each, times 10·Δt apart; 7 f64 series + the contact byte = 57 B per sample.
        let m = linear_model(3.8e8, 0.05, 1000.0, 16);
        let r = simulate(
            &m,
            &run_for(&m, 3000.0, 20.0),
            &OnedParams {
                steps_per_mesh: Some(32.0),
                record: Record {
                    every: 10,
                    ..Record::all()
                },
                ..OnedParams::default()
            },
            &Control::none(),
        )
        .unwrap();
        assert_eq!(r.run.steps, 640);
        assert_eq!(r.samples(), 65);
        assert_eq!(r.bytes_per_sample(), 57);
        // The buffers were sized once before the loop and never grew (a regrowth would at least
        // double the capacity): the hot loop did not allocate for recording.
        assert_eq!(r.mesh_force.capacity(), r.samples());
        assert_eq!(r.contact.capacity(), r.samples());
        assert!(r.envelopes.force_max.capacity() <= r.envelopes.len() + 3);
        let csv = r.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "time_s,speed_rad_s,phase,dte_m,dte_velocity_m_s,deflection_m,elastic_force_N,mesh_force_N,contact"
        );
        assert_eq!(lines.len(), 66);
        let t1: f64 = lines[2].split(',').next().unwrap().parse().unwrap();
        assert!((t1 - 10.0 * r.run.step).abs() < 1e-15);
        let f = r.series(Quantity::MeshForce).unwrap();
        assert_eq!(
            (f.len(), f.unit.as_str(), f.name.as_str()),
            (65, "N", "mesh force")
        );
        assert!((f.x[64] - 640.0 * r.run.step).abs() < 1e-12);
        assert_eq!(
            Quantity::from_name("dte_velocity"),
            Some(Quantity::DteVelocity)
        );

        // Nothing recorded: no series, a time-only CSV, no memory beyond the summaries.
        let r = simulate(
            &m,
            &run_for(&m, 3000.0, 20.0),
            &params(32.0, Record::none()),
            &Control::none(),
        )
        .unwrap();
        assert!(r.series(Quantity::Dte).is_none());
        assert_eq!(r.bytes_per_sample(), 0);
        assert_eq!(r.recorded_bytes(), 0);
        assert!(r.envelopes.is_empty());
        assert!((r.max_force - 1000.0).abs() < 1e-9);
    }
}
