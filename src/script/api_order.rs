//! Order-analysis bindings: `order_track`, `order_map`, `envelope` (per mesh cycle or
//! revolution, dynamic factor), `against_rpm` for display and the synthetic test signal
//! `order_signal`. Argument conversion only; the analysis is [`crate::signal::order`] and
//! [`crate::signal::envelope`].
//!
//! Every analysis needs the shaft angle, from exactly one reference: `speed` (a speed series
//! over s, or one constant speed as a quantity, `1500*rpm`), `angle` (an angle series over s)
//! or `phase` (a mesh-phase series in cycles, wrapped or not) with `teeth`. Series come back
//! over speed in rad/s (their unit text says so); orders, teeth and cycle counts are plain.

use super::api_plot::save_bytes;
use super::api_series::to_series;
use super::api_series::Row;
use super::api_signal::{
    heat_opts, series_in, series_of, sig_err, spectral, speed_series, PICTURE, SPECTRAL,
};
use super::args::{count, fail, floats, num, Opts, RResult};
use super::quantity_ops::{measure, unit_q};
use super::{def, getter, Ctx};
use crate::plot::heatmap::HeatmapOptions;
use crate::quantity::{Dim, Quantity};
use crate::series::{fmt_num, Series};
use crate::signal::envelope::{envelope, Envelope, Statistic};
use crate::signal::order::{order_map, track_orders, OrderMap, OrderParams};
use crate::signal::Reference;
use crate::units::RPM;
use rhai::{Array, Dynamic, Engine, Map, INT};
use std::sync::Arc;

/// The script's order map and its picture options.
#[derive(Clone)]
pub struct OrderMapObj {
    /// The analysis.
    pub map: Arc<OrderMap>,
    /// Picture options.
    pub opts: HeatmapOptions,
}

/// The script's per-cycle envelope.
#[derive(Clone)]
pub struct Env(pub Arc<Envelope>);

impl OrderMapObj {
    /// The picture as SVG (speed in rpm × order).
    pub fn svg(&self) -> RResult<String> {
        let grid = self.map.grid().map_err(sig_err("order_map"))?;
        crate::plot::heatmap::render(&grid, &self.opts)
            .map_err(|e| format!("order_map: {e}").into())
    }
}

/// What fixes the shaft angle: `speed` (series or number), `angle` (series) or `phase` + `teeth`.
enum RefOwned {
    Speed(Series),
    Angle(Series),
    Phase(Series, f64),
}

impl RefOwned {
    fn parse(o: &Opts, signal: &Series, func: &str) -> RResult<Self> {
        let given: Vec<&str> = ["speed", "angle", "phase"]
            .into_iter()
            .filter(|k| o.has(k))
            .collect();
        let (Some(v), [key]) = (given.first().and_then(|k| o.get(k)), &given[..]) else {
            return fail(format!("{func}: give exactly one reference: `speed` (a speed series, or a constant speed e.g. 1500*rpm), `angle` (an angle series) or `phase` (mesh cycles series, with `teeth`); got {}", if given.is_empty() { "none".into() } else { given.join(", ") }));
        };
        Ok(match *key {
            "speed" => RefOwned::Speed(speed_series(v, signal, func)?),
            "angle" => RefOwned::Angle(series_in(
                &to_series(v, &format!("{func}: angle"))?,
                Dim::ANGLE,
                &format!("{func}: angle"),
            )?),
            _ => match o.f64("teeth")? {
                Some(z) => RefOwned::Phase(to_series(v, &format!("{func}: phase"))?, z),
                None => return fail(format!("{func}: a `phase` reference needs `teeth`, the tooth count of the gear whose mesh phase it is")),
            },
        })
    }

    fn get(&self) -> Reference<'_> {
        match self {
            RefOwned::Speed(s) => Reference::Speed(s),
            RefOwned::Angle(s) => Reference::Angle(s),
            RefOwned::Phase(phase, teeth) => Reference::MeshPhase {
                phase,
                teeth: *teeth,
            },
        }
    }
}

const REFERENCE: &[&str] = &["speed [rpm]", "angle", "phase", "teeth"];
const ORDER: &[&str] = &["revolutions", "overlap", "samples_per_rev"];

