//! Rendering script errors for people: `file:line:col`, the source line with a caret under the
//! spot, one plain sentence, and notes for the function calls and imports it came through.
//!
//! ```text
//! error: gear `pinion`: pressure angle 40° is outside 10°–35°
//!   --> scripts/study.rhai:3:14
//!    |
//!  3 | let g = gear(#{ teeth: 28, pressure_angle: 40*deg });
//!    |              ^
//! ```

use super::Context;
use rhai::{Engine, EvalAltResult, ParseError, Position};

/// Render a compile error of source `name`.
pub fn render_parse(err: &ParseError, name: &str, ctx: &Context) -> String {
    let msg = sentence(&err.0.to_string());
    render(&msg, name, err.1, ctx, &[])
}

/// Render a runtime error raised while running source `name`.
pub fn render_eval(err: &EvalAltResult, name: &str, ctx: &Context) -> String {
    render_eval_with(None, err, name, ctx)
}

/// Render a runtime error of `engine`: a call to an unknown function also gets the closest
/// names ("did you mean"), and a call with the wrong arguments the expected signatures.
pub fn render_eval_in(engine: &Engine, err: &EvalAltResult, name: &str, ctx: &Context) -> String {
    render_eval_with(Some(engine), err, name, ctx)
}

fn render_eval_with(
    engine: Option<&Engine>,
    err: &EvalAltResult,
    name: &str,
    ctx: &Context,
) -> String {
    let mut notes = Vec::new();
    let mut source = name.to_string();
    let mut e = err;
    // Walk down through function calls and imports to the error itself; each wrapper's
    // position is in the source of the level above it.
    loop {
        match e {
            EvalAltResult::ErrorInFunctionCall(f, src, inner, pos) => {
                let f = if f.starts_with("anon$") {
                    "a closure".to_string()
                } else {
                    format!("function `{f}`")
                };
                notes.push(format!("in {f}, called at {}", location(&source, *pos)));
                if !src.is_empty() {
                    source = src.clone();
                }
                e = inner;
            }
            EvalAltResult::ErrorInModule(m, inner, pos) => {
                notes.push(format!(
                    "in module `{m}`, imported at {}",
                    location(&source, *pos)
                ));
                source = m.clone();
                e = inner;
            }
            _ => break,
        }
    }
    notes.reverse();
    let mut msg = leaf_message(e);
    if let (Some(engine), EvalAltResult::ErrorFunctionNotFound(sig, _)) = (engine, e) {
        msg = function_not_found(engine, ctx, sig);
    }
    render(&msg, &source, e.position(), ctx, &notes)
}

/// Render the message `msg` at `pos` of source `name` as an error (file, line, caret).
pub fn render_at(msg: &str, name: &str, pos: Position, ctx: &Context) -> String {
    render(msg, name, pos, ctx, &[])
}

/// Render a warning raised by a call at `pos` of source `name`.
pub fn render_warning(msg: &str, name: &str, pos: Position, ctx: &Context) -> String {
    let text = render(msg, name, pos, ctx, &[]);
    text.replacen("error:", "warning:", 1)
}

fn location(source: &str, pos: Position) -> String {
    match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => format!("{source}:{l}:{c}"),
        (Some(l), None) => format!("{source}:{l}"),
        _ => source.to_string(),
    }
}

/// Argument types of a rhai signature in the words of the reference.
fn plain_types(sig: &str) -> String {
    sig.replace("i64", "integer")
        .replace("f64", "number")
        .replace("rhai::", "")
        .replace("ImmutableString", "string")
        .replace("&str", "string")
}

/// "no function `spectrogam (series)`" with the closest names, or with the signatures the
/// function does take when the name exists (wrong number or types of arguments).
pub fn function_not_found(engine: &Engine, ctx: &Context, sig: &str) -> String {
    let shown = plain_types(sig);
    let name = sig.split(" (").next().unwrap_or(sig).trim();
    let (module, bare) = match name.rsplit_once("::") {
        Some((m, b)) => (Some(m), b),
        None => (None, name),
    };
    let mut known = super::symbols::signatures(engine, ctx);
    if module.is_some() {
        known.retain(|(_, _, m)| m.is_some());
    }
    let same: Vec<&String> = known
        .iter()
        .filter(|(n, _, _)| n == bare)
        .map(|(_, s, _)| s)
        .collect();
    if !same.is_empty() {
        let mut list: Vec<String> = same.iter().take(8).map(|s| format!("`{s}`")).collect();
        if same.len() > 8 {
            list.push(format!("and {} more (geardyn doc {bare})", same.len() - 8));
        }
        return format!("no function `{shown}`; `{bare}` takes {}", list.join(", "));
    }
    let names: Vec<&str> = known.iter().map(|(n, _, _)| n.as_str()).collect();
    match super::args::suggest(bare, names.iter().copied()) {
        Some(s) => {
            let q = module
                .map(|m| format!("{m}::{s}"))
                .unwrap_or_else(|| s.to_string());
            let sigs: Vec<String> = known
                .iter()
                .filter(|(n, _, _)| *n == s)
                .take(3)
                .map(|(_, sig, _)| format!("`{sig}`"))
                .collect();
            format!(
                "no function `{shown}`; did you mean `{q}`? ({})",
                sigs.join(", ")
            )
        }
        None => format!(
            "no function `{shown}`; see `geardyn doc` for the functions and their parameter types"
        ),
    }
}

