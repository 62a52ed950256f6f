//! What the 1D and 3D time integrators share: the run record (step, step counts, decimation,
//! warnings, how the run stopped), the divergence report, running statistics and the
//! per-mesh-cycle envelope recorder, and the cadence of stop polls and progress reports.
//!
//! Every message about how a run stopped is formatted here, once: [`Divergence`]'s `Display`
//! says what blew up, [`RunRecord::status`] says why the run stopped early. The integrators
//! push the divergence status into the warnings; the bindings show the warnings and, for an
//! interrupted run, the status.

use crate::control::Control;
use crate::series::{fmt_num, Series};
use std::sync::Arc;

/// Long loops poll the stop token and report progress every 2^12 steps.
pub(crate) const POLL_MASK: usize = (1 << 12) - 1;

/// Report `done` of `total` steps of `what`, then poll the stop token: true when the loop must
/// stop (called every [`POLL_MASK`] + 1 steps; one relaxed atomic load without a receiver).
#[inline]
pub(crate) fn poll(control: &Control, what: &str, done: usize, total: usize) -> bool {
    control.report(what, done as u64, total as u64);
    control.is_stopped()
}

/// Where and why a time integration (1D or 3D) stopped because its state diverged.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Divergence {
    /// Time of the first bad step (s).
    pub time: f64,
    /// Speed of the reference shaft then (pinion in 1D, input shaft in 3D) (rad/s).
    pub speed: f64,
    /// What blew up, e.g. "mesh deflection" or "deflection of mesh `m1`".
    pub quantity: String,
    /// Its value (m; NaN or infinite when not finite).
    pub value: f64,
    /// The limit it exceeded (m).
    pub limit: f64,
}

impl std::fmt::Display for Divergence {
    /// "the mesh deflection reached 1.2e-2 m (limit 3e-3 m) at t = 0.0123 s (3000 rpm)".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the {} reached {} m (limit {} m) at t = {} s ({} rpm)",
            self.quantity,
            fmt_num(self.value),
            fmt_num(self.limit),
            fmt_num(self.time),
            fmt_num(self.speed / crate::units::RPM)
        )
    }
}

/// The bookkeeping of one time integration, the same for the 1D and the 3D integrator.
///
/// Samples are recorded at steps 0, `every`, 2·`every`, … (step 0 is the initial state), so
/// sample i is at time i·`every`·`step`.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// Time step (s).
    pub step: f64,
    /// Steps taken (fewer than planned when interrupted or diverged).
    pub steps: usize,
    /// Steps planned for the whole run.
    pub planned_steps: usize,
    /// Steps per period of the fastest mesh at the top speed (1).
    pub steps_per_mesh: f64,
    /// A sample is recorded every `every` steps (≥ 1).
    pub every: usize,
    /// Warnings about the run (coarse step, ignored inputs, lost contact, divergence).
    pub warnings: Vec<String>,
    /// True when the run was stopped by its stop token (the results are partial).
    pub interrupted: bool,
    /// Set when the run stopped because the state diverged (the results are partial).
    pub divergence: Option<Divergence>,
    /// How the step was chosen: automatically from the model (and why) or given.
    pub step_note: String,
    /// The energy balance over the steps taken.
    pub energy: crate::solve::EnergyAudit,
}

impl RunRecord {
    /// A record of a run planned as `planned_steps` steps of `step` (s), recording every
    /// `every`-th step, before any step is taken.
    pub fn new(step: f64, planned_steps: usize, steps_per_mesh: f64, every: usize) -> Self {
        RunRecord {
            step,
            steps: 0,
            planned_steps,
            steps_per_mesh,
            every,
            ..RunRecord::default()
        }
    }

    /// Number of recorded samples per series (1).
    pub fn samples(&self) -> usize {
        self.steps / self.every.max(1) + 1
    }

    /// Times of the recorded samples (s).
    pub fn time(&self) -> Vec<f64> {
        let h = self.step * self.every as f64;
        (0..self.samples()).map(|i| i as f64 * h).collect()
    }

    /// True when the run stopped before its planned end (interrupted or diverged).
    pub fn is_partial(&self) -> bool {
        self.interrupted || self.divergence.is_some()
    }

