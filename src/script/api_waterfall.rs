//! The `waterfall` picture: spectra stacked front to back, from a spectrogram or from a series
//! with the spectrogram options (parsed by [`super::api_signal`]); `waterfall(data[, opts])`, its
//! `save`, `to_svg` and summary. The drawing is [`crate::plot::heatmap::render_waterfall`].

use super::api_plot::save_bytes;
use super::api_series::to_series;
use super::api_signal::{make_spectrogram, range, sig_err, spectrogram_keys, Spectro};
use super::args::{count, Opts, RResult};
use super::{def, Ctx};
use crate::plot::heatmap::{render_waterfall, WaterfallOptions};
use crate::signal::Grid;
use rhai::{Dynamic, Engine, Map};
use std::sync::Arc;

/// The script's waterfall picture.
#[derive(Clone)]
pub struct Waterfall {
    /// The spectrogram grid (x time in s or speed in rpm, y frequency in Hz).
    pub grid: Arc<Grid>,
    /// Picture options.
    pub opts: WaterfallOptions,
}

fn waterfall(v: &Dynamic, map: &Map) -> RResult<Waterfall> {
    let sg = if let Some(s) = v.read_lock::<Spectro>() {
        Opts::new("waterfall", map, WATERFALL_OWN)?;
        s.clone()
    } else {
        let series = to_series(v, "waterfall: signal")?;
        let mut keys: Vec<&str> = spectrogram_keys()
            .into_iter()
            .filter(|k| !WATERFALL_OWN.contains(k) && !["levels", "orders"].contains(k))
            .collect();
        keys.extend(WATERFALL_OWN);
        let o = Opts::new("waterfall", map, &keys)?;
        make_spectrogram(&series, &o, "waterfall")?
    };
    // The keys were checked above; wrap the map again to read the picture options.
    let o = Opts::new("waterfall", map, &waterfall_options())?;
    let grid = sg.sg.grid(sg.axis).map_err(sig_err("waterfall"))?;
    let mut opts = WaterfallOptions {
        title: o.str("title")?.unwrap_or_default(),
        range: range(&o, "waterfall", "range")?,
        span: o.f64("span")?,
        ..WaterfallOptions::default()
    };
    if let Some(v) = o.get("max_traces") {
        opts.max_traces = count(v, "waterfall: max_traces", 2)?;
    }
    if let Some(v) = o.get("width") {
        opts.width = count(v, "waterfall: width", 320)? as u32;
    }
    if let Some(v) = o.get("height") {
        opts.height = count(v, "waterfall: height", 200)? as u32;
    }
    Ok(Waterfall {
        grid: Arc::new(grid),
        opts,
    })
}

/// Register `waterfall(data[, opts])`, its `save`, `to_svg` and summary.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Waterfall>("waterfall");
    def(engine, "waterfall", &["data: series | spectrogram", "opts: map", "waterfall"],
        "Spectra stacked front to back, an alternative to the heatmap: from a spectrogram, or a series with the spectrogram options; #{ title, width, height (px), max_traces (default 40), range [lo, hi], span }.",
        |v: Dynamic, m: Map| waterfall(&v, &m));
    def(
        engine,
        "waterfall",
        &["data: series | spectrogram", "waterfall"],
        "Spectra stacked front to back with the defaults.",
        |v: Dynamic| waterfall(&v, &Map::new()),
    );
    let c = Arc::clone(ctx);
    def(engine, "save", &["w: &mut waterfall", "path: string", "string"],
        "Write the waterfall as SVG; relative paths go into the output folder. Returns the path written.",
        move |w: &mut Waterfall, path: &str| -> RResult<String> {
            let svg = render_waterfall(&w.grid, &w.opts).map_err(|e| e.to_string())?;
            save_bytes(&c, path, svg.as_bytes())
        });
    def(
        engine,
        "to_svg",
        &["w: &mut waterfall", "string"],
        "The waterfall as SVG text.",
        |w: &mut Waterfall| -> RResult<String> {
            render_waterfall(&w.grid, &w.opts).map_err(|e| e.to_string().into())
        },
    );
    engine.register_fn("to_string", |w: &mut Waterfall| {
        format!(
            "waterfall of `{}`: {} spectra; save it with .save(\"name.svg\")",
            w.grid.name,
            w.grid.nx()
        )
    });
}

/// The waterfall's own picture options.
const WATERFALL_OWN: &[&str] = &["title", "width", "height", "max_traces", "range", "span"];

/// Options of `waterfall` (a spectrogram's, when given a signal, and its own).
pub fn waterfall_options() -> Vec<&'static str> {
    [spectrogram_keys(), WATERFALL_OWN.to_vec()].concat()
}
