//! Reference documentation generated from the registered function metadata and the embedded
//! standard library's doc comments, so it cannot drift from what the engine really accepts:
//! `geardyn doc [NAME]`, the REPL's `:help`, and the Jupyter kernel's inspection.

use rhai::Engine;

/// One documented script function (or one overload of it), or a standard-library export.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Function or property name as written in scripts (without a module prefix).
    pub name: String,
    /// Signature with parameter names and types, e.g. `linspace(a: number, b: number, n: int) -> array`.
    pub signature: String,
    /// The doc text (units stated there).
    pub doc: String,
    /// Type of the first parameter (the object a method belongs to), empty for none.
    pub receiver: String,
    /// Return type, empty when unknown (stdlib functions are untyped).
    pub returns: String,
    /// The standard module it comes from (`bearings` for `std/bearings`), `None` when built in.
    pub module: Option<String>,
}

impl Entry {
    /// The entry as the reference shows it: signature, then the doc indented.
    pub fn render(&self) -> String {
        let mut s = match &self.module {
            Some(m) => format!("std/{m}: {}\n", self.signature),
            None => format!("{}\n", self.signature),
        };
        for line in wrap_text(&self.doc, 88) {
            s.push_str(&format!("    {line}\n"));
        }
        if let Some(m) = &self.module {
            let alias = alias_of(m);
            s.push_str(&format!(
                "    (import \"std/{m}\" as {alias}; then {alias}::{})\n",
                self.name
            ));
        }
        s
    }
}

/// The alias the tutorials and the README use for a standard module.
pub fn alias_of(module: &str) -> &str {
    match module {
        "bearings" => "brg",
        "materials" => "mat",
        "signals" => "sig",
        "units" => "u",
        "compare" => "cmp",
        other => other,
    }
}

fn first_type(t: &str) -> String {
    t.trim_start_matches("&mut ")
        .split(['|', ' '])
        .next()
        .unwrap_or("")
        .trim()
        .to_string()
}

