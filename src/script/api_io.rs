//! Data in: `read_csv` (a series from a column of a CSV file, errors naming the line and
//! column); `to_json` and `read_json` are in `api_json.rs`.
//!
//! Non-finite values ([`crate::finite`]): the readers refuse NaN, ±inf and numbers beyond the
//! range of a double with file, line and column unless `non_finite` says otherwise (`read_csv`:
//! "skip" or "keep"; `read_json`: "keep"), and warn with the count when they drop or keep some.
//! `to_json` writes non-finite numbers as the strings "NaN", "Infinity", "-Infinity" (warned),
//! or refuses them with `non_finite: "refuse"`. Path handling is [`read_text`] alone.
//!
//! CSV conventions: `#` starts a comment line; fields are trimmed; a first row that does not
//! parse as numbers in the chosen columns is the header. A header cell "force (N)" gives the
//! series name "force" and unit "N", and a column may be chosen by either "force" or
//! "force (N)". A time header in ms, µs/us or min is converted to s (SI in); any other time unit
//! needs `time_scale` (the factor to s).

use super::args::{fail, int, Opts, RResult};
use super::{def, warn_call, Ctx};
use crate::finite::{classify, Field, NonFinite};
use crate::series::Series;
use rhai::{Engine, Map, NativeCallContext};
use std::sync::Arc;

/// A column chosen by header name or 0-based index.
enum Col {
    Name(String),
    Index(usize),
}

fn col(o: &Opts, key: &str) -> RResult<Option<Col>> {
    match o.get(key) {
        None => Ok(None),
        Some(v) if v.is_string() => Ok(Some(Col::Name(v.to_string()))),
        Some(v) => {
            let i = int(v, &format!("read_csv: option {key}"))?;
            if i < 0 {
                return fail(format!(
                    "read_csv: `{key}` index {i} must be ≥ 0 (columns count from 0)"
                ));
            }
            Ok(Some(Col::Index(i as usize)))
        }
    }
}

/// "force (N)" → ("force", "N"); "force" → ("force", "").
fn split_header(h: &str) -> (String, String) {
    match (h.rfind('('), h.ends_with(')')) {
        (Some(i), true) => (
            h[..i].trim().to_string(),
            h[i + 1..h.len() - 1].trim().to_string(),
        ),
        _ => (h.trim().to_string(), String::new()),
    }
}

fn resolve(c: &Col, header: Option<&[String]>, file: &str, what: &str) -> RResult<usize> {
    match (c, header) {
        (Col::Index(i), _) => Ok(*i),
        (Col::Name(n), Some(h)) => h
            .iter()
            .position(|x| x == n || split_header(x).0 == *n)
            .map_or_else(|| fail(format!("read_csv: `{file}` has no {what} column `{n}`; its header is: {}", h.join(", "))), Ok),
        (Col::Name(n), None) => fail(format!("read_csv: `{file}` has no header row, so the {what} column `{n}` must be given as an index (0 = first)")),
    }
}

