//! The `series` script type: a named, unit-carrying signal backed by shared vectors.

use super::args::{count, fail, floats, num, qfloats, qnum, type_of, Opts, RResult};
use super::quantity_ops::{measure, q_of, qv, qv_in, unit_q};
use super::{def, getter, warn_call, Ctx};
use crate::quantity::{Dim, Quantity};
use crate::series::{fmt_num, linspace, Series};
use rhai::{Array, Dynamic, Engine, FnPtr, Map, NativeCallContext, INT};
use std::sync::Arc;

/// One row of a table of properties or methods: name, doc line (with units), the function.
pub(super) type Row<T, R> = (&'static str, &'static str, fn(&mut T) -> R);

/// Summary shown by `print(series)`.
pub fn summary(s: &Series) -> String {
    if s.is_empty() {
        return format!("series `{}` ({}) — empty", s.name, s.unit);
    }
    let u = if s.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", s.unit)
    };
    let xu = if s.x_unit.is_empty() {
        String::new()
    } else {
        format!(" {}", s.x_unit)
    };
    let bad = s.non_finite();
    let note = if bad > 0 {
        format!(
            " ({bad} non-finite samples skipped, statistics over the {} finite ones)",
            s.len() - bad
        )
    } else {
        String::new()
    };
    format!(
        "series `{}`: {} samples, {} {} … {}{xu}; min {}{u}, max {}{u}, mean {}{u}, rms {}{u}{note}",
        s.name,
        s.len(),
        s.x_name,
        fmt_num(s.x.first().copied().unwrap_or(f64::NAN)),
        fmt_num(s.x.last().copied().unwrap_or(f64::NAN)),
        fmt_num(s.min()),
        fmt_num(s.max()),
        fmt_num(s.mean()),
        fmt_num(s.rms())
    )
}

/// The warning for a series holding NaN or ±inf samples (statistics skip them), or `None`.
pub fn non_finite_note(s: &Series) -> Option<String> {
    let bad = s.non_finite();
    let i = s.y.iter().position(|v| !v.is_finite())?;
    let xu = if s.x_unit.is_empty() {
        String::new()
    } else {
        format!(" {}", s.x_unit)
    };
    Some(format!(
        "series `{}` has {bad} non-finite samples of {} (the first, {}, at {} = {}{xu}); its statistics are over the {} finite ones",
        s.name,
        s.len(),
        s.y[i],
        s.x_name,
        fmt_num(s.x[i]),
        s.len() - bad
    ))
}

/// A series from a value: a series itself, or an array of numbers over the sample index.
pub fn to_series(v: &Dynamic, what: &str) -> RResult<Series> {
    if let Some(s) = v.read_lock::<Series>() {
        return Ok(s.clone());
    }
    if v.is_array() {
        let (y, unit) = samples(v, what)?;
        let x = (0..y.len()).map(|i| i as f64).collect();
        return Series::new(what, &unit, "sample", "", x, y).map_err(|e| e.to_string().into());
    }
    fail(format!(
        "`{what}` must be a series or an array of numbers, got {}",
        type_of(v)
    ))
}

/// The samples of a script array and their unit: plain numbers as they are (unit ""), or
/// quantities of one dimension in SI (unit the SI unit of that dimension).
fn samples(v: &Dynamic, what: &str) -> RResult<(Vec<f64>, String)> {
    let dim = v
        .read_lock::<Array>()
        .and_then(|a| a.iter().find_map(|x| x.clone().try_cast::<Quantity>()))
        .map(|q| q.dim);
    match dim {
        None => Ok((floats(v, what)?, String::new())),
        Some(d) => {
            let unit = d.unit_text();
            Ok((qfloats(v, what, &unit)?, unit))
        }
    }
}

/// Samples `y` in SI of unit `si`, restated in the unit `want` the user named; `want` must
/// have the same dimension.
fn restate(y: Vec<f64>, si: &str, want: &str, what: &str) -> RResult<Vec<f64>> {
    let (a, b) = (unit_q(si), unit_q(want));
    if a.dim != b.dim {
        return fail(format!(
            "{what}: the samples are {}, the unit \"{want}\" is {}",
            a.dim.describe(),
            b.dim.describe()
        ));
    }
    Ok(y.into_iter().map(|v| v / b.value).collect())
}