fn order_params(o: &Opts, func: &str) -> RResult<OrderParams> {
    let (window, kind, db_reference, remove_mean) = spectral(o, func)?;
    let mut p = OrderParams {
        window,
        kind,
        db_reference,
        remove_mean,
        overlap: o.f64_or("overlap", 0.5)?,
        ..OrderParams::default()
    };
    if let Some(r) = o.get("revolutions") {
        p.revolutions = count(r, &format!("{func}: revolutions"), 1)?;
    }
    if let Some(r) = o.get("samples_per_rev") {
        p.samples_per_rev = Some(count(r, &format!("{func}: samples_per_rev"), 4)?);
    }
    p.max_order = o.f64("max_order")?;
    Ok(p)
}

fn tracks(s: &Series, map: &Map) -> RResult<Array> {
    let o = Opts::new("order_track", map, &order_track_options())?;
    let Some(orders) = o.get("orders") else {
        return fail("order_track: option `orders` (array of orders, multiples of the shaft speed) is required");
    };
    let orders = floats(orders, "order_track: orders")?;
    let r = RefOwned::parse(&o, s, "order_track")?;
    let over_time = match o.str("x")?.as_deref() {
        None | Some("speed") => false,
        Some("time") => true,
        Some(x) => {
            return fail(format!(
                "order_track: x \"{x}\" is unknown; use \"speed\" or \"time\""
            ))
        }
    };
    let t = track_orders(
        s,
        r.get(),
        &orders,
        &order_params(&o, "order_track")?,
        &super::run_control::control(),
    )
    .map_err(sig_err("order_track"))?;
    Ok(t.iter()
        .map(|tr| {
            let mut ser = tr.to_series();
            if over_time {
                ser.x_name = "time".into();
                ser.x_unit = "s".into();
                ser.x = Arc::new(tr.time.clone());
            }
            Dynamic::from(ser)
        })
        .collect())
}

fn map_of(s: &Series, map: &Map) -> RResult<OrderMapObj> {
    let o = Opts::new("order_map", map, &order_map_options())?;
    let r = RefOwned::parse(&o, s, "order_map")?;
    let m = order_map(
        s,
        r.get(),
        &order_params(&o, "order_map")?,
        &super::run_control::control(),
    )
    .map_err(sig_err("order_map"))?;
    Ok(OrderMapObj {
        map: Arc::new(m),
        opts: heat_opts(&o, "order_map")?,
    })
}

fn envelope_of(s: &Series, map: &Map) -> RResult<Env> {
    let o = Opts::new("envelope", map, &envelope_options())?;
    let r = RefOwned::parse(&o, s, "envelope")?;
    let cycles = match (o.f64("cycles_per_rev")?, o.f64("teeth")?) {
        (Some(c), _) => c,
        (None, Some(z)) => z,
        (None, None) => 1.0,
    };
    Ok(Env(Arc::new(
        envelope(s, r.get(), cycles).map_err(sig_err("envelope"))?,
    )))
}

fn synth(speed: &Series, map: &Map) -> RResult<Series> {
    let speed = &series_in(speed, Dim::SPEED, "order_signal: speed")?;
    let o = Opts::new("order_signal", map, ORDER_SIGNAL_OPTIONS)?;
    let fs = o.req_f64("sample_rate")?;
    let Some(orders) = o.get("orders") else {
        return fail("order_signal: option `orders` (array of orders, multiples of the shaft speed) is required");
    };
    let orders = floats(orders, "order_signal: orders")?;
    let amps = match o.get("amplitudes") {
        Some(a) => floats(a, "order_signal: amplitudes")?,
        None => vec![1.0; orders.len()],
    };
    let phases = o
        .floats("phases")?
        .unwrap_or_else(|| vec![0.0; orders.len()]);
    if amps.len() != orders.len() || phases.len() != orders.len() {
        return fail(format!(
            "order_signal: {} orders but {} amplitudes and {} phases; give one of each per order",
            orders.len(),
            amps.len(),
            phases.len()
        ));
    }
    let components: Vec<crate::signal::synth::OrderComponent> = orders
        .iter()
        .zip(&amps)
        .zip(&phases)
        .map(
            |((&order, &amplitude), &phase)| crate::signal::synth::OrderComponent {
                order,
                amplitude,
                phase,
            },
        )
        .collect();
    let name = o.str("name")?.unwrap_or_else(|| "signal".into());
    let unit = o.str("unit")?.unwrap_or_default();
    crate::signal::synth::order_signal(
        speed,
        fs,
        &components,
        o.f64_or("offset", 0.0)?,
        &name,
        &unit,
    )
    .map_err(sig_err("order_signal"))
}