/// Every registered geardyn function with its signature and doc line, sorted by name.
pub fn entries(engine: &Engine) -> Vec<Entry> {
    let json = engine.gen_fn_metadata_to_json(false).unwrap_or_default();
    let value: serde_json::Value = serde_json::from_str(&json).unwrap_or_default();
    let mut out = Vec::new();
    for f in value["functions"].as_array().into_iter().flatten() {
        let raw = f["name"].as_str().unwrap_or_default();
        let docs: Vec<String> = f["docComments"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|d| d.as_str())
            .flat_map(|d| {
                d.lines()
                    .map(|l| l.trim_start_matches("///").trim().to_string())
            })
            .collect();
        if docs.is_empty() {
            continue; // operators and to_string helpers carry no docs of their own
        }
        let receiver = first_type(f["params"][0]["type"].as_str().unwrap_or(""));
        let returns = first_type(f["returnType"].as_str().unwrap_or(""));
        let (name, signature) = if let Some(prop) = raw.strip_prefix("get$") {
            let ty = f["returnType"].as_str().unwrap_or("?");
            (prop.to_string(), format!("{receiver}.{prop} -> {ty}"))
        } else {
            let sig = f["signature"].as_str().unwrap_or(raw).replace("&mut ", "");
            (raw.to_string(), sig)
        };
        out.push(Entry {
            name,
            signature,
            doc: docs.join(" "),
            receiver,
            returns,
            module: None,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name).then(a.signature.cmp(&b.signature)));
    out.dedup();
    out
}

/// The functions and exported constants of every embedded standard module, with their doc
/// comments (`///` before a function, `//` lines before an `export const`).
pub fn stdlib_entries(engine: &Engine) -> Vec<Entry> {
    let mut out = Vec::new();
    for (module, text) in super::stdlib::MODULES {
        out.extend(module_entries(engine, module, text));
    }
    out
}

/// The documented exports of one module source `text`, named as module `module`.
pub fn module_entries(engine: &Engine, module: &str, text: &str) -> Vec<Entry> {
    let mut out = Vec::new();
    if let Ok(ast) = engine.compile(text) {
        for f in ast.iter_functions() {
            if f.access == rhai::FnAccess::Private {
                continue;
            }
            let doc: Vec<String> = f
                .comments
                .iter()
                .flat_map(|c| c.lines())
                .map(|l| l.trim_start_matches("///").trim().to_string())
                .collect();
            out.push(Entry {
                name: f.name.to_string(),
                signature: format!("{}({})", f.name, f.params.join(", ")),
                doc: doc.join(" "),
                receiver: String::new(),
                returns: String::new(),
                module: Some(module.to_string()),
            });
        }
    }
    let lines: Vec<&str> = text.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        let Some(rest) = line.strip_prefix("export const ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let mut doc = Vec::new();
        for prev in lines[..i].iter().rev() {
            match prev.trim_start().strip_prefix("//") {
                Some(c) if !prev.trim_start().starts_with("//!") => {
                    doc.push(c.trim_start_matches('/').trim().to_string())
                }
                _ => break,
            }
        }
        doc.reverse();
        let value = rest.split_once('=').map_or("", |(_, v)| v.trim());
        out.push(Entry {
            signature: format!("{name} (constant) = {}", value.trim_end_matches(';')),
            name,
            doc: doc.join(" "),
            receiver: String::new(),
            returns: String::new(),
            module: Some(module.to_string()),
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

/// `geardyn doc dimensions`: the rules of quantities (docs/DESIGN.md §2).
pub const DIMENSIONS: &str = "\
quantities: a number with a unit is a value with its dimension (length, mass, time, angle,
temperature and their products). `3*mm` is a length; `x / mm` is a plain number again;
`to_unit(x, um)` is its text in µm. Plain numbers stay plain: teeth, ratios, counts, damping
ratios, friction coefficients, orders. A plain 0 is zero of any dimension.

  +  -  compare   need one dimension (`3*mm + 2*Nm` is an error naming both)
  *  /  **n       multiply the dimensions; sqrt halves them (sqrt(4*mm**2) is 2 mm)
  sin cos tan     take an angle: sin(20*deg)
  min max abs     keep the dimension

angles are a dimension (rad, deg, rev = 2*pi rad); a rotation speed is an angle per time
(rpm = rev/min); a frequency is cycles per time (Hz). They meet through the revolution:
`speed / rev` is in Hz, `f * rev` in rpm, so a mesh frequency is `z * speed / rev`. The angle
is dropped once a length or a mass is in the product (SI counts the radian as 1): torque x
speed is a power in W, torque / angle a torsional stiffness. A per-time quantity not counted
in cycles (sqrt(k/m)) prints in 1/s: divide by 2*PI() and by Hz for a number of hertz.

options and arguments declare their unit (`geardyn doc gear` shows `module [mm]`): a plain
number where a length is expected is refused with the fix, a wrong dimension names both.
results are quantities and print in the unit of their size with 6 significant digits.
--set values and param() follow the same rules. Files (CSV, JSON) hold SI numbers.
";

/// The unit constants of the prelude as a reference table.
pub fn units_text() -> String {
    let mut s = String::from(
        "units (prelude constants: each is a quantity, a value with its dimension; `3*mm` is a length,\n`x / mm` a plain number again, `to_unit(x, mm)` its text; see `geardyn doc dimensions`):\n",
    );
    for u in crate::quantity::UNITS {
        s.push_str(&format!(
            "  {:<10} {:<24} {}\n",
            u.name,
            u.dim.describe(),
            u.what
        ));
    }
    s
}

/// The object groups of `:help`, in the order shown, with the script types that belong to each.
pub const GROUPS: &[(&str, &[&str])] = &[
    ("gear", &["gear"]),
    ("pair", &["mesh"]),
    ("STE", &["ste", "ste_table"]),
    (
        "1D",
        &[
            "oned",
            "oned_results",
            "steady_results",
            "sweep",
            "torque_profile",
        ],
    ),
    ("gearbox", &["gearbox", "shaft", "modes", "static_solution"]),
    ("results", &["dynamics_results", "reduction"]),
    (
        "signals",
        &["series", "spectrogram", "order_map", "envelope"],
    ),
    ("plots", &["plot", "campbell", "waterfall"]),
];

const DATA_WORDS: &[&str] = &["read_", "to_json", "to_csv", "from_json", "csv", "json"];

/// The group of `:help` an entry belongs to: by the object it acts on, else by what it makes,
/// else `data` (files) or `core` (numbers, arrays, checks).
pub fn group_of(e: &Entry) -> &'static str {
    // Functions that make no object of their group but belong to it.
    match e.name.as_str() {
        "report" => return "plots",
        "ball_bearing" => return "gearbox",
        _ => {}
    }
    for t in [&e.receiver, &e.returns] {
        if let Some((g, _)) = GROUPS.iter().find(|(_, types)| types.contains(&t.as_str())) {
            return g;
        }
    }
    if DATA_WORDS.iter().any(|w| e.name.contains(w)) {
        return "data";
    }
    "core"
}

/// The `:help` overview: functions grouped by the object they belong to, the standard modules
/// with their exports, and the units.
pub fn overview(engine: &Engine, width: usize) -> String {
    let all = entries(engine);
    let mut s = String::new();
    let groups = GROUPS
        .iter()
        .map(|g| g.0)
        .chain(["data", "core"])
        .collect::<Vec<_>>();
    for g in groups {
        let mut names: Vec<String> = all
            .iter()
            .filter(|e| group_of(e) == g)
            .map(|e| {
                if e.signature.contains('.') && !e.signature.contains('(') {
                    format!(".{}", e.name)
                } else {
                    e.name.clone()
                }
            })
            .collect();
        names.sort();
        names.dedup();
        if names.is_empty() {
            continue;
        }
        s.push_str(&format!("{g}:\n"));
        s.push_str(&wrap_words(&names, width));
    }
    s.push_str("standard modules (import \"std/NAME\" as x; then x::name):\n");
    let std = stdlib_entries(engine);
    for (m, _) in super::stdlib::MODULES {
        let names: Vec<String> = std
            .iter()
            .filter(|e| e.module.as_deref() == Some(m))
            .map(|e| e.name.clone())
            .collect();
        s.push_str(&format!("  std/{m}: {}\n", names.join(" ")));
    }
    s.push_str("units: ");
    let units: Vec<&str> = crate::quantity::UNITS.iter().map(|u| u.name).collect();
    s.push_str(&units.join(" "));
    s.push('\n');
    s
}

/// The whole reference, one function per entry, then the standard library.
pub fn render_all(engine: &Engine) -> String {
    let mut s = String::from("geardyn script reference (geardyn doc NAME for one entry)\n\n");
    for e in entries(engine) {
        s.push_str(&format!("{}\n    {}\n", e.signature, e.doc));
    }
    s.push('\n');
    s.push_str(&units_text());
    s.push_str("\nstandard modules (import \"std/NAME\" as x; then x::name):\n\n");
    for e in stdlib_entries(engine) {
        s.push_str(&e.render());
    }
    s.push('\n');
    s.push_str(super::sandbox::DOC);
    s
}

/// The entries for `name` (all overloads), or a hint with the closest names. `name` may be a
/// function, a property, a unit, `units`, a standard module (`std/bearings`) or a module
/// export, plain (`skf_6203`) or qualified (`bearings::skf_6203`, `std/bearings::skf_6203`).
pub fn render_one(engine: &Engine, name: &str) -> Result<String, String> {
    if name == "sandbox" || name == "security" {
        return Ok(super::sandbox::DOC.to_string());
    }
    render_one_with(engine, name, &[])
}

/// As [`render_one`], with the session's module aliases (`("brg", "bearings")` for
/// `import "std/bearings" as brg;`) so `brg::skf_6203` is found too.
pub fn render_one_with(
    engine: &Engine,
    name: &str,
    aliases: &[(String, String)],
) -> Result<String, String> {
    let name = name.trim();
    if name == "units" {
        return Ok(units_text());
    }
    if name == "dimensions" || name == "quantities" {
        return Ok(DIMENSIONS.to_string());
    }
    if let Some(u) = crate::quantity::unit(name) {
        return Ok(format!(
            "{}: {}, {} = {} {}\n",
            u.name,
            u.what,
            u.name,
            crate::quantity::fmt_sig(u.si),
            u.dim.si_symbol()
        ));
    }
    if let Some(m) = name.strip_prefix("std/").filter(|m| !m.contains("::")) {
        if let Some(src) = super::stdlib::source(m) {
            return Ok(src.to_string());
        }
    }
    let (module, bare) = match name.rsplit_once("::") {
        Some((m, n)) => {
            let m = m.trim_start_matches("std/");
            let m = aliases
                .iter()
                .find(|(a, _)| a == m)
                .map_or(m, |(_, path)| path.trim_start_matches("std/"));
            (Some(m.to_string()), n)
        }
        None => (None, name),
    };
    let std = stdlib_entries(engine);
    let all = entries(engine);
    // An unknown qualifier (an alias of another session) searches every module.
    let known_module = module
        .as_ref()
        .is_some_and(|m| super::stdlib::source(m).is_some());
    let mut found: Vec<&Entry> = std
        .iter()
        .filter(|e| e.name == bare && (!known_module || e.module == module))
        .collect();
    if module.is_none() {
        found.splice(0..0, all.iter().filter(|e| e.name == bare));
    }
    if found.is_empty() {
        let names = all
            .iter()
            .map(|e| e.name.as_str())
            .chain(std.iter().map(|e| e.name.as_str()));
        let hint = super::args::suggest(bare, names)
            .map(|s| format!("; did you mean `{s}`?"))
            .unwrap_or_default();
        return Err(format!("no function or unit named `{name}`{hint}"));
    }
    let mut text: String = found.iter().map(|e| e.render()).collect();
    text.push_str(&options_text(bare));
    Ok(text)
}

/// Every option table of the bindings, by the name of what reads it: the very tables the
/// bindings parse their option maps with (`args::Opts`), so `geardyn doc NAME` shows each
/// option with the unit it is declared in (DESIGN.md §2).
pub fn option_tables() -> Vec<(&'static str, Vec<&'static str>)> {
    use super::*;
    vec![
        ("gear", api_gear::GEAR_OPTIONS.to_vec()),
        ("gear: material", api_gear::MATERIAL_OPTIONS.to_vec()),
        ("gear: rack", api_gear::RACK_OPTIONS.to_vec()),
        ("mesh", api_gear::MESH_OPTIONS.to_vec()),
        ("ste", api_ste::STE_OPTIONS.to_vec()),
        ("ste: tip_relief", api_ste::TIP_RELIEF_OPTIONS.to_vec()),
        ("ste: pinion / wheel", api_ste::FLANK_OPTIONS.to_vec()),
        ("iso6336", api_ste::ISO6336_OPTIONS.to_vec()),
        (
            "ste_table (import)",
            api_ste_table::STE_TABLE_IMPORT_OPTIONS.to_vec(),
        ),
        ("shaft", api_box::SHAFT_OPTIONS.to_vec()),
        ("shaft: sections", api_box::SECTION_OPTIONS.to_vec()),
        ("bearing", api_box::BEARING_OPTIONS.to_vec()),
        ("mass", api_box::MASS_OPTIONS.to_vec()),
        ("brake", api_box::BRAKE_OPTIONS.to_vec()),
        ("load", api_box::LOAD_OPTIONS.to_vec()),
        ("damping", api_box::DAMPING_OPTIONS.to_vec()),
        ("ball_bearing", api_box::BALL_BEARING_OPTIONS.to_vec()),
        ("connect", api_box::CONNECT_OPTIONS.to_vec()),
        ("modes", api_box_results::MODES_OPTIONS.to_vec()),
        ("face_load", api_box_results::FACE_LOAD_OPTIONS.to_vec()),
        ("static", api_box_results::STATIC_OPTIONS.to_vec()),
        ("campbell", api_box_runs::CAMPBELL_OPTIONS.to_vec()),
        (
            "campbell (chart)",
            api_report::CAMPBELL_CHART_OPTIONS.to_vec(),
        ),
        ("simulate", api_dyn_opts::SIMULATE_OPTIONS.to_vec()),
        ("simulate: probes", api_dyn_opts::PROBE_OPTIONS.to_vec()),
        ("simulate (1D)", api_oned::ONED_SIMULATE_OPTIONS.to_vec()),
        ("oned", api_oned::ONED_OPTIONS.to_vec()),
        ("oned: stiffness", api_oned::STIFFNESS_MAP_OPTIONS.to_vec()),
        ("oned: friction", api_oned::FRICTION_OPTIONS.to_vec()),
        ("steady", api_oned::STEADY_OPTIONS.to_vec()),
        (
            "paper_gearbox",
            api_examples::PAPER_GEARBOX_OPTIONS.to_vec(),
        ),
        ("paper_pair", api_examples::PAPER_PAIR_OPTIONS.to_vec()),
        ("spectrogram", api_signal::spectrogram_keys()),
        ("spectrum", api_signal::spectrum_options()),
        ("order_track", api_order::order_track_options()),
        ("order_map", api_order::order_map_options()),
        ("envelope", api_order::envelope_options()),
        ("order_signal", api_order::ORDER_SIGNAL_OPTIONS.to_vec()),
        ("waterfall", api_waterfall::waterfall_options()),
        ("plot", api_plot::PLOT_OPTIONS.to_vec()),
        ("report", api_report::REPORT_OPTIONS.to_vec()),
        ("report: tables", api_report::REPORT_TABLE_OPTIONS.to_vec()),
        ("series", api_series::SERIES_OPTIONS.to_vec()),
        ("read_csv", api_io::READ_CSV_OPTIONS.to_vec()),
        ("read_json", api_json::READ_JSON_OPTIONS.to_vec()),
        ("to_json", api_json::TO_JSON_OPTIONS.to_vec()),
    ]
}

/// The option tables read by `name` and its nested maps ("gear" also gives "gear: material"),
/// one line each with the units: "options of gear: teeth, module [mm], …".
pub fn options_text(name: &str) -> String {
    let mut s = String::new();
    for (func, table) in option_tables() {
        let head = func.split([':', ' ']).next().unwrap_or(func);
        if head == name {
            let line = format!("options of {func}: {}", table.join(", "));
            s.push_str("    ");
            s.push_str(&wrap_text(&line, 92).join("\n      "));
            s.push('\n');
        }
    }
    if !s.is_empty() {
        s.insert_str(0, "  (a [unit] is the option's dimension: give a quantity, e.g. `3*mm`; no unit: a plain number, a string, a map or a value of its own type)\n");
    }
    s
}

/// Break `text` into lines of at most `width` characters at spaces.
pub fn wrap_text(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for w in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + w.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(w);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

fn wrap_words(words: &[String], width: usize) -> String {
    let mut out = String::from("  ");
    let mut col = 2;
    for w in words {
        if col + w.len() + 1 > width && col > 2 {
            out.push_str("\n  ");
            col = 2;
        }
        out.push_str(w);
        out.push(' ');
        col += w.len() + 1;
    }
    out.push('\n');
    out
}