    /// Why the run stopped early, one sentence; `None` for a complete run. The one place the
    /// interruption and divergence messages are formatted.
    pub fn status(&self) -> Option<String> {
        let (done, planned) = (self.steps, self.planned_steps);
        if let Some(d) = &self.divergence {
            Some(format!(
                "the run diverged after {done} of {planned} steps: {d}; the results stop there"
            ))
        } else if self.interrupted {
            Some(format!(
                "interrupted after {done} of {planned} steps; the results are partial"
            ))
        } else {
            None
        }
    }

    /// Record that the run stopped at divergence `d`, with its status among the warnings.
    pub(crate) fn diverged(&mut self, d: Divergence) {
        self.divergence = Some(d);
        self.warnings.extend(self.status());
    }

    /// True when the run stopped because its state diverged (the results are partial).
    pub fn is_diverged(&self) -> bool {
        self.divergence.is_some()
    }

    /// Store the energy audit, with its warning when the balance misses more than 1 %; a
    /// diverged run's balance is not checked (its divergence is the message).
    pub(crate) fn set_energy(&mut self, audit: crate::solve::EnergyAudit) {
        if self.divergence.is_none() {
            self.warnings.extend(audit.warning());
        }
        self.energy = audit;
    }
}

impl std::fmt::Display for RunRecord {
    /// The status of a partial run, or "complete after N steps".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.status() {
            Some(s) => f.write_str(&s),
            None => write!(f, "complete after {} steps", self.steps),
        }
    }
}

/// Running largest, smallest, sum and sum of squares of one quantity (its unit; squared for
/// `sq`), for per-cycle and per-window statistics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Sum of the values.
    pub sum: f64,
    /// Sum of the squares.
    pub sq: f64,
}

impl Stats {
    /// No value yet: max −∞, min +∞, sums 0.
    pub const EMPTY: Stats = Stats {
        max: f64::NEG_INFINITY,
        min: f64::INFINITY,
        sum: 0.0,
        sq: 0.0,
    };

    /// Add the value `v`.
    #[inline(always)]
    pub fn add(&mut self, v: f64) {
        self.max = self.max.max(v);
        self.min = self.min.min(v);
        self.sum += v;
        self.sq += v * v;
    }

    /// Mean over `n` values.
    pub fn mean(&self, n: f64) -> f64 {
        self.sum / n
    }

    /// Root mean square over `n` values, mean included.
    pub fn rms(&self, n: f64) -> f64 {
        (self.sq / n).sqrt()
    }
}

/// Per-mesh-cycle envelopes of one mesh, from every step: one entry per completed mesh cycle
/// (a trailing partial cycle is dropped). The 1D model also fills the DTE envelopes; the 3D
/// model leaves them empty (its DTE is a probe).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshEnvelopes {
    /// Mesh name (empty for the 1D model).
    pub name: String,
    /// Mean time of the cycle's steps (s).
    pub time: Vec<f64>,
    /// Mean reference speed over the cycle (pinion in 1D, input shaft in 3D) (rad/s).
    pub speed: Vec<f64>,
    /// Largest total mesh force in the cycle (N).
    pub force_max: Vec<f64>,
    /// Smallest total mesh force in the cycle (N).
    pub force_min: Vec<f64>,
    /// RMS of the total mesh force over the cycle's steps, mean included (N).
    pub force_rms: Vec<f64>,
    /// Largest mesh deflection δ in the cycle (m).
    pub deflection_max: Vec<f64>,
    /// Smallest mesh deflection δ in the cycle (m).
    pub deflection_min: Vec<f64>,
    /// RMS of the mesh deflection over the cycle's steps, mean included (m).
    pub deflection_rms: Vec<f64>,
    /// Largest DTE in the cycle (m; 1D only).
    pub dte_max: Vec<f64>,
    /// Smallest DTE in the cycle (m; 1D only).
    pub dte_min: Vec<f64>,
    /// RMS of the DTE over the cycle's steps, mean included (m; 1D only).
    pub dte_rms: Vec<f64>,
}

impl MeshEnvelopes {
    /// Number of completed mesh cycles.
    pub fn len(&self) -> usize {
        self.speed.len()
    }

    /// True when no mesh cycle was completed (or envelopes were not recorded).
    pub fn is_empty(&self) -> bool {
        self.speed.is_empty()
    }

    /// Bytes held by the recorded envelopes (8 per value).
    pub fn bytes(&self) -> usize {
        8 * self
            .columns()
            .iter()
            .map(|(_, _, v)| v.len())
            .sum::<usize>()
            + 8 * (self.time.len() + self.speed.len())
    }

