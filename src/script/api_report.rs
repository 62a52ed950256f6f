//! The Campbell diagram and the study report: `campbell` and `report("report.html", [plots…],
//! #{ … })`. Argument conversion, crossings of straight order lines with mode lines, and HTML
//! assembly; the pictures are [`crate::plot::heatmap`].
//!
//! Campbell crossings come from the engine's one search, `crate::solve::campbell::crossing_speeds`
//! (exact on the piecewise-linear speed grid; a constant mode f crosses order k at n = 60·f/k).

use super::api_order::OrderMapObj;
use super::api_plot::{save_bytes, Plot};
use super::api_signal::Spectro;
use super::api_waterfall::Waterfall;
use super::args::{count, fail, floats, num, qfloats, qnum, type_of, Opts, RResult};
use super::quantity_ops::qv;
use super::{def, getter, Ctx};
use crate::plot::heatmap::{render_lines, render_waterfall, ChartLine, LineChart, Marker};
use crate::quantity::Quantity;
use crate::series::{fmt_num, Series};
use crate::signal::stft::order_label;
use crate::units::RPM;
use rhai::{Array, Dynamic, Engine, Map, INT};
use std::f64::consts::PI;
use std::sync::Arc;

/// A crossing of a mode line with an order line.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Index of the mode (0-based).
    pub mode: usize,
    /// Order (multiples of the shaft speed).
    pub order: f64,
    /// Shaft speed (rad/s).
    pub speed: f64,
    /// Frequency (Hz).
    pub frequency: f64,
}

/// The script's Campbell diagram: the chart and its crossings.
#[derive(Clone)]
pub struct Campbell {
    /// The chart (x in rpm, y in Hz).
    pub chart: Arc<LineChart>,
    /// Crossings of every mode with every order.
    pub crossings: Arc<Vec<Crossing>>,
}

/// Crossings of mode lines `modes[m][i]` (Hz at speeds `w[i]` rad/s) with order lines k·ω/2π
/// (the search is `crate::solve::campbell::crossing_speeds`).
pub fn crossings(w: &[f64], modes: &[Vec<f64>], orders: &[f64]) -> Vec<Crossing> {
    let mut out = Vec::new();
    for (mode, f) in modes.iter().enumerate() {
        for &order in orders {
            for speed in crate::solve::campbell::crossing_speeds(w, f, order) {
                out.push(Crossing {
                    mode,
                    order,
                    speed,
                    frequency: order * speed / (2.0 * PI),
                });
            }
        }
    }
    out
}

