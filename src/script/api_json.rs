//! JSON in and out: `to_json` (series, analysis objects, maps and arrays of them) and
//! `read_json`, with the documented encoding of non-finite numbers (THEORY.md §H.2):
//! `to_json` writes NaN, inf and -inf as the strings "NaN", "Infinity", "-Infinity" (warned) or
//! refuses them with `non_finite: "refuse"`; `read_json` refuses them, overflowing numbers
//! (`1e400`) and bare NaN tokens with line and column unless `non_finite: "keep"`.

use super::api_io::{non_finite_option, read_text};
use super::api_order::{Env, OrderMapObj};
use super::api_plot::save_bytes;
use super::api_report::Campbell;
use super::api_signal::Spectro;
use super::args::{fail, num, type_of, Opts, RResult};
use super::{def, warn_call, Ctx};
use crate::finite::{json_decode, json_encode, scan_json, JsonSpot, NonFinite};
use crate::series::Series;
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext};
use serde_json::Value;
use std::sync::Arc;

/// What `to_json` does with a non-finite number, and what it met.
pub struct JsonWriter {
    /// Refuse non-finite numbers instead of writing their string encoding.
    pub refuse: bool,
    /// Non-finite numbers written as strings.
    pub encoded: usize,
    /// Where the first one is, e.g. `force.y[2]`.
    pub first: Option<String>,
}