    /// The envelope columns as (script name, unit, values), DTE ones only when recorded.
    pub fn columns(&self) -> Vec<(&'static str, &'static str, &Vec<f64>)> {
        let mut c = vec![
            ("force_max", "N", &self.force_max),
            ("force_min", "N", &self.force_min),
            ("force_rms", "N", &self.force_rms),
            ("deflection_max", "m", &self.deflection_max),
            ("deflection_min", "m", &self.deflection_min),
            ("deflection_rms", "m", &self.deflection_rms),
        ];
        if !self.dte_max.is_empty() {
            c.push(("dte_max", "m", &self.dte_max));
            c.push(("dte_min", "m", &self.dte_min));
            c.push(("dte_rms", "m", &self.dte_rms));
        }
        c
    }

    /// The envelope `name` (e.g. "force_max", "dte_rms") as a series over speed (rad/s).
    pub fn column(&self, name: &str) -> Option<Series> {
        let (_, unit, y) = self.columns().into_iter().find(|c| c.0 == name)?;
        let label = name.replace("force", "mesh force").replace('_', " ");
        let label = if self.name.is_empty() {
            label
        } else {
            format!("{label} `{}`", self.name)
        };
        Some(Series {
            name: label,
            unit: unit.to_string(),
            x_name: "speed".into(),
            x_unit: "rad/s".into(),
            x: Arc::new(self.speed.clone()),
            y: Arc::new(y.clone()),
        })
    }

    /// Every recorded envelope as a series over speed (rad/s), e.g. "mesh force max `m1`".
    pub fn series(&self) -> Vec<Series> {
        self.columns()
            .iter()
            .filter_map(|(n, _, _)| self.column(n))
            .collect()
    }
}

/// Running statistics of one mesh over one mesh cycle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CycleStats {
    /// Steps added (1).
    pub n: f64,
    /// Sum of the step times (s).
    pub t: f64,
    /// Sum of the speeds (rad/s).
    pub w: f64,
    /// Total mesh force (N).
    pub force: Stats,
    /// Mesh deflection (m).
    pub deflection: Stats,
    /// DTE (m).
    pub dte: Stats,
}

impl CycleStats {
    /// No step yet.
    pub const EMPTY: CycleStats = CycleStats {
        n: 0.0,
        t: 0.0,
        w: 0.0,
        force: Stats::EMPTY,
        deflection: Stats::EMPTY,
        dte: Stats::EMPTY,
    };

    /// Add a step at time `t` (s), speed `w` (rad/s) with force `f` (N), deflection `d` (m)
    /// and DTE `x` (m).
    #[inline(always)]
    pub fn add(&mut self, t: f64, w: f64, f: f64, d: f64, x: f64) {
        self.n += 1.0;
        self.t += t;
        self.w += w;
        self.force.add(f);
        self.deflection.add(d);
        self.dte.add(x);
    }
}

/// Records [`MeshEnvelopes`] in a step loop: capacity for every cycle of the run is reserved
/// up front and a cycle beyond it is dropped, so the loop never allocates.
pub(crate) struct EnvelopeRecorder {
    on: bool,
    index: f64,
    cycle: CycleStats,
    env: MeshEnvelopes,
}

impl EnvelopeRecorder {
    /// A recorder for mesh `name` (`on` false: records nothing) with room for `cycles` cycles,
    /// DTE envelopes when `with_dte`, seeded with step 0 at time 0, speed `w0` (rad/s), force
    /// `f0` (N), deflection `d0` (m) and DTE `x0` (m) in cycle 0.
    pub fn new(name: &str, on: bool, with_dte: bool, cycles: usize, step0: [f64; 4]) -> Self {
        let cap = if on { cycles } else { 0 };
        let v = || Vec::with_capacity(cap);
        let dte = || Vec::with_capacity(if with_dte { cap } else { 0 });
        let mut cycle = CycleStats::EMPTY;
        let [w0, f0, d0, x0] = step0;
        cycle.add(0.0, w0, f0, d0, x0);
        EnvelopeRecorder {
            on,
            index: 0.0,
            cycle,
            env: MeshEnvelopes {
                name: name.to_string(),
                time: v(),
                speed: v(),
                force_max: v(),
                force_min: v(),
                force_rms: v(),
                deflection_max: v(),
                deflection_min: v(),
                deflection_rms: v(),
                dte_max: dte(),
                dte_min: dte(),
                dte_rms: dte(),
            },
        }
    }

    /// True when the recorder records (envelopes were asked for).
    pub fn is_on(&self) -> bool {
        self.on
    }