fn against_rpm(s: &Series, speed: Option<&Series>) -> RResult<Series> {
    let x: Vec<f64> = match speed {
        None => {
            if s.x_unit != "rad/s" {
                return fail(format!("against_rpm: series `{}` is over {} ({}), not speed in rad/s; give the speed series too: against_rpm(s, speed)", s.name, s.x_name, s.x_unit));
            }
            s.x.iter().map(|w| w / RPM).collect()
        }
        Some(sp) => {
            let sp = &series_in(sp, Dim::SPEED, "against_rpm: speed")?;
            if sp.len() < 2
                || sp
                    .x
                    .windows(2)
                    .any(|p| p[1].partial_cmp(&p[0]) != Some(std::cmp::Ordering::Greater))
            {
                return fail(format!(
                    "against_rpm: speed `{}` must have at least 2 samples at increasing times",
                    sp.name
                ));
            }
            let (a, b) = (sp.x[0], sp.x[sp.len() - 1]);
            if let Some(t) =
                s.x.iter()
                    .find(|t| **t < a - 1e-9 * (b - a) || **t > b + 1e-9 * (b - a))
            {
                return fail(format!(
                    "against_rpm: `{}` has a sample at {t} s outside the speed's {a}–{b} s",
                    s.name
                ));
            }
            let mut k = 0;
            s.x.iter()
                .map(|&t| crate::signal::lerp_at(&sp.x, &sp.y, t.clamp(a, b), &mut k) / RPM)
                .collect()
        }
    };
    Ok(Series {
        x_name: "speed".into(),
        x_unit: "rpm".into(),
        x: Arc::new(x),
        ..s.clone()
    })
}

/// Register the order-analysis functions and types.
/// Register the order-analysis functions and types.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<OrderMapObj>("order_map");
    engine.register_type_with_name::<Env>("envelope");
    register_order_tracks(engine);
    register_order_maps(engine, ctx);
    register_envelopes(engine, ctx);
    register_synthetic(engine);
}

/// `order_track(signal, #{ … })`.
fn register_order_tracks(engine: &mut Engine) {
    def(engine, "order_track", &["signal: series", "opts: map", "array"],
        "Amplitude of each order against shaft speed (angle-domain, exact orders): an array of series over speed (rad/s), or time (s) with x: \"time\". #{ orders (required, multiples of the shaft speed), speed (a speed series, or a constant speed e.g. 1500*rpm) | angle (an angle series) | phase (mesh cycles series) + teeth, revolutions (block length, default 8), overlap (default 0.5), window, kind \"amplitude\"|\"rms\"|\"power\", db, remove_mean }.",
        |s: Series, map: Map| tracks(&s, &map));
}

