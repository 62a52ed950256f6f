//! Spectral bindings: `spectrogram` (with its picture, ridge, frames), `spectrum` and `peak`,
//! and the option parsing the other signal bindings share (`api_waterfall`, `api_order`,
//! `api_report`). Argument conversion only; the analysis is [`crate::signal`], the pictures
//! [`crate::plot::heatmap`].
//!
//! Quantities in and out (issue 15): times, frequencies and speeds are given with their units
//! (`frame: 0.1*s`, `f_max: 5*kHz`, `speed: 1500*rpm`) and numbers come back as quantities;
//! series stay SI (time s, speed rad/s, frequency Hz, angle rad) with their unit text. Only the
//! display axes of the saved pictures show rpm. A `speed` option takes a speed series (its unit a
//! rotation speed, rad/s or rpm) or one constant speed (a quantity, e.g. `1500*rpm`). Orders,
//! overlaps, dB spans and picture ranges are plain numbers.

use super::api_plot::save_bytes;
use super::api_series::Row;
use super::args::{count, fail, floats, num, qnum, type_of, Opts, RResult};
use super::quantity_ops::{qv_in, unit_q};
use super::{def, getter, qgetters, warn_call, Ctx, QRow};
use crate::plot::heatmap::{spectrogram_svg, HeatmapOptions};
use crate::quantity::{Dim, Quantity};
use crate::series::{fmt_num, Series};
use crate::signal::alias::{aliased_orders, speed_history};
use crate::signal::fft::{spectrum, SpectrumKind, SpectrumParams};
use crate::signal::stft::{spectrogram, FrameLength, Spectrogram, SpectrogramParams, XAxis};
use crate::signal::window::Window;
use rhai::{Dynamic, Engine, Map, NativeCallContext, INT};
use std::sync::Arc;

/// The script's spectrogram: the STFT and how its picture is drawn.
#[derive(Clone)]
pub struct Spectro {
    /// The analysis (speed attached when one was given).
    pub sg: Arc<Spectrogram>,
    /// x axis of the picture.
    pub axis: XAxis,
    /// Orders drawn as lines (multiples of the shaft speed).
    pub orders: Vec<f64>,
    /// Picture options.
    pub opts: HeatmapOptions,
}

/// Prefix `func: ` unless the engine's message already names it.
pub fn sig_err(
    func: &'static str,
) -> impl Fn(crate::signal::SignalError) -> Box<rhai::EvalAltResult> {
    move |e| {
        let m = e.to_string();
        if m.starts_with(func) {
            m.into()
        } else {
            format!("{func}: {m}").into()
        }
    }
}

/// The common spectral options: window, kind, dB reference, mean removal.
pub fn spectral(o: &Opts, func: &str) -> RResult<(Window, SpectrumKind, Option<f64>, bool)> {
    let window = match o.str("window")? {
        None => Window::Hann,
        Some(w) => Window::parse(&w).map_err(|e| format!("{func}: {e}"))?,
    };
    let kind = match o.str("kind")?.as_deref() {
        None | Some("amplitude") => SpectrumKind::Amplitude,
        Some("rms") => SpectrumKind::Rms,
        Some("power") => SpectrumKind::Power,
        Some("psd") => SpectrumKind::Psd,
        Some(k) => {
            return fail(format!(
                "{func}: kind \"{k}\" is unknown; use \"amplitude\", \"rms\", \"power\" or \"psd\""
            ))
        }
    };
    let db = match o.get("db") {
        None => None,
        Some(v) if v.is_bool() => v.as_bool().ok().filter(|b| *b).map(|_| 1.0),
        Some(v) => Some(num(v, &format!("{func}: db"))?),
    };
    let remove_mean = o.bool("remove_mean")?.unwrap_or(true);
    Ok((window, kind, db, remove_mean))
}

/// `[lo, hi]` from option `key`, lo < hi.
pub fn range(o: &Opts, func: &str, key: &str) -> RResult<Option<(f64, f64)>> {
    let Some(v) = o.get(key) else { return Ok(None) };
    let r = floats(v, &format!("{func}: {key}"))?;
    match r[..] {
        [a, b] if a < b => Ok(Some((a, b))),
        _ => fail(format!(
            "{func}: option `{key}` must be [min, max] with min < max, got {r:?}"
        )),
    }
}

