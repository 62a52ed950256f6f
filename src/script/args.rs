//! Argument conversion shared by every binding: numbers (integer literals accepted wherever a
//! float is expected), option maps with unknown-key detection, and error construction.
//!
//! Rhai does not coerce `28` to `28.0` for native functions, so bindings take numbers as
//! `Dynamic` and convert them here, once.

use rhai::{Dynamic, EvalAltResult, Map, INT};

/// Result type of every binding.
pub type RResult<T> = Result<T, Box<EvalAltResult>>;

/// A runtime error with `msg`; rhai attaches the calling script position.
pub fn fail<T>(msg: impl Into<String>) -> RResult<T> {
    Err(msg.into().into())
}

/// Map any displayable engine error into a script error.
pub fn engine_err(e: impl std::fmt::Display) -> Box<EvalAltResult> {
    e.to_string().into()
}

/// Plain type name of a value as a user reads it.
pub fn type_of(v: &Dynamic) -> String {
    match v.type_name() {
        "i64" | "i32" => "integer".into(),
        "f64" | "f32" => "number".into(),
        "string" | "ImmutableString" => "string".into(),
        t => {
            // Registered geardyn types by their script names (as `geardyn doc` shows them).
            let short = t.rsplit("::").next().unwrap_or(t);
            match short {
                "Pair" => "mesh",
                "Ste" => "ste",
                "SteTab" => "ste_table",
                "SpeedProfile" => "sweep",
                "TorqueProfile" => "torque_profile",
                "OnedModel" => "oned",
                "OnedRun" => "oned_results",
                "Steady" => "steady_results",
                "ShaftSpec" => "shaft",
                "Static" => "static_solution",
                "Run3d" => "dynamics_results",
                "Plot" => "plot",
                "Map" => "map",
                "Array" | "Vec<Dynamic>" => "array",
                other => return other.to_lowercase(),
            }
            .to_string()
        }
    }
}

/// "func: `param`" from "func: param" (how messages name an argument).
pub(crate) fn quoted(what: &str) -> String {
    match what.split_once(": ") {
        Some((f, p)) => format!("{f}: `{}`", p.trim_start_matches("option ")),
        None => format!("`{what}`"),
    }
}

/// A plain number from an integer or float value; `what` names the argument in the error.
pub(crate) fn plain_num(v: &Dynamic, what: &str) -> RResult<f64> {
    if let Ok(x) = v.as_float() {
        Ok(x)
    } else if let Ok(i) = v.as_int() {
        Ok(i as f64)
    } else {
        fail(format!(
            "{} must be a number, got {}",
            quoted(what),
            type_of(v)
        ))
    }
}

/// A plain number (no dimension) from an integer or float value; `what` names the argument:
/// a quantity is refused naming its dimension (teeth, ratios, damping ratios are plain).
pub fn num(v: &Dynamic, what: &str) -> RResult<f64> {
    super::quantity_ops::measure(v, what, crate::quantity::Dim::NONE)
}

/// The SI value of an argument declared in `unit` ("mm", "Nm", "rpm"; "" for a plain
/// number); `what` names it ("runup: from").
pub fn qnum(v: &Dynamic, what: &str, unit: &str) -> RResult<f64> {
    super::quantity_ops::measure_in(v, what, unit)
}

/// An integer from an integer value or an integral float; `what` names the argument.
pub fn int(v: &Dynamic, what: &str) -> RResult<INT> {
    if let Ok(i) = v.as_int() {
        return Ok(i);
    }
    if let Some(q) = v.clone().try_cast::<crate::quantity::Quantity>() {
        return fail(format!(
            "{} is a whole number (a count), got {} ({q})",
            quoted(what),
            q.dim.describe()
        ));
    }
    match v.as_float() {
        Ok(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => Ok(x as INT),
        Ok(x) => fail(format!("{} must be a whole number, got {x}", quoted(what))),
        Err(_) => fail(format!(
            "{} must be a whole number, got {}",
            quoted(what),
            type_of(v)
        )),
    }
}

/// A count ≥ `min` from an integer value; `what` names the argument.
pub fn count(v: &Dynamic, what: &str, min: usize) -> RResult<usize> {
    let i = int(v, what)?;
    if i < min as INT {
        return fail(format!("{} must be at least {min}, got {i}", quoted(what)));
    }
    Ok(i as usize)
}

/// A vector of plain numbers from a script array (integers accepted).
pub fn floats(v: &Dynamic, what: &str) -> RResult<Vec<f64>> {
    qfloats(v, what, "")
}

/// A vector of SI values from a script array of quantities declared in `unit` ("" for plain
/// numbers).
pub fn qfloats(v: &Dynamic, what: &str, unit: &str) -> RResult<Vec<f64>> {
    let Some(arr) = v.read_lock::<rhai::Array>() else {
        let kind = if unit.is_empty() {
            "numbers"
        } else {
            "quantities"
        };
        return fail(format!(
            "{} must be an array of {kind}, got {}",
            quoted(what),
            type_of(v)
        ));
    };
    super::quantity_ops::measure_each(&arr, what, unit)
}

/// The name of an option-table entry: `"module [mm]"` is `module`.
pub fn opt_name(entry: &str) -> &str {
    entry.split_once(" [").map_or(entry, |(n, _)| n)
}

/// The unit an option-table entry declares: `"module [mm]"` is `mm`, `"teeth"` none.
pub fn opt_unit(entry: &str) -> Option<&str> {
    entry.split_once(" [").map(|(_, u)| u.trim_end_matches(']'))
}

/// Edit distance with adjacent transpositions (optimal string alignment), for "did you mean"
/// hints: `rmp` is one step from `rpm`.
fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// The closest of `candidates` to `word`, if it is close enough to be a likely typo.
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| {
            let len = |s: &str| s.chars().count();
            (distance(word, c), len(word).abs_diff(len(c)), c)
        })
        .filter(|(d, _, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, len_diff, _)| (*d, *len_diff))
        .map(|(.., c)| c)
}