/// `order_map(signal, #{ … })`, its picture, properties and `at_order`.
fn register_order_maps(engine: &mut Engine, ctx: &Ctx) {
    def(engine, "order_map", &["signal: series", "opts: map", "order_map"],
        "Every order of every block (speed × order) by angle-domain resampling: #{ speed | angle | phase + teeth, max_order, revolutions (default 8, resolution 1/revolutions), overlap, samples_per_rev, window, kind, db, title, width, height, range, span, levels }; .save(\"x.svg\").",
        |s: Series, map: Map| map_of(&s, &map));
    let c = Arc::clone(ctx);
    def(engine, "save", &["m: &mut order_map", "path: string", "string"],
        "Write the order map as an SVG heatmap (speed in rpm × order, colour bar); relative paths go into the output folder. Returns the path written.",
        move |m: &mut OrderMapObj, path: &str| save_bytes(&c, path, m.svg()?.as_bytes()));
    def(
        engine,
        "to_svg",
        &["m: &mut order_map", "string"],
        "The order map picture as SVG text.",
        |m: &mut OrderMapObj| m.svg(),
    );
    #[rustfmt::skip]
    let counts: [Row<OrderMapObj, INT>; 3] = [
        ("blocks", "Number of blocks (speeds).", |m| m.map.speed.len() as INT),
        ("revolutions", "Block length (revolutions); the order resolution is 1/revolutions.", |m| m.map.revolutions as INT),
        ("samples_per_rev", "Angle-domain samples per revolution used.", |m| m.map.samples_per_rev as INT),
    ];
    for (name, doc, f) in counts {
        getter(engine, "order_map", name, "int", doc, f);
    }
    def(
        engine,
        "at_order",
        &["m: &mut order_map", "order: number", "series"],
        "The nearest order bin of the map as a series over speed (rad/s).",
        |m: &mut OrderMapObj, order: Dynamic| -> RResult<Series> {
            let o = num(&order, "at_order: order")?;
            let om = &m.map;
            let d = 1.0 / om.revolutions as f64;
            let top = om.order.last().copied().unwrap_or(0.0);
            if !(o >= 0.0 && o <= top + 0.5 * d) {
                return fail(format!("at_order: order {o} is outside the map's 0–{top}"));
            }
            let k = ((o / d).round() as usize).min(om.order.len() - 1);
            let no = om.order.len();
            let y = (0..om.speed.len()).map(|b| om.values[b * no + k]).collect();
            Ok(series_of(
                &format!(
                    "{} order {}",
                    om.name,
                    crate::signal::stft::order_label(om.order[k])
                ),
                &om.unit,
                "speed",
                "rad/s",
                &om.speed,
                y,
            ))
        },
    );
    engine.register_fn("to_string", |m: &mut OrderMapObj| {
        format!("order map of `{}`: {} blocks × {} orders (to {}), {}-revolution blocks, {} samples/rev ({}); save it with .save(\"name.svg\")",
            m.map.name, m.map.speed.len(), m.map.order.len(), fmt_num(m.map.order.last().copied().unwrap_or(0.0)), m.map.revolutions, m.map.samples_per_rev, m.map.unit)
    });
}

/// `envelope(signal, #{ … })` and the per-cycle statistics, `dynamic_factor`, `to_csv`.
fn register_envelopes(engine: &mut Engine, ctx: &Ctx) {
    def(engine, "envelope", &["signal: series", "opts: map", "envelope"],
        "Max, min, mean and RMS per mesh cycle or revolution against speed: #{ speed (a speed series, or a constant speed e.g. 1500*rpm) | angle (an angle series) | phase (mesh cycles series) + teeth, cycles_per_rev (default teeth = mesh cycles, else 1 = revolutions) }.",
        |s: Series, map: Map| envelope_of(&s, &map));
    #[rustfmt::skip]
    let stats = [
        ("max", Statistic::Max, "Largest sample per cycle (unit of the signal over speed in rad/s)."),
        ("min", Statistic::Min, "Smallest sample per cycle (unit of the signal over speed in rad/s)."),
        ("mean", Statistic::Mean, "Mean per cycle (unit of the signal over speed in rad/s)."),
        ("rms", Statistic::Rms, "RMS per cycle (unit of the signal over speed in rad/s)."),
        ("ptp", Statistic::PeakToPeak, "Max − min per cycle (unit of the signal over speed in rad/s)."),
    ];
    for (name, stat, doc) in stats {
        getter(
            engine,
            "envelope",
            name,
            "series",
            doc,
            move |e: &mut Env| e.0.series(stat),
        );
    }
    getter(
        engine,
        "envelope",
        "len",
        "int",
        "Number of complete cycles.",
        |e: &mut Env| e.0.len() as INT,
    );
    getter(
        engine,
        "envelope",
        "cycles_per_rev",
        "number",
        "Cycles per shaft revolution (1 = revolutions, z = mesh cycles).",
        |e: &mut Env| e.0.cycles_per_rev,
    );
    getter(
        engine,
        "envelope",
        "time",
        "series",
        "Time of each cycle's mid-angle (s over speed in rad/s).",
        |e: &mut Env| series_of("time", "s", "speed", "rad/s", &e.0.speed, e.0.time.clone()),
    );
    def(engine, "dynamic_factor", &["e: &mut envelope", "static: quantity (unit of the signal)", "series"],
        "Per-cycle max over the static value (dimensionless over speed in rad/s), e.g. dynamic over static mesh force: `static` has the signal's dimension (e.g. r.static_force for a force in N), a plain number for a signal without a unit.",
        |e: &mut Env, st: Dynamic| -> RResult<Series> {
            let v = e.0.dynamic_factor(static_value(&st, &e.0.unit)?).map_err(sig_err("dynamic_factor"))?;
            Ok(series_of(&format!("{} dynamic factor", e.0.name), "", "speed", "rad/s", &e.0.speed, v))
        });
    let c = Arc::clone(ctx);
    def(engine, "to_csv", &["e: &mut envelope", "path: string", "string"],
        "Write the envelope as CSV: speed (rad/s), time (s), max, min, mean, rms (unit of the signal). Returns the path written.",
        move |e: &mut Env, path: &str| -> RResult<String> {
            let mut cols = vec![series_of("time", "s", "speed", "rad/s", &e.0.speed, e.0.time.clone())];
            cols.extend([Statistic::Max, Statistic::Min, Statistic::Mean, Statistic::Rms].map(|s| e.0.series(s)));
            let text = crate::export::series_csv(&cols).map_err(super::args::engine_err)?;
            save_bytes(&c, path, text.as_bytes())
        });
    engine.register_fn("to_string", |e: &mut Env| {
        let speed = |w: Option<&f64>| Quantity::new(w.copied().unwrap_or(f64::NAN), Dim::SPEED);
        format!("envelope of `{}`: {} cycles ({} per revolution), speed {} … {}; max {} {u}, rms {} … {} {u}",
            e.0.name, e.0.len(), fmt_num(e.0.cycles_per_rev),
            speed(e.0.speed.first()), speed(e.0.speed.last()),
            fmt_num(e.0.max.iter().copied().fold(f64::NAN, f64::max)),
            fmt_num(e.0.rms.iter().copied().fold(f64::NAN, f64::min)), fmt_num(e.0.rms.iter().copied().fold(f64::NAN, f64::max)), u = e.0.unit)
    });
}