/// A Campbell diagram from script options (see the `campbell` doc line).
pub fn campbell(map: &Map) -> RResult<Campbell> {
    let o = Opts::new("campbell", map, CAMPBELL_CHART_OPTIONS)?;
    let Some(s) = o.get("speeds") else {
        return fail("campbell: option `speeds` (array of shaft speeds, ascending, e.g. [0*rpm, 15000*rpm]; [from, to] is enough for constant modes) is required");
    };
    let w = qfloats(s, "campbell: speeds", "rpm")?;
    if w.len() < 2
        || w.windows(2)
            .any(|p| p[1].partial_cmp(&p[0]) != Some(std::cmp::Ordering::Greater))
        || w.iter().any(|v| !v.is_finite() || *v < 0.0)
    {
        return fail(format!(
            "campbell: `speeds` must hold at least 2 ascending speeds ≥ 0 rpm, got [{}] rpm",
            w.iter()
                .map(|v| fmt_num(v / RPM))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let mut modes = Vec::new();
    if let Some(f) = o.get("frequencies") {
        let Some(arr) = f.read_lock::<Array>() else {
            return fail(format!("campbell: `frequencies` must be an array of mode frequencies (Hz, or an array of Hz per speed), got {}", type_of(f)));
        };
        for (i, m) in arr.iter().enumerate() {
            let what = format!("campbell: frequencies[{i}]");
            let line = if m.is_array() {
                qfloats(m, &what, "Hz")?
            } else {
                vec![qnum(m, &what, "Hz")?; w.len()]
            };
            if line.len() != w.len() {
                return fail(format!(
                    "campbell: frequencies[{i}] has {} values for {} speeds",
                    line.len(),
                    w.len()
                ));
            }
            modes.push(line);
        }
    }
    let orders = match o.get("orders") {
        Some(v) => floats(v, "campbell: orders")?,
        None => Vec::new(),
    };
    if let Some(k) = orders.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
        return fail(format!("campbell: order {k} must be above 0"));
    }
    let labels: Vec<String> = match o.get("labels") {
        None => (1..=modes.len()).map(|i| format!("mode {i}")).collect(),
        Some(v) => {
            let arr = v
                .read_lock::<Array>()
                .map(|a| a.iter().map(|x| x.to_string()).collect::<Vec<_>>())
                .unwrap_or_default();
            if arr.len() != modes.len() {
                return fail(format!(
                    "campbell: {} labels for {} modes; give one string per mode",
                    arr.len(),
                    modes.len()
                ));
            }
            arr
        }
    };
    let rpm: Vec<f64> = w.iter().map(|w| w / RPM).collect();
    let mut chart = LineChart {
        title: o.str("title")?.unwrap_or_else(|| "Campbell diagram".into()),
        x_name: "speed".into(),
        x_unit: "rpm".into(),
        y_name: "frequency".into(),
        y_unit: "Hz".into(),
        ..LineChart::default()
    };
    for (f, label) in modes.iter().zip(&labels) {
        chart.lines.push(ChartLine {
            label: label.clone(),
            points: rpm.iter().copied().zip(f.iter().copied()).collect(),
            dashed: false,
        });
    }
    let (w0, w1) = (w[0], w[w.len() - 1]);
    for &k in &orders {
        let f = |w: f64| k * w / (2.0 * PI);
        chart.lines.push(ChartLine {
            label: order_label(k),
            points: vec![(w0 / RPM, f(w0)), (w1 / RPM, f(w1))],
            dashed: true,
        });
    }
    let cross = if o.bool("crossings")?.unwrap_or(true) {
        crossings(&w, &modes, &orders)
    } else {
        Vec::new()
    };
    chart.markers = cross
        .iter()
        .map(|c| Marker {
            x: c.speed / RPM,
            y: c.frequency,
            label: format!("{} rpm", fmt_num(c.speed / RPM)),
            // Higher crossings first: the mesh orders' (the gear's main excitation) sit there,
            // and the low ones crowd; the `crossings` table lists every one.
            weight: c.frequency,
        })
        .collect();
    if let Some(f) = o.f64("f_max")? {
        chart.y_range = Some((0.0, f));
    }
    if let Some(v) = o.get("width") {
        chart.width = count(v, "campbell: width", 320)? as u32;
    }
    if let Some(v) = o.get("height") {
        chart.height = count(v, "campbell: height", 200)? as u32;
    }
    Ok(Campbell {
        chart: Arc::new(chart),
        crossings: Arc::new(cross),
    })
}

/// Title and SVG of anything that draws: plot, spectrogram, order map, Campbell, waterfall.
pub fn figure_svg(v: &Dynamic) -> Option<RResult<(String, String)>> {
    let err = |e: &dyn std::fmt::Display| -> Box<rhai::EvalAltResult> { e.to_string().into() };
    if let Some(p) = v.read_lock::<Plot>() {
        return Some(
            p.0.to_svg()
                .map(|s| (p.0.title.clone(), s))
                .map_err(|e| err(&e)),
        );
    }
    if let Some(s) = v.read_lock::<Spectro>() {
        let t = if s.opts.title.is_empty() {
            format!("spectrogram of {}", s.sg.name)
        } else {
            s.opts.title.clone()
        };
        return Some(s.svg().map(|svg| (t, svg)));
    }
    if let Some(m) = v.read_lock::<OrderMapObj>() {
        let t = if m.opts.title.is_empty() {
            format!("order map of {}", m.map.name)
        } else {
            m.opts.title.clone()
        };
        return Some(m.svg().map(|svg| (t, svg)));
    }
    if let Some(c) = v.read_lock::<Campbell>() {
        return Some(
            render_lines(&c.chart)
                .map(|s| (c.chart.title.clone(), s))
                .map_err(|e| err(&e)),
        );
    }
    if let Some(w) = v.read_lock::<Waterfall>() {
        let t = if w.opts.title.is_empty() {
            format!("waterfall of {}", w.grid.name)
        } else {
            w.opts.title.clone()
        };
        return Some(
            render_waterfall(&w.grid, &w.opts)
                .map(|s| (t, s))
                .map_err(|e| err(&e)),
        );
    }
    None
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One row of the numbers table: (name, value text, unit).
fn number_row(name: &str, v: &Dynamic) -> RResult<(String, String, String)> {
    if let Some(q) = v.clone().try_cast::<Quantity>() {
        let shown = q.to_string();
        let (value, unit) = shown.split_once(' ').unwrap_or((&shown, ""));
        return Ok((name.into(), value.to_string(), unit.to_string()));
    }
    let text = |v: &Dynamic| -> RResult<String> {
        if let Ok(x) = num(v, "report: number") {
            return Ok(if v.is_int() {
                x.to_string()
            } else {
                fmt_num(x)
            });
        }
        if v.is_string() || v.is_bool() {
            return Ok(v.to_string());
        }
        fail(format!("report: number `{name}` must be a number, a string, [value, \"unit\"] or #{{ value, unit }}, got {}", type_of(v)))
    };
    // A quantity with a unit named beside it is stated in that unit (`[x, "mm"]`).
    let stated = |value: &Dynamic, unit: &str| -> RResult<String> {
        match value.clone().try_cast::<Quantity>() {
            Some(q) => {
                let u = super::quantity_ops::unit_q(unit);
                if u.dim != q.dim {
                    return fail(format!(
                        "report: number `{name}` is {} ({q}), its unit \"{unit}\" is {}",
                        q.dim.describe(),
                        u.dim.describe()
                    ));
                }
                Ok(fmt_num(q.value / u.value))
            }
            None => text(value),
        }
    };
    if let Some(arr) = v.read_lock::<Array>() {
        if let [value, unit] = &arr[..] {
            let unit = unit.to_string();
            return Ok((name.into(), stated(value, &unit)?, unit));
        }
        return fail(format!(
            "report: number `{name}` as an array must be [value, \"unit\"]"
        ));
    }
    if let Some(m) = v.read_lock::<Map>() {
        let value = m.get("value").cloned().unwrap_or_default();
        let unit = m.get("unit").map(|u| u.to_string()).unwrap_or_default();
        return Ok((name.into(), stated(&value, &unit)?, unit));
    }
    Ok((name.into(), text(v)?, String::new()))
}

/// Text without ANSI colour escapes (`ESC [ … m`).
fn strip_ansi(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The cell text of a table value: numbers with 4 significant digits, integers as they are.
fn cell_text(v: &Dynamic) -> String {
    if let Some(q) = v.clone().try_cast::<Quantity>() {
        return q.to_string();
    }
    if v.is_int() {
        return v.to_string();
    }
    match v.as_float() {
        Ok(x) => fmt_num(x),
        Err(_) => v.to_string(),
    }
}

/// The `tables` option: `[#{ title, columns: [..], rows: [[..], ..], note }]`, each rendered as a
/// heading, an HTML table and an optional note below it.
fn report_tables(v: &Dynamic) -> RResult<Vec<String>> {
    let Some(list) = v.read_lock::<Array>().map(|a| a.to_vec()) else {
        return fail(format!("report: `tables` must be an array of #{{ title, columns: [..], rows: [[..]] }}, got {}", type_of(v)));
    };
    let mut out = Vec::new();
    for (i, t) in list.iter().enumerate() {
        let Some(m) = t.read_lock::<Map>().map(|m| m.clone()) else {
            return fail(format!(
                "report: tables[{i}] must be a map #{{ title, columns, rows }}, got {}",
                type_of(t)
            ));
        };
        let o = Opts::new("report: tables", &m, REPORT_TABLE_OPTIONS)?;
        let title = o.str("title")?.unwrap_or_default();
        let arr = |key: &str| -> RResult<Array> {
            match o.get(key) {
                Some(x) if x.is_array() => Ok(x
                    .read_lock::<Array>()
                    .map(|a| a.to_vec())
                    .unwrap_or_default()),
                Some(x) => fail(format!(
                    "report: tables[{i}].{key} must be an array, got {}",
                    type_of(x)
                )),
                None => fail(format!("report: tables[{i}] needs `{key}`")),
            }
        };
        let columns = arr("columns")?;
        let rows = arr("rows")?;
        let mut h = String::new();
        if !title.is_empty() {
            h.push_str(&format!("<h2>{}</h2>\n", esc(&title)));
        }
        h.push_str("<table class=\"data\">\n<tr>");
        for c in &columns {
            h.push_str(&format!("<th>{}</th>", esc(&c.to_string())));
        }
        h.push_str("</tr>\n");
        for (r, row) in rows.iter().enumerate() {
            let Some(cells) = row.read_lock::<Array>().map(|a| a.to_vec()) else {
                return fail(format!(
                    "report: tables[{i}].rows[{r}] must be an array of cells, got {}",
                    type_of(row)
                ));
            };
            if cells.len() != columns.len() {
                return fail(format!(
                    "report: tables[{i}].rows[{r}] has {} cells for {} columns",
                    cells.len(),
                    columns.len()
                ));
            }
            h.push_str("<tr>");
            for c in &cells {
                let class = if c.is_int() || c.is_float() {
                    " class=\"value\""
                } else {
                    ""
                };
                h.push_str(&format!("<td{class}>{}</td>", esc(&cell_text(c))));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
        if let Some(n) = o.str("note")? {
            h.push_str(&format!("<p class=\"table-note\">{}</p>\n", esc(&n)));
        }
        out.push(h);
    }
    Ok(out)
}

/// The report page: title, key numbers, notes, every figure's SVG inlined. Deterministic: the
/// date appears only when given.
pub fn report_html(items: &Array, map: &Map, warnings: &[String]) -> RResult<String> {
    let o = Opts::new("report", map, REPORT_OPTIONS)?;
    let tables = match o.get("tables") {
        None => Vec::new(),
        Some(v) => report_tables(v)?,
    };
    let show_warnings = match o.get("warnings") {
        None => true,
        Some(v) => v.as_bool().map_err(|t| {
            format!("report: `warnings` must be true (list the run's warnings, the default) or false, got {t}")
        })?,
    };
    let title = o.str("title")?.unwrap_or_else(|| "geardyn report".into());
    let mut rows = Vec::new();
    match o.get("numbers") {
        None => {}
        Some(v) if v.is_map() => {
            for (k, x) in v.read_lock::<Map>().iter().flat_map(|m| m.iter()) {
                rows.push(number_row(k, x)?);
            }
        }
        Some(v) if v.is_array() => {
            for (i, e) in v.read_lock::<Array>().iter().flat_map(|a| a.iter()).enumerate() {
                let row = e.read_lock::<Array>().map(|a| a.to_vec()).unwrap_or_default();
                match &row[..] {
                    [n, x] => rows.push(number_row(&n.to_string(), x)?),
                    [n, x, u] => rows.push(number_row(&n.to_string(), &Dynamic::from(vec![x.clone(), u.clone()]))?),
                    _ => return fail(format!("report: numbers[{i}] must be [name, value] or [name, value, \"unit\"]")),
                }
            }
        }
        Some(v) => return fail(format!("report: `numbers` must be a map #{{ name: value }} or an array of [name, value, \"unit\"], got {}", type_of(v))),
    }
    let notes: Vec<String> = match o.get("notes") {
        None => Vec::new(),
        Some(v) if v.is_array() => v
            .read_lock::<Array>()
            .iter()
            .flat_map(|a| a.iter())
            .map(|x| x.to_string())
            .collect(),
        Some(v) => vec![v.to_string()],
    };
    let mut figs = Vec::new();
    for (i, v) in items.iter().enumerate() {
        match figure_svg(v) {
            Some(r) => figs.push(r?),
            None => {
                let what = if v.is::<Series>() {
                    "series".to_string()
                } else {
                    type_of(v)
                };
                return fail(format!("report: item {i} is a {what}, not a plot; give plots (plot(series)), spectrograms, order maps, Campbell diagrams or waterfalls"));
            }
        }
    }
    let mut h = String::with_capacity(64 * 1024 + figs.iter().map(|f| f.1.len()).sum::<usize>());
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!(
        "<meta name=\"generator\" content=\"geardyn {}\">\n<title>{}</title>\n",
        env!("CARGO_PKG_VERSION"),
        esc(&title)
    ));
    h.push_str("<style>\nbody{font-family:sans-serif;max-width:960px;margin:2em auto;padding:0 1em;color:#222}\ntable{border-collapse:collapse;margin:1em 0}\ntd,th{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left}\ntd.value{text-align:right;font-variant-numeric:tabular-nums}\npre.warning{background:#fff8e1;border-left:3px solid #e0a800;padding:0.4em 0.8em;white-space:pre-wrap;font-size:0.85em}\np.table-note{color:#555;font-size:0.9em;margin-top:-0.5em}\nfigure{margin:2em 0}\nfigure svg{max-width:100%;height:auto}\nfooter{color:#777;font-size:0.85em;margin-top:3em}\n</style>\n</head>\n<body>\n");
    h.push_str(&format!("<h1>{}</h1>\n", esc(&title)));
    for n in &notes {
        h.push_str(&format!("<p class=\"note\">{}</p>\n", esc(n)));
    }
    if !rows.is_empty() {
        h.push_str(
            "<table class=\"numbers\">\n<tr><th>quantity</th><th>value</th><th>unit</th></tr>\n",
        );
        for (n, v, u) in &rows {
            h.push_str(&format!(
                "<tr><td>{}</td><td class=\"value\">{}</td><td>{}</td></tr>\n",
                esc(n),
                esc(v),
                esc(u)
            ));
        }
        h.push_str("</table>\n");
    }
    for t in &tables {
        h.push_str(t);
    }
    if show_warnings && !warnings.is_empty() {
        h.push_str(&format!(
            "<h2>Warnings of the run ({})</h2>\n",
            warnings.len()
        ));
        for w in warnings {
            h.push_str(&format!(
                "<pre class=\"warning\">{}</pre>\n",
                esc(&strip_ansi(w).replace(['\r'], ""))
            ));
        }
    }
    for (i, (t, svg)) in figs.iter().enumerate() {
        let body = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
        h.push_str(&format!(
            "<figure id=\"figure-{}\">\n{}\n<figcaption>Figure {}{}</figcaption>\n</figure>\n",
            i + 1,
            body.trim_end(),
            i + 1,
            if t.is_empty() {
                String::new()
            } else {
                format!(": {}", esc(t))
            }
        ));
    }
    let date = o
        .str("date")?
        .map(|d| format!(", {}", esc(&d)))
        .unwrap_or_default();
    h.push_str(&format!(
        "<footer>geardyn {}{date}</footer>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    ));
    Ok(h)
}

/// Register Campbell diagrams and the report.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Campbell>("campbell");
    def(engine, "campbell", &["opts: map", "campbell"],
        "Campbell diagram: #{ speeds ([speeds] ascending, e.g. [0*rpm, 15000*rpm]; [from, to] for constant modes), frequencies ([one per mode], each a frequency or an array of frequencies per speed), labels, orders ([multiples of shaft speed], dashed lines \"28×\"), crossings (default true: marked, with their speeds), title, width, height (px), f_max (a frequency) }; x in rpm on the picture.",
        |m: Map| campbell(&m));
    getter(engine, "campbell", "crossings", "array", "Crossings of every mode with every order: [#{ mode (index), order, speed (a rotation speed), frequency }].", |c: &mut Campbell| -> Array {
        c.crossings.iter().map(|x| {
            let mut m = Map::new();
            m.insert("mode".into(), Dynamic::from_int(x.mode as INT));
            m.insert("order".into(), Dynamic::from_float(x.order));
            m.insert("speed".into(), qv(x.speed, "rad/s"));
            m.insert("frequency".into(), qv(x.frequency, "Hz"));
            Dynamic::from_map(m)
        }).collect()
    });
    let c = Arc::clone(ctx);
    def(engine, "save", &["c: &mut campbell", "path: string", "string"],
        "Write the Campbell diagram as SVG; relative paths go into the output folder. Returns the path written.",
        move |x: &mut Campbell, path: &str| -> RResult<String> {
            let svg = render_lines(&x.chart).map_err(|e| e.to_string())?;
            save_bytes(&c, path, svg.as_bytes())
        });
    def(
        engine,
        "to_svg",
        &["c: &mut campbell", "string"],
        "The Campbell diagram as SVG text.",
        |x: &mut Campbell| -> RResult<String> {
            render_lines(&x.chart).map_err(|e| e.to_string().into())
        },
    );
    engine.register_fn("to_string", |c: &mut Campbell| {
        format!(
            "Campbell diagram `{}`: {} lines, {} crossings; save it with .save(\"name.svg\")",
            c.chart.title,
            c.chart.lines.len(),
            c.crossings.len()
        )
    });
    let c = Arc::clone(ctx);
    def(engine, "report", &["path: string", "plots: array", "opts: map", "string"],
        "One self-contained HTML page (SVGs inlined) of plots, spectrograms, order maps, Campbell diagrams and waterfalls: #{ title, numbers: #{ name: value | [value, \"unit\"] } or [[name, value, \"unit\"], …] (kept in order), notes (string or array), tables: [#{ title, columns: [..], rows: [[..]], note }] (headed tables, numbers with 4 significant digits), warnings (default true: the run's warnings so far, each with its script line), date (shown only if given, so reports are reproducible) }; written atomically into the output folder. Returns the path written.",
        move |path: &str, items: Array, m: Map| -> RResult<String> {
            let warnings = c.warnings.lock().map(|w| w.clone()).unwrap_or_default();
            save_bytes(&c, path, report_html(&items, &m, &warnings)?.as_bytes())
        });
    let c = Arc::clone(ctx);
    def(
        engine,
        "report",
        &["path: string", "plots: array", "string"],
        "One self-contained HTML page of the plots (SVGs inlined). Returns the path written.",
        move |path: &str, items: Array| -> RResult<String> {
            let warnings = c.warnings.lock().map(|w| w.clone()).unwrap_or_default();
            save_bytes(
                &c,
                path,
                report_html(&items, &Map::new(), &warnings)?.as_bytes(),
            )
        },
    );
}

/// Options of `campbell` (units in brackets, DESIGN.md §2).
pub const CAMPBELL_CHART_OPTIONS: &[&str] = &[
    "speeds [rpm]",
    "frequencies [Hz]",
    "labels",
    "orders",
    "crossings",
    "title",
    "width",
    "height",
    "f_max [Hz]",
];

/// Options of `report: tables` (units in brackets, DESIGN.md §2).
pub const REPORT_TABLE_OPTIONS: &[&str] = &["title", "columns", "rows", "note"];

/// Options of `report` (units in brackets, DESIGN.md §2).
pub const REPORT_OPTIONS: &[&str] = &["title", "numbers", "notes", "date", "tables", "warnings"];
