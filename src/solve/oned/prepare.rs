//! The model prepared for the hot loop: stiffness and excitation laws with tables pre-sliced
//! at a constant torque (or interpolated in torque each step when it varies), and constants;
//! and a run prepared for its step loop ([`Prepared`]: plan, checks, initial state).

use super::fdf::FdfMesh;
use super::newmark::{
    check_params, coarse_warning, divergence_limit, input_warnings, mesh_law, plan,
    static_deflection, Coef, InitialState, OnedParams, Out, State, MAX_SAMPLES,
};
use super::{Excitation, MeshLaw, MeshStiffness, OnedError, OnedModel};
use crate::solve::contact::Prev;
use crate::solve::run::RunRecord;
use crate::solve::steps::{self, StepChoice};
use crate::sweep::{SpeedClock, SpeedProfile};
use crate::table::{periodic_lerp, periodic_lerp_slope, PhaseTable};
use std::f64::consts::PI;

/// A stiffness law prepared for the hot loop.
#[derive(Clone, Debug)]
pub(crate) enum Law {
    /// Constant (N/m).
    Const(f64),
    /// One row over phase (torque constant or irrelevant).
    Row(Vec<f64>),
    /// Full table, interpolated in torque each step.
    Table(PhaseTable),
    /// Phase-independent but torque-dependent (the mean of a table at each torque row).
    Torque(Vec<f64>, Vec<f64>),
}

/// Linear interpolation in `(xs, ys)`, clamped at both ends.
#[inline]
fn clamped_lerp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 1 || x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let j = xs.partition_point(|&v| v <= x) - 1;
    ys[j] + (ys[j + 1] - ys[j]) * (x - xs[j]) / (xs[j + 1] - xs[j])
}

impl Law {
    pub(crate) fn new(k: &MeshStiffness, mean_only: bool, torque: Option<f64>) -> Law {
        match (k, mean_only, torque) {
            (MeshStiffness::Constant(v), _, _) => Law::Const(*v),
            (MeshStiffness::Table(t), true, Some(tq)) => Law::Const(t.mean_at(tq)),
            (MeshStiffness::Table(t), true, None) => Law::Torque(
                t.torques.clone(),
                (0..t.torque_count())
                    .map(|j| t.row(j).iter().sum::<f64>() / t.n as f64)
                    .collect(),
            ),
            (MeshStiffness::Table(t), false, Some(tq)) => Law::Row(t.at_torque(tq)),
            (MeshStiffness::Table(t), false, None) => {
                if t.torque_count() == 1 {
                    Law::Row(t.row(0).to_vec())
                } else {
                    Law::Table(t.clone())
                }
            }
        }
    }

    /// Stiffness at mesh phase `phase` and torque `torque` (N/m).
    #[inline(always)]
    pub(crate) fn eval(&self, phase: f64, torque: f64) -> f64 {
        match self {
            Law::Const(k) => *k,
            Law::Row(r) => row_lerp(r, phase),
            Law::Table(t) => t.eval(phase, torque),
            Law::Torque(ts, ks) => clamped_lerp(ts, ks, torque),
        }
    }
}

/// Sample index and fraction of a phase ≥ 0 in a periodic row of `n` samples. Truncation, not
/// `floor` (a libm call on baseline x86-64), because this runs every step.
#[inline(always)]
fn index(n: usize, phase: f64) -> (usize, f64) {
    let s = phase * n as f64;
    // On [0, 2⁶³) (every step: the phase is below 1) the signed conversions give exactly the
    // unsigned ones, in one instruction each instead of about ten and five on x86-64.
    let (i, fi) = if (0.0..9_223_372_036_854_775_808.0).contains(&s) {
        let i = s as i64;
        (i as usize, i as f64)
    } else {
        let i = s as usize;
        (i, i as f64)
    };
    let f = s - fi;
    (if i < n { i } else { i % n }, f)
}

/// Periodic linear interpolation of `row` at `phase` (any real; fast for phase ≥ 0); the same
/// values as [`periodic_lerp`].
#[inline(always)]
fn row_lerp(row: &[f64], phase: f64) -> f64 {
    if phase < 0.0 {
        return periodic_lerp(row, phase);
    }
    let n = row.len();
    let (i0, f) = index(n, phase);
    let i1 = if i0 + 1 == n { 0 } else { i0 + 1 };
    row[i0] + f * (row[i1] - row[i0])
}