/// Picture options of a heatmap: title, width, height (px), range, span, levels.
pub fn heat_opts(o: &Opts, func: &str) -> RResult<HeatmapOptions> {
    let mut h = HeatmapOptions {
        title: o.str("title")?.unwrap_or_default(),
        range: range(o, func, "range")?,
        span: o.f64("span")?,
        ..HeatmapOptions::default()
    };
    if let Some(w) = o.get("width") {
        h.width = count(w, &format!("{func}: width"), 320)? as u32;
    }
    if let Some(v) = o.get("height") {
        h.height = count(v, &format!("{func}: height"), 200)? as u32;
    }
    if let Some(v) = o.get("levels") {
        h.levels = count(v, &format!("{func}: levels"), 2)?;
    }
    Ok(h)
}

/// Picture options of a heatmap.
pub const PICTURE: &[&str] = &["title", "width", "height", "range", "span", "levels"];
/// Spectral options shared by every analysis.
pub const SPECTRAL: &[&str] = &["window", "kind", "db", "remove_mean"];
const SPECTROGRAM: &[&str] = &[
    "length",
    "frame [s]",
    "overlap",
    "f_max [Hz]",
    "orders",
    "speed [rpm]",
    "x",
];

/// Options `spectrogram` accepts.
pub fn spectrogram_keys() -> Vec<&'static str> {
    [SPECTROGRAM, SPECTRAL, PICTURE].concat()
}

/// `s` with its values in SI units of `dim` (a series stated in rpm or deg is scaled to rad/s
/// or rad); a series whose unit is another dimension is refused naming both, one without a
/// unit is taken as SI (`what` names the option, "order_map: speed").
pub fn series_in(s: &Series, dim: Dim, what: &str) -> RResult<Series> {
    let u = unit_q(&s.unit);
    if u.dim == dim {
        if u.value == 1.0 {
            return Ok(s.clone());
        }
        return Ok(Series {
            unit: dim.si_symbol(),
            y: Arc::new(s.y.iter().map(|y| y * u.value).collect()),
            ..s.clone()
        });
    }
    if u.dim.is_none() {
        return Ok(s.clone());
    }
    fail(format!(
        "{what}: series `{}` is in {} ({}), but {} is expected",
        s.name,
        s.unit,
        u.dim.describe(),
        dim.describe()
    ))
}

/// A speed series (its values in rad/s, or in the rotation-speed unit of its unit text), or a
/// constant speed (a quantity, e.g. `1500*rpm`) as a two-point series over `signal`'s span.
pub fn speed_series(v: &Dynamic, signal: &Series, func: &str) -> RResult<Series> {
    if let Some(s) = v.read_lock::<Series>() {
        let s = series_in(&s, Dim::SPEED, &format!("{func}: speed"))?;
        if let Some(i) = s.y.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
            return fail(format!("{func}: speed is {} at t = {} s (sample {i}); the speed must be ≥ 0 rpm and finite (a negative one is not taken as its absolute value: give the shaft's speed magnitude)", Quantity::new(s.y[i], Dim::SPEED), s.x[i]));
        }
        return Ok(s);
    }
    if !(v.is_float() || v.is_int() || v.is::<Quantity>()) {
        return fail(format!("{func}: option `speed` must be a speed series (over time in s) or a constant rotation speed (e.g. 1500*rpm), got {}", type_of(v)));
    }
    let w = qnum(v, &format!("{func}: speed"), "rpm")?;
    if !(w.is_finite() && w > 0.0) {
        return fail(format!("{func}: speed {} must be positive and finite (> 0 rpm); a negative speed is not taken as its absolute value", Quantity::new(w, Dim::SPEED)));
    }
    let (t0, t1) = (
        signal.x.first().copied().unwrap_or(0.0),
        signal.x.last().copied().unwrap_or(1.0),
    );
    let pad = (t1 - t0).abs().max(1.0);
    Series::time("speed", "rad/s", vec![t0 - pad, t1 + pad], vec![w, w])
        .map_err(|e| e.to_string().into())
}