fn member(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// JSON of a script value at `path` (for messages): series and analysis objects as their
/// fields, maps, arrays, numbers, strings, booleans and () as null. A non-finite number is
/// written as the string "NaN", "Infinity" or "-Infinity" ([`crate::finite::json_encode`]),
/// or refused with its path when `w.refuse`.
pub fn to_value(v: &Dynamic, path: &str, w: &mut JsonWriter) -> RResult<Value> {
    if path.is_empty() {
        super::limits::check_nesting(v, "to_json")?;
    }
    let fields = |r: Result<Dynamic, Box<rhai::EvalAltResult>>, w: &mut JsonWriter| {
        r.and_then(|d| to_value(&d, path, w))
    };
    if let Some(s) = v.read_lock::<Series>() {
        return fields(rhai::serde::to_dynamic(&*s), w);
    }
    if let Some(s) = v.read_lock::<Spectro>() {
        return fields(rhai::serde::to_dynamic(&*s.sg), w);
    }
    if let Some(m) = v.read_lock::<OrderMapObj>() {
        return fields(rhai::serde::to_dynamic(&*m.map), w);
    }
    if let Some(e) = v.read_lock::<Env>() {
        return fields(rhai::serde::to_dynamic(&*e.0), w);
    }
    if let Some(c) = v.read_lock::<Campbell>() {
        let mut m = Map::new();
        m.insert("chart".into(), rhai::serde::to_dynamic(&*c.chart)?);
        m.insert("crossings".into(), rhai::serde::to_dynamic(&*c.crossings)?);
        return to_value(&Dynamic::from_map(m), path, w);
    }
    if let Some(m) = v.read_lock::<Map>() {
        return m
            .iter()
            .map(|(k, x)| Ok((k.to_string(), to_value(x, &member(path, k), w)?)))
            .collect::<RResult<serde_json::Map<_, _>>>()
            .map(Value::Object);
    }
    if let Some(a) = v.read_lock::<Array>() {
        return a
            .iter()
            .enumerate()
            .map(|(i, x)| to_value(x, &format!("{path}[{i}]"), w))
            .collect::<RResult<Vec<_>>>()
            .map(Value::Array);
    }
    if v.is_unit() {
        return Ok(Value::Null);
    }
    if v.is_int() {
        return Ok(Value::from(v.as_int().unwrap_or_default()));
    }
    if let Some(q) = v.clone().try_cast::<crate::quantity::Quantity>() {
        // JSON holds a quantity as its SI number (docs/DESIGN.md §2: files are SI).
        return to_value(&Dynamic::from_float(q.value), path, w);
    }
    if v.is_float() {
        let x = num(v, "to_json")?;
        if let Some(n) = serde_json::Number::from_f64(x) {
            return Ok(Value::Number(n));
        }
        let at = if path.is_empty() {
            "the value".to_string()
        } else {
            format!("`{path}`")
        };
        if w.refuse {
            return fail(format!("to_json: {at} is {x}, and JSON has no non-finite numbers; leave out `non_finite: \"refuse\"` to write it as the string \"{}\"", json_encode(x).unwrap_or("NaN")));
        }
        w.encoded += 1;
        w.first.get_or_insert(at);
        return Ok(Value::String(json_encode(x).unwrap_or("NaN").into()));
    }
    if let Ok(b) = v.as_bool() {
        return Ok(Value::Bool(b));
    }
    if v.is_string() {
        return Ok(Value::String(v.to_string()));
    }
    fail(format!(
        "to_json: a {} cannot be written as JSON; give series, maps, arrays, numbers or strings",
        type_of(v)
    ))
}

/// Where a non-finite JSON value is, for messages: "`a.json` line 3, column 12 (in `y`): `\"NaN\"` …".
fn spot_message(file: &str, s: &JsonSpot) -> String {
    let key = s
        .key
        .as_ref()
        .map_or(String::new(), |k| format!(" (in `{k}`)"));
    let what = if s.encoded {
        format!(
            "encodes a non-finite number ({}) as `to_json` writes it",
            s.value
        )
    } else {
        s.problem.describe().to_string()
    };
    format!(
        "`{file}` line {}, column {}{key}: `{}` {what}",
        s.line, s.column, s.token
    )
}

/// Refuse JSON `text` (named `file`) that holds a non-finite value, naming its line and column.
pub fn refuse_non_finite_json(text: &str, file: &str, func: &str, why: &str) -> RResult<()> {
    match scan_json(text).first() {
        None => Ok(()),
        Some(s) => fail(format!("{func}: {}; {why}", spot_message(file, s))),
    }
}

/// A JSON value as a script value; with `decode`, the strings "NaN", "Infinity", "-Infinity" become numbers.
fn json_to_dynamic(v: Value, decode: bool) -> Dynamic {
    match v {
        Value::Null => Dynamic::UNIT,
        Value::Bool(b) => Dynamic::from_bool(b),
        Value::Number(n) => match n.as_i64() {
            Some(i) => Dynamic::from_int(i),
            None => Dynamic::from_float(n.as_f64().unwrap_or(f64::NAN)),
        },
        Value::String(s) => match json_decode(&s).filter(|_| decode) {
            Some(x) => Dynamic::from_float(x),
            None => Dynamic::from(s),
        },
        Value::Array(a) => {
            Dynamic::from_array(a.into_iter().map(|x| json_to_dynamic(x, decode)).collect())
        }
        Value::Object(m) => Dynamic::from_map(
            m.into_iter()
                .map(|(k, x)| (k.into(), json_to_dynamic(x, decode)))
                .collect(),
        ),
    }
}

/// Parse JSON `text` (named `file`) with the `non_finite` option of `map`: refuse (default) or
/// keep the encoded strings, overflowing numbers and bare NaN/Infinity tokens as NaN/±inf.
/// Returns the value and the note on kept values (for a warning), if any.
pub fn parse_json(text: &str, file: &str, map: &Map) -> RResult<(Dynamic, Option<String>)> {
    let o = Opts::new("read_json", map, READ_JSON_OPTIONS)?;
    let policy = non_finite_option(&o, "read_json", &[NonFinite::Refuse, NonFinite::Keep])?;
    let spots = scan_json(text);
    if policy == NonFinite::Refuse {
        refuse_non_finite_json(
            text,
            file,
            "read_json",
            "give `non_finite: \"keep\"` to read such values as NaN or ±inf",
        )?;
    }
    // Overflowing numbers and bare tokens are not JSON the parser accepts: write them as the
    // string encoding first, which the conversion then decodes like the rest.
    let mut clean = String::with_capacity(text.len());
    let mut at = 0;
    for s in spots.iter().filter(|s| !s.encoded) {
        clean.push_str(&text[at..s.span.0]);
        clean.push_str(&format!("\"{}\"", json_encode(s.value).unwrap_or("NaN")));
        at = s.span.1;
    }
    clean.push_str(&text[at..]);
    let v: Value = serde_json::from_str(&clean).map_err(|e| format!("read_json: `{file}`: {e}"))?;
    let note = spots.first().map(|s| {
        format!(
            "read_json: kept {} non-finite values (the first at {})",
            spots.len(),
            spot_message(file, s)
        )
    });
    Ok((json_to_dynamic(v, policy == NonFinite::Keep), note))
}

/// Register `to_json` and `read_json`.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    for with_opts in [false, true] {
        let c = Arc::clone(ctx);
        let params: &[&str] = if with_opts {
            &["value: any", "path: string", "opts: map", "string"]
        } else {
            &["value: any", "path: string", "string"]
        };
        let doc = if with_opts {
            "Write a value as JSON with #{ non_finite: \"strings\" (default: NaN, inf, -inf as the strings \"NaN\", \"Infinity\", \"-Infinity\", with a warning) | \"refuse\" (an error naming the value's path) }. Returns the path written."
        } else {
            "Write a series, spectrogram, order map, envelope, Campbell diagram, or a map/array of them and numbers as JSON (SI units); relative paths go into the output folder; non-finite numbers become the strings \"NaN\", \"Infinity\", \"-Infinity\" (with a warning; read_json(path, #{ non_finite: \"keep\" }) reads them back). Returns the path written."
        };
        let f = move |nc: NativeCallContext, v: Dynamic, path: &str, m: Map| -> RResult<String> {
            let o = Opts::new("to_json", &m, TO_JSON_OPTIONS)?;
            let refuse = match o.str("non_finite")?.as_deref() {
                None | Some("strings") => false,
                Some("refuse") => true,
                Some(x) => {
                    return fail(format!(
                        "to_json: non_finite \"{x}\" is unknown; use \"strings\" or \"refuse\""
                    ))
                }
            };
            let mut w = JsonWriter {
                refuse,
                encoded: 0,
                first: None,
            };
            let mut text = serde_json::to_string(&to_value(&v, "", &mut w)?)
                .map_err(|e| format!("to_json: {e}"))?;
            text.push('\n');
            let written = save_bytes(&c, path, text.as_bytes())?;
            if let Some(first) = w.first {
                warn_call(&c, &nc, &format!("to_json: wrote {} non-finite numbers as the strings \"NaN\", \"Infinity\", \"-Infinity\" (the first at {first}); read them back with read_json(path, #{{ non_finite: \"keep\" }})", w.encoded));
            }
            Ok(written)
        };
        if with_opts {
            def(engine, "to_json", params, doc, f);
        } else {
            def(
                engine,
                "to_json",
                params,
                doc,
                move |nc: NativeCallContext, v: Dynamic, path: &str| f(nc, v, path, Map::new()),
            );
        }
    }
    for with_opts in [false, true] {
        let c = Arc::clone(ctx);
        let doc = if with_opts {
            "Read a JSON file with #{ non_finite: \"refuse\" (default: the strings \"NaN\", \"Infinity\", \"-Infinity\", numbers beyond ±1.8e308 and bare NaN tokens are errors naming line and column) | \"keep\" (read them as NaN and ±inf, with a warning) }."
        } else {
            "Read a JSON file (path relative to the script) as maps, arrays, numbers and strings; a saved series comes back as a map with x and y arrays; non-finite values are refused with their line and column (see the opts form)."
        };
        let f = move |nc: NativeCallContext, path: &str, m: Map| -> RResult<Dynamic> {
            let text = read_text(&c, path, "read_json")?;
            let (v, note) = parse_json(&text, path, &m)?;
            if let Some(n) = note {
                warn_call(&c, &nc, &n);
            }
            Ok(v)
        };
        if with_opts {
            def(
                engine,
                "read_json",
                &["path: string", "opts: map", "any"],
                doc,
                f,
            );
        } else {
            def(
                engine,
                "read_json",
                &["path: string", "any"],
                doc,
                move |nc: NativeCallContext, path: &str| f(nc, path, Map::new()),
            );
        }
    }
}

/// Options of `read_json` (units in brackets, DESIGN.md §2).
pub const READ_JSON_OPTIONS: &[&str] = &["non_finite"];

/// Options of `to_json` (units in brackets, DESIGN.md §2).
pub const TO_JSON_OPTIONS: &[&str] = &["non_finite"];
