//! The `geardyn` command: argument parsing only; the work is in the library.

use clap::{Parser, Subcommand};
use geardyn::script::{self, Context};
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[cfg(feature = "kernel")]
#[path = "kernel/cli.rs"]
mod kernel_cli;

#[derive(Parser)]
#[command(
    name = "geardyn",
    version,
    about = "Scripting language and REPL for gear-transmission dynamics"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a study script; relative output paths go into the output folder.
    Run {
        /// The .rhai script.
        file: PathBuf,
        /// Output folder for relative paths (default `out/`).
        #[arg(long, value_name = "DIR", default_value = "out")]
        out: PathBuf,
        /// Define a script parameter before the run: a number, `3000*rpm`, true/false or a string.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
        set: Vec<(String, String)>,
        /// Run one case of this case table (CSV or JSON) as `--set` would, and write its record.
        #[arg(long, value_name = "TABLE", requires = "case", conflicts_with = "set")]
        cases: Option<PathBuf>,
        /// The case to run (from 0, in table order); with --cases.
        #[arg(long, value_name = "N", requires = "cases")]
        case: Option<usize>,
        /// Where the case's JSON record goes (default OUT/record-N.json); with --cases.
        #[arg(long, value_name = "FILE", requires = "cases")]
        record: Option<PathBuf>,
        #[command(flatten)]
        guard: script::sandbox::SandboxArgs,
    },
    /// Batch runs of a study over a case table: plan, run --local, submit --slurm, status, resume, merge.
    Batch {
        #[command(subcommand)]
        cmd: script::batch_cli::BatchCommand,
    },
    /// Compile a script without running it (syntax check).
    Check {
        /// The .rhai script.
        file: PathBuf,
        #[command(flatten)]
        guard: script::sandbox::SandboxArgs,
    },
    /// Show the script reference: every function with its signature, units and doc line.
    Doc {
        /// One function, unit (`units`, `mm`) or standard module (`std/materials`).
        name: Option<String>,
    },
    /// Start the interactive REPL (also the default with no command).
    Repl {
        /// Output folder for relative paths (default `out/`).
        #[arg(long, value_name = "DIR", default_value = "out")]
        out: PathBuf,
        #[command(flatten)]
        guard: script::sandbox::SandboxArgs,
    },
    /// Time the engine's benchmark cases against references in the same run (ratios, medians).
    Bench {
        /// Only cases whose name contains this text.
        filter: Option<String>,
        /// Timed repeats per case (at least 1).
        #[arg(long, default_value_t = 5, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
        repeats: usize,
        /// Also write the figures as JSON to this file.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// List the cases with their references and targets instead of timing them.
        #[arg(long)]
        list: bool,
        /// Another `geardyn` binary (the previous release) whose run of each case is timed
        /// interleaved with this one's, as one more reference.
        #[arg(long, value_name = "BINARY")]
        baseline: Option<PathBuf>,
    },
    /// Run as a Jupyter kernel (started by Jupyter), or install its kernelspec.
    #[cfg(feature = "kernel")]
    Kernel(kernel_cli::KernelArgs),
    /// Write the tutorial notebooks notebooks/NN_*.ipynb from scripts/NN_*.rhai.
    #[cfg(feature = "kernel")]
    Notebooks(kernel_cli::NotebooksArgs),
}

fn parse_set(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not NAME=VALUE"))?;
    let k = k.trim();
    if !rhai::is_valid_identifier(k) {
        return Err(format!(
            "`{k}` is not a valid script name (letters, digits, _; not starting with a digit)"
        ));
    }
    Ok((k.to_string(), v.to_string()))
}

fn script_context(out: &Path, file: Option<&Path>) -> Context {
    let base = file
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    Context::new(out, base)
}

/// Stack of the thread that runs the command (bytes): deeply nested script values are dropped
/// and size-checked recursively by the script engine; 256 MiB of address space is only
/// committed as far as it is used.
const MAIN_STACK: usize = 256 << 20;

fn main() {
    let code = std::thread::Builder::new()
        .name("geardyn".into())
        .stack_size(MAIN_STACK)
        .spawn(real_main)
        .ok()
        .and_then(|h| h.join().ok())
        .unwrap_or(101);
    std::process::exit(code);
}