fn build(x: &Dynamic, y: &Dynamic, opts: &Map) -> RResult<Series> {
    let o = Opts::new("series", opts, SERIES_OPTIONS)?;
    let (mut xs, x_si) = samples(x, "series: x")?;
    let (mut ys, y_si) = samples(y, "series: y")?;
    let name = o.str("name")?.unwrap_or_else(|| "y".into());
    let mut unit = o.str("unit")?.unwrap_or_else(|| y_si.clone());
    if !y_si.is_empty() && unit != y_si {
        ys = restate(ys, &y_si, &unit, "series: unit")?;
    } else if y_si.is_empty() {
        unit = o.str("unit")?.unwrap_or_default();
    }
    let x_name = o.str("x_name")?.unwrap_or_else(|| "time".into());
    let mut x_unit = o.str("x_unit")?.unwrap_or_else(|| {
        if !x_si.is_empty() {
            x_si.clone()
        } else if x_name == "time" {
            "s".into()
        } else {
            String::new()
        }
    });
    if !x_si.is_empty() && x_unit != x_si {
        xs = restate(xs, &x_si, &x_unit, "series: x_unit")?;
    } else if x_si.is_empty() && o.str("x_unit")?.is_none() && x_name != "time" {
        x_unit = String::new();
    }
    Series::new(&name, &unit, &x_name, &x_unit, xs, ys).map_err(|e| e.to_string().into())
}

/// A series restated in SI: its samples times its unit's factor, the unit the SI one of its
/// dimension ("µm" samples become "m"); plain and free-text units are kept as they are.
fn in_si(a: &Series) -> (Series, Quantity) {
    let u = unit_q(&a.unit);
    if u.dim.is_none() || u.value == 1.0 {
        return (a.clone(), u);
    }
    let s = a.map_y(&a.name, &u.dim.unit_text(), |v| v * u.value);
    (s, Quantity { value: 1.0, ..u })
}

/// Element-wise combination of a series with a number, a quantity or a series of the same
/// length; the dimensions follow the quantity rules (DESIGN.md §2): a sum needs equal
/// dimensions, a product's unit is the SI unit of the product's dimension.
fn combine(a: &Series, b: &Dynamic, op: &str, f: fn(f64, f64) -> f64) -> RResult<Series> {
    let additive = op == "add" || op == "subtract";
    let (a, ua) = in_si(a);
    let (bv, ub): (Result<Series, f64>, Quantity) = if let Some(bs) = b.read_lock::<Series>() {
        if bs.len() != a.len() {
            return fail(format!(
                "cannot {op} series `{}` ({} samples) and `{}` ({} samples): lengths differ",
                a.name,
                a.len(),
                bs.name,
                bs.len()
            ));
        }
        let (bs, ub) = in_si(&bs);
        (Ok(bs), ub)
    } else if let Some(q) = b.clone().try_cast::<Quantity>() {
        (Err(q.value), Quantity { value: 1.0, ..q })
    } else {
        (Err(num(b, "operand")?), Quantity::new(1.0, Dim::NONE))
    };
    let zero = matches!(bv, Err(0.0)) && ub.dim.is_none();
    let unit = if additive {
        if ua.dim != ub.dim && !zero {
            return Err(crate::quantity::Mismatch {
                op: if op == "add" { "add" } else { "subtract" },
                left: ua.dim,
                right: ub.dim,
            }
            .to_string()
            .into());
        }
        a.unit.clone()
    } else if ub.dim.is_none() {
        a.unit.clone()
    } else {
        let d = if op == "multiply" {
            ua.dim * ub.dim
        } else {
            ua.dim / ub.dim
        };
        d.unit_text()
    };
    let y = match bv {
        Ok(bs) => {
            a.y.iter()
                .zip(bs.y.iter())
                .map(|(p, q)| f(*p, *q))
                .collect()
        }
        Err(k) => a.y.iter().map(|p| f(*p, k)).collect(),
    };
    Ok(Series {
        unit,
        y: Arc::new(y),
        ..a
    })
}

/// Register the series type and its functions.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    engine.register_type_with_name::<Series>("series");
    register_constructors(engine);
    register_properties(engine);
    register_statistics(engine, ctx);
    register_transforms(engine);
    register_operators(engine);
    engine.register_fn("to_string", |s: &mut Series| summary(s));
    engine.register_fn("to_debug", |s: &mut Series| summary(s));
}