/// The spectrogram of `signal` with options `o` (keys checked by the caller).
pub fn make_spectrogram(signal: &Series, o: &Opts, func: &'static str) -> RResult<Spectro> {
    let (window, kind, db_reference, remove_mean) = spectral(o, func)?;
    let length = match (o.get("length"), o.f64("frame")?) {
        (Some(_), Some(_)) => {
            return fail(format!(
                "{func}: give `length` (samples) or `frame` (a time, e.g. 0.1*s), not both"
            ))
        }
        (Some(l), None) => FrameLength::Samples(count(l, &format!("{func}: length"), 1)?),
        (None, Some(f)) => FrameLength::Seconds(f),
        (None, None) => {
            let n = signal.len().max(8);
            FrameLength::Samples(4096.min(1 << (usize::BITS - 1 - n.leading_zeros())))
        }
    };
    let params = SpectrogramParams {
        window,
        length,
        overlap: o.f64_or("overlap", 0.5)?,
        f_max: o.f64("f_max")?,
        kind,
        db_reference,
        remove_mean,
    };
    let mut sg =
        spectrogram(signal, &params, &super::run_control::control()).map_err(sig_err(func))?;
    let speed = o.get("speed");
    if let Some(v) = speed {
        if let Some(s) = v.read_lock::<Series>() {
            let s = series_in(&s, Dim::SPEED, &format!("{func}: speed"))?;
            sg = sg.with_speed(&s).map_err(sig_err(func))?;
        } else {
            let w = qnum(v, &format!("{func}: speed"), "rpm")?;
            sg = sg.with_speed_fn(|_| w);
        }
    }
    let is_series = speed.is_some_and(|v| v.is::<Series>());
    let axis = match o.str("x")?.as_deref() {
        None if is_series => XAxis::Speed,
        None | Some("time") => XAxis::Time,
        Some("speed") if is_series => XAxis::Speed,
        Some("speed") => return fail(format!("{func}: x: \"speed\" needs option `speed` as a speed series (over time in s); a constant speed cannot span an axis")),
        Some(x) => return fail(format!("{func}: x \"{x}\" is unknown; use \"time\" or \"speed\"")),
    };
    let orders = match o.get("orders") {
        None => Vec::new(),
        Some(v) => floats(v, &format!("{func}: orders"))?,
    };
    if !orders.is_empty() && speed.is_none() {
        return fail(format!("{func}: order lines need option `speed` (a speed series over time in s, or a constant speed, e.g. 1500*rpm)"));
    }
    if let (XAxis::Speed, Some(w)) = (axis, sg.speed.as_deref()) {
        let up = w.first() <= w.last();
        if let Some(i) = (1..w.len()).find(|&i| {
            if up {
                w[i] <= w[i - 1]
            } else {
                w[i] >= w[i - 1]
            }
        }) {
            return fail(format!(
                "{func}: a speed axis needs a speed that rises (or falls) through every frame, but it stalls or turns at {} s ({}); use x: \"time\", or analyse the run-up part alone",
                fmt_num(sg.time[i]),
                Quantity::new(w[i], Dim::SPEED)
            ));
        }
    }
    let out = Spectro {
        sg: Arc::new(sg),
        axis,
        orders,
        opts: heat_opts(o, func)?,
    };
    out.sg
        .order_lines(&out.orders, out.axis)
        .map_err(sig_err(func))?;
    Ok(out)
}

impl Spectro {
    /// One warning per drawn order that passes the Nyquist frequency at some frame's speed.
    pub fn aliasing(&self) -> Vec<String> {
        self.sg
            .aliased_orders(&self.orders)
            .iter()
            .map(|a| a.message(&self.sg.name))
            .collect()
    }

    /// The picture as SVG.
    pub fn svg(&self) -> RResult<String> {
        spectrogram_svg(&self.sg, self.axis, &self.orders, &self.opts)
            .map_err(|e| format!("spectrogram: {e}").into())
    }
}