fn real_main() -> i32 {
    // A panic is a bug in geardyn, never a user mistake: say so in one line, without a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!(
            "error: internal error in geardyn (a bug, please report it with the script): {info}"
        );
    }));
    let cli = Cli::parse();
    let code = match cli.command {
        None => geardyn::repl::run(Arc::new(script_context(Path::new("out"), None))),
        Some(Command::Repl { out, guard }) => {
            let mut ctx = script_context(&out, None);
            guard.apply(&mut ctx);
            geardyn::repl::run(Arc::new(ctx))
        }
        Some(Command::Run {
            file,
            out,
            cases: Some(table),
            case: Some(n),
            record,
            ..
        }) => script::batch_cli::run_one(&file, &table, n, &out, record.as_deref()),
        Some(Command::Batch { cmd }) => script::batch_cli::main(cmd),
        Some(Command::Run {
            file,
            out,
            set,
            guard,
            ..
        }) => {
            geardyn::script::run_control::install_ctrlc_handler();
            let mut ctx = script_context(&out, Some(&file));
            guard.apply(&mut ctx);
            for (k, v) in set {
                if let Err(e) = script::prelude::check_set_name(&k) {
                    eprintln!("error: --set {k}={v}: {e}");
                    std::process::exit(2);
                }
                match script::prelude::parse_param(&k, &v) {
                    Ok(value) => {
                        ctx.params.insert(k, value);
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        std::process::exit(2);
                    }
                }
            }
            match script::run_file(&Arc::new(ctx), &file) {
                Ok(()) => 0,
                Err(e) => {
                    eprintln!("{e}");
                    1
                }
            }
        }
        Some(Command::Check { file, guard }) => {
            let mut ctx = script_context(Path::new("out"), Some(&file));
            guard.apply(&mut ctx);
            let ctx = Arc::new(ctx);
            match script::check_file(&ctx, &file) {
                Ok(()) => {
                    println!("{}: ok", file.display());
                    0
                }
                Err(e) => {
                    eprintln!("{e}");
                    1
                }
            }
        }
        Some(Command::Doc { name }) => {
            let ctx = Arc::new(Context::default());
            let engine = script::engine(&ctx);
            match name {
                None => {
                    print!("{}", script::docs::render_all(&engine));
                    0
                }
                Some(n) => match script::docs::render_one(&engine, &n) {
                    Ok(s) => {
                        print!("{s}");
                        0
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        1
                    }
                },
            }
        }
        Some(Command::Bench { list: true, .. }) => bench_list(),
        Some(Command::Bench {
            filter,
            repeats,
            json,
            baseline,
            ..
        }) => bench(
            filter.as_deref(),
            repeats,
            json.as_deref(),
            baseline.as_deref(),
        ),
        #[cfg(feature = "kernel")]
        Some(Command::Kernel(args)) => kernel_cli::kernel(args),
        #[cfg(feature = "kernel")]
        Some(Command::Notebooks(args)) => kernel_cli::notebooks(args),
    };
    code
}

fn bench_list() -> i32 {
    let claims = geardyn::bench::comparisons();
    println!(
        "{:<36} {:<36} {:<16}  what",
        "case", "reference (same run)", "target"
    );
    for c in geardyn::bench::all_cases() {
        let mine: Vec<_> = claims.iter().filter(|k| k.case == c.name).collect();
        let abs = c.target.map(|t| format!("< {t:.3} s here"));
        if mine.is_empty() {
            println!(
                "{:<36} {:<36} {:<16}  {}",
                c.name,
                "-",
                abs.clone().unwrap_or_else(|| "-".into()),
                c.what
            );
        }
        for k in mine {
            let target = k
                .target
                .map(|t| t.describe())
                .or(abs.clone())
                .unwrap_or_else(|| "-".into());
            println!(
                "{:<36} {:<36} {:<16}  {} ({})",
                c.name,
                k.reference.label(),
                target,
                c.what,
                k.claim
            );
        }
    }
    0
}

