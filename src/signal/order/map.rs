//! The order map: every order of every block, by resampling each block at uniform angle steps
//! and one FFT (see the [`super`] module doc).

use super::{too_short, validate, OrderParams, MAX_SAMPLES_PER_REV};
use crate::control::Control;
use crate::series::Series;
use crate::signal::fft::{windowed, BinScale};
use crate::signal::window::gains;
use crate::signal::{Grid, Reference, SignalError};
use crate::units::RPM;
use rayon::prelude::*;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Every order of every block: an order map (speed × order).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OrderMap {
    /// Name of the analysed signal.
    pub name: String,
    /// Unit of `values`.
    pub unit: String,
    /// Block centre times (s).
    pub time: Vec<f64>,
    /// Shaft speed at the block centres (rad/s).
    pub speed: Vec<f64>,
    /// Orders of the bins, k/`revolutions` (multiples of the shaft speed).
    pub order: Vec<f64>,
    /// Values, block-major: `values[block * orders + k]` (unit `unit`).
    pub values: Vec<f64>,
    /// Block length (revolutions).
    pub revolutions: usize,
    /// Angle-domain resolution (samples per revolution).
    pub samples_per_rev: usize,
}

impl OrderMap {
    /// Display grid: speed (rpm) on x, order on y; blocks are sorted by increasing speed.
    pub fn grid(&self) -> Result<Grid, SignalError> {
        let nb = self.speed.len();
        let no = self.order.len();
        let mut idx: Vec<usize> = (0..nb).collect();
        idx.sort_by(|&a, &b| self.speed[a].total_cmp(&self.speed[b]));
        let rpm: Vec<f64> = idx.iter().map(|&i| self.speed[i] / RPM).collect();
        if nb < 2 {
            return Err(SignalError::Insufficient {
                what: "order map",
                detail: format!(
                    "a speed axis needs at least 2 blocks, `{}` has {nb}",
                    self.name
                ),
            });
        }
        if let Some(i) = (1..nb).find(|&i| rpm[i] <= rpm[i - 1]) {
            return Err(SignalError::NotMonotonic {
                name: format!("speed of `{}`", self.name),
                time: self.time[idx[i]],
            });
        }
        let mut x_edges = vec![rpm[0] - 0.5 * (rpm[1] - rpm[0])];
        x_edges.extend((0..nb - 1).map(|i| 0.5 * (rpm[i] + rpm[i + 1])));
        x_edges.push(rpm[nb - 1] + 0.5 * (rpm[nb - 1] - rpm[nb - 2]));
        let d = 1.0 / self.revolutions as f64;
        let mut y_edges: Vec<f64> = self.order.iter().map(|o| (o - 0.5 * d).max(0.0)).collect();
        y_edges.push(self.order[no - 1] + 0.5 * d);
        let mut values = Vec::with_capacity(nb * no);
        for &i in &idx {
            values.extend_from_slice(&self.values[i * no..(i + 1) * no]);
        }
        Ok(Grid {
            name: format!("{} order map", self.name),
            unit: self.unit.clone(),
            x_name: "speed".into(),
            x_unit: "rpm".into(),
            y_name: "order".into(),
            y_unit: "".into(),
            x_edges,
            y_edges,
            values,
        })
    }
}

/// The resampling plan of the order map.
struct Plan {
    theta: Vec<f64>,
    spr: usize,
    step: f64,
    block: usize,
    hop: usize,
    blocks: usize,
    dt: f64,
    t0: f64,
}

fn plan(
    signal: &Series,
    reference: Reference<'_>,
    params: &OrderParams,
    highest: f64,
) -> Result<Plan, SignalError> {
    let (dt, theta) = validate(signal, reference, params)?;
    let spr = match params.samples_per_rev {
        Some(s) if (4..=1 << 20).contains(&s) => s,
        Some(s) => {
            return Err(SignalError::OutOfRange {
                what: "order analysis",
                parameter: "samples_per_rev",
                value: s as f64,
                range: "4–1048576 samples per revolution".into(),
            })
        }
        None => {
            let min_step = theta
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
            // Angle-domain rate at the lowest speed ≥ time-domain rate: Δθ ≤ the smallest step.
            let by_rate = (2.0 * PI / min_step).ceil();
            let by_order = (4.0 * highest).ceil();
            let want = by_rate
                .max(by_order)
                .max(64.0)
                .min(MAX_SAMPLES_PER_REV as f64) as usize;
            want.next_power_of_two().min(MAX_SAMPLES_PER_REV)
        }
    };
    let step = 2.0 * PI / spr as f64;
    let n = theta.len();
    // Targets from θ[1] to θ[n−2] keep the 4-point stencil inside the record.
    let span = theta[n - 2] - theta[1];
    let total = (span / step).floor() as usize;
    let block = spr * params.revolutions;
    if total < block {
        return Err(too_short(signal, span, params.revolutions));
    }
    let hop = ((block as f64 * (1.0 - params.overlap)).round() as usize).max(1);
    Ok(Plan {
        theta,
        spr,
        step,
        block,
        hop,
        blocks: 1 + (total - block) / hop,
        dt,
        t0: signal.x[0],
    })
}