/// An options map of a script call, e.g. `gear(#{ teeth: 28, module: 3*mm })`, with its
/// option table: each entry is a name, and a dimensioned option declares its unit once,
/// `"module [mm]"` (the unit of the fix an error writes, and of `geardyn doc`).
pub struct Opts<'a> {
    func: &'a str,
    map: &'a Map,
    units: Vec<(String, String)>,
}

impl<'a> Opts<'a> {
    /// Wrap `map` for the function `func`; unknown keys are refused with the allowed list.
    pub fn new(func: &'a str, map: &'a Map, allowed: &[&str]) -> RResult<Self> {
        let names: Vec<&str> = allowed.iter().map(|e| opt_name(e)).collect();
        for key in map.keys() {
            let key = key.as_str();
            if !names.contains(&key) {
                let hint = suggest(key, names.iter().copied())
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                return fail(format!(
                    "{func}: unknown option `{key}`{hint}; allowed: {}",
                    names.join(", ")
                ));
            }
        }
        let units = allowed
            .iter()
            .filter_map(|e| opt_unit(e).map(|u| (opt_name(e).to_string(), u.to_string())))
            .collect();
        Ok(Opts { func, map, units })
    }

    /// The unit `key` is declared in ("" for a plain number).
    pub fn unit(&self, key: &str) -> &str {
        self.units
            .iter()
            .find(|(k, _)| k == key)
            .map_or("", |(_, u)| u.as_str())
    }

    /// The raw value of `key`, if given.
    pub fn get(&self, key: &str) -> Option<&'a Dynamic> {
        self.map.get(key)
    }

    /// True when `key` is given.
    pub fn has(&self, key: &str) -> bool {
        self.map.contains_key(key)
    }

    /// How errors name option `key`: "gear: module".
    pub fn what(&self, key: &str) -> String {
        format!("{}: {key}", self.func)
    }

    /// `key` as a number in SI (of its declared unit's dimension), if given.
    pub fn f64(&self, key: &str) -> RResult<Option<f64>> {
        self.get(key)
            .map(|v| qnum(v, &self.what(key), self.unit(key)))
            .transpose()
    }

    /// `key` as an array of numbers in SI (of its declared unit's dimension), if given.
    pub fn floats(&self, key: &str) -> RResult<Option<Vec<f64>>> {
        self.get(key)
            .map(|v| qfloats(v, &self.what(key), self.unit(key)))
            .transpose()
    }

    /// `key` as a number, or `default`.
    pub fn f64_or(&self, key: &str, default: f64) -> RResult<f64> {
        Ok(self.f64(key)?.unwrap_or(default))
    }

    /// `key` as a number; an error names the missing option.
    pub fn req_f64(&self, key: &str) -> RResult<f64> {
        match self.f64(key)? {
            Some(v) => Ok(v),
            None => fail(format!("{}: option `{key}` is required", self.func)),
        }
    }

    /// `key` as an integer, if given.
    pub fn int(&self, key: &str) -> RResult<Option<INT>> {
        self.get(key).map(|v| int(v, &self.what(key))).transpose()
    }

    /// `key` as a string, if given.
    pub fn str(&self, key: &str) -> RResult<Option<String>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.clone().into_string() {
                Ok(s) => Ok(Some(s)),
                Err(t) => fail(format!(
                    "{}: option `{key}` must be a string, got {t}",
                    self.func
                )),
            },
        }
    }

    /// `key` as a boolean, if given.
    pub fn bool(&self, key: &str) -> RResult<Option<bool>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => v.as_bool().map(Some).or_else(|_| {
                fail(format!(
                    "{}: option `{key}` must be true or false, got {}",
                    self.func,
                    type_of(v)
                ))
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_are_numbers() {
        assert_eq!(num(&Dynamic::from(28 as INT), "teeth").unwrap(), 28.0);
        assert_eq!(num(&Dynamic::from(2.5), "x").unwrap(), 2.5);
        assert!(num(&Dynamic::from("a"), "x").is_err());
        assert_eq!(int(&Dynamic::from(3.0), "n").unwrap(), 3);
        assert!(int(&Dynamic::from(3.5), "n").is_err());
    }

    #[test]
    fn typos_get_a_hint() {
        assert_eq!(
            suggest("modul", ["teeth", "module", "face_width"]),
            Some("module")
        );
        assert_eq!(suggest("xyz", ["teeth", "module"]), None);
        let mut m = Map::new();
        m.insert("modul".into(), Dynamic::from(1.0));
        let e = Opts::new("gear", &m, &["teeth", "module"])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("did you mean `module`"), "{e}");
    }
}