/// The one-sentence message of a leaf error, without rhai's position suffix.
pub fn leaf_message(e: &EvalAltResult) -> String {
    match e {
        EvalAltResult::ErrorRuntime(d, _) => d
            .clone()
            .into_string()
            .unwrap_or_else(|_| format!("script threw {d}")),
        EvalAltResult::ErrorVariableNotFound(v, _) => {
            // Only a near miss of a unit of the same length or one longer is a likely typo
            // (`mn` for `mm`); a one-letter variable is not a misspelt unit.
            let hint = super::args::suggest(v, crate::quantity::UNITS.iter().map(|u| u.name))
                .filter(|s| v.len() >= 2 && s.len() + 1 >= v.len())
                .map(|s| format!(" (did you mean the unit `{s}`?)"))
                .unwrap_or_default();
            format!("`{v}` is not defined{hint}")
        }
        EvalAltResult::ErrorFunctionNotFound(sig, _) => {
            let sig = plain_types(sig);
            format!("no function `{sig}`; see `geardyn doc` for the functions and their parameter types")
        }
        EvalAltResult::ErrorTerminated(..) => "interrupted by Ctrl-C".to_string(),
        EvalAltResult::ErrorParsing(p, _) => sentence(&p.to_string()),
        other => {
            let text = other.to_string();
            // rhai appends " (line L, position C)"; the location is rendered separately.
            let text = match text.rfind(" (line ") {
                Some(i) if text.ends_with(')') => text[..i].to_string(),
                _ => text,
            };
            sentence(&text)
        }
    }
}

/// Lower-case the first letter, as the rest of geardyn's messages are.
fn sentence(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) if f.is_uppercase() && c.clone().next().is_some_and(|n| n.is_lowercase()) => {
            f.to_lowercase().collect::<String>() + c.as_str()
        }
        _ => s.to_string(),
    }
}

/// Widest source line an error shows whole (characters); longer ones are cut around the column.
const MAX_SHOWN: usize = 160;

/// `line` cut to at most [`MAX_SHOWN`] characters around column `col`, with `…` marking the
/// cuts, and the column within the cut text.
fn window(line: &str, col: usize) -> (String, usize) {
    let n = line.chars().count();
    if n <= MAX_SHOWN {
        return (line.to_string(), col);
    }
    let start = col.saturating_sub(MAX_SHOWN / 2).min(n - MAX_SHOWN);
    let body: String = line.chars().skip(start).take(MAX_SHOWN).collect();
    let head = if start > 0 { "…" } else { "" };
    let tail = if start + MAX_SHOWN < n { "…" } else { "" };
    (
        format!("{head}{body}{tail}"),
        col - start + head.chars().count(),
    )
}

fn render(msg: &str, source: &str, pos: Position, ctx: &Context, notes: &[String]) -> String {
    let mut out = format!("error: {msg}\n");
    let Some(line_no) = pos.line() else {
        out.push_str(&format!("  --> {source}\n"));
        for n in notes {
            out.push_str(&format!("   = note: {n}\n"));
        }
        return out.trim_end().to_string();
    };
    let col = pos.position().unwrap_or(1);
    let pad = " ".repeat(line_no.to_string().len());
    out.push_str(&format!("{pad}--> {source}:{line_no}:{col}\n"));
    if let Some(text) = ctx.source_text(source) {
        if let Some(full) = text.lines().nth(line_no - 1) {
            let num = line_no.to_string();
            // A long line (a generated one-line script) is shown as a window around the
            // column, so an error never echoes megabytes.
            let (line, col) = window(full, col);
            // Columns count characters; tabs are kept so the caret lines up under them.
            let lead: String = line
                .chars()
                .take(col.saturating_sub(1))
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            out.push_str(&format!("{pad} |\n{num} | {line}\n{pad} | {lead}^\n"));
        }
    }
    for n in notes {
        out.push_str(&format!("{pad} = note: {n}\n"));
    }
    out.trim_end().to_string()
}