    /// Add the step at time `t` (s) in mesh cycle `cycle` (its whole number of cycles), speed
    /// `w` (rad/s), force `f` (N), deflection `d` (m), DTE `x` (m); a new cycle closes the last.
    #[inline(always)]
    pub fn add(&mut self, cycle: f64, t: f64, w: f64, f: f64, d: f64, x: f64) {
        if !self.on {
            return;
        }
        if cycle != self.index {
            self.close();
            self.cycle = CycleStats::EMPTY;
            self.index = cycle;
        }
        self.cycle.add(t, w, f, d, x);
    }

    /// Append the open cycle (within the reserved capacity).
    fn close(&mut self) {
        let (c, e) = (&self.cycle, &mut self.env);
        if c.n == 0.0 || e.time.len() == e.time.capacity() {
            return;
        }
        let n = c.n;
        e.time.push(c.t / n);
        e.speed.push(c.w / n);
        e.force_max.push(c.force.max);
        e.force_min.push(c.force.min);
        e.force_rms.push(c.force.rms(n));
        e.deflection_max.push(c.deflection.max);
        e.deflection_min.push(c.deflection.min);
        e.deflection_rms.push(c.deflection.rms(n));
        if e.dte_max.capacity() > e.dte_max.len() {
            e.dte_max.push(c.dte.max);
            e.dte_min.push(c.dte.min);
            e.dte_rms.push(c.dte.rms(n));
        }
    }

    /// The completed cycles (the open one is dropped).
    pub fn finish(self) -> MeshEnvelopes {
        self.env
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_is_formatted_once_and_names_the_stop() {
        let mut r = RunRecord::new(1e-5, 1000, 32.0, 10);
        r.steps = 1000;
        assert_eq!(r.status(), None);
        assert_eq!(r.to_string(), "complete after 1000 steps");
        assert_eq!(r.samples(), 101);
        assert!((r.time()[100] - 1e-2).abs() < 1e-15);
        r.steps = 400;
        r.interrupted = true;
        assert_eq!(
            r.status().unwrap(),
            "interrupted after 400 of 1000 steps; the results are partial"
        );
        r.interrupted = false;
        r.diverged(Divergence {
            time: 4e-3,
            speed: 3000.0 * crate::units::RPM,
            quantity: "mesh deflection".into(),
            value: 1.5e-2,
            limit: 3e-3,
        });
        assert!(r.is_partial());
        assert_eq!(r.warnings.len(), 1);
        assert_eq!(
            r.warnings[0],
            "the run diverged after 400 of 1000 steps: the mesh deflection reached 0.015 m (limit 0.003 m) at t = 0.004 s (3000 rpm); the results stop there"
        );
        assert_eq!(r.to_string(), r.warnings[0]);
    }

    #[test]
    fn recorder_closes_whole_cycles_within_its_capacity() {
        // Cycle 0 holds step 0 and steps 1–3, cycle 1 steps 4–7; cycle 2 (step 8) stays open.
        let mut r = EnvelopeRecorder::new("m", true, true, 3, [1.0, 0.0, 0.0, 0.0]);
        for s in 1..=8 {
            let f = s as f64;
            r.add((s / 4) as f64, f, 1.0, f, -f, 2.0 * f);
        }
        let e = r.finish();
        assert_eq!(e.len(), 2);
        assert_eq!((e.force_max[0], e.force_min[0]), (3.0, 0.0));
        assert!((e.force_rms[0] - (14.0f64 / 4.0).sqrt()).abs() < 1e-15);
        assert_eq!((e.deflection_max[1], e.deflection_min[1]), (-4.0, -7.0));
        assert_eq!(e.dte_max[1], 14.0);
        assert_eq!(e.time[1], 5.5);
        assert_eq!(e.column("force_max").unwrap().name, "mesh force max `m`");
        assert_eq!(e.series().len(), 9);
        // No DTE, capacity for one cycle: the second is dropped rather than allocated.
        let mut r = EnvelopeRecorder::new("", true, false, 1, [1.0, 0.0, 0.0, 0.0]);
        for s in 1..=8 {
            r.add((s / 4) as f64, s as f64, 1.0, 1.0, 1.0, 1.0);
        }
        let e = r.finish();
        assert_eq!((e.len(), e.dte_max.len(), e.series().len()), (1, 0, 6));
        assert_eq!(e.column("deflection_rms").unwrap().name, "deflection rms");
    }
}
