//! The script side of batch runs: what a study reads (its parameters, its imports and their
//! hash), case values turned into script values with the `--set` rules, the checks of a case
//! table against a study, and one case run as `geardyn run STUDY --cases TABLE --case N`.

use super::{stdlib, Context, Ctx};
use crate::batch::{self, Case, CaseTable, Record, Status};
use rhai::{ASTNode, Dynamic, Engine, Expr, Stmt, AST};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// What a study script reads and what it is made of.
#[derive(Clone, Debug, Default)]
pub struct Study {
    /// The script as given.
    pub path: PathBuf,
    /// Names read with `param("name", default)` (script and its file imports).
    pub params: BTreeSet<String>,
    /// Names used as variables but defined nowhere in the script: units or `--set` values.
    pub free: BTreeSet<String>,
    /// (import path, text) of every module it imports, directly or not, in path order.
    pub imports: Vec<(String, String)>,
    /// Hash of the script and its imports (`crate::batch::study_hash`).
    pub hash: String,
}

impl Study {
    /// Parameters the script cannot run without: free names that are not prelude units.
    pub fn required(&self) -> Vec<&str> {
        self.free
            .iter()
            .map(String::as_str)
            .filter(|n| super::prelude::unit(n).is_none())
            .collect()
    }
}

#[derive(Default)]
struct Scan {
    params: BTreeSet<String>,
    /// Variables the parser did not resolve to a local (no stack index): prelude units,
    /// `--set` values, or mistakes.
    used: BTreeSet<String>,
    declared: BTreeSet<String>,
    /// Parameters of every function, closures included (a closure's captured variables are
    /// parameters of its function, used unresolved in its body).
    fn_params: BTreeSet<String>,
    imports: Vec<String>,
    /// The script calls `eval`, after which Rhai resolves no variable at compile time.
    evals: bool,
}

fn scan(ast: &AST, out: &mut Scan) {
    for f in ast.iter_functions() {
        out.fn_params.extend(f.params.iter().map(|p| p.to_string()));
    }
    ast.walk(&mut |path: &[ASTNode]| {
        match path.last() {
            Some(ASTNode::Expr(Expr::Variable(x, short, _)))
                if x.2.is_empty() && x.0.is_none() && short.is_none() =>
            {
                out.used.insert(x.1.to_string());
            }
            Some(ASTNode::Expr(Expr::FnCall(f, _))) if f.name == "eval" => out.evals = true,
            Some(ASTNode::Expr(Expr::FnCall(f, _))) if f.name == "param" => {
                if let Some(Expr::StringConstant(s, _)) = f.args.first() {
                    out.params.insert(s.to_string());
                }
            }
            Some(ASTNode::Stmt(Stmt::Var(x, ..))) => {
                out.declared.insert(x.0.name.to_string());
            }
            Some(ASTNode::Stmt(Stmt::For(x, _))) => {
                out.declared.insert(x.0.name.to_string());
                if let Some(i) = &x.1 {
                    out.declared.insert(i.name.to_string());
                }
            }
            Some(ASTNode::Stmt(Stmt::Import(x, _))) => {
                if let Expr::StringConstant(s, _) = &x.0 {
                    out.imports.push(s.to_string());
                }
                out.declared.insert(x.1.name.to_string());
            }
            _ => {}
        }
        true
    });
}