/// The spectrum of `s` with options `map`, and a warning per requested order (`orders` with
/// `speed`) that passes the Nyquist frequency over the analysed stretch.
fn spectrum_of(s: &Series, map: &Map) -> RResult<(Series, Vec<String>)> {
    let o = Opts::new("spectrum", map, &spectrum_options())?;
    let (window, kind, db_reference, remove_mean) = spectral(&o, "spectrum")?;
    let p = SpectrumParams {
        window,
        kind,
        db_reference,
        remove_mean,
        start: o.f64("start")?,
        end: o.f64("end")?,
    };
    let sp = spectrum(s, &p).map_err(sig_err("spectrum"))?.to_series();
    let orders = match o.get("orders") {
        None => Vec::new(),
        Some(v) => floats(v, "spectrum: orders")?,
    };
    let warnings = match o.get("speed") {
        None if !orders.is_empty() => return fail("spectrum: `orders` need option `speed` (a speed series over time in s, or a constant speed, e.g. 1500*rpm) to check them against the Nyquist frequency"),
        None => Vec::new(),
        Some(v) => {
            let profile = speed_series(v, s, "spectrum")?;
            let fs = 1.0 / crate::signal::sample_interval(s, 2).map_err(sig_err("spectrum"))?;
            let t0 = p.start.unwrap_or(s.x[0]);
            let t1 = p.end.unwrap_or(s.x[s.len() - 1]);
            let (t, w) = speed_history(&profile, t0, t1);
            aliased_orders(&orders, &t, &w, fs).iter().map(|a| a.message(&s.name)).collect()
        }
    };
    let sp = match o.f64("f_max")? {
        None => sp,
        Some(f) if f > 0.0 => {
            let k = sp.x.partition_point(|&x| x <= f);
            Series::new(
                &sp.name,
                &sp.unit,
                "frequency",
                "Hz",
                sp.x[..k].to_vec(),
                sp.y[..k].to_vec(),
            )
            .map_err(|e| e.to_string())?
        }
        Some(f) => {
            return fail(format!(
                "spectrum: f_max {} must be above 0 Hz",
                Quantity::hz(f)
            ))
        }
    };
    Ok((sp, warnings))
}

/// A series from its labels, abscissa and values.
pub fn series_of(
    name: &str,
    unit: &str,
    x_name: &str,
    x_unit: &str,
    x: &[f64],
    y: Vec<f64>,
) -> Series {
    Series {
        name: name.into(),
        unit: unit.into(),
        x_name: x_name.into(),
        x_unit: x_unit.into(),
        x: Arc::new(x.to_vec()),
        y: Arc::new(y),
    }
}

/// Register the signal-analysis functions and types.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Spectro>("spectrogram");
    register_spectrograms(engine, ctx);
    register_spectrogram_properties(engine);
    register_spectrogram_results(engine);
    register_spectra(engine, ctx);
}

/// `spectrogram(signal[, opts])`, its picture (`save`, `to_svg`) and summary.
fn register_spectrograms(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "spectrogram", &["signal: series", "opts: map", "spectrogram"],
        "Short-time FFT of a time series: #{ window \"hann\"|\"rectangular\"|\"hamming\"|\"blackman\"|\"flat_top\", length (samples, default 4096 or the largest power of two in the series) | frame (a time, e.g. 0.1*s), overlap (0–0.95, default 0.5), f_max (a frequency, e.g. 5*kHz), kind \"amplitude\"|\"rms\"|\"power\"|\"psd\", db (true = re 1 unit, or the reference as a plain number in the signal's unit), speed (a speed series, or a constant speed e.g. 1500*rpm), orders ([multiples of shaft speed] drawn as lines \"28×\"; an order above the Nyquist frequency at some frame warns with the speed where it crosses and the sample rate that avoids it), x \"time\"|\"speed\" (default speed with a speed series), title, width, height (px), range [lo, hi], span (dB shown below the peak), levels }.",
        move |nc: NativeCallContext, s: Series, map: Map| -> RResult<Spectro> {
            let o = Opts::new("spectrogram", &map, &spectrogram_keys())?;
            let sg = make_spectrogram(&s, &o, "spectrogram")?;
            for w in sg.aliasing() {
                warn_call(&c, &nc, &format!("spectrogram: {w}"));
            }
            Ok(sg)
        });
    def(engine, "spectrogram", &["signal: series", "spectrogram"],
        "Short-time FFT of a time series over time with the defaults (Hann, 4096 samples, 50 % overlap, amplitude); no speed needed.",
        |s: Series| make_spectrogram(&s, &Opts::new("spectrogram", &Map::new(), &[])?, "spectrogram"));
    let c = Arc::clone(ctx);
    def(engine, "save", &["sg: &mut spectrogram", "path: string", "string"],
        "Write the spectrogram as an SVG heatmap (colour bar, order lines; MAX-binned to at most 300 × 256 cells so the file stays small); relative paths go into the output folder. Returns the path written.",
        move |s: &mut Spectro, path: &str| save_bytes(&c, path, s.svg()?.as_bytes()));
    def(
        engine,
        "to_svg",
        &["sg: &mut spectrogram", "string"],
        "The spectrogram picture as SVG text.",
        |s: &mut Spectro| s.svg(),
    );
    engine.register_fn("to_string", |s: &mut Spectro| {
        format!("spectrogram of `{}`: {} frames × {} bins, {} Hz per bin, {}-sample {} frames, hop {} ({}); save it with .save(\"name.svg\")",
            s.sg.name, s.sg.frames(), s.sg.bins(), fmt_num(s.sg.resolution()), s.sg.frame_length, s.sg.window.name(), s.sg.hop, s.sg.unit)
    });
}