impl Plan {
    /// Resample block `b` of `x` into `out`; returns (centre time s, centre speed rad/s).
    fn resample(&self, x: &[f64], b: usize, out: &mut [f64]) -> (f64, f64) {
        let th = &self.theta;
        let start = th[1] + (b * self.hop) as f64 * self.step;
        // First interval [θi, θi+1) holding `start`.
        let mut i = th.partition_point(|&v| v <= start).saturating_sub(1).max(1);
        let centre = self.block / 2;
        let mut times = [0.0; 3];
        for (j, o) in out.iter_mut().enumerate() {
            let target = start + j as f64 * self.step;
            while i + 2 < th.len() - 1 && th[i + 1] <= target {
                i += 1;
            }
            let u = ((target - th[i]) / (th[i + 1] - th[i])).clamp(0.0, 1.0);
            let c_m1 = -u * (u - 1.0) * (u - 2.0) / 6.0;
            let c_0 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0;
            let c_1 = -(u + 1.0) * u * (u - 2.0) / 2.0;
            let c_2 = (u + 1.0) * u * (u - 1.0) / 6.0;
            *o = c_m1 * x[i - 1] + c_0 * x[i] + c_1 * x[i + 1] + c_2 * x[i + 2];
            if j + 1 >= centre && j <= centre + 1 {
                times[j + 1 - centre] = self.t0 + (i as f64 + u) * self.dt;
            }
        }
        (times[1], 2.0 * self.step / (times[2] - times[0]))
    }
}

/// Order map of `signal`: every order up to `params.max_order` for every block; `control`'s stop
/// token is polled before each block (a stop returns [`SignalError::Interrupted`]).
pub fn order_map(
    signal: &Series,
    reference: Reference<'_>,
    params: &OrderParams,
    control: &Control,
) -> Result<OrderMap, SignalError> {
    if let Some(m) = params.max_order {
        if !(m.is_finite() && m > 0.0) {
            return Err(SignalError::OutOfRange {
                what: "order map",
                parameter: "max_order",
                value: m,
                range: "above 0".into(),
            });
        }
    }
    let p = plan(signal, reference, params, params.max_order.unwrap_or(0.0))?;
    let r = params.revolutions as f64;
    let all = p.block / 2 + 1;
    let kept = match params.max_order {
        Some(m) => ((m * r).floor() as usize + 1).min(all),
        None => all,
    };
    let w = params.window.coefficients(p.block);
    let w_sum = gains(&w).sum;
    let scale = BinScale::new(params.kind, &w, p.spr as f64, params.db_reference);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(p.block);
    let x = &signal.y[..];
    let rows: Vec<(f64, f64, Vec<f64>)> = (0..p.blocks)
        .into_par_iter()
        .map_init(
            || {
                (
                    vec![0.0; p.block],
                    fft.make_input_vec(),
                    fft.make_output_vec(),
                    fft.make_scratch_vec(),
                )
            },
            |(raw, input, output, scratch), b| {
                if control.is_stopped() {
                    return Err(SignalError::Interrupted("order map"));
                }
                let (t, speed) = p.resample(x, b, raw);
                windowed(input, raw, &w, w_sum, params.remove_mean);
                fft.process_with_scratch(input, output, scratch)
                    .map_err(|e| SignalError::Fft(e.to_string()))?;
                Ok((
                    t,
                    speed,
                    (0..kept).map(|k| scale.value(k, output[k])).collect(),
                ))
            },
        )
        .collect::<Result<_, SignalError>>()?;
    let mut values = Vec::with_capacity(rows.len() * kept);
    for r in &rows {
        values.extend_from_slice(&r.2);
    }
    Ok(OrderMap {
        name: signal.name.clone(),
        unit: params.kind.unit(&signal.unit, params.db_reference),
        time: rows.iter().map(|r| r.0).collect(),
        speed: rows.iter().map(|r| r.1).collect(),
        order: (0..kept).map(|k| k as f64 / r).collect(),
        values,
        revolutions: params.revolutions,
        samples_per_rev: p.spr,
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::runup;
    use super::*;
    use crate::signal::order::track_orders;

    #[test]
    fn order_map_peaks_at_the_synthetic_orders() {
        // The map has bins at k/revolutions; order 28 must be the largest bin of every block, and
        // read as the tracked amplitude up to the map's cubic-interpolation loss (< 0.1 % at
        // ≥ 35 samples per period of order 28 here; tracking has none), so 1e-3 relative.
        let (s, speed, _) = runup();
        let params = OrderParams {
            revolutions: 4,
            max_order: Some(64.0),
            ..Default::default()
        };
        let map = order_map(&s, Reference::Speed(&speed), &params, &Control::none()).unwrap();
        let tracks = track_orders(
            &s,
            Reference::Speed(&speed),
            &[28.0],
            &params,
            &Control::none(),
        )
        .unwrap();
        let no = map.order.len();
        assert_eq!(no, 257);
        assert_eq!(map.speed.len(), tracks[0].speed.len());
        let mut worst: f64 = 0.0;
        for b in 0..map.speed.len() {
            let row = &map.values[b * no..(b + 1) * no];
            let k = (0..no).fold(0, |m, k| if row[k] > row[m] { k } else { m });
            assert_eq!(map.order[k], 28.0);
            worst = worst.max((row[k] / tracks[0].values[b] - 1.0).abs());
        }
        println!("order map vs tracking at 28×: worst relative difference {worst:.2e}");
        assert!(worst < 1e-3, "{worst}");
        let g = map.grid().unwrap();
        g.validate().unwrap();
        assert_eq!((g.x_unit.as_str(), g.y_name.as_str()), ("rpm", "order"));
    }
}