/// The static value of `dynamic_factor` in the unit the envelope's samples are stated in
/// (`unit`, e.g. "N" or "µm"): a quantity of that unit's dimension, a plain number when the
/// signal has no unit of the table (THEORY.md §H: the per-cycle maximum over the static value).
fn static_value(v: &Dynamic, unit: &str) -> RResult<f64> {
    let u = unit_q(unit);
    let x = measure(v, "dynamic_factor: static", u.dim)?;
    Ok(x / u.value)
}

/// `order_signal(speed, #{ … })` and `against_rpm` for display.
fn register_synthetic(engine: &mut Engine) {
    def(engine, "order_signal", &["speed: series", "opts: map", "series"],
        "A synthetic test signal phase-locked to a shaft: offset + Σ a·sin(order·θ(t) + phase), θ the integral of the speed series (a rotation speed over s), sampled uniformly over its span. #{ sample_rate (a frequency, e.g. 10*kHz; required), orders, amplitudes (plain numbers in `unit`), phases (angles, e.g. 90*deg; default 0), offset (plain, in `unit`), name, unit }.",
        |speed: Series, map: Map| synth(&speed, &map));
    def(engine, "against_rpm", &["s: series", "series"],
        "A series over speed in rad/s (an order track, an envelope) with its x converted to rpm, for display.",
        |s: Series| against_rpm(&s, None));
    def(engine, "against_rpm", &["s: series", "speed: series", "series"],
        "A time series re-plotted against the shaft speed in rpm (speed: a speed series over s, interpolated at each sample time), for display.",
        |s: Series, speed: Series| against_rpm(&s, Some(&speed)));
}

/// Options of `order_signal` (units in brackets, DESIGN.md §2).
pub const ORDER_SIGNAL_OPTIONS: &[&str] = &[
    "sample_rate [Hz]",
    "orders",
    "amplitudes",
    "phases [deg]",
    "offset",
    "name",
    "unit",
];

/// Options of `order_track` (units in brackets, DESIGN.md §2).
pub fn order_track_options() -> Vec<&'static str> {
    [REFERENCE, ORDER, SPECTRAL, &["orders", "x"]].concat()
}

/// Options of `order_map`.
pub fn order_map_options() -> Vec<&'static str> {
    [REFERENCE, ORDER, SPECTRAL, PICTURE, &["max_order"]].concat()
}

/// Options of `envelope`.
pub fn envelope_options() -> Vec<&'static str> {
    [REFERENCE, &["cycles_per_rev"]].concat()
}