/// The spectrogram's properties: frames, bins, resolution (Hz), frame length, hop, sample rate
/// (Hz) as quantities, unit, speed (series in rad/s).
fn register_spectrogram_properties(engine: &mut Engine) {
    #[rustfmt::skip]
    let counts: [Row<Spectro, INT>; 4] = [
        ("frames", "Number of frames.", |s| s.sg.frames() as INT),
        ("bins", "Number of frequency bins kept.", |s| s.sg.bins() as INT),
        ("frame_length", "Frame length (samples).", |s| s.sg.frame_length as INT),
        ("hop", "Hop between frames (samples).", |s| s.sg.hop as INT),
    ];
    for (name, doc, f) in counts {
        getter(engine, "spectrogram", name, "int", doc, f);
    }
    #[rustfmt::skip]
    let numbers: [QRow<Spectro>; 2] = [
        ("resolution", "Hz", "Bin width (Hz).", |s| s.sg.resolution()),
        ("sample_rate", "Hz", "Sample rate of the analysed series (Hz).", |s| s.sg.sample_rate),
    ];
    qgetters(engine, "spectrogram", &numbers);
    getter(
        engine,
        "spectrogram",
        "unit",
        "string",
        "Unit of the values, e.g. \"N\" or \"dB re 1 N\".",
        |s: &mut Spectro| s.sg.unit.clone(),
    );
    getter(
        engine,
        "spectrogram",
        "speed",
        "series",
        "Shaft speed at each frame centre (rad/s over s); empty without a speed.",
        |s: &mut Spectro| {
            let w = s.sg.speed.clone().unwrap_or_default();
            let t = if w.is_empty() {
                &[][..]
            } else {
                &s.sg.time[..]
            };
            series_of("speed", "rad/s", "time", "s", t, w)
        },
    );
}

/// `sg.ridge()` and `sg.frame(i)`.
fn register_spectrogram_results(engine: &mut Engine) {
    def(
        engine,
        "ridge",
        &["sg: &mut spectrogram", "series"],
        "Frequency of the largest bin of every frame (Hz over frame-centre time in s).",
        |s: &mut Spectro| {
            series_of(
                &format!("{} ridge", s.sg.name),
                "Hz",
                "time",
                "s",
                &s.sg.time,
                s.sg.ridge(),
            )
        },
    );
    def(engine, "frame", &["sg: &mut spectrogram", "i: int", "series"],
        "The spectrum of frame i (unit of the spectrogram over frequency in Hz); negative i counts from the end.",
        |s: &mut Spectro, i: INT| -> RResult<Series> {
            let n = s.sg.frames() as INT;
            let j = if i < 0 { n + i } else { i };
            if !(0..n).contains(&j) {
                return fail(format!("frame: index {i} is outside 0..{n} frames"));
            }
            let t = s.sg.time[j as usize];
            Ok(series_of(&format!("{} at {} s", s.sg.name, fmt_num(t)), &s.sg.unit, "frequency", "Hz", &s.sg.frequency, s.sg.frame(j as usize).to_vec()))
        });
}

