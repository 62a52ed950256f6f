//! The interactive REPL: a [`Session`] keeps variables, functions and imports across inputs;
//! [`run`] drives it from a terminal (rustyline: history, completion, multi-line input) or from
//! piped standard input (no banner, no history), so it can be tested.

pub mod input;

use crate::script::{self, docs, Ctx};
use rhai::{Dynamic, Engine, Scope, AST};
use std::io::{BufRead, IsTerminal, Write};
use std::sync::{Arc, Mutex};

/// What one input produced.
#[derive(Debug, PartialEq)]
pub enum Outcome {
    /// Nothing to show (a statement, or an empty line).
    Nothing,
    /// Text to show (a value, or a command's output).
    Text(String),
    /// A rendered error; the session goes on.
    Error(String),
    /// `:quit`.
    Quit,
}

/// REPL commands with their one-line help.
pub const COMMANDS: &[(&str, &str)] = &[
    (
        ":help [NAME]",
        "list functions, or show one with its parameters, units and doc",
    ),
    (
        ":load FILE",
        "run a script file in this session (its variables and functions stay)",
    ),
    (":vars", "list the variables in scope with their values"),
    (":quit", "leave (Ctrl-D does too)"),
];

/// One REPL session: engine, variables, functions and imports that persist across inputs.
pub struct Session {
    /// The script engine (imports are added to it as static modules).
    pub engine: Engine,
    /// Variables that persist across inputs.
    pub scope: Scope<'static>,
    ctx: Ctx,
    functions: AST,
    count: usize,
    /// Names of the registered functions (from the metadata, computed once).
    registered: Vec<String>,
}

impl Session {
    /// A fresh session with outputs going to `ctx.out_dir`.
    pub fn new(ctx: Ctx) -> Self {
        let engine = script::engine(&ctx);
        let mut registered: Vec<String> =
            docs::entries(&engine).into_iter().map(|e| e.name).collect();
        registered.dedup();
        Session {
            engine,
            scope: Scope::new(),
            ctx,
            functions: AST::empty(),
            count: 0,
            registered,
        }
    }

    /// Handle one complete input: a `:command` or script text.
    pub fn handle(&mut self, input: &str) -> Outcome {
        let trimmed = input.trim();
        if trimmed.is_empty() {
            return Outcome::Nothing;
        }
        if let Some(cmd) = trimmed.strip_prefix(':') {
            return self.command(cmd);
        }
        self.count += 1;
        let name = format!("<repl {}>", self.count);
        self.eval_source(&name, input, true)
    }

    fn command(&mut self, cmd: &str) -> Outcome {
        let (word, rest) = cmd.split_once(char::is_whitespace).unwrap_or((cmd, ""));
        let rest = rest.trim();
        match word {
            "q" | "quit" | "exit" => Outcome::Quit,
            "h" | "help" if rest.is_empty() => {
                let mut s = String::from("commands:\n");
                for (c, d) in COMMANDS {
                    s.push_str(&format!("  {c:<14} {d}\n"));
                }
                s.push_str("\nfunctions (:help NAME for one):\n");
                let names = &self.registered;
                s.push_str(&wrap(names, 92));
                s.push_str("\nunits: ");
                let units: Vec<&str> = crate::units::PRELUDE.iter().map(|u| u.0).collect();
                s.push_str(&units.join(" "));
                Outcome::Text(s)
            }
            "h" | "help" => match docs::render_one(&self.engine, rest) {
                Ok(s) => Outcome::Text(s.trim_end().to_string()),
                Err(e) => Outcome::Error(format!("error: {e}")),
            },
            "vars" => {
                let mut s = String::new();
                for (name, constant, value) in self.scope.iter_raw() {
                    let kind = if constant { "const" } else { "let" };
                    let shown = script::show(&self.engine, value);
                    s.push_str(&format!("{kind} {name} = {}\n", first_line(&shown, 100)));
                }
                if s.is_empty() {
                    s = "no variables yet".into();
                }
                Outcome::Text(s.trim_end().to_string())
            }
            "load" | "l" => {
                if rest.is_empty() {
                    return Outcome::Error(
                        "error: :load needs a file, e.g. :load scripts/hello.rhai".into(),
                    );
                }
                match std::fs::read_to_string(rest) {
                    Ok(text) => self.eval_source(rest, &text, false),
                    Err(e) => Outcome::Error(format!("error: cannot read `{rest}`: {e}")),
                }
            }
            other => {
                let names = ["help", "load", "vars", "quit"];
                let hint = script::args::suggest(other, names)
                    .map(|s| format!("; did you mean `:{s}`?"))
                    .unwrap_or_default();
                Outcome::Error(format!(
                    "error: unknown command `:{other}`{hint} (try :help)"
                ))
            }
        }
    }

