//! Steady-state response at a list of constant speeds, with continuation.
//!
//! Each speed is integrated at constant speed for `settle_cycles` mesh periods (transient, not
//! measured) and then `measure_cycles` mesh periods (measured), with exactly `steps_per_mesh`
//! steps per mesh period, so the mesh phase is i/steps_per_mesh exactly and the measure window
//! holds whole periods. The state (DTE and its velocity) carries over from one speed to the next
//! — the acceleration is recomputed from the equation of motion at the new speed — so a list
//! swept up and then down follows each branch of a multivalued response: jumps and hysteresis
//! show as in a slow physical sweep. The first speed starts at static equilibrium.

use super::newmark::{
    divergence_limit, dynamic_factor, impact_warning, input_warnings, mesh_law, static_deflection,
    step_warnings, Coef, State, Sums,
};
use super::prepare::Mesh;
use super::results::Divergence;
use super::{OnedError, OnedModel};
use crate::control::Control;
use crate::series::Series;
use crate::solve::contact::Prev;
use crate::solve::run::{Stats, POLL_MASK};
use std::f64::consts::PI;

/// Steady-state response per speed (one entry per speed computed, in the order given).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SteadyResults {
    /// Pinion speeds (rad/s).
    pub speed: Vec<f64>,
    /// Largest total mesh force in the measure window (N).
    pub force_max: Vec<f64>,
    /// Smallest total mesh force in the measure window (N).
    pub force_min: Vec<f64>,
    /// RMS of the total mesh force over the window, mean included (N).
    pub force_rms: Vec<f64>,
    /// Largest DTE in the window (m).
    pub dte_max: Vec<f64>,
    /// Smallest DTE in the window (m).
    pub dte_min: Vec<f64>,
    /// RMS of the DTE over the window, mean included (m).
    pub dte_rms: Vec<f64>,
    /// Dynamic factor: largest total mesh force / static force (min/F when F < 0) (1).
    pub dynamic_factor: Vec<f64>,
    /// Share of the window without contact (0–1).
    pub contact_loss_share: Vec<f64>,
    /// Share of the window in back contact (0–1).
    pub back_contact_share: Vec<f64>,
    /// Static mesh force T/r_b1 (N).
    pub static_force: f64,
    /// Steps per mesh period.
    pub steps_per_mesh: usize,
    /// Warnings about the run.
    pub warnings: Vec<String>,
    /// True when stopped by the stop token (fewer speeds than asked).
    pub interrupted: bool,
    /// Set when the state diverged (fewer speeds than asked).
    pub divergence: Option<Divergence>,
}

impl SteadyResults {
    /// Peak-to-peak DTE per speed (m).
    pub fn dte_ptp(&self) -> Vec<f64> {
        self.dte_max
            .iter()
            .zip(&self.dte_min)
            .map(|(a, b)| a - b)
            .collect()
    }

    /// The per-speed quantities as series over speed (rad/s).
    pub fn series(&self) -> Vec<Series> {
        let x = std::sync::Arc::new(self.speed.clone());
        let mk = |name: &str, unit: &str, y: Vec<f64>| Series {
            name: name.to_string(),
            unit: unit.to_string(),
            x_name: "speed".to_string(),
            x_unit: "rad/s".to_string(),
            x: x.clone(),
            y: std::sync::Arc::new(y),
        };
        vec![
            mk("mesh force max", "N", self.force_max.clone()),
            mk("mesh force min", "N", self.force_min.clone()),
            mk("mesh force rms", "N", self.force_rms.clone()),
            mk("dte max", "m", self.dte_max.clone()),
            mk("dte min", "m", self.dte_min.clone()),
            mk("dte rms", "m", self.dte_rms.clone()),
            mk("dte ptp", "m", self.dte_ptp()),
            mk("dynamic factor", "", self.dynamic_factor.clone()),
            mk("contact loss share", "", self.contact_loss_share.clone()),
            mk("back contact share", "", self.back_contact_share.clone()),
        ]
    }
}

