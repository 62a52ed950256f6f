//! Script operators on quantities (DESIGN.md §2 "Dimensions"; the values and the rule are
//! [`crate::quantity`]): `*`, `/`, `+`, `-`, `**` (integer powers), comparisons, `abs`, `sqrt`,
//! `min`, `max` check dimensions, and a result without a dimension is a plain number again, so
//! `x / mm` is a number. A plain zero adds to and compares with any quantity (`force > 0`, a sum
//! started at 0.0).
//!
//! Bindings declare the unit of every dimensioned argument once, in their option tables
//! (`"module [mm]"`, read by [`super::args::Opts`]) or at the call ([`measure_in`]), and return
//! results with [`qv`]: the engine itself never sees a quantity.

use super::args::RResult;
use crate::quantity::{Dim, Mismatch, Quantity, UNITS};
use rhai::{Dynamic, Engine, INT};

/// A quantity as a script value: a plain number when it has no dimension.
fn out(q: Quantity) -> Dynamic {
    if q.dim.is_none() {
        Dynamic::from_float(q.value)
    } else {
        Dynamic::from(q)
    }
}

fn plain(x: f64) -> Quantity {
    Quantity::new(x, Dim::NONE)
}

fn err(e: Mismatch) -> Box<rhai::EvalAltResult> {
    e.to_string().into()
}

/// Sum or difference, a plain zero taking the other's dimension.
fn add(a: Quantity, b: Quantity, minus: bool) -> RResult<Dynamic> {
    let zero = |q: Quantity| q.dim.is_none() && q.value == 0.0;
    let (a, b) = match (zero(a), zero(b)) {
        (true, false) => (Quantity { value: 0.0, ..b }, b),
        (false, true) => (a, Quantity { value: 0.0, ..a }),
        _ => (a, b),
    };
    let r = if minus { a.try_sub(b) } else { a.try_add(b) };
    r.map(out).map_err(err)
}

fn cmp(a: Quantity, b: Quantity) -> RResult<Option<std::cmp::Ordering>> {
    a.compare(b).map_err(err)
}

/// The name of a table unit with exactly this value, for `to_unit`'s text.
fn unit_name(u: Quantity) -> Option<&'static str> {
    UNITS
        .iter()
        .find(|t| t.dim == u.dim && t.si == u.value)
        .map(|t| t.name)
}

/// The unit an argument of dimension `dim` is usually written in, for the fix in an error
/// ("write `3*mm`").
fn usual_unit(dim: Dim) -> &'static str {
    const USUAL: &[(Dim, &str)] = &[
        (Dim::LENGTH, "mm"),
        (Dim::MASS, "kg"),
        (Dim::TIME, "s"),
        (Dim::ANGLE, "deg"),
        (Dim::SPEED, "rpm"),
        (Dim::FREQUENCY, "Hz"),
        (Dim::FORCE, "N"),
        (Dim::TORQUE, "Nm"),
        (Dim::POWER, "kW"),
        (Dim::STIFFNESS, "N_per_m"),
        (Dim::DAMPING, "Ns_per_m"),
        (Dim::PRESSURE, "MPa"),
        (Dim::INERTIA, "kg*m**2"),
        (Dim::DENSITY, "kg/m**3"),
        (Dim::TEMPERATURE, "K"),
    ];
    USUAL
        .iter()
        .find(|(d, _)| *d == dim)
        .map(|(_, u)| *u)
        .unwrap_or("")
}

/// The unit a text names ("mm", "N/m", "kg·m²", "rad/s²") as a quantity of one such unit;
/// a plain one for "", "–", "-" and texts that are not made of table units ("dB", "cycles").
pub fn unit_q(text: &str) -> Quantity {
    let t = text.trim();
    if t.is_empty() || t == "–" || t == "-" {
        return plain(1.0);
    }
    crate::quantity::parse_unit(t).unwrap_or_else(|_| plain(1.0))
}

/// The dimension of a binding's declared unit text; the text must be made of table units
/// (a wrong declaration is a bug of the binding, caught by the option-table test).
pub fn unit_dim(text: &str) -> Dim {
    match crate::quantity::parse_unit(text) {
        Ok(q) => q.dim,
        Err(e) => panic!("binding declares unit `{text}`: {e}"),
    }
}

/// A result of the engine, `value` in SI, as a script value of the dimension of `unit`
/// (a plain number when `unit` is "" or "–").
pub fn qv(value: f64, unit: &str) -> Dynamic {
    q_si(value, unit_q(unit))
}

