//! Synthetic test signals: sums of shaft orders over a run's speed profile, phase-locked to the
//! shaft angle, for checking analyses against known amplitudes.

use super::{shaft_angle, Reference, SignalError};
use crate::series::Series;
use std::sync::Arc;

/// Largest number of samples [`order_signal`] makes (memory guard).
pub const MAX_SAMPLES: f64 = 5.0e7;

/// One shaft order of a synthetic signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderComponent {
    /// Order: cycles per shaft revolution (–).
    pub order: f64,
    /// Amplitude (unit of the signal).
    pub amplitude: f64,
    /// Phase at zero shaft angle (rad).
    pub phase: f64,
}

/// A constant-acceleration speed ω(t) = ω0 + a·t (rad/s) sampled at the times `t` (s): the
/// speed reference of a linear run-up.
pub fn linear_speed(t: Vec<f64>, w0: f64, a: f64) -> Series {
    let w = t.iter().map(|t| w0 + a * t).collect();
    Series::time("speed", "rad/s", t, w).expect("one speed per time")
}

/// offset + Σ a_k sin(k θ(t) + φ_k), sampled at `sample_rate` (Hz) over the time span of
/// `speed` (rad/s over s), θ the shaft angle integrated from the speed.
pub fn order_signal(
    speed: &Series,
    sample_rate: f64,
    components: &[OrderComponent],
    offset: f64,
    name: &str,
    unit: &str,
) -> Result<Series, SignalError> {
    if speed.len() < 2 {
        return Err(SignalError::TooShort {
            name: speed.name.clone(),
            len: speed.len(),
            min: 2,
        });
    }
    let (t0, t1) = (speed.x[0], speed.x[speed.len() - 1]);
    let n = ((t1 - t0) * sample_rate).floor() + 1.0;
    if !(sample_rate.is_finite() && sample_rate > 0.0 && (2.0..=MAX_SAMPLES).contains(&n)) {
        return Err(SignalError::OutOfRange {
            what: "order_signal",
            parameter: "sample count",
            value: n,
            range: format!("2–5e7 (sample_rate {sample_rate} Hz over {} s)", t1 - t0),
        });
    }
    let t: Vec<f64> = (0..n as usize)
        .map(|i| t0 + i as f64 / sample_rate)
        .collect();
    let mut sig = Series {
        name: name.to_string(),
        unit: unit.to_string(),
        x_name: "time".into(),
        x_unit: "s".into(),
        y: Arc::new(vec![0.0; t.len()]),
        x: Arc::new(t),
    };
    let theta = shaft_angle(&sig, Reference::Speed(speed))?;
    sig.y = Arc::new(
        theta
            .iter()
            .map(|th| {
                offset
                    + components
                        .iter()
                        .map(|c| c.amplitude * (c.order * th + c.phase).sin())
                        .sum::<f64>()
            })
            .collect(),
    );
    Ok(sig)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_speed_order_is_a_sine_at_order_times_speed() {
        // At constant ω the angle is ωt, so order k is sin(kωt): compare with the closed form.
        let w = 10.0;
        let speed = Series::time("speed", "rad/s", vec![0.0, 1.0], vec![w, w]).unwrap();
        let c = [OrderComponent {
            order: 3.0,
            amplitude: 2.0,
            phase: 0.5,
        }];
        let s = order_signal(&speed, 1000.0, &c, 1.0, "x", "N").unwrap();
        assert_eq!(s.len(), 1001);
        for (t, y) in s.x.iter().zip(s.y.iter()).step_by(97) {
            let exact = 1.0 + 2.0 * (3.0 * w * t + 0.5).sin();
            assert!((y - exact).abs() < 1e-9, "t = {t}: {y} vs {exact}");
        }
        assert!(order_signal(&speed, -1.0, &c, 0.0, "x", "N").is_err());
    }
}