/// `spectrum(signal[, opts])` and `peak(series)`.
fn register_spectra(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "spectrum", &["signal: series", "opts: map", "series"],
        "One-sided FFT spectrum of a stretch of a time series, over frequency (Hz): #{ window (default \"hann\"; \"flat_top\" reads amplitudes within 0.1 % anywhere in a bin), kind \"amplitude\"|\"rms\"|\"power\"|\"psd\", start, end (times, e.g. 0.2*s), db (true = re 1 unit, or the reference as a plain number in the signal's unit), f_max (a frequency, e.g. 5*kHz), remove_mean, orders ([multiples of shaft speed], with speed: a speed series or a constant speed e.g. 1500*rpm) — an order above the Nyquist frequency over the stretch warns with the speed where it crosses and the sample rate that avoids it }.",
        move |nc: NativeCallContext, s: Series, map: Map| -> RResult<Series> {
            let (sp, warnings) = spectrum_of(&s, &map)?;
            for w in warnings {
                warn_call(&c, &nc, &format!("spectrum: {w}"));
            }
            Ok(sp)
        });
    def(
        engine,
        "spectrum",
        &["signal: series", "series"],
        "One-sided amplitude spectrum (Hann, whole series) over frequency (Hz).",
        |s: Series| -> RResult<Series> { Ok(spectrum_of(&s, &Map::new())?.0) },
    );
    let c = Arc::clone(ctx);
    def(engine, "peak", &["s: series", "map"],
        "The largest finite sample of a series and where it is: #{ x (a quantity of the series' x unit, e.g. a frequency for a spectrum), y (a quantity of the series' unit; a plain number for dB or a unit outside the table), index }; NaN and ±inf samples are skipped, with a warning.",
        move |nc: NativeCallContext, s: Series| -> RResult<Map> {
            if let Some(w) = super::api_series::non_finite_note(&s) {
                warn_call(&c, &nc, &w);
            }
            let Some((i, y)) = s.peak() else {
                return fail(format!("peak: series `{}` has no finite sample", s.name));
            };
            let mut m = Map::new();
            m.insert("x".into(), qv_in(s.x[i], &s.x_unit));
            m.insert("y".into(), qv_in(y, &s.unit));
            m.insert("index".into(), Dynamic::from_int(i as INT));
            Ok(m)
        });
}

/// Options of `spectrum` (units in brackets, DESIGN.md §2).
pub fn spectrum_options() -> Vec<&'static str> {
    [
        SPECTRAL,
        &[
            "start [s]",
            "end [s]",
            "f_max [Hz]",
            "orders",
            "speed [rpm]",
        ],
    ]
    .concat()
}

#[cfg(test)]
mod tests {
    use crate::script::{engine, Context};
    use crate::series::Series;
    use rhai::{Dynamic, Scope};
    use std::sync::Arc;

    /// Evaluate `src` with the speed series `sp` (1500 rpm for 1 s, stated in `unit`) in scope.
    fn eval(src: &str, unit: &str, value: f64) -> Result<Dynamic, String> {
        let mut c = Context::new(std::env::temp_dir(), std::env::temp_dir());
        c.echo_warnings = false;
        let ctx = Arc::new(c);
        let e = engine(&ctx);
        let mut scope = Scope::new();
        let sp = Series::time("speed", unit, vec![0.0, 1.0], vec![value; 2]).unwrap();
        scope.push("sp", sp);
        e.eval_with_scope::<Dynamic>(&mut scope, src)
            .map_err(|e| e.to_string())
    }

    const RAD_S: f64 = 1500.0 * std::f64::consts::TAU / 60.0;