fn bench(
    filter: Option<&str>,
    repeats: usize,
    json: Option<&Path>,
    baseline: Option<&Path>,
) -> i32 {
    use geardyn::bench::{self as b, Reference};
    let all = b::all_cases();
    let claims = b::comparisons();
    let cases: Vec<_> = all
        .iter()
        .filter(|c| filter.is_none_or(|f| c.name.contains(f)))
        .collect();
    if cases.is_empty() {
        eprintln!("error: no benchmark case matches; run `geardyn bench --list` to list them all");
        return 1;
    }
    if let Some(bin) = baseline {
        if !bin.is_file() {
            eprintln!(
                "error: the baseline binary {} does not exist",
                bin.display()
            );
            return 2;
        }
    }
    println!(
        "machine: {}; load average {} (1, 5, 15 min) before",
        b::machine(),
        b::load()
    );
    println!(
        "ratio = case time / reference time, median of {repeats} interleaved pairs [min–max]; times are on this machine only"
    );
    println!(
        "{:<36} {:<36} {:>22} {:<16} {:>5} {:>10}  note",
        "case", "reference", "ratio [min–max]", "target", "met", "case s"
    );
    let mut reports = Vec::new();
    let row = |r: &b::Report, what: &str, label: &str, in_note: Option<b::Target>| {
        let (reference, ratio, target, met) = match &r.ratio {
            Some(q) => (
                q.reference.clone(),
                format!(
                    "{:.3} [{:.3}–{:.3}]",
                    q.ratio.median, q.ratio.min, q.ratio.max
                ),
                q.target.map(|t| t.describe()).unwrap_or_else(|| "-".into()),
                match q.met {
                    Some(true) => "yes",
                    Some(false) => "NO",
                    None => "-",
                },
            ),
            None if in_note.is_some() => (
                label.to_string(),
                "(in the note)".to_string(),
                in_note.map(|t| t.describe()).unwrap_or_default(),
                "note",
            ),
            None => (
                label.to_string(),
                "-".to_string(),
                r.target
                    .map(|t| format!("< {t:.3} s here"))
                    .unwrap_or_else(|| "-".into()),
                match r.target {
                    Some(t) if r.median <= t => "yes",
                    Some(_) => "NO",
                    None => "-",
                },
            ),
        };
        println!(
            "{:<36} {:<36} {:>22} {:<16} {:>5} {:>10.4}  {what} — {}",
            r.name, reference, ratio, target, met, r.median, r.note
        );
        if let Some(q) = &r.ratio {
            if !q.reference_note.is_empty() {
                println!(
                    "{:<36} reference {:.4} s: {}",
                    "", q.reference_time.median, q.reference_note
                );
            }
        }
    };
    for case in &cases {
        let mut measured = false;
        for k in claims.iter().filter(|k| k.case == case.name) {
            let r = match k.reference {
                Reference::Case(name) => {
                    let Some(rc) = all.iter().find(|c| c.name == name) else {
                        eprintln!(
                            "error: the reference `{name}` of `{}` is not a case",
                            case.name
                        );
                        return 1;
                    };
                    b::measure_against(
                        case,
                        &|| b::time_case(rc),
                        name.to_string(),
                        k.target,
                        repeats,
                        true,
                    )
                }
                Reference::InNote(_) => b::measure(case, repeats),
            };
            let in_note = match k.reference {
                Reference::InNote(_) => k.target,
                Reference::Case(_) => None,
            };
            row(&r, case.what, &k.reference.label(), in_note);
            reports.push(r);
            measured = true;
        }
        if let Some(bin) = baseline {
            let reference = || match b::baseline_run(bin, case.name) {
                Ok(v) => v,
                Err(e) => (f64::NAN, format!("error: {e}")),
            };
            let r = b::measure_against(
                case,
                &reference,
                format!("baseline {}", bin.display()),
                None,
                repeats,
                false,
            );
            row(&r, case.what, "", None);
            reports.push(r);
            measured = true;
        }
        if !measured {
            let r = b::measure(case, repeats);
            row(&r, case.what, "-", None);
            reports.push(r);
        }
    }
    println!("load average {} (1, 5, 15 min) after", b::load());
    if let Some(path) = json {
        let text = serde_json::to_string_pretty(&reports).unwrap_or_default();
        if let Err(e) = geardyn::export::write_atomic(path, text.as_bytes()) {
            eprintln!("error: {e}");
            return 1;
        }
    }
    0
}
