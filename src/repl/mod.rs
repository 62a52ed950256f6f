//! The interactive REPL: a [`Session`] keeps variables, functions and imports across inputs;
//! [`run`] drives it from a terminal (rustyline: history, completion, a continuation prompt for
//! multi-line input) or from piped standard input (no banner, no history), so it can be tested.
//! The Jupyter kernel (`crate::kernel`) runs its cells in the same [`Session`].

pub mod complete;
pub mod input;
mod terminal;

use crate::script::{self, docs, Ctx};
use rhai::{Dynamic, Engine, Scope, AST};
use std::io::{BufRead, IsTerminal, Write};
use std::sync::Arc;

pub use terminal::history_path;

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
        "functions by object, or one with its parameters, units and doc (also brg::skf_6203)",
    ),
    (
        ":load FILE",
        "run a script file in this session (its variables and functions stay)",
    ),
    (":vars", "list the variables in scope with their values"),
    (":quit", "leave (Ctrl-D does too)"),
];

/// The command words (without the colon), for completion and "did you mean".
const COMMAND_WORDS: [&str; 4] = ["help", "load", "vars", "quit"];

/// One REPL session: engine, variables, functions and imports that persist across inputs.
pub struct Session {
    /// The script engine (imports are added to it as static modules).
    pub engine: Engine,
    /// Variables that persist across inputs.
    pub scope: Scope<'static>,
    ctx: Ctx,
    functions: AST,
    count: usize,
    label: &'static str,
    /// Names of the registered functions (from the metadata, computed once).
    registered: Vec<String>,
    /// Imported modules: (alias, import path, exported names).
    modules: Vec<(String, String, Vec<String>)>,
}

impl Session {
    /// A fresh session with outputs going to `ctx.out_dir`; inputs are named `<repl N>`.
    pub fn new(ctx: Ctx) -> Self {
        Session::labelled(ctx, "repl")
    }

    /// A fresh session whose inputs are named `<LABEL N>` in messages (the kernel's `cell`).
    pub fn labelled(ctx: Ctx, label: &'static str) -> Self {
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
            label,
            registered,
            modules: Vec::new(),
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
        self.ctx.take_written();
        match self.evaluate(input) {
            Err(e) => Outcome::Error(e),
            Ok(value) if value.is_unit() => Outcome::Nothing,
            Ok(value) => {
                // `p.save("x.svg")` returns the path the write already announced: say it once.
                let written = self.ctx.take_written();
                let is_written_path = value.clone().into_string().is_ok_and(|s| {
                    self.ctx.announce_writes && written.iter().any(|w| w.display().to_string() == s)
                });
                if is_written_path {
                    Outcome::Nothing
                } else {
                    Outcome::Text(script::show(&self.engine, &value))
                }
            }
        }
    }