/// `series(x, y[, opts])` and `linspace(a, b, n)`.
fn register_constructors(engine: &mut Engine) {
    def(
        engine,
        "series",
        &["x: array", "y: array", "series"],
        "A series y(x) from two arrays of equal length (x taken as time in s).",
        |x: Dynamic, y: Dynamic| build(&x, &y, &Map::new()),
    );
    def(
        engine,
        "series",
        &["x: array", "y: array", "opts: map", "series"],
        "A series y(x) with #{ name, unit, x_name, x_unit } (defaults: x is time in s).",
        |x: Dynamic, y: Dynamic, o: Map| build(&x, &y, &o),
    );
    def(
        engine,
        "linspace",
        &["a: number", "b: number", "n: int", "array"],
        "An array of n equally spaced values from a to b inclusive (numbers, or quantities of a's dimension: linspace(1000*rpm, 15000*rpm, 8)).",
        |a: Dynamic, b: Dynamic, n: Dynamic| -> RResult<Array> {
            let n = count(&n, "linspace: n", 1)?;
            if n > super::limits::MAX_ARRAY {
                return fail(format!("linspace: n = {n} exceeds the largest script array, {} elements; use fewer points (a series is not limited this way)", super::limits::MAX_ARRAY));
            }
            let unit = [&a, &b]
                .iter()
                .find_map(|v| (*v).clone().try_cast::<Quantity>())
                .map(|q| q.dim.unit_text())
                .unwrap_or_default();
            let (a, b) = (qnum(&a, "linspace: a", &unit)?, qnum(&b, "linspace: b", &unit)?);
            Ok(linspace(a, b, n).into_iter().map(|v| qv(v, &unit)).collect())
        },
    );
}

/// `s.len`, `s.name`, `s.unit`, `s.x`.
fn register_properties(engine: &mut Engine) {
    getter(
        engine,
        "series",
        "len",
        "int",
        "Number of samples.",
        |s: &mut Series| s.len() as INT,
    );
    getter(
        engine,
        "series",
        "name",
        "string",
        "Name of the quantity.",
        |s: &mut Series| s.name.clone(),
    );
    getter(
        engine,
        "series",
        "unit",
        "string",
        "Unit of the samples, e.g. \"N\".",
        |s: &mut Series| s.unit.clone(),
    );
    getter(
        engine,
        "series",
        "x",
        "series",
        "The abscissa as a series of its own (e.g. time in s).",
        |s: &mut Series| Series {
            name: s.x_name.clone(),
            unit: s.x_unit.clone(),
            y: Arc::clone(&s.x),
            ..s.clone()
        },
    );
}

/// A statistic: name, whether it is of the abscissa, doc line, the value (unit of the series
/// or of x).
type StatRow = (&'static str, bool, &'static str, fn(&mut Series) -> f64);

/// `s.len()`, `max`, `min`, `mean`, `rms`, `ptp`, `x_at_max`, `x_at_min` (unit of the series or
/// of x), all over the finite samples; a series with NaN or ±inf samples warns once with their count.
fn register_statistics(engine: &mut Engine, ctx: &Ctx) {
    def(
        engine,
        "len",
        &["s: &mut series", "int"],
        "Number of samples.",
        |s: &mut Series| s.len() as INT,
    );
    #[rustfmt::skip]
    let stats: [StatRow; 7] = [
        ("max", false, "Largest finite sample (unit of the series); NaN and ±inf samples are skipped, with a warning.", |s| s.max()),
        ("min", false, "Smallest finite sample (unit of the series).", |s| s.min()),
        ("mean", false, "Mean of the finite samples (unit of the series).", |s| s.mean()),
        ("rms", false, "Root mean square of the finite samples (unit of the series).", |s| s.rms()),
        ("ptp", false, "Peak to peak of the finite samples, max − min (unit of the series).", |s| s.ptp()),
        ("x_at_max", true, "Abscissa of the largest finite sample (unit of x), e.g. the speed of a resonance peak.", |s| s.x_at_max()),
        ("x_at_min", true, "Abscissa of the smallest finite sample (unit of x).", |s| s.x_at_min()),
    ];
    for (name, of_x, doc, f) in stats {
        let c = Arc::clone(ctx);
        def(
            engine,
            name,
            &["s: &mut series", "quantity"],
            doc,
            move |nc: NativeCallContext, s: &mut Series| {
                if let Some(w) = non_finite_note(s) {
                    warn_call(&c, &nc, &w);
                }
                let unit = if of_x {
                    s.x_unit.clone()
                } else {
                    s.unit.clone()
                };
                qv_in(f(s), &unit)
            },
        );
    }
    def(
        engine,
        "non_finite",
        &["s: &mut series", "int"],
        "Number of samples that are NaN or ±inf (the statistics skip them).",
        |s: &mut Series| s.non_finite() as INT,
    );
}