/// `value` in SI as a script value of the dimension of `u` (a [`unit_q`], read once for many
/// values).
pub fn q_si(value: f64, u: Quantity) -> Dynamic {
    q_of(value, Quantity { value: 1.0, ..u })
}

/// An engine number `value` stated in `unit` (a series sample in "µm") as a script value.
pub fn qv_in(value: f64, unit: &str) -> Dynamic {
    q_of(value, unit_q(unit))
}

/// `value` stated in the unit `u` (a [`unit_q`], read once for many values) as a script value.
pub fn q_of(value: f64, u: Quantity) -> Dynamic {
    out(Quantity {
        value: value * u.value,
        dim: u.dim,
        cyclic: u.cyclic,
    })
}

/// The SI value of an argument declared in `unit` ("mm", "Nm", "rpm"; "" for a plain number):
/// as [`measure`], the fix written in that unit.
pub fn measure_in(v: &Dynamic, what: &str, unit: &str) -> RResult<f64> {
    if unit.is_empty() {
        return measure(v, what, Dim::NONE);
    }
    let dim = unit_dim(unit);
    measure_with(v, what, dim, unit)
}

/// The SI value of an argument that must have dimension `dim` (`what` names it as
/// "gear: module"): a plain number where a dimension is expected is refused with the fix, a
/// wrong dimension names both, a quantity where a plain number is expected names its dimension.
pub fn measure(v: &Dynamic, what: &str, dim: Dim) -> RResult<f64> {
    measure_with(v, what, dim, usual_unit(dim))
}

/// The SI values of the array elements `arr`, each declared in `unit` as [`measure_in`]; the
/// unit is read once, and an element's name (`what[i]`) is written only for an error.
pub fn measure_each(arr: &[Dynamic], what: &str, unit: &str) -> RResult<Vec<f64>> {
    let (dim, usual) = if unit.is_empty() {
        (Dim::NONE, usual_unit(Dim::NONE))
    } else {
        (unit_dim(unit), unit)
    };
    arr.iter()
        .enumerate()
        .map(|(i, x)| match x.clone().try_cast::<Quantity>() {
            Some(q) if q.dim == dim => Ok(q.value),
            _ => measure_with(x, &format!("{what}[{i}]"), dim, usual),
        })
        .collect()
}

fn measure_with(v: &Dynamic, what: &str, dim: Dim, usual: &str) -> RResult<f64> {
    let name = super::args::quoted(what);
    if let Some(q) = v.clone().try_cast::<Quantity>() {
        if q.dim == dim {
            return Ok(q.value);
        }
        if dim.is_none() {
            return Err(format!("{name} is a plain number, got {} ({q})", q.dim.describe()).into());
        }
        return Err(format!(
            "{name} expects {}, got {} ({q}){}",
            dim.describe(),
            q.dim.describe(),
            Mismatch {
                op: "pass",
                left: dim,
                right: q.dim
            }
            .hint()
        )
        .into());
    }
    let x = super::args::plain_num(v, what)?;
    // A plain zero is zero of any dimension (`backlash: 0`, `[0, 10*s]`), as in sums.
    if dim.is_none() || x == 0.0 {
        return Ok(x);
    }
    let shown = crate::quantity::fmt_sig(x);
    // A number meant in SI (an old script's `0.12` for 120 mm) gets its own fix beside.
    let factor = unit_q(usual).value;
    let si = if (factor - 1.0).abs() > 1e-12 {
        format!(
            " (or `{}*{usual}` if {shown} was in {})",
            crate::quantity::fmt_sig(x / factor),
            dim.unit_text()
        )
    } else {
        String::new()
    };
    Err(format!(
        "{name} is {}: write `{shown}*{usual}`{si}",
        with_article(&dim.describe())
    )
    .into())
}

/// "a length (m)", "an angle (rad)".
fn with_article(what: &str) -> String {
    let vowel = what.starts_with(|c: char| "aeiou".contains(c));
    format!("{} {what}", if vowel { "an" } else { "a" })
}