    /// Run one script input (named `<LABEL N>`) and return its value; imports stay for later
    /// inputs. `Err` is the rendered error.
    pub fn evaluate(&mut self, text: &str) -> Result<Dynamic, String> {
        self.count += 1;
        let name = format!("<{} {}>", self.label, self.count);
        self.eval_source(&name, text)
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
                s.push_str("\nfunctions by object (:help NAME for one):\n");
                s.push_str(&docs::overview(&self.engine, 96));
                Outcome::Text(s.trim_end().to_string())
            }
            "h" | "help" => match self.help(rest) {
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
                    Ok(text) => match self.eval_source(rest, &text) {
                        Ok(_) => Outcome::Nothing,
                        Err(e) => Outcome::Error(e),
                    },
                    Err(e) => Outcome::Error(format!("error: cannot read `{rest}`: {e}")),
                }
            }
            other => {
                let hint = script::args::suggest(other, COMMAND_WORDS)
                    .map(|s| format!("; did you mean `:{s}`?"))
                    .unwrap_or_default();
                Outcome::Error(format!(
                    "error: unknown command `:{other}`{hint} (try :help)"
                ))
            }
        }
    }

    /// The reference text of `name`: a function, unit, standard module or module export, also
    /// through this session's import aliases (`brg::skf_6203`).
    pub fn help(&self, name: &str) -> Result<String, String> {
        let aliases: Vec<(String, String)> = self
            .modules
            .iter()
            .map(|(a, p, _)| (a.clone(), p.clone()))
            .collect();
        docs::render_one_with(&self.engine, name, &aliases)
    }

    fn eval_source(&mut self, name: &str, text: &str) -> Result<Dynamic, String> {
        let ast = script::compile(&self.engine, &self.ctx, name, text)?;
        let imports = imports_of(&ast);
        // Earlier functions first; this input's functions override them.
        let run = self.functions.merge(&ast);
        let result = script::run_ast(&self.engine, &self.ctx, &mut self.scope, &run);
        self.functions = self.functions.merge(&ast.clone_functions_only());
        let value = result?;
        self.keep_imports(name, &imports);
        Ok(value)
    }

    /// Make this input's `import "path" as alias;` visible to later inputs.
    fn keep_imports(&mut self, source: &str, imports: &[(String, String)]) {
        use rhai::ModuleResolver;
        let resolver = script::stdlib::Resolver::new(Arc::clone(&self.ctx));
        for (path, alias) in imports {
            if let Ok(m) = resolver.resolve(&self.engine, Some(source), path, rhai::Position::NONE)
            {
                let mut names: Vec<String> = m
                    .gen_fn_signatures_with_mapper(|s| s.into())
                    .map(|s| s.split('(').next().unwrap_or("").trim().to_string())
                    .collect();
                names.extend(m.iter_var().map(|(n, _)| n.to_string()));
                names.sort();
                names.dedup();
                self.modules.retain(|(a, ..)| a != alias);
                self.modules.push((alias.clone(), path.clone(), names));
                self.engine.register_static_module(alias, m);
            }
        }
    }

    /// Names to complete: functions, variables in scope, units, commands, and the exports of
    /// imported modules qualified by their alias (`brg::skf_6203`).
    pub fn names(&self) -> Vec<String> {
        let mut v = self.registered.clone();
        v.extend(self.scope.iter_raw().map(|(n, ..)| n.to_string()));
        v.extend(crate::quantity::UNITS.iter().map(|u| u.name.to_string()));
        v.extend(COMMAND_WORDS.iter().map(|c| format!(":{c}")));
        for f in self.functions.iter_functions() {
            if !f.name.starts_with("anon$") {
                v.push(f.name.to_string());
            }
        }
        for (alias, _, names) in &self.modules {
            v.extend(names.iter().map(|n| format!("{alias}::{n}")));
        }
        v.sort();
        v.dedup();
        v
    }

    /// Completions of the word before byte `pos` of `line`: (byte where the word starts, the
    /// candidates). Words include `::`, so `brg::sk` completes to `brg::skf_6203`.
    pub fn complete(&self, line: &str, pos: usize) -> (usize, Vec<String>) {
        complete::candidates(&self.names(), line, pos)
    }

    /// The session's context (output folder, warnings).
    pub fn context(&self) -> &Ctx {
        &self.ctx
    }

    /// Evaluate and return a value, for tests (`Err` is the rendered error).
    pub fn eval_value(&mut self, text: &str) -> Result<Dynamic, String> {
        self.evaluate(text)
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

/// Run the REPL on the terminal, or on piped standard input when it is not a terminal.
pub fn run(ctx: Ctx) -> i32 {
    crate::script::run_control::install_ctrlc_handler();
    let session = Session::new(ctx);
    if std::io::stdin().is_terminal() {
        terminal::run(session)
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
    if !buf.trim().is_empty() {
        eprintln!("error: the input ended inside an open bracket, string or comment");
        failed = true;
    }
    i32::from(failed)
}
