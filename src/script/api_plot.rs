//! The `plot` script type and file output of series: SVG and CSV, written atomically into the
//! output folder.

use super::api_series::to_series;
use super::args::{engine_err, fail, num, Opts, RResult};
use super::{def, warn_call, Ctx};
use crate::plot::LinePlot;
use crate::series::Series;
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext};
use std::sync::Arc;

/// A plot ready to save.
#[derive(Clone)]
pub struct Plot(pub LinePlot);

/// One plottable value: a series, an array of numbers, or an object with a natural curve
/// (an STE plots its curve in µm).
fn plottable(v: &Dynamic, what: &str) -> RResult<Series> {
    if let Some(s) = super::api_ste::plot_series(v) {
        return Ok(s);
    }
    to_series(v, what)
}

fn series_list(v: &Dynamic) -> RResult<Vec<Series>> {
    if let Some(arr) = v.read_lock::<Array>() {
        let numbers = arr.iter().all(|x| x.is_float() || x.is_int());
        if !arr.is_empty() && !numbers {
            return arr
                .iter()
                .enumerate()
                .map(|(i, s)| plottable(s, &format!("plot: item {i}")))
                .collect();
        }
    }
    Ok(vec![plottable(v, "plot: data")?])
}

/// The plot of `v` with options `opts`; a warning at the calling line counts non-finite points (drawn as gaps).
fn make_warn(ctx: &Ctx, nc: &NativeCallContext, v: &Dynamic, opts: &Map) -> RResult<Plot> {
    let p = make(v, opts)?;
    if let Some(note) = p.0.non_finite_note() {
        let title = &p.0.title;
        warn_call(
            ctx,
            nc,
            &format!("plot `{title}`: {note}; they are drawn as gaps in the line"),
        );
    }
    Ok(p)
}

fn make(v: &Dynamic, opts: &Map) -> RResult<Plot> {
    let o = Opts::new("plot", opts, PLOT_OPTIONS)?;
    let list = series_list(v)?;
    let mut p = LinePlot::from_series(&list);
    let all_ste = match v.read_lock::<Array>() {
        Some(arr) => !arr.is_empty() && arr.iter().all(super::api_ste::is_ste),
        None => super::api_ste::is_ste(v),
    };
    if all_ste {
        p.y_label = "STE (µm)".into();
        p.title = "static transmission error".into();
    }
    if let Some(t) = o.str("title")? {
        p.title = t;
    }
    if let Some(t) = o.str("x_label")? {
        p.x_label = t;
    }
    if let Some(t) = o.str("y_label")? {
        p.y_label = t;
    }
    if let Some(labels) = o.get("labels") {
        let Some(arr) = labels.read_lock::<Array>() else {
            return fail("plot: option `labels` must be an array of strings, one per series");
        };
        if arr.len() != p.curves.len() {
            return fail(format!(
                "plot: {} labels given for {} series",
                arr.len(),
                p.curves.len()
            ));
        }
        for (c, l) in p.curves.iter_mut().zip(arr.iter()) {
            c.label = l.to_string();
        }
    }
    let w = o.f64_or("width", p.size.0 as f64)?;
    let h = o.f64_or("height", p.size.1 as f64)?;
    if !(200.0..=4000.0).contains(&w) || !(150.0..=4000.0).contains(&h) {
        return fail(format!(
            "plot: size {w}×{h} px is outside 200–4000 × 150–4000 px"
        ));
    }
    p.size = (w as u32, h as u32);
    p.panels = o.bool("panels")?.unwrap_or(false);
    for (key, slot) in [("x_range", &mut p.x_range), ("y_range", &mut p.y_range)] {
        if let Some(r) = o.get(key) {
            let Some(arr) = r.read_lock::<Array>() else {
                return fail(format!("plot: option `{key}` must be [min, max]"));
            };
            if arr.len() != 2 {
                return fail(format!("plot: option `{key}` must be [min, max]"));
            }
            // A range in quantities is restated in the axis' unit (the first series'), plain
            // numbers are in that unit already.
            let axis = list.first().map_or(String::new(), |s| {
                if key == "x_range" {
                    s.x_unit.clone()
                } else {
                    s.unit.clone()
                }
            });
            let u = super::quantity_ops::unit_q(&axis);
            let end = |v: &Dynamic| -> RResult<f64> {
                if v.is::<crate::quantity::Quantity>() {
                    Ok(
                        super::args::qnum(v, &format!("plot: {key}"), &u.dim.unit_text())?
                            / u.value,
                    )
                } else {
                    num(v, key)
                }
            };
            let (a, b) = (end(&arr[0])?, end(&arr[1])?);
            if a.partial_cmp(&b) != Some(std::cmp::Ordering::Less) {
                return fail(format!(
                    "plot: option `{key}` = [{a}, {b}] must have min < max"
                ));
            }
            *slot = Some((a, b));
        }
    }
    Ok(Plot(p))
}