/// A `--set name=value` text as a script value: an integer, a number, `true`/`false`, a number
/// times units (`80*Nmm`, `2.5e8 N/m`) as a quantity, anything else a string; a value that starts
/// like a number but names an unknown unit is refused naming `--set`, the unit and the likely
/// one.
pub fn set_value(name: &str, text: &str) -> Result<Dynamic, String> {
    let t = text.trim();
    if let Ok(i) = t.parse::<INT>() {
        return Ok(Dynamic::from_int(i));
    }
    match t {
        "true" => return Ok(Dynamic::from_bool(true)),
        "false" => return Ok(Dynamic::from_bool(false)),
        _ => {}
    }
    let numeric = t.starts_with(|c: char| c.is_ascii_digit() || "+-.".contains(c));
    match crate::quantity::parse(t) {
        Ok(q) => Ok(out(q)),
        Err(crate::quantity::ParseError::UnknownUnit(u)) if numeric => {
            let hint = super::args::suggest(&u, UNITS.iter().map(|x| x.name))
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            Err(format!(
                "--set {name}={text}: unknown unit `{u}`{hint}; units: {}",
                UNITS.iter().map(|x| x.name).collect::<Vec<_>>().join(", ")
            ))
        }
        Err(e) if numeric => Err(format!(
            "--set {name}={text}: {e}; write a number times units, e.g. `100*Nm`"
        )),
        Err(_) => Ok(Dynamic::from(t.to_string())),
    }
}

/// Check a `--set` value against the dimension of the script's `param(name, default)`.
pub fn check_param(name: &str, given: &Dynamic, default: &Dynamic) -> Result<(), String> {
    let dim = |v: &Dynamic| v.clone().try_cast::<Quantity>().map(|q| q.dim);
    let numeric = |v: &Dynamic| v.is_int() || v.is_float() || v.is::<Quantity>();
    if !numeric(default) || !numeric(given) {
        return Ok(());
    }
    let (want, got) = (
        dim(default).unwrap_or(Dim::NONE),
        dim(given).unwrap_or(Dim::NONE),
    );
    if want == got {
        return Ok(());
    }
    let default = match default.clone().try_cast::<Quantity>() {
        Some(q) => q.to_string(),
        None => default.to_string(),
    };
    let shown = given
        .as_float()
        .or_else(|_| given.as_int().map(|i| i as f64))
        .map(crate::quantity::fmt_sig)
        .unwrap_or_else(|_| given.to_string());
    if got.is_none() {
        return Err(format!(
            "--set {name}={shown}: `{name}` is {} (the script's default is {default}): write `--set {name}={shown}*{}`",
            with_article(&want.describe()),
            usual_unit(want)
        ));
    }
    Err(format!(
        "--set {name}: `{name}` expects {} (the script's default is {default}), got {}",
        want.describe(),
        got.describe()
    ))
}

/// `v` with every quantity in it (in arrays and maps too) replaced by its SI number, for files
/// (JSON records are SI, docs/DESIGN.md §2).
pub fn to_si(v: &Dynamic) -> Dynamic {
    if let Some(q) = v.clone().try_cast::<Quantity>() {
        return Dynamic::from_float(q.value);
    }
    if let Some(a) = v.read_lock::<rhai::Array>() {
        return Dynamic::from_array(a.iter().map(to_si).collect());
    }
    if let Some(m) = v.read_lock::<rhai::Map>() {
        return Dynamic::from_map(m.iter().map(|(k, x)| (k.clone(), to_si(x))).collect());
    }
    v.clone()
}

/// Register `f` as `name` with a doc line (shown by `geardyn doc`).
fn documented<A: 'static, const N: usize, const X: bool, R, const F: bool, FUNC>(
    engine: &mut Engine,
    name: &str,
    params: &[&str],
    doc: &str,
    f: FUNC,
) where
    R: rhai::Variant + Clone,
    FUNC: rhai::RhaiNativeFunc<A, N, X, R, F> + Send + Sync + 'static,
{
    rhai::FuncRegistration::new(name)
        .with_params_info(params)
        .with_comments([format!("/// {doc}")])
        .register_into_engine(engine, f);
}