/// Read what the study at `path` uses: compile it and its imports (without running them).
/// Returns the study and the script's compiled form.
pub fn study(engine: &Engine, ctx: &Ctx, path: &Path) -> Result<(Study, AST), String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("error: cannot read script `{name}`: {e}"))?;
    let ast = super::compile(engine, ctx, &name, &text)?;
    let resolver = stdlib::Resolver::new(Arc::clone(ctx));
    let mut s = Scan::default();
    scan(&ast, &mut s);
    let mut queue: Vec<(String, Option<String>)> = s
        .imports
        .drain(..)
        .map(|i| (i, Some(name.clone())))
        .collect();
    let mut imports: BTreeMap<String, String> = BTreeMap::new();
    let mut seen = BTreeSet::new();
    while let Some((import, from)) = queue.pop() {
        let (key, module) = resolver
            .load(from.as_deref(), &import, rhai::Position::NONE)
            .map_err(|e| format!("error: {name}: {e}"))?;
        if !seen.insert(key.clone()) {
            continue;
        }
        let module_ast = engine
            .compile(&module)
            .map_err(|e| format!("error: module `{key}` imported by `{name}`: {e}"))?;
        let mut m = Scan::default();
        scan(&module_ast, &mut m);
        if !import.starts_with("std/") {
            s.params.extend(m.params);
            s.used.extend(m.used);
            s.declared.extend(m.declared);
            s.fn_params.extend(m.fn_params);
            s.evals |= m.evals;
        }
        queue.extend(m.imports.into_iter().map(|i| (i, Some(key.clone()))));
        imports.insert(import, module);
    }
    let imports: Vec<(String, String)> = imports.into_iter().collect();
    let mut sources = vec![("main".to_string(), text)];
    sources.extend(imports.iter().cloned());
    let study = Study {
        path: path.to_path_buf(),
        // With `eval` nothing is resolved at compile time: fall back to the names no `let`,
        // `for`, parameter or import declares anywhere.
        free: s
            .used
            .iter()
            .filter(|n| !(s.fn_params.contains(*n) || (s.evals && s.declared.contains(*n))))
            .cloned()
            .collect(),
        params: s.params,
        hash: batch::study_hash(&sources),
        imports,
    };
    Ok((study, ast))
}

/// A case's parameters as script values, by the `--set` rules; a value shaped like a number
/// with a unit that does not evaluate to a number (`100 Nm`, `1,5*mm`) is refused.
pub fn case_values(case: &Case) -> Result<Vec<(String, Dynamic)>, String> {
    case.values
        .iter()
        .map(|(name, text)| {
            let v = super::prelude::parse_param(name, text)
                .map_err(|e| format!("case {} (line {}), `{name}`: {e}", case.index, case.line))?;
            if v.is_string() && batch::cases::starts_numeric(text) {
                return Err(format!(
                    "case {} (line {}), `{name}`: `{text}` is not a number; write a number times units, e.g. `100*Nm`, `20*um`",
                    case.index, case.line
                ));
            }
            Ok((name.clone(), v))
        })
        .collect()
}

/// A script value as JSON (numbers, strings, booleans, arrays and maps of them).
pub fn to_json(v: &Dynamic, what: &str) -> Result<serde_json::Value, String> {
    super::limits::check_nesting(v, what).map_err(|e| super::errors::leaf_message(&e))?;
    let v = &super::quantity_ops::to_si(v);
    if let Ok(x) = v.as_float() {
        return Ok(serde_json::Value::from(x));
    }
    rhai::serde::from_dynamic::<serde_json::Value>(v).map_err(|_| {
        format!(
            "{what} is a {}; record numbers, strings, booleans, or arrays and maps of them",
            super::args::type_of(v)
        )
    })
}

/// What a case value is, for the one-kind-per-column check: a quantity by its dimension (so a
/// column mixing `50*Nm` and a plain `60` is a unit slip), a number, true/false or text.
fn kind(v: &Dynamic) -> String {
    if let Some(q) = v.clone().try_cast::<crate::quantity::Quantity>() {
        return format!("a {}", q.dim.describe());
    }
    if v.is_int() || v.is_float() {
        "a number".into()
    } else if v.is_bool() {
        "true/false".into()
    } else {
        "text".into()
    }
}

/// Check `table` against `study`: every column is read by the script, every parameter the
/// script needs has a column, each column holds one kind of value, no two cases are equal.
/// Returns notes (parameters left at their defaults).
pub fn check_table(study: &Study, table: &CaseTable) -> Result<Vec<String>, String> {
    let notes = check_columns(study, table)?;
    check_values(table)?;
    Ok(notes)
}

