//! The Rhai binding layer: converts arguments, calls one engine function, maps the error.
//! No physics here.
//!
//! [`Context`] carries what a run needs beyond the script: where outputs go, where inputs are
//! read from, `--set` parameters, the source texts for error rendering, and warnings.

pub mod args;
pub mod batch;
pub mod batch_cli;
pub mod docs;
pub mod errors;
pub mod limits;
pub mod prelude;
pub mod quantity_ops;
pub mod run_control;
pub mod sandbox;
pub mod stdlib;
pub mod symbols;

mod api_batch;
mod api_box;
mod api_box_results;
mod api_box_runs;
mod api_core;
mod api_dyn;
mod api_dyn_opts;
mod api_examples;
mod api_gear;
mod api_io;
mod api_json;
mod api_oned;
mod api_oned_results;
mod api_order;
mod api_plot;
mod api_report;
mod api_series;
mod api_show;
mod api_signal;
mod api_ste;
mod api_ste_table;
mod api_sweep;
mod api_waterfall;

use rhai::{Dynamic, Engine, FuncRegistration, RhaiNativeFunc, Scope, Variant, AST};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Everything a script run needs besides the script: folders, parameters, sources, warnings.
#[derive(Debug, Default)]
pub struct Context {
    /// Folder that relative output paths (`save("x.svg")`) are written into.
    pub out_dir: PathBuf,
    /// Folder that relative input paths and user modules are resolved against.
    pub base_dir: PathBuf,
    /// `--set name=value` parameters.
    pub params: BTreeMap<String, Dynamic>,
    /// Parameters the script has read (to warn about unused `--set` values).
    pub params_read: Mutex<BTreeSet<String>>,
    /// Source texts by source name (main script, modules, REPL lines) for error rendering.
    pub sources: Mutex<HashMap<String, String>>,
    /// Warnings raised while running, already rendered.
    pub warnings: Mutex<Vec<String>>,
    /// Messages already warned about (each is shown once per run, at its first location).
    pub warned: Mutex<BTreeSet<String>>,
    /// Print warnings to stderr as they arise (the CLI and REPL do; tests may collect only).
    pub echo_warnings: bool,
    /// Print `wrote PATH` to stderr for every file written (the CLI does).
    pub announce_writes: bool,
    /// The script being run (its functions), for native functions that call script
    /// functions from several threads (`doe`).
    pub ast: Mutex<Option<Arc<AST>>>,
    /// Files written since the front end last took them (full paths, in order).
    pub written: Mutex<Vec<PathBuf>>,
    /// A front end that shows figures, files and warnings as they arise (the Jupyter kernel).
    pub frontend: FrontendSlot,
    /// The batch case being run (`geardyn run --cases … --case N`), for `batch_case()`.
    pub case: Option<usize>,
    /// Results given to `record(#{…})` during the run, merged in call order.
    pub recorded: Mutex<rhai::Map>,
    /// Which folders the script may read and write beyond its own (docs/SECURITY.md).
    pub sandbox: sandbox::Sandbox,
    /// Resource limits of the run (`--max-ops`, script array and string sizes).
    pub limits: limits::Limits,
}

/// A front end that shows what a script makes while it runs (the Jupyter kernel's cells).
pub trait Frontend: Send + Sync {
    /// Show a figure or page: (MIME type, content) pairs, richest first, e.g.
    /// `("image/svg+xml", svg)`, `("text/plain", summary)`.
    fn display(&self, data: Vec<(String, String)>);
    /// A file was written (full path) with these bytes.
    fn wrote(&self, path: &Path, bytes: &[u8]);
    /// A warning, already rendered with its location.
    fn warning(&self, rendered: &str);
}

/// The optional [`Frontend`] of a context (none for the command line and the REPL).
#[derive(Clone, Default)]
pub struct FrontendSlot(pub Option<Arc<dyn Frontend>>);

impl std::fmt::Debug for FrontendSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Frontend"
        } else {
            "no frontend"
        })
    }
}

/// Shared handle to a run's context.
pub type Ctx = Arc<Context>;

impl Context {
    /// A context writing into `out_dir` and reading relative to `base_dir`.
    pub fn new(out_dir: impl Into<PathBuf>, base_dir: impl Into<PathBuf>) -> Self {
        Context {
            out_dir: out_dir.into(),
            base_dir: base_dir.into(),
            echo_warnings: true,
            announce_writes: true,
            ..Default::default()
        }
    }

    /// Where a script's output path goes: inside `out_dir` (or an `--allow-write` folder);
    /// anything else is refused with the rule and the flag that widens it.
    pub fn output_path(&self, path: &str) -> Result<PathBuf, String> {
        self.sandbox.output(&self.out_dir, path)
    }

    /// Where a script's input path is read from: relative to the script's folder, inside its
    /// tree, the output folder or an `--allow-read` folder; anything else is refused.
    pub fn input_path(&self, path: &str) -> Result<PathBuf, String> {
        self.sandbox.input(&self.base_dir, &self.out_dir, path)
    }