/// Parse CSV `text` (named `file` in messages) into a series with options `map`, and the note
/// on non-finite values dropped or kept (for a warning), if any.
pub fn parse_csv(text: &str, file: &str, map: &Map) -> RResult<(Series, Option<String>)> {
    let o = Opts::new("read_csv", map, READ_CSV_OPTIONS)?;
    let policy = non_finite_option(
        &o,
        "read_csv",
        &[NonFinite::Refuse, NonFinite::Skip, NonFinite::Keep],
    )?;
    let delimiter = match o.str("delimiter")?.as_deref() {
        None => b',',
        Some(d) if d.len() == 1 => d.as_bytes()[0],
        Some("\\t") | Some("tab") => b'\t',
        Some(d) => return fail(format!("read_csv: delimiter \"{d}\" must be one character")),
    };
    let fs = o.f64("sample_rate")?;
    if let Some(f) = fs.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return fail(format!(
            "read_csv: sample_rate {f} Hz must be positive and finite (> 0 Hz)"
        ));
    }
    if fs.is_some() && o.has("time_column") {
        return fail("read_csv: give `time_column` or `sample_rate` (Hz, for a file without a time column), not both");
    }
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .delimiter(delimiter)
        .from_reader(text.as_bytes());
    let mut rows: Vec<(u64, csv::StringRecord)> = Vec::new();
    for r in rdr.records() {
        let r = r.map_err(|e| {
            let line = e
                .position()
                .map_or(String::new(), |p| format!(" line {}", p.line()));
            format!("read_csv: `{file}`{line}: {e}")
        })?;
        let line = r.position().map_or(0, |p| p.line());
        if r.iter().all(|f| f.is_empty()) {
            continue;
        }
        rows.push((line, r));
    }
    let Some((_, first)) = rows.first() else {
        return fail(format!("read_csv: `{file}` holds no data rows"));
    };
    if first.len() == 1 && delimiter == b',' {
        for d in [';', '\t', ' '] {
            if first[0].contains(d) {
                let shown = if d == '\t' {
                    "\\t".to_string()
                } else {
                    d.to_string()
                };
                return fail(format!("read_csv: `{file}` line {}: the row has one field holding `{shown}`; the file separates columns with `{shown}`, not commas: give delimiter: \"{shown}\"", rows[0].0));
            }
        }
    }
    let is_header = first.iter().any(|f| f.parse::<f64>().is_err());
    let header: Option<Vec<String>> = is_header.then(|| first.iter().map(str::to_string).collect());
    let tcol = match (col(&o, "time_column")?, fs) {
        (_, Some(_)) => None,
        (Some(c), None) => Some(resolve(&c, header.as_deref(), file, "time")?),
        (None, None) => Some(0),
    };
    let ycol = match col(&o, "column")? {
        Some(c) => resolve(&c, header.as_deref(), file, "value")?,
        None if tcol == Some(0) => 1,
        None => 0,
    };
    let head = |i: usize| {
        header
            .as_ref()
            .and_then(|h| h.get(i))
            .map(|h| split_header(h))
    };
    let (hname, hunit) =
        head(ycol).unwrap_or_else(|| (format!("column {}", ycol + 1), String::new()));
    let mut time_scale = o.f64("time_scale")?;
    if time_scale.is_none() {
        if let Some((_, u)) = tcol.and_then(head) {
            time_scale = Some(match u.as_str() {
                "" | "s" => 1.0,
                "ms" => 1e-3,
                "us" | "µs" => 1e-6,
                "min" => 60.0,
                other => return fail(format!("read_csv: `{file}`: time unit `{other}` is not known; give `time_scale` (its factor to s)")),
            });
        }
    }
    let (ts, ys) = (time_scale.unwrap_or(1.0), o.f64_or("scale", 1.0)?);
    // A field's location for messages: "line 4, column 2 (`force`)".
    let at = |line: u64, c: usize| {
        let name = head(c).map_or(String::new(), |h| format!(" (`{}`)", h.0));
        format!("line {line}, column {}{name}", c + 1)
    };
    // A number, or (a non-finite one, with its message) for the policy to decide.
    let field =
        |line: u64, r: &csv::StringRecord, c: usize| -> RResult<Result<f64, (f64, String)>> {
            let Some(f) = r.get(c) else {
                let name = head(c).map_or(String::new(), |h| format!(" (`{}`)", h.0));
                return fail(format!(
                "read_csv: `{file}` line {line}: column {}{name} is missing; the row has {} fields",
                c + 1,
                r.len()
            ));
            };
            match classify(f) {
                Field::Finite(v) => Ok(Ok(v)),
                Field::NonFinite(v, why) => Ok(Err((
                    v,
                    format!("{}: `{f}` {}", at(line, c), why.describe()),
                ))),
                Field::Invalid => fail(format!(
                    "read_csv: `{file}` {}: `{f}` is not a number",
                    at(line, c)
                )),
            }
        };
    let data = &rows[usize::from(is_header)..];
    if data.is_empty() {
        return fail(format!("read_csv: `{file}` has a header but no data rows"));
    }
    let mut t = Vec::with_capacity(data.len());
    let mut y = Vec::with_capacity(data.len());
    let mut lines = Vec::with_capacity(data.len());
    let (mut dropped, mut kept, mut first_bad) = (0usize, 0usize, None::<String>);
    let hint = "give `non_finite: \"skip\"` to drop such rows or `non_finite: \"keep\"` to keep the values";
    for (i, (line, r)) in data.iter().enumerate() {
        let value = field(*line, r, ycol)?;
        let time = match (tcol, fs) {
            (Some(c), _) => field(*line, r, c)?,
            (None, Some(f)) => Ok(i as f64 / f),
            (None, None) => Ok(i as f64),
        };
        let bad = match (&time, &value) {
            (Err((_, m)), _) | (Ok(_), Err((_, m))) => Some(m.clone()),
            _ => None,
        };
        if let Some(m) = bad {
            match policy {
                NonFinite::Refuse => return fail(format!("read_csv: `{file}` {m}; {hint}")),
                NonFinite::Keep if time.is_err() => return fail(format!("read_csv: `{file}` {m}; times must be finite even with `non_finite: \"keep\"` (use \"skip\" to drop the row)")),
                NonFinite::Skip => {
                    dropped += 1;
                    first_bad.get_or_insert(m);
                    continue;
                }
                NonFinite::Keep => {
                    kept += 1;
                    first_bad.get_or_insert(m);
                }
            }
        }
        let v = value.unwrap_or_else(|(v, _)| v);
        y.push(ys * v);
        t.push(ts * time.unwrap_or_else(|(v, _)| v));
        lines.push(*line);
    }
    if t.is_empty() {
        return fail(format!("read_csv: `{file}`: every data row holds a non-finite value, so none is left after `non_finite: \"skip\"`"));
    }
    let note = first_bad.map(|m| match policy {
        NonFinite::Skip => format!("read_csv: dropped {dropped} of {} rows of `{file}` holding non-finite values (the first at {m})", data.len()),
        _ => format!("read_csv: kept {kept} non-finite values of `{file}` (the first at {m}); statistics skip them and plots show gaps"),
    });
    if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
        return fail(format!(
            "read_csv: `{file}` line {}: time {} s does not increase after {} s",
            lines[i],
            t[i],
            t[i - 1]
        ));
    }
    let name = o.str("name")?.unwrap_or(hname);
    let unit = o.str("unit")?.unwrap_or(hunit);
    let series = Series::time(&name, &unit, t, y).map_err(|e| e.to_string())?;
    Ok((series, note))
}