    #[test]
    fn a_synthetic_order_peaks_at_order_times_shaft_frequency() {
        // Order 20 at 1500 rpm (25 Hz) is a 500 Hz line (THEORY.md §H: f = order·n/60); the
        // flat-top window's scalloping loss is below 0.1 % (its documented accuracy, see the
        // `spectrum` doc line); 1 % allowed here.
        let src =
            "let s = order_signal(sp, #{ sample_rate: 4*kHz, orders: [20], amplitudes: [2.0] });
                   let pk = peak(spectrum(s, #{ window: \"flat_top\" }));
                   [pk.x / Hz, pk.y]";
        for (unit, v) in [("rad/s", RAD_S), ("rpm", 1500.0)] {
            let r = eval(src, unit, v).unwrap().cast::<rhai::Array>();
            let (f, a) = (r[0].as_float().unwrap(), r[1].as_float().unwrap());
            // One bin is 4000/4001 Hz wide: the line is read within one bin.
            assert!((f - 500.0).abs() < 1.0, "{unit}: peak at {f} Hz");
            assert!((a - 2.0).abs() < 0.02, "{unit}: amplitude {a}");
        }
    }

    #[test]
    fn signal_options_take_units_and_refuse_slips_with_the_fix() {
        let e = eval(
            "order_signal(sp, #{ sample_rate: 4000, orders: [20] })",
            "rad/s",
            RAD_S,
        )
        .unwrap_err();
        assert!(
            e.contains("order_signal: `sample_rate` is a frequency (Hz): write `4000*Hz`"),
            "{e}"
        );
        let e = eval(
            "let s = order_signal(sp, #{ sample_rate: 4*kHz, orders: [20] }); spectrogram(s, #{ speed: 1500, orders: [20] })",
            "rad/s",
            RAD_S,
        )
        .unwrap_err();
        assert!(
            e.contains("spectrogram: `speed` is a rotation speed (rad/s): write `1500*rpm`"),
            "{e}"
        );
        let e = eval(
            "order_signal(sp, #{ sample_rate: 4*kHz, orders: [20] })",
            "N",
            1.0,
        )
        .unwrap_err();
        assert!(
            e.contains("order_signal: speed: series `speed` is in N (force (N))")
                && e.contains("rotation speed (rad/s) is expected"),
            "{e}"
        );
        // The sample rate comes back as a frequency: 4001 samples over 1 s is 4 kHz exactly.
        let r = eval(
            "let sig = order_signal(sp, #{ sample_rate: 4*kHz, orders: [20] }); let sg = spectrogram(sig, #{ speed: 1500*rpm, frame: 0.25*s }); [sg.sample_rate / Hz, sg.resolution / Hz, sg.frame_length]",
            "rad/s",
            RAD_S,
        )
        .unwrap()
        .cast::<rhai::Array>();
        let fs = r[0].as_float().unwrap();
        assert!((fs - 4000.0).abs() < 1e-6 * 4000.0, "{fs}");
        // A 0.25 s frame at 4 kHz is 1000 samples (rounded by the engine to its frame rule);
        // the bin width is fs / frame length.
        let n = r[2].as_int().unwrap() as f64;
        assert!((r[1].as_float().unwrap() - fs / n).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn phases_are_angles_and_the_static_value_has_the_signal_dimension() {
        // sin(0 + 90°) = 1: the first sample is offset + amplitude (closed form).
        let s = eval(
            "order_signal(sp, #{ sample_rate: 4*kHz, orders: [20], amplitudes: [2.0], phases: [90*deg], offset: 10.0, unit: \"N\" })",
            "rad/s",
            RAD_S,
        )
        .unwrap()
        .cast::<Series>();
        assert!((s.y[0] - 12.0).abs() < 1e-12, "{}", s.y[0]);
        let e = eval(
            "order_signal(sp, #{ sample_rate: 4*kHz, orders: [20], phases: [1.57] })",
            "rad/s",
            RAD_S,
        )
        .unwrap_err();
        assert!(
            e.contains("order_signal: `phases[0]`") && e.contains("write `1.57*deg`"),
            "{e}"
        );
        // Per-cycle max (10 + 2) N over the static 10 N: 1.2 in every cycle (closed form).
        let src = "let s = order_signal(sp, #{ sample_rate: 4*kHz, orders: [20], amplitudes: [2.0], offset: 10.0, unit: \"N\" });
                   let e = envelope(s, #{ speed: sp, teeth: 20 });
                   e.dynamic_factor(STATIC)";
        let d = eval(&src.replace("STATIC", "10*N"), "rad/s", RAD_S)
            .unwrap()
            .cast::<Series>();
        // The 200-sample cycle's samples straddle the crest: cos(π/200)-level error, < 1e-3.
        assert!(d.y.iter().all(|v| (v - 1.2).abs() < 1e-3), "{:?}", d.y);
        let e = eval(&src.replace("STATIC", "10"), "rad/s", RAD_S).unwrap_err();
        assert!(
            e.contains("dynamic_factor: `static` is a force (N): write `10*N`"),
            "{e}"
        );
    }
}