    /// Remember the text of source `name` for error rendering.
    pub fn add_source(&self, name: &str, text: &str) {
        if let Ok(mut s) = self.sources.lock() {
            s.insert(name.to_string(), text.to_string());
        }
    }

    /// Text of source `name`, if known.
    pub fn source_text(&self, name: &str) -> Option<String> {
        self.sources.lock().ok()?.get(name).cloned()
    }

    /// Record (and, when echoing, print) a warning already rendered with its location.
    pub fn warn(&self, rendered: String) {
        if let Some(f) = &self.frontend.0 {
            f.warning(&rendered);
        } else if self.echo_warnings {
            eprintln!("{rendered}");
        }
        if let Ok(mut w) = self.warnings.lock() {
            w.push(rendered);
        }
    }

    /// Note that the file `path` was written with `bytes` (the front end may show it).
    pub fn note_written(&self, path: &Path, bytes: &[u8]) {
        if let Ok(mut w) = self.written.lock() {
            w.push(path.to_path_buf());
        }
        if let Some(f) = &self.frontend.0 {
            f.wrote(path, bytes);
        }
    }

    /// The files written since the last call (full paths, in order).
    pub fn take_written(&self) -> Vec<PathBuf> {
        self.written
            .lock()
            .map(|mut w| std::mem::take(&mut *w))
            .unwrap_or_default()
    }

    /// `--set` names the script never read.
    pub fn unused_params(&self) -> Vec<String> {
        let read = self
            .params_read
            .lock()
            .map(|r| r.clone())
            .unwrap_or_default();
        self.params
            .keys()
            .filter(|k| !read.contains(*k))
            .cloned()
            .collect()
    }
}

/// Record a warning raised by an engine call, pointing at the calling script line.
pub fn warn_call(ctx: &Context, nc: &rhai::NativeCallContext, msg: &str) {
    let first = ctx
        .warned
        .lock()
        .map(|mut w| w.insert(msg.to_string()))
        .unwrap_or(true);
    if !first {
        return;
    }
    let src = nc.call_source().unwrap_or("<script>").to_string();
    ctx.warn(errors::render_warning(msg, &src, nc.call_position(), ctx));
}

/// Register a script function with its parameter list (`"name: type"`, last entry the return
/// type) and one doc line (with units), so `geardyn doc` and `:help` show it.
pub fn def<A: 'static, const N: usize, const X: bool, R, const F: bool, FUNC>(
    engine: &mut Engine,
    name: &str,
    params: &[&str],
    doc: &str,
    func: FUNC,
) where
    R: Variant + Clone,
    FUNC: RhaiNativeFunc<A, N, X, R, F> + Send + Sync + 'static,
{
    let comments: Vec<String> = doc.lines().map(|l| format!("/// {l}")).collect();
    FuncRegistration::new(name)
        .with_params_info(params)
        .with_comments([comments.join("\n")])
        .register_into_engine(engine, func);
}

/// Register a property getter `obj.name` with its doc line (with units); the getter may be
/// fallible (return `RResult<T>`).
pub fn getter<A: 'static, const N: usize, const X: bool, R, const F: bool, FUNC>(
    engine: &mut Engine,
    type_name: &str,
    name: &str,
    ret: &str,
    doc: &str,
    func: FUNC,
) where
    R: Variant + Clone,
    FUNC: RhaiNativeFunc<A, N, X, R, F> + Send + Sync + 'static,
{
    let this = format!("obj: &mut {type_name}");
    FuncRegistration::new_getter(name)
        .with_params_info([this.as_str(), ret])
        .with_comments([format!("/// {doc}")])
        .register_into_engine(engine, func);
}