/// A flank's stiffness k(φ, T) as the step loop evaluates it (N/m), so that the loop can be
/// compiled for one stiffness row alone ([`RowFlank`]) or for any prepared law (`&Law`).
pub(crate) trait Flank: Copy {
    /// Stiffness at mesh phase `phase` ≥ 0 and torque `torque` (N·m) (N/m).
    fn k(self, phase: f64, torque: f64) -> f64;
}

/// One stiffness row over phase (N/m), interpolated as [`Law::Row`] is.
#[derive(Clone, Copy)]
pub(crate) struct RowFlank<'a>(pub &'a [f64]);

impl Flank for RowFlank<'_> {
    #[inline(always)]
    fn k(self, phase: f64, _torque: f64) -> f64 {
        row_lerp(self.0, phase)
    }
}

impl Flank for &Law {
    #[inline(always)]
    fn k(self, phase: f64, torque: f64) -> f64 {
        self.eval(phase, torque)
    }
}

/// The STE displacement excitation prepared for the hot loop (zero-mean rows).
#[derive(Clone, Debug)]
pub(crate) enum Exc {
    /// No displacement excitation.
    None,
    /// One zero-mean row (m).
    Row(Vec<f64>),
    /// Zero-mean rows at ascending torques (N·m), interpolated in torque.
    Table(Vec<f64>, Vec<Vec<f64>>),
}

impl Exc {
    fn new(ste: &PhaseTable, torque: Option<f64>) -> Exc {
        let zero_mean = |row: Vec<f64>| {
            let m = row.iter().sum::<f64>() / row.len() as f64;
            row.into_iter().map(|v| v - m).collect::<Vec<f64>>()
        };
        match torque {
            Some(tq) => Exc::Row(zero_mean(ste.at_torque(tq))),
            None if ste.torque_count() == 1 => Exc::Row(zero_mean(ste.row(0).to_vec())),
            None => Exc::Table(
                ste.torques.clone(),
                (0..ste.torque_count())
                    .map(|j| zero_mean(ste.row(j).to_vec()))
                    .collect(),
            ),
        }
    }

    /// `(e (m), de/dφ (m per mesh period))` at `phase` and `torque` (N·m).
    #[inline(always)]
    pub(crate) fn eval(&self, phase: f64, torque: f64) -> (f64, f64) {
        match self {
            Exc::None => (0.0, 0.0),
            Exc::Row(r) => periodic_lerp_slope(r, phase),
            Exc::Table(ts, rows) => {
                let n = ts.len();
                if torque <= ts[0] {
                    return periodic_lerp_slope(&rows[0], phase);
                }
                if torque >= ts[n - 1] {
                    return periodic_lerp_slope(&rows[n - 1], phase);
                }
                let j = ts.partition_point(|&v| v <= torque) - 1;
                let f = (torque - ts[j]) / (ts[j + 1] - ts[j]);
                let (a, da) = periodic_lerp_slope(&rows[j], phase);
                let (b, db) = periodic_lerp_slope(&rows[j + 1], phase);
                (a + f * (b - a), da + f * (db - da))
            }
        }
    }

    /// Largest |e| (m).
    fn max_abs(&self) -> f64 {
        match self {
            Exc::None => 0.0,
            Exc::Row(r) => r.iter().fold(0.0, |m, v| m.max(v.abs())),
            Exc::Table(_, rows) => rows.iter().flatten().fold(0.0, |m, v| m.max(v.abs())),
        }
    }
}

/// A validated model prepared for integration: constants and hot-loop laws.
#[derive(Clone, Debug)]
pub(crate) struct Mesh {
    /// Equivalent mass (kg).
    pub m: f64,
    /// Damping coefficient (N·s/m).
    pub c: f64,
    /// Dead-zone half-width (m).
    pub b: f64,
    /// Pinion base radius (m).
    pub r_b1: f64,
    /// Pinion teeth.
    pub teeth: u32,
    /// Drive-flank stiffness.
    pub kd: Law,
    /// Back-flank stiffness.
    pub kb: Law,
    /// Displacement excitation.
    pub exc: Exc,
    /// The torque when it is constant (N·m).
    pub const_torque: Option<f64>,
    /// Smallest and largest stiffness over both flanks (N/m).
    pub k_range: (f64, f64),
    /// Largest |e| (m).
    pub e_max: f64,
    /// The FDF law when the model uses it (THEORY.md §A.9); `kd`, `kb` are then unused.
    pub fdf: Option<FdfMesh>,
    /// Tooth friction prepared for the loop (THEORY.md §A.11).
    pub fric: Option<FricRows>,
}