/// Write `bytes` to the script's output path `path`; returns the full path written.
pub fn save_bytes(ctx: &Ctx, path: &str, bytes: &[u8]) -> RResult<String> {
    let full = ctx.output_path(path)?;
    crate::export::write_atomic(&full, bytes).map_err(engine_err)?;
    ctx.note_written(&full, bytes);
    if ctx.announce_writes {
        eprintln!("wrote {}", full.display());
    }
    Ok(full.display().to_string())
}

/// Register `plot` and file output.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Plot>("plot");
    let c = Arc::clone(ctx);
    def(engine, "plot", &["data: series | [series]", "plot"],
        "A line plot of a series or an array of series (axis labels from their names and units); NaN and ±inf samples are gaps in the line, counted in a note and a warning.",
        move |nc: NativeCallContext, v: Dynamic| make_warn(&c, &nc, &v, &Map::new()));
    let c = Arc::clone(ctx);
    def(engine, "plot", &["data: series | [series]", "opts: map", "plot"],
        "A line plot with #{ title, x_label, y_label, labels, width, height (px), x_range, y_range, panels (one stacked panel per series with a shared x axis, default false) }.",
        move |nc: NativeCallContext, v: Dynamic, o: Map| make_warn(&c, &nc, &v, &o));
    let c = Arc::clone(ctx);
    def(engine, "save", &["p: &mut plot", "path: string", "string"],
        "Write the plot as SVG; a relative path goes into the output folder (folders are created, the write is atomic). Returns the path written.",
        move |p: &mut Plot, path: &str| -> RResult<String> {
            let svg = p.0.to_svg().map_err(engine_err)?;
            save_bytes(&c, path, svg.as_bytes())
        });
    def(
        engine,
        "to_svg",
        &["p: &mut plot", "string"],
        "The plot as SVG text.",
        |p: &mut Plot| -> RResult<String> { p.0.to_svg().map_err(engine_err) },
    );
    let c = Arc::clone(ctx);
    def(engine, "to_csv", &["s: &mut series", "path: string", "string"],
        "Write the series as CSV (header with units); relative paths go into the output folder. Returns the path written.",
        move |s: &mut Series, path: &str| -> RResult<String> {
            let text = crate::export::series_csv(std::slice::from_ref(s)).map_err(engine_err)?;
            save_bytes(&c, path, text.as_bytes())
        });
    let c = Arc::clone(ctx);
    def(engine, "to_csv", &["list: [series]", "path: string", "string"],
        "Write series of equal length side by side as CSV (x column from the first). Returns the path written.",
        move |list: Array, path: &str| -> RResult<String> {
            let s: Vec<Series> = list.iter().enumerate().map(|(i, v)| to_series(v, &format!("to_csv: series {i}"))).collect::<RResult<_>>()?;
            let text = crate::export::series_csv(&s).map_err(engine_err)?;
            save_bytes(&c, path, text.as_bytes())
        });
    engine.register_fn("to_string", |p: &mut Plot| {
        format!(
            "plot `{}`: {} curve(s), {}×{} px; save it with .save(\"name.svg\")",
            p.0.title,
            p.0.curves.len(),
            p.0.size.0,
            p.0.size.1
        )
    });
    engine.register_fn("to_debug", |p: &mut Plot| format!("plot `{}`", p.0.title));
}

/// Options of `plot` (units in brackets, DESIGN.md §2).
pub const PLOT_OPTIONS: &[&str] = &[
    "title", "x_label", "y_label", "labels", "width", "height", "x_range", "y_range", "panels",
];