/// `slice_x`, `abs`, `to_array`, `rename`, `map` and the indexer `s[i]`.
fn register_transforms(engine: &mut Engine) {
    def(
        engine,
        "slice_x",
        &["s: &mut series", "a: quantity", "b: quantity", "series"],
        "The samples with abscissa in [a, b] (of the dimension of x), e.g. one speed band of an envelope: s.slice_x(3000*rpm, 5000*rpm).",
        |s: &mut Series, a: Dynamic, b: Dynamic| -> RResult<Series> {
            let u = unit_q(&s.x_unit);
            let unit = u.dim.unit_text();
            let (a, b) = (qnum(&a, "slice_x: a", &unit)?, qnum(&b, "slice_x: b", &unit)?);
            Ok(s.slice_x(a / u.value, b / u.value))
        },
    );
    def(
        engine,
        "abs",
        &["s: &mut series", "series"],
        "Absolute value of every sample.",
        |s: &mut Series| s.map_y(&s.name.clone(), &s.unit.clone(), f64::abs),
    );
    def(
        engine,
        "to_array",
        &["s: &mut series", "array"],
        "The samples as a script array of quantities of the series' unit (slow for millions of samples).",
        |s: &mut Series| -> Array {
            let u = unit_q(&s.unit);
            s.y.iter().map(|v| q_of(*v, u)).collect()
        },
    );
    def(
        engine,
        "rename",
        &["s: &mut series", "name: string", "unit: string", "series"],
        "A copy with another name and unit (samples shared; the unit text states the samples' dimension, e.g. \"N\", \"µm\", \"rpm\").",
        |s: &mut Series, name: &str, unit: &str| Series {
            name: name.into(),
            unit: unit.into(),
            ..s.clone()
        },
    );
    def(engine, "map", &["s: &mut series", "f: fn(quantity) -> quantity", "series"],
        "A series of f(y) for every sample y, y a quantity of the series' unit (runs the script function per sample: slow on long series).",
        |nc: NativeCallContext, s: &mut Series, f: FnPtr| -> RResult<Series> {
            let mut y = Vec::with_capacity(s.len());
            // The sample unit is read once; the results take the first result's dimension.
            let us = unit_q(&s.unit);
            let mut dim: Option<Dim> = None;
            for v in s.y.iter() {
                let r: Dynamic = f.call_within_context(&nc, (q_of(*v, us),))?;
                let d = *dim.get_or_insert_with(|| {
                    r.clone().try_cast::<Quantity>().map_or(Dim::NONE, |q| q.dim)
                });
                y.push(measure(&r, "map: result", d)?);
            }
            let unit = dim.map(|d| d.unit_text()).unwrap_or_default();
            Ok(Series { y: Arc::new(y), unit, ..s.clone() })
        });
    engine.register_indexer_get(|s: &mut Series, i: INT| -> RResult<Dynamic> {
        let n = s.len() as INT;
        let j = if i < 0 { n + i } else { i };
        if j < 0 || j >= n {
            return fail(format!(
                "index {i} is outside series `{}` of {n} samples (0..={})",
                s.name,
                n - 1
            ));
        }
        Ok(qv_in(s.y[j as usize], &s.unit))
    });
}

/// Arithmetic between series and numbers (`+ - * /`, unary `-`).
fn register_operators(engine: &mut Engine) {
    for (op, name, f) in [
        ("+", "add", (|a, b| a + b) as fn(f64, f64) -> f64),
        ("-", "subtract", |a, b| a - b),
        ("*", "multiply", |a, b| a * b),
        ("/", "divide", |a, b| a / b),
    ] {
        engine.register_fn(op, move |a: &mut Series, b: Dynamic| {
            combine(a, &b, name, f)
        });
    }
    engine.register_fn("*", |k: f64, a: Series| {
        combine(&a, &Dynamic::from_float(k), "multiply", |p, q| p * q)
    });
    engine.register_fn("*", |k: Quantity, a: Series| {
        combine(&a, &Dynamic::from(k), "multiply", |p, q| p * q)
    });
    engine.register_fn("*", |k: INT, a: Series| {
        combine(&a, &Dynamic::from_int(k), "multiply", |p, q| p * q)
    });
    engine.register_fn("-", |a: &mut Series| {
        a.map_y(&a.name.clone(), &a.unit.clone(), |v| -v)
    });
}

/// Options of `series` (units in brackets, DESIGN.md §2).
pub const SERIES_OPTIONS: &[&str] = &["name", "unit", "x_name", "x_unit"];