/// Tooth friction prepared for the hot loop: rows over
/// [`crate::solve::friction::PHASE_SAMPLES`] phases.
#[derive(Clone, Debug)]
pub(crate) struct FricRows {
    /// Per phase sample: the friction factor Λ(φ) of the DTE equation (1) and the sliding-loss
    /// length L(φ) (m; the loss is N·(ω1 + ω2)·L), interleaved so one lookup reads both.
    pub rows: Vec<[f64; 2]>,
    /// (ω1 + ω2)/ω1 = 1 + r_b1/r_b2 (1).
    pub speed_sum: f64,
}

impl Mesh {
    /// The friction factor Λ(φ) at mesh phase `phase` (1; 0 without friction).
    #[inline(always)]
    pub(crate) fn friction_factor(&self, phase: f64) -> f64 {
        self.friction_rows(phase).0
    }

    /// `(Λ(φ) (1), L(φ) (m))` at mesh phase `phase` ≥ 0; zeros without friction.
    #[inline(always)]
    pub(crate) fn friction_rows(&self, phase: f64) -> (f64, f64) {
        match &self.fric {
            Some(f) => {
                let n = f.rows.len();
                let (i0, t) = index(n, phase);
                let i1 = if i0 + 1 == n { 0 } else { i0 + 1 };
                let (a, b) = (f.rows[i0], f.rows[i1]);
                (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            }
            None => (0.0, 0.0),
        }
    }

    /// The friction force Λ·f of the DTE equation for the elastic force `elastic` (N) on
    /// branch `contact` at `phase` (N): friction acts on the drive flank only (§A.11).
    pub(crate) fn friction_force(&self, phase: f64, elastic: f64, contact: i8) -> f64 {
        if contact == 1 {
            self.friction_factor(phase) * elastic
        } else {
            0.0
        }
    }

    /// True when the model has an STE displacement excitation.
    pub(crate) fn has_excitation(&self) -> bool {
        !matches!(self.exc, Exc::None)
    }

    /// The contact mode √(k_max/m_eq) with the stiffest flank value (rad/s).
    pub(crate) fn contact_mode(&self) -> f64 {
        (self.k_range.1 / self.m).sqrt()
    }

    /// Validate `model` and prepare it.
    pub(crate) fn new(model: &OnedModel) -> Result<Mesh, OnedError> {
        model.validate()?;
        let const_torque = model.torque.is_constant().then(|| model.torque.torque(0.0));
        let mean_only = model.excitation == Excitation::Ste;
        let back = model.back_stiffness.as_ref().unwrap_or(&model.stiffness);
        let exc = match (&model.ste, model.excitation) {
            (Some(ste), Excitation::Ste | Excitation::Both) => Exc::new(ste, const_torque),
            _ => Exc::None,
        };
        let (d0, d1) = model.stiffness.range();
        let (b0, b1) = back.range();
        let fdf = match &model.law {
            MeshLaw::Fdf(law) => Some(FdfMesh::new(
                law,
                model
                    .back_stiffness
                    .as_ref()
                    .map(|k| Law::new(k, false, const_torque)),
            )),
            _ => None,
        };
        // The FDF's stiffness range is that of its segment slopes (the step and the divergence
        // limit follow the stiffest and the softest segment).
        let k_range = match &fdf {
            Some(f) => f.slope_range((b0, b1)),
            None => (d0.min(b0), d1.max(b1)),
        };
        Ok(Mesh {
            m: model.equivalent_mass(),
            c: model.damping_coefficient(),
            b: 0.5 * model.backlash,
            r_b1: model.base_radius1,
            teeth: model.teeth1,
            kd: Law::new(&model.stiffness, mean_only, const_torque),
            kb: Law::new(back, mean_only, const_torque),
            e_max: exc.max_abs(),
            exc,
            const_torque,
            k_range,
            fdf,
            fric: model.friction.as_ref().map(|f| {
                let (lam, loss) = f.oned_rows(model.inertia1, model.inertia2);
                FricRows {
                    rows: lam.into_iter().zip(loss).map(|(l, s)| [l, s]).collect(),
                    speed_sum: 1.0 + model.base_radius1 / model.base_radius2,
                }
            }),
        })
    }

    /// With the FDF law, set the segment, potential and law flag of `st` from its deflection
    /// `st.prev.r` at `phase` and `torque` (N·m); nothing otherwise.
    pub(crate) fn set_fdf_state(&self, st: &mut State, phase: f64, torque: f64) {
        if let Some(fdf) = &self.fdf {
            let p = fdf.state(st.prev.r, phase, torque, self.b);
            (st.seg, st.v_mesh, st.fdf) = (p.s, p.v, true);
        }
    }
}

/// A validated run ready to step: the plan, the prepared mesh, the initial state and limits.
pub(crate) struct Prepared<'a> {
    /// The model.
    pub model: &'a OnedModel,
    /// The speed profile.
    pub speed: &'a SpeedProfile,
    /// The model prepared for the hot loop.
    pub mesh: Mesh,
    /// Newmark coefficients of the step.
    pub coef: Coef,
    /// The run record so far: step, plan, decimation, warnings on the inputs.
    pub run: RunRecord,
    /// Samples per recorded series.
    pub samples: usize,
    /// True when any series is recorded.
    pub any_series: bool,
    /// Mesh cycles of the whole run.
    pub total_cycles: f64,
    /// Initial speed (rad/s).
    pub w0: f64,
    /// Initial state (m, m/s, m/s²).
    pub st0: State,
    /// Initial mesh deflection, forces and contact state.
    pub out0: Out,
    /// Divergence limit on |δ| (m).
    pub limit: f64,
    /// How the step was chosen.
    pub choice: StepChoice,
}