    fn eval_source(&mut self, name: &str, text: &str, show_value: bool) -> Outcome {
        let ast = match script::compile(&self.engine, &self.ctx, name, text) {
            Ok(a) => a,
            Err(e) => return Outcome::Error(e),
        };
        let imports = imports_of(&ast);
        // Earlier functions first; this input's functions override them.
        let run = self.functions.merge(&ast);
        let result = script::run_ast(&self.engine, &self.ctx, &mut self.scope, &run);
        self.functions = self.functions.merge(&ast.clone_functions_only());
        match result {
            Err(e) => Outcome::Error(e),
            Ok(value) => {
                self.keep_imports(name, &imports);
                if show_value && !value.is_unit() {
                    Outcome::Text(script::show(&self.engine, &value))
                } else {
                    Outcome::Nothing
                }
            }
        }
    }

    /// Make this input's `import "path" as alias;` visible to later inputs.
    fn keep_imports(&mut self, source: &str, imports: &[(String, String)]) {
        use rhai::ModuleResolver;
        let resolver = script::stdlib::Resolver::new(Arc::clone(&self.ctx));
        for (path, alias) in imports {
            if let Ok(m) = resolver.resolve(&self.engine, Some(source), path, rhai::Position::NONE)
            {
                self.engine.register_static_module(alias, m);
            }
        }
    }

    /// Names to complete: functions, variables in scope, commands.
    pub fn names(&self) -> Vec<String> {
        let mut v = self.registered.clone();
        v.extend(self.scope.iter_raw().map(|(n, ..)| n.to_string()));
        v.extend(crate::units::PRELUDE.iter().map(|u| u.0.to_string()));
        v.extend(
            ["help", "load", "vars", "quit"]
                .iter()
                .map(|c| format!(":{c}")),
        );
        for f in self.functions.iter_functions() {
            v.push(f.name.to_string());
        }
        v.sort();
        v.dedup();
        v
    }

    /// The session's context (output folder, warnings).
    pub fn context(&self) -> &Ctx {
        &self.ctx
    }

    /// Evaluate and return a value, for tests (`Err` is the rendered error).
    pub fn eval_value(&mut self, text: &str) -> Result<Dynamic, String> {
        self.count += 1;
        let name = format!("<repl {}>", self.count);
        let ast = script::compile(&self.engine, &self.ctx, &name, text)?;
        let run = self.functions.merge(&ast);
        let r = script::run_ast(&self.engine, &self.ctx, &mut self.scope, &run);
        self.functions = self.functions.merge(&ast.clone_functions_only());
        r
    }
}

fn imports_of(ast: &AST) -> Vec<(String, String)> {
    ast.statements()
        .iter()
        .filter_map(|s| match s {
            rhai::Stmt::Import(x, _) => match &x.0 {
                rhai::Expr::StringConstant(path, _) if !x.1.name.is_empty() => {
                    Some((path.to_string(), x.1.name.to_string()))
                }
                _ => None,
            },
            _ => None,
        })
        .collect()
}

fn first_line(s: &str, max: usize) -> String {
    let line = s.lines().next().unwrap_or("");
    if line.chars().count() > max {
        format!("{}…", line.chars().take(max).collect::<String>())
    } else {
        line.to_string()
    }
}