/// Register the quantity type and its operators on `engine`.
pub fn register(engine: &mut Engine) {
    engine.register_type_with_name::<Quantity>("quantity");
    engine.register_fn("to_string", |q: &mut Quantity| q.to_string());
    engine.register_fn("to_debug", |q: &mut Quantity| q.to_string());
    engine.register_fn("-", |q: Quantity| Quantity {
        value: -q.value,
        ..q
    });

    macro_rules! both_ways {
        ($op:literal, $f:expr) => {{
            let f = $f;
            let doc = match $op {
                "min" => "The smaller of two values of one dimension (quantities or numbers).",
                "max" => "The larger of two values of one dimension (quantities or numbers).",
                _ => "Quantity arithmetic and comparison, checking dimensions (docs/DESIGN.md §2).",
            };
            let p = ["a: quantity", "b: quantity", "quantity"];
            documented(engine, $op, &p, doc, move |a: Quantity, b: Quantity| f(a, b));
            documented(engine, $op, &p, doc, move |a: Quantity, b: f64| f(a, plain(b)));
            documented(engine, $op, &p, doc, move |a: f64, b: Quantity| f(plain(a), b));
            documented(engine, $op, &p, doc, move |a: Quantity, b: INT| f(a, plain(b as f64)));
            documented(engine, $op, &p, doc, move |a: INT, b: Quantity| f(plain(a as f64), b));
        }};
    }
    both_ways!("*", |a: Quantity, b: Quantity| out(a * b));
    both_ways!("/", |a: Quantity, b: Quantity| out(a / b));
    both_ways!("+", |a, b| add(a, b, false));
    both_ways!("-", |a, b| add(a, b, true));
    both_ways!("==", |a, b| cmp(a, b)
        .map(|o| o == Some(std::cmp::Ordering::Equal)));
    both_ways!("!=", |a, b| cmp(a, b)
        .map(|o| o != Some(std::cmp::Ordering::Equal)));
    both_ways!("<", |a, b| cmp(a, b)
        .map(|o| o == Some(std::cmp::Ordering::Less)));
    both_ways!(">", |a, b| cmp(a, b)
        .map(|o| o == Some(std::cmp::Ordering::Greater)));
    both_ways!("<=", |a, b| cmp(a, b)
        .map(|o| matches!(o, Some(o) if o.is_le())));
    both_ways!(">=", |a, b| cmp(a, b)
        .map(|o| matches!(o, Some(o) if o.is_ge())));
    both_ways!("min", |a: Quantity, b: Quantity| {
        cmp(a, b).map(|o| {
            out(if o == Some(std::cmp::Ordering::Greater) {
                b
            } else {
                a
            })
        })
    });
    both_ways!("max", |a: Quantity, b: Quantity| {
        cmp(a, b).map(|o| {
            out(if o == Some(std::cmp::Ordering::Less) {
                b
            } else {
                a
            })
        })
    });
    engine.register_fn("**", |a: Quantity, n: INT| out(a.powi(n as i32)));
    documented(
        engine,
        "abs",
        &["q: quantity", "quantity"],
        "Absolute value, in the dimension of q.",
        |q: Quantity| Quantity {
            value: q.value.abs(),
            ..q
        },
    );
    documented(
        engine,
        "sqrt",
        &["q: quantity", "quantity"],
        "Square root; every exponent of q's dimension must be even (sqrt(4*mm**2) is 2 mm).",
        |q: Quantity| q.sqrt().map(out).map_err(err),
    );
    // Plain numbers print with 6 significant digits too (`7000`, not `7000.000000000001`).
    engine.register_fn("to_string", |x: f64| crate::quantity::fmt_sig(x));
    engine.register_fn("to_debug", |x: f64| crate::quantity::fmt_sig(x));
    // Trigonometry takes angles: sin(20*deg); a plain number is taken as radians there, as the
    // script language's own functions do.
    for (name, f) in [
        ("sin", f64::sin as fn(f64) -> f64),
        ("cos", f64::cos),
        ("tan", f64::tan),
    ] {
        let doc = format!("{name} of an angle (e.g. {name}(20*deg)), a plain number.");
        documented(
            engine,
            name,
            &["angle: quantity", "number"],
            &doc,
            move |q: Quantity| -> RResult<f64> {
                if q.dim == Dim::ANGLE {
                    Ok(f(q.value))
                } else {
                    Err(format!(
                        "{name} takes an angle (e.g. 20*deg), got {} ({q})",
                        q.dim.describe()
                    )
                    .into())
                }
            },
        );
    }
    documented(engine, "to_unit", &["x: quantity", "unit: quantity", "string"], "The text of x in the unit `unit` (to_unit(3*mm, um) is \"3000 um\"); the dimensions must agree.", |q: Quantity, u: Quantity| -> RResult<String> {
        if q.dim != u.dim {
            return Err(err(Mismatch {
                op: "convert",
                left: q.dim,
                right: u.dim,
            }));
        }
        let v = crate::quantity::fmt_sig(q.value / u.value);
        Ok(match unit_name(u) {
            Some(name) => format!("{v} {name}"),
            None => format!("{v} × {u}"),
        })
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An engine with the operators and every table unit as a constant.
    fn eval(src: &str) -> RResult<Dynamic> {
        let mut engine = Engine::new();
        register(&mut engine);
        let mut scope = rhai::Scope::new();
        for u in UNITS {
            if u.name.is_ascii() {
                scope.push_constant(u.name, out(Quantity::of(1.0, u)));
            }
        }
        engine.eval_with_scope::<Dynamic>(&mut scope, src)
    }

    fn truth(src: &str) -> bool {
        eval(src)
            .unwrap()
            .as_bool()
            .unwrap_or_else(|_| panic!("{src} is not a bool"))
    }

    #[test]
    fn the_issue_identities_hold_in_scripts() {
        // issue 15's arithmetic identities; exact in binary floating point for these factors.
        assert!(truth("1*m == 1000*mm"));
        assert!(truth("1*Nm / (1*m) == 1*N"));
        assert!(truth("abs((1500*rpm) / rev - 25*Hz) < 1e-12*Hz"));
        assert!(truth("abs(60*rpm - 2*PI()*rad/s) < 1e-12*rpm"));
        // `x / mm` is a plain number again.
        let x = eval("3*mm / mm").unwrap();
        assert!((x.as_float().unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(
            eval("(3*mm).to_string()").unwrap().into_string().unwrap(),
            "3 mm"
        );
        assert_eq!(
            eval("to_unit(3*mm, um)").unwrap().into_string().unwrap(),
            "3000 um"
        );
        // A plain zero adds to and compares with anything.
        assert!(truth(
            "let s = 0.0; for f in [1*N, 2*N] { s = s + f; } s == 3*N"
        ));
        assert!(truth("5*N > 0"));
    }

    #[test]
    fn arguments_take_their_dimension_or_say_the_fix() {
        let q = |src: &str| eval(src).unwrap();
        assert_eq!(
            measure(&q("3*mm"), "gear: module", Dim::LENGTH).unwrap(),
            0.003
        );
        let e = measure(&q("3"), "gear: module", Dim::LENGTH)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("gear: `module` is a length (m): write `3*mm`"),
            "{e}"
        );
        let e = measure(&q("80*N"), "oned: torque", Dim::TORQUE)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`torque` expects torque (N·m), got force (N) (80 N)"),
            "{e}"
        );
        let e = measure(&q("28*mm"), "gear: teeth", Dim::NONE)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`teeth` is a plain number, got length (m)"),
            "{e}"
        );
        assert_eq!(measure(&q("28"), "gear: teeth", Dim::NONE).unwrap(), 28.0);
        let e = measure(&q("25*Hz"), "runup: from", Dim::SPEED)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("expects rotation speed (rad/s), got frequency (Hz) (25 Hz)"),
            "{e}"
        );
    }

    #[test]
    fn set_values_read_units_and_name_the_slip() {
        let torque = set_value("torque", "80*Nmm").unwrap().cast::<Quantity>();
        assert_eq!(torque, Quantity::new(0.08, Dim::TORQUE));
        assert_eq!(set_value("n", "12").unwrap().as_int().unwrap(), 12);
        assert_eq!(set_value("x", "2.5").unwrap().as_float().unwrap(), 2.5);
        assert_eq!(
            set_value("case", "solid").unwrap().into_string().unwrap(),
            "solid"
        );
        let e = set_value("torque", "80*Nmn").unwrap_err();
        assert!(
            e.contains("--set torque=80*Nmn: unknown unit `Nmn` (did you mean `Nmm`?)"),
            "{e}"
        );
        let default = eval("100*Nm").unwrap();
        let e = check_param("torque", &set_value("torque", "200").unwrap(), &default).unwrap_err();
        assert!(e.contains("`torque` is a torque (N·m) (the script's default is 100 N·m): write `--set torque=200*Nm`"), "{e}");
        let e =
            check_param("torque", &set_value("torque", "200 N").unwrap(), &default).unwrap_err();
        assert!(
            e.contains("expects torque (N·m)") && e.contains("got force (N)"),
            "{e}"
        );
        assert!(check_param("torque", &set_value("torque", "0.2 kNm").unwrap(), &default).is_ok());
    }

    #[test]
    fn a_unit_slip_is_an_error_naming_both_dimensions() {
        let e = eval("3*mm + 2*Nm").unwrap_err().to_string();
        assert!(
            e.contains("length (m)") && e.contains("torque (N·m)"),
            "{e}"
        );
        let e = eval("1500*rpm > 25*Hz").unwrap_err().to_string();
        assert!(e.contains("`speed / rev`"), "{e}");
        let e = eval("3*mm > 2").unwrap_err().to_string();
        assert!(e.contains("length (m) and a plain number"), "{e}");
        assert!(eval("sqrt(4*mm)").is_err());
        assert!(eval("to_unit(3*mm, N)").is_err());
        // Powers and roots keep the dimensions: √(m²) is a length.
        assert!(truth("sqrt((3*mm)**2) == 3*mm"));
    }
}