/// The column part of [`check_table`] (what one case's process checks; the plan checked the
/// values of every case).
pub fn check_columns(study: &Study, table: &CaseTable) -> Result<Vec<String>, String> {
    let columns: BTreeSet<&str> = table.columns.iter().map(|c| c.name.as_str()).collect();
    let reads: BTreeSet<&str> = study
        .params
        .iter()
        .chain(study.free.iter())
        .map(String::as_str)
        .collect();
    let script = study.path.display();
    for c in &columns {
        if !reads.contains(c) {
            let hint = super::args::suggest(c, reads.iter().copied())
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            let known: Vec<&str> = reads
                .iter()
                .copied()
                .filter(|n| super::prelude::unit(n).is_none())
                .collect();
            return Err(format!(
                "error: case table column `{c}` is not read by `{script}`{hint}; the script reads: {}",
                if known.is_empty() { "no parameter".to_string() } else { known.join(", ") }
            ));
        }
    }
    let missing: Vec<&str> = study
        .required()
        .into_iter()
        .filter(|n| !columns.contains(n))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "error: `{script}` uses {} without defining or defaulting it, and the case table has no such column; add the column(s) or read them with param(\"name\", default)",
            missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    let defaults: Vec<&str> = study
        .params
        .iter()
        .map(String::as_str)
        .filter(|p| !columns.contains(p))
        .collect();
    Ok(if defaults.is_empty() {
        vec![]
    } else {
        vec![format!(
            "left at the script's defaults: {}",
            defaults.join(", ")
        )]
    })
}

/// Each column holds one kind of value and no two cases have the same values.
fn check_values(table: &CaseTable) -> Result<(), String> {
    let mut first: BTreeMap<String, (usize, String)> = BTreeMap::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for case in table.cases() {
        let values = case_values(&case).map_err(|e| format!("error: {e}"))?;
        let mut key = String::new();
        for (name, v) in &values {
            let k = kind(v);
            let (c0, k0) = first
                .entry(name.clone())
                .or_insert((case.index, k.clone()))
                .clone();
            if k != k0 {
                return Err(format!(
                    "error: case table column `{name}`: case {c0} is {k0} but case {} (line {}) is {k} (`{v}`); a unit slip?",
                    case.index, case.line
                ));
            }
            key += &format!("{name}={:?};", to_json(v, name).unwrap_or_default());
        }
        if let Some(j) = seen.insert(key, case.index) {
            return Err(format!(
                "error: cases {j} and {} have the same values (line {}); each case must differ",
                case.index, case.line
            ));
        }
    }
    Ok(())
}

/// A script engine and context for running case `case` of `table` with outputs in `out`.
fn case_context(out: &Path, script: &Path, case: usize, values: &[(String, Dynamic)]) -> Ctx {
    let base = script
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let mut ctx = Context::new(out, base);
    ctx.case = Some(case);
    ctx.params = values.iter().cloned().collect();
    Arc::new(ctx)
}