impl<'a> Prepared<'a> {
    /// Validate the inputs, plan the steps, check the recording size and set the initial state.
    pub(crate) fn new(
        model: &'a OnedModel,
        speed: &'a SpeedProfile,
        params: &OnedParams,
    ) -> Result<Self, OnedError> {
        speed.validate()?;
        check_params(params)?;
        let mesh = Mesh::new(model)?;
        let choice = steps::choose(
            params.steps_per_mesh,
            mesh.contact_mode(),
            mesh.teeth as f64 * speed.max_speed() / (2.0 * PI),
            speed.max_speed(),
            "the mesh",
        );
        let spm = choice.spm;
        let (n_steps, dt) = plan(speed, mesh.teeth, spm);
        let every = params.record.every;
        let r = &params.record;
        let any_series = r.speed
            || r.phase
            || r.dte
            || r.dte_velocity
            || r.deflection
            || r.elastic_force
            || r.mesh_force
            || r.contact;
        let samples = (n_steps / every) as u64 + 1;
        if any_series && samples > MAX_SAMPLES {
            return Err(OnedError::TooManySamples {
                what: "samples per series",
                samples,
                steps: n_steps as u64,
                limit: MAX_SAMPLES,
                hint: "record every n-th step with a larger `every`",
            });
        }
        let n_series = [
            r.speed,
            r.phase,
            r.dte,
            r.dte_velocity,
            r.deflection,
            r.elastic_force,
            r.mesh_force,
            r.contact,
        ]
        .iter()
        .filter(|b| **b)
        .count();
        // Each recorded series keeps one f64 per sample, plus the shared time axis; the speed
        // record holds two shafts, so count it twice.
        let per_sample = (n_series + usize::from(r.speed) + 1) as f64 * 8.0;
        if any_series {
            crate::limits::check(
                &format!("1D run: {samples} samples × {} recorded series ({n_steps} steps)", n_series),
                samples as f64 * per_sample,
                "record every n-th step with a larger `every`, fewer series with `record`, or a shorter run",
            )
            .map_err(OnedError::Budget)?;
        }
        let total_cycles = mesh.teeth as f64 / (2.0 * PI) * speed.angle(speed.duration());
        if r.envelopes && total_cycles > MAX_SAMPLES as f64 {
            return Err(OnedError::TooManySamples {
                what: "mesh-cycle envelopes",
                samples: total_cycles as u64,
                steps: n_steps as u64,
                limit: MAX_SAMPLES,
                hint: "switch the envelopes off",
            });
        }
        let mut run = RunRecord::new(dt, n_steps, spm, every);
        run.warnings = coarse_warning(spm, speed.max_speed()).into_iter().collect();
        run.warnings.extend(choice.warning.clone());
        run.warnings.extend(input_warnings(model));
        run.step_note = choice.note.clone();

        // Initial state at t = 0 (θ1 = 0, φ = 0).
        let zf = mesh.teeth as f64 / (2.0 * PI);
        let (_, w0, _) = SpeedClock::new(speed).at(0.0);
        let tq0 = mesh
            .const_torque
            .unwrap_or_else(|| model.torque.torque(0.0));
        let f0 = tq0 * (1.0 / mesh.r_b1);
        let (e0, de0) = mesh.exc.eval(0.0, tq0);
        let edot0 = de0 * zf * w0;
        let (x0, v0) = match params.initial {
            InitialState::Static => (e0 + static_deflection(&mesh, 0.0, tq0, f0), edot0),
            InitialState::Given { dte, velocity } => (dte, velocity),
        };
        let (el0, c0) = mesh_law(&mesh, x0 - e0, 0.0, tq0);
        let fl0 = mesh.friction_force(0.0, el0, c0);
        let mut st0 = State {
            x: x0,
            v: v0,
            a: (f0 - el0 - fl0 - mesh.c * (v0 - edot0)) / mesh.m,
            prev: Prev {
                r: x0 - e0,
                f: el0,
                s: c0,
            },
            q: 0.0,
            e: e0,
            edot: edot0,
            force: f0,
            fl: fl0,
            ..State::default()
        };
        mesh.set_fdf_state(&mut st0, 0.0, tq0);
        let out0 = Out {
            delta: x0 - e0,
            elastic: el0,
            total: el0 + mesh.c * (v0 - edot0),
            contact: c0,
            loss: 0.0,
        };
        let limit = {
            let (lo, hi) = model.torque.range();
            divergence_limit(&mesh, lo.abs().max(hi.abs()) / mesh.r_b1, x0)
        };
        let coef = Coef::new(&mesh, dt);
        Ok(Prepared {
            model,
            speed,
            mesh,
            coef,
            run,
            samples: samples as usize,
            any_series,
            total_cycles,
            w0,
            st0,
            out0,
            limit,
            choice,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_interpolation_of_prepared_laws_matches_the_table() {
        // Rows at 0 and 100 N·m; at 25 N·m every prepared form must equal the table's own
        // torque interpolation (exact: linear in rows, and the mean/zero-mean are linear too).
        let t = PhaseTable::new(
            vec![0.0, 100.0],
            4,
            vec![1.0, 2.0, 3.0, 2.0, 3.0, 3.0, 7.0, 3.0],
        )
        .unwrap();
        let k = MeshStiffness::Table(t.clone());
        let full = Law::new(&k, false, None);
        let mean = Law::new(&k, true, None);
        let sliced = Law::new(&k, false, Some(25.0));
        for &p in &[0.0, 0.3, 0.5, 0.9] {
            assert!((full.eval(p, 25.0) - t.eval(p, 25.0)).abs() < 1e-15);
            assert!((sliced.eval(p, 99.0) - t.eval(p, 25.0)).abs() < 1e-15);
        }
        assert!((mean.eval(0.7, 25.0) - t.mean_at(25.0)).abs() < 1e-15);
        // The truncating row interpolation equals the shared periodic one, wrapping included.
        let r = t.at_torque(25.0);
        for &p in &[0.0, 0.124, 0.5, 0.99, 1.0, 1.3, 7.875, -0.2] {
            assert!(
                (row_lerp(&r, p) - periodic_lerp(&r, p)).abs() < 1e-12,
                "{p}"
            );
            assert!(
                (periodic_lerp_slope(&r, p).0 - periodic_lerp(&r, p)).abs() < 1e-12,
                "{p}"
            );
        }
        let e = Exc::new(&t, None);
        // At 25 N·m the row is (1.5, 2.25, 4, 2.25), mean 2.5: zero-mean value at φ = 0.5 is 1.5.
        // Segment slopes (per sample) 0.75, 1.75, −1.75, −0.75. At mid-segment φ = 0.375 the
        // averaged slope is the segment's, 1.75·4 = 7 per period; at φ = 0.3 (s = 1.2) it is
        // (0.3·0.75 + 0.7·1.75)·4 = 5.8; at the node φ = 0.5 the mean of 1.75 and −1.75, zero.
        let (v, s0) = e.eval(0.5, 25.0);
        assert!((v - 1.5).abs() < 1e-15 && s0.abs() < 1e-12, "{v} {s0}");
        assert!((e.eval(0.375, 25.0).1 - 7.0).abs() < 1e-12);
        assert!((e.eval(0.3, 25.0).1 - 5.8).abs() < 1e-12);
        // Wrapping round: at φ = 0 the slopes −0.75 (last segment) and 0.75 average to zero.
        assert!(e.eval(0.0, 25.0).1.abs() < 1e-12);
        // Zero-mean rows (−1, 0, 1, 0) and (−1, −1, 3, −1): the largest |e| is 3.
        assert!((e.max_abs() - 3.0).abs() < 1e-15);
    }
}