/// One numeric property of a script type: name, the unit of its value ("m", "rad", "N/m";
/// "" for a plain number), its doc line, and the getter returning the value in SI.
pub type QRow<T> = (&'static str, &'static str, &'static str, fn(&mut T) -> f64);

/// The doc type of a value in `unit`: "number" for a plain one, else "quantity (unit)".
pub fn qtype(unit: &str) -> String {
    if unit.is_empty() {
        "number".into()
    } else {
        format!("quantity ({unit})")
    }
}

/// Register the numeric properties `rows` of `type_name`, each returned as a quantity of its
/// unit's dimension (a plain number when the unit is "").
pub fn qgetters<T: Variant + Clone>(engine: &mut Engine, type_name: &str, rows: &[QRow<T>]) {
    for &(name, unit, doc, f) in rows {
        let u = quantity_ops::unit_q(unit);
        getter(
            engine,
            type_name,
            name,
            &qtype(unit),
            doc,
            move |t: &mut T| quantity_ops::q_si(f(t), u),
        );
    }
}

/// A script engine with the prelude (units, `--set` parameters), the standard library resolver,
/// the interrupt poll and every geardyn function registered.
pub fn engine(ctx: &Ctx) -> Engine {
    let mut engine = Engine::new();
    limits::apply(&mut engine, &ctx.limits);
    engine.on_progress(|_| {
        run_control::interrupted().then(|| Dynamic::from("interrupted by Ctrl-C"))
    });
    prelude::install(&mut engine, ctx);
    quantity_ops::register(&mut engine);
    engine.set_module_resolver(stdlib::Resolver::new(Arc::clone(ctx)));
    api_core::register(&mut engine, ctx);
    api_series::register(&mut engine, ctx);
    api_gear::register(&mut engine, ctx);
    api_ste::register(&mut engine, ctx);
    api_sweep::register(&mut engine, ctx);
    api_oned::register(&mut engine, ctx);
    api_box::register(&mut engine, ctx);
    api_box_results::register(&mut engine);
    api_box_runs::register(&mut engine, ctx);
    api_examples::register(&mut engine);
    api_dyn::register(&mut engine, ctx);
    api_plot::register(&mut engine, ctx);
    api_signal::register(&mut engine, ctx);
    api_waterfall::register(&mut engine, ctx);
    api_order::register(&mut engine, ctx);
    api_report::register(&mut engine, ctx);
    api_io::register(&mut engine, ctx);
    api_show::register(&mut engine, ctx);
    api_batch::register(&mut engine, ctx);
    limits::register(&mut engine);
    engine
}

/// The picture of a figure value (plot, spectrogram, order map, Campbell diagram, waterfall) as
/// `(title, SVG text)`; `None` when the value is not a figure.
pub fn figure_svg(value: &Dynamic) -> Option<Result<(String, String), String>> {
    api_report::figure_svg(value).map(|r| r.map_err(|e| errors::leaf_message(&e)))
}

/// Compile `text` as source `name` (recorded in the context for error rendering).
pub fn compile(engine: &Engine, ctx: &Ctx, name: &str, text: &str) -> Result<AST, String> {
    ctx.add_source(name, text);
    let mut ast = engine
        .compile(text)
        .map_err(|e| errors::render_parse(&e, name, ctx))?;
    ast.set_source(name);
    Ok(ast)
}

/// Run `ast` in `scope`; errors come back rendered with file, line, caret and notes.
pub fn run_ast(
    engine: &Engine,
    ctx: &Ctx,
    scope: &mut Scope,
    ast: &AST,
) -> Result<Dynamic, String> {
    run_control::clear_interrupt();
    if let Ok(mut slot) = ctx.ast.lock() {
        *slot = Some(Arc::new(ast.clone()));
    }
    let name = ast.source().unwrap_or("<script>").to_string();
    engine
        .eval_ast_with_scope::<Dynamic>(scope, ast)
        .map_err(|e| errors::render_eval_in(engine, &e, &name, ctx))
}

/// Run the script file at `path` (shown in messages as given). Warnings about unused `--set`
/// parameters are recorded in the context.
pub fn run_file(ctx: &Ctx, path: &Path) -> Result<(), String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("error: cannot read script `{name}`: {e}"))?;
    let engine = engine(ctx);
    let ast = compile(&engine, ctx, &name, &text)?;
    let mut scope = Scope::new();
    let _ = run_ast(&engine, ctx, &mut scope, &ast).map_err(|e| with_set_note(ctx, e))?;
    for p in ctx.unused_params() {
        ctx.warn(format!(
            "warning: --set `{p}` was never read by `{name}`; read it with param(\"{p}\", default) or use the name `{p}` in the script"
        ));
    }
    Ok(())
}

/// `e` with a note naming the `--set` parameters that became strings, when the error is
/// about a string where a number was wanted (`--set teeth=abc`).
fn with_set_note(ctx: &Context, e: String) -> String {
    let strings: Vec<String> = ctx
        .params
        .iter()
        .filter(|(_, v)| v.is_string())
        .map(|(k, v)| format!("--set {k}={v}"))
        .collect();
    if strings.is_empty() || !e.contains("string") {
        return e;
    }
    format!(
        "{e}\nnote: {} gave text, not a number; a number is written 28, 2.5 or 3*mm",
        strings.join(", ")
    )
}

/// Compile the script at `path` without running it, then resolve its imports and the names
/// of the functions it calls (`symbols::check`); every problem found is rendered.
pub fn check_file(ctx: &Ctx, path: &Path) -> Result<(), String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("error: cannot read script `{name}`: {e}"))?;
    let engine = engine(ctx);
    let ast = compile(&engine, ctx, &name, &text)?;
    symbols::check(&engine, ctx, &ast)
}

/// Text of a value as `print` shows it (custom types use their registered `to_string`).
pub fn show(engine: &Engine, value: &Dynamic) -> String {
    let mut scope = Scope::new();
    scope.push("__v", value.clone());
    engine
        .eval_with_scope::<String>(&mut scope, "to_string(__v)")
        .unwrap_or_else(|_| value.to_string())
}