/// Steady-state response of `model` at each speed of `speeds` (rad/s), in order, continuing
/// from the previous speed's state (see the module documentation). The torque must be constant.
///
/// `control`'s stop token is polled before each speed and every 4096 steps; progress
/// ("steady", speeds done of the speeds asked) is reported after each speed.
pub fn steady(
    model: &OnedModel,
    speeds: &[f64],
    settle_cycles: usize,
    measure_cycles: usize,
    steps_per_mesh: usize,
    control: &Control,
) -> Result<SteadyResults, OnedError> {
    let mesh = Mesh::new(model)?;
    let Some(tq) = mesh.const_torque else {
        let (min, max) = model.torque.range();
        return Err(OnedError::SteadyTorque { min, max });
    };
    if let Some((index, &value)) = speeds
        .iter()
        .enumerate()
        .find(|(_, w)| !(w.is_finite() && **w > 0.0))
    {
        return Err(OnedError::SteadySpeed { index, value });
    }
    if measure_cycles == 0 {
        return Err(OnedError::Param {
            what: "measure_cycles",
            value: 0.0,
            range: "≥ 1 mesh period",
        });
    }
    if !(1..=100_000).contains(&steps_per_mesh) {
        return Err(OnedError::Param {
            what: "steps_per_mesh",
            value: steps_per_mesh as f64,
            range: "1–100000 steps per mesh period",
        });
    }
    let spm = steps_per_mesh;
    let zf = mesh.teeth as f64 / (2.0 * PI);
    let force = tq / mesh.r_b1;
    let mut out = SteadyResults {
        static_force: force,
        steps_per_mesh: spm,
        ..SteadyResults::default()
    };
    if let Some(w_min) = speeds.iter().copied().reduce(f64::min) {
        let w_max = speeds.iter().copied().fold(w_min, f64::max);
        out.warnings = step_warnings(&mesh, 1.0 / (zf * w_min * spm as f64), spm as f64, w_max);
    }
    out.warnings.extend(input_warnings(model));
    let x0 = static_deflection(&mesh, 0.0, tq, force) + mesh.exc.eval(0.0, tq).0;
    let limit = divergence_limit(&mesh, force, x0);
    let mut st = State {
        x: x0,
        ..State::default()
    };
    let mut first = true;
    let mut open_steps = 0usize;
    let (settle, total) = (settle_cycles * spm, (settle_cycles + measure_cycles) * spm);

    control.report("steady", 0, speeds.len() as u64);
    'speeds: for (done, &w) in speeds.iter().enumerate() {
        if control.is_stopped() {
            out.interrupted = true;
            break;
        }
        let rate = zf * w;
        let dt = 1.0 / (rate * spm as f64);
        let coef = Coef::new(&mesh, dt);
        // The steady sweep reports no energy audit: the step's sums are not read.
        let mut sums = Sums::default();
        let (e, de) = mesh.exc.eval(0.0, tq);
        if first {
            st.v = de * rate; // at rest relative to the STE
            first = false;
        }
        let (el, contact) = mesh_law(&mesh, st.x - e, 0.0, tq);
        // Restart the recursion from the physical acceleration at the new step (q = 0, §E.4).
        st.fl = mesh.friction_force(0.0, el, contact);
        st.a = (force - el - st.fl - mesh.c * (st.v - de * rate)) / mesh.m;
        st.q = 0.0;
        st.prev = Prev {
            r: st.x - e,
            f: el,
            s: contact,
        };
        (st.e, st.edot, st.force) = (e, de * rate, force);
        mesh.set_fdf_state(&mut st, 0.0, tq);

        let (mut f_stats, mut x_stats) = (Stats::EMPTY, Stats::EMPTY);
        let (mut n_free, mut n_back) = (0usize, 0usize);
        let mut k = 0usize; // step within the mesh period
        for j in 1..=total {
            k += 1;
            if k == spm {
                k = 0;
            }
            let phase = k as f64 / spm as f64;
            let o = match &mesh.fdf {
                Some(fdf) if mesh.fric.is_some() => {
                    coef.step_fdf::<true, true>(&mesh, fdf, &mut st, &mut sums, phase, tq, force)
                }
                Some(fdf) => {
                    coef.step_fdf::<true, false>(&mesh, fdf, &mut st, &mut sums, phase, tq, force)
                }
                None if mesh.fric.is_some() => {
                    coef.step::<true, true, true>(&mesh, &mut st, &mut sums, phase, rate, tq, force)
                }
                None => coef
                    .step::<true, true, false>(&mesh, &mut st, &mut sums, phase, rate, tq, force),
            };
            if o.delta.is_nan() || o.delta.abs() > limit {
                let d = Divergence {
                    time: j as f64 * dt,
                    speed: w,
                    quantity: "mesh deflection".to_string(),
                    value: o.delta,
                    limit,
                };
                out.warnings.push(format!(
                    "steady: the state diverged: {d}; later speeds are not computed"
                ));
                out.divergence = Some(d);
                break 'speeds;
            }
            if j > settle {
                f_stats.add(o.total);
                x_stats.add(st.x);
                n_free += usize::from(o.contact == 0);
                n_back += usize::from(o.contact == -1);
            }
            if j & POLL_MASK == 0 && control.is_stopped() {
                out.interrupted = true;
                break 'speeds;
            }
        }
        let n = (total - settle) as f64;
        out.speed.push(w);
        out.force_max.push(f_stats.max);
        out.force_min.push(f_stats.min);
        out.force_rms.push(f_stats.rms(n));
        out.dte_max.push(x_stats.max);
        out.dte_min.push(x_stats.min);
        out.dte_rms.push(x_stats.rms(n));
        out.dynamic_factor
            .push(dynamic_factor(f_stats.max, f_stats.min, force));
        out.contact_loss_share.push(n_free as f64 / n);
        out.back_contact_share.push(n_back as f64 / n);
        open_steps += n_free + n_back;
        control.report("steady", done as u64 + 1, speeds.len() as u64);
    }
    control.finish("steady");
    out.warnings.extend(impact_warning(open_steps, spm as f64));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::tests::linear_model;
    use super::super::Excitation;
    use super::*;
    use crate::sweep::TorqueProfile;
    use crate::table::PhaseTable;

    #[test]
    fn linear_steady_response_matches_the_frequency_response() {
        // Linear STE forcing e_a·cos(Ωτ), always in contact: the force amplitude is
        // k·e_a·Ω²·√(1 + (2ζΩ)²)/√((1 − Ω²)² + (2ζΩ)²). The trapezoidal rule is the bilinear
        // transform, so the discrete response is that formula at the warped frequency
        // Ω·tan(h)/h, h = ω_mΔt/2 = π/256; it must match within 1e-4 (the extremes are read
        // from 256 samples per period, under-reading by at most 1 − cos(π/256) = 7.5e-5), and
        // the unwarped formula within 5e-4 (the warping, ≈ 2Ω²·h²/3/|1 − Ω²|, is ≤ 3e-4 here).
        let (k, zeta, ea) = (3.8e8, 0.05, 0.5e-6);
        let mut m = linear_model(k, zeta, 3800.0, 16);
        m.excitation = Excitation::Ste;
        let n = 512;
        let e: Vec<f64> = (0..n)
            .map(|i| ea * (2.0 * PI * i as f64 / n as f64).cos())
            .collect();
        m.ste = Some(PhaseTable::single(e).unwrap());
        let omegas = [0.5, 0.8, 1.0, 1.2, 1.5];
        let wn = 2.0 * PI * m.natural_frequency();
        let speeds: Vec<f64> = omegas.iter().map(|o| o * wn / 16.0).collect();
        let r = steady(&m, &speeds, 150, 20, 256, &Control::none()).unwrap();
        let h = PI / 256.0;
        for (i, o) in omegas.iter().enumerate() {
            let amp = 0.5 * (r.force_max[i] - r.force_min[i]);
            let resp = |o: f64| {
                let q = 2.0 * zeta * o;
                k * ea * o * o * (1.0 + q * q).sqrt() / ((1.0 - o * o).powi(2) + q * q).sqrt()
            };
            let exact = resp(*o);
            let warped = resp(o * h.tan() / h);
            assert!(
                (amp / warped - 1.0).abs() < 1e-4,
                "Ω = {o}: {amp} N vs warped {warped} N"
            );
            assert!(
                (amp / exact - 1.0).abs() < 5e-4,
                "Ω = {o}: {amp} N vs {exact} N"
            );
            assert_eq!(r.contact_loss_share[i], 0.0);
            assert!((r.dynamic_factor[i] - r.force_max[i] / 3800.0).abs() < 1e-12);
        }
        assert_eq!(r.series().len(), 10);
    }

    #[test]
    fn steady_refuses_varying_torque_and_bad_speeds() {
        let mut m = linear_model(3.8e8, 0.05, 3800.0, 16);
        assert!(matches!(
            steady(&m, &[100.0, -1.0], 10, 10, 32, &Control::none()),
            Err(OnedError::SteadySpeed { index: 1, .. })
        ));
        assert!(steady(&m, &[100.0], 10, 0, 32, &Control::none()).is_err());
        m.torque = TorqueProfile::Ramp {
            from: 0.0,
            to: 10.0,
            duration: 1.0,
        };
        let e = steady(&m, &[100.0], 10, 10, 32, &Control::none()).unwrap_err();
        assert!(e.to_string().contains("varies from 0 N·m to 10 N·m"), "{e}");
    }
}