/// Run case `case` of the table at `table_path` with the study `script`, write its record to
/// `record` and return the exit code (0 done, 1 the study failed, 2 bad table or case).
pub fn run_case(script: &Path, table_path: &Path, case: usize, out: &Path, record: &Path) -> i32 {
    let started = batch::unix_now();
    let t0 = Instant::now();
    let table = match CaseTable::read(table_path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let prepared = table
        .case(case)
        .map_err(|e| format!("error: {e}"))
        .and_then(|c| {
            let values = case_values(&c).map_err(|e| format!("error: {e}"))?;
            Ok((c, values))
        });
    let (c, values) = match prepared {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let ctx = case_context(out, script, case, &values);
    let engine = super::engine(&ctx);
    let (study, ast) = match study(&engine, &ctx, script) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    if let Err(e) = check_columns(&study, &table) {
        eprintln!("{e}");
        return 2;
    }
    let name = script.display().to_string();
    let t_study = Instant::now();
    let result = super::run_ast(&engine, &ctx, &mut rhai::Scope::new(), &ast);
    let study_s = t_study.elapsed().as_secs_f64();
    let mut outputs = ctx.recorded.lock().map(|m| m.clone()).unwrap_or_default();
    let mut error = None;
    match result {
        Ok(v) => {
            if let Some(map) = v.read_lock::<rhai::Map>() {
                outputs.extend(map.iter().map(|(k, v)| (k.clone(), v.clone())));
            } else if !v.is_unit() && outputs.is_empty() {
                error = Some(format!(
                    "`{name}` returned a {}, not a map of results; end the study with #{{ name: value, … }} or call record(#{{…}})",
                    super::args::type_of(&v)
                ));
            }
        }
        Err(e) => error = Some(e),
    }
    let mut json_outputs = serde_json::Map::new();
    for (k, v) in &outputs {
        match to_json(v, &format!("output `{k}`")) {
            Ok(j) => {
                json_outputs.insert(k.to_string(), j);
            }
            Err(e) => error = error.or(Some(e)),
        }
    }
    let inputs = values
        .iter()
        .map(|(k, v)| (k.clone(), to_json(v, k).unwrap_or_default()))
        .collect();
    let warnings = ctx.warnings.lock().map(|w| w.clone()).unwrap_or_default();
    let status = if error.is_some() {
        Status::Failed
    } else {
        Status::Done
    };
    if let Some(e) = &error {
        eprintln!("{e}");
    }
    let rec = Record {
        case,
        status,
        inputs,
        inputs_text: c.values.iter().cloned().collect(),
        outputs: json_outputs,
        error,
        warnings,
        started,
        study_s,
        elapsed_s: t0.elapsed().as_secs_f64(),
        geardyn: env!("CARGO_PKG_VERSION").to_string(),
        script: name,
        script_hash: study.hash,
        host: batch::record::host_name(),
        runner: batch::record::runner(),
    };
    if let Err(e) = rec.write(record) {
        eprintln!("error: {e}");
        return 1;
    }
    if ctx.announce_writes {
        eprintln!("wrote {}", record.display());
    }
    match status {
        Status::Done => 0,
        Status::Failed => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_text(text: &str) -> Study {
        let dir = std::env::temp_dir().join(format!("geardyn-scan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.rhai");
        std::fs::write(&path, text).unwrap();
        let ctx: Ctx = Arc::new(Context::new(&dir, &dir));
        let engine = super::super::engine(&ctx);
        let (s, _) = study(&engine, &ctx, &path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        s
    }

    #[test]
    fn the_scan_finds_parameters_free_names_and_imports() {
        // `relief` is a loop variable in one scope and a free name (a column) in another;
        // `gain` is free, `rpm` is a unit, `speed` is read with a default. A closure turns
        // every outer name it uses into a parameter of its function (`total`, and `offset`
        // too), so names inside closures are never required: the scan may miss a missing
        // column there (the run then fails at that line), but never refuses a good table.
        let text = r#"
import "std/doe" as d;
let x = param("speed", 1000*rpm);
fn f(a) { a * gain }
let total = 0;
let add = |v| total + v + offset;
for relief in [1, 2] { total += relief; }
if batch_case() >= 0 { return #{ r: relief }; }
"#;
        let s = scan_text(text);
        assert_eq!(s.params, BTreeSet::from(["speed".to_string()]));
        assert_eq!(s.required(), vec!["gain", "relief"]);
        assert!(s.free.contains("rpm"));
        assert_eq!(s.imports.len(), 1);
        assert_eq!(s.imports[0].0, "std/doe");
        assert_ne!(s.hash, scan_text(&text.replace("1000", "1001")).hash);
    }
}