/// The `non_finite` option of a reader: one of `allowed`, default refuse.
pub fn non_finite_option(o: &Opts, func: &str, allowed: &[NonFinite]) -> RResult<NonFinite> {
    match o.str("non_finite")? {
        None => Ok(NonFinite::Refuse),
        Some(n) => NonFinite::parse(&n, allowed).map_err(|e| format!("{func}: {e}").into()),
    }
}

/// The text of the script's input file `path` (path handling only; the readers check values).
pub(super) fn read_text(ctx: &Ctx, path: &str, func: &str) -> RResult<String> {
    let full = ctx.input_path(path).map_err(|e| format!("{func}: {e}"))?;
    std::fs::read_to_string(&full)
        .map_err(|e| format!("{func}: cannot read `{}`: {e}", full.display()).into())
}

/// Register `read_csv`, and `to_json` and `read_json` from `api_json`.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "read_csv", &["path: string", "opts: map", "series"],
        "A time series from a CSV file (path relative to the script): #{ column (header name or index from 0; default the column after time), time_column (name or index, default 0; a ms/µs/min header is converted to s), sample_rate (Hz, instead of a time column), name, unit (default from a header \"force (N)\"), scale, time_scale (factors to SI), delimiter, non_finite (\"refuse\" default: NaN, inf and out-of-range numbers like 1e400 are errors; \"skip\" drops their rows, \"keep\" keeps the values; both warn with the count) }; errors name the line and column.",
        move |nc: NativeCallContext, path: &str, m: Map| -> RResult<Series> {
            let text = read_text(&c, path, "read_csv")?;
            let (s, note) = parse_csv(&text, path, &m)?;
            if let Some(n) = note {
                warn_call(&c, &nc, &n);
            }
            Ok(s)
        });
    let c = Arc::clone(ctx);
    def(engine, "read_csv", &["path: string", "series"],
        "A time series from the first two columns of a CSV file (time in s, value), path relative to the script.",
        move |path: &str| -> RResult<Series> {
            let text = read_text(&c, path, "read_csv")?;
            Ok(parse_csv(&text, path, &Map::new())?.0)
        });
    super::api_json::register(engine, ctx);
}

/// Options of `read_csv` (units in brackets, DESIGN.md §2).
pub const READ_CSV_OPTIONS: &[&str] = &[
    "column",
    "time_column",
    "sample_rate [Hz]",
    "unit",
    "name",
    "scale",
    "time_scale",
    "delimiter",
    "non_finite",
];