fn wrap(words: &[String], width: usize) -> String {
    let mut out = String::from("  ");
    let mut col = 2;
    for w in words {
        if col + w.len() + 1 > width {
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

/// Run the REPL on the terminal, or on piped standard input when it is not a terminal.
pub fn run(ctx: Ctx) -> i32 {
    crate::script::run_control::install_ctrlc_handler();
    let session = Session::new(ctx);
    if std::io::stdin().is_terminal() {
        terminal(session)
    } else {
        piped(session)
    }
}

/// Piped mode: read inputs line by line (continuing while brackets are open), print results
/// and errors; no banner, no prompt, no history. Exit code 1 if any input failed.
pub fn piped(mut session: Session) -> i32 {
    let stdin = std::io::stdin();
    let mut buf = String::new();
    let mut failed = false;
    let out = std::io::stdout();
    for line in stdin.lock().lines() {
        let Ok(line) = line else { break };
        buf.push_str(&line);
        buf.push('\n');
        if input::is_incomplete(&buf) {
            continue;
        }
        let text = std::mem::take(&mut buf);
        match session.handle(&text) {
            Outcome::Nothing => {}
            Outcome::Text(t) => println!("{t}"),
            Outcome::Error(e) => {
                failed = true;
                eprintln!("{e}");
            }
            Outcome::Quit => break,
        }
        let _ = out.lock().flush();
    }
    i32::from(failed)
}

struct LineHelper {
    names: Arc<Mutex<Vec<String>>>,
}

impl rustyline::completion::Completer for LineHelper {
    type Candidate = rustyline::completion::Pair;
    fn complete(
        &self,
        line: &str,
        pos: usize,
        _ctx: &rustyline::Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Self::Candidate>)> {
        let before = &line[..pos];
        let start = before
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .map(|i| i + before[i..].chars().next().map_or(1, char::len_utf8))
            .unwrap_or(0);
        let word = &before[start..];
        let names = self.names.lock().map(|n| n.clone()).unwrap_or_default();
        let hits = names
            .into_iter()
            .filter(|n| n.starts_with(word) && !word.is_empty())
            .map(|n| rustyline::completion::Pair {
                display: n.clone(),
                replacement: n,
            })
            .collect();
        Ok((start, hits))
    }
}

impl rustyline::hint::Hinter for LineHelper {
    type Hint = String;
}
impl rustyline::highlight::Highlighter for LineHelper {}
impl rustyline::validate::Validator for LineHelper {
    fn validate(
        &self,
        ctx: &mut rustyline::validate::ValidationContext,
    ) -> rustyline::Result<rustyline::validate::ValidationResult> {
        Ok(if input::is_incomplete(ctx.input()) {
            rustyline::validate::ValidationResult::Incomplete
        } else {
            rustyline::validate::ValidationResult::Valid(None)
        })
    }
}
impl rustyline::Helper for LineHelper {}

/// History file in the user's data folder (e.g. ~/.local/share/geardyn/history.txt).
pub fn history_path() -> Option<std::path::PathBuf> {
    dirs::data_dir().map(|d| d.join("geardyn").join("history.txt"))
}

fn terminal(mut session: Session) -> i32 {
    use rustyline::error::ReadlineError;
    let names = Arc::new(Mutex::new(session.names()));
    let mut editor =
        match rustyline::Editor::<LineHelper, rustyline::history::DefaultHistory>::new() {
            Ok(e) => e,
            Err(e) => {
                eprintln!("error: cannot start the line editor: {e}; falling back to plain input");
                return piped(session);
            }
        };
    editor.set_helper(Some(LineHelper {
        names: Arc::clone(&names),
    }));
    let history = history_path();
    if let Some(h) = &history {
        let _ = editor.load_history(h);
    }
    println!(
        "geardyn {} — gear-transmission dynamics. :help lists functions, :quit or Ctrl-D leaves.",
        env!("CARGO_PKG_VERSION")
    );
    loop {
        match editor.readline("geardyn> ") {
            Ok(line) => {
                let _ = editor.add_history_entry(line.as_str());
                match session.handle(&line) {
                    Outcome::Nothing => {}
                    Outcome::Text(t) => println!("{t}"),
                    Outcome::Error(e) => eprintln!("{e}"),
                    Outcome::Quit => break,
                }
                if let Ok(mut n) = names.lock() {
                    *n = session.names();
                }
            }
            Err(ReadlineError::Interrupted) => continue, // Ctrl-C at the prompt clears the line
            Err(ReadlineError::Eof) => break,
            Err(e) => {
                eprintln!("error: {e}");
                break;
            }
        }
    }
    if let Some(h) = &history {
        if let Some(dir) = h.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = editor.save_history(h);
    }
    0
}
