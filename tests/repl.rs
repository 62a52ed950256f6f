//! REPL tests: (input, expected output) pairs fed to one session, as koto does, and the binary
//! driven through piped standard input (no terminal: no banner, no history).

mod common;

use geardyn::repl::{Outcome, Session};
use std::io::Write;
use std::process::{Command, Stdio};

fn session(name: &str) -> Session {
    let out = common::scratch(&format!("repl-{name}"));
    Session::new(common::quiet_context(&out, &out))
}

fn text(o: Outcome) -> String {
    match o {
        Outcome::Text(t) => t,
        other => panic!("expected text, got {other:?}"),
    }
}

#[test]
fn variables_functions_and_imports_persist_across_inputs() {
    let mut s = session("persist");
    assert_eq!(s.handle("let width = 26 * mm;"), Outcome::Nothing);
    assert_eq!(text(s.handle("width / mm")), "26");
    assert_eq!(s.handle("fn area(b, h) { b * h }"), Outcome::Nothing);
    assert_eq!(text(s.handle("area(width, 2) / mm")), "52");
    assert_eq!(
        s.handle("import \"std/materials\" as mat;"),
        Outcome::Nothing
    );
    assert_eq!(text(s.handle("mat::steel.E / GPa")), "200");
    assert_eq!(
        text(s.handle("mat::shear_modulus(mat::steel) / GPa")),
        // E/(2(1 + ν)) = 200/2.6 GPa, printed with 6 significant digits (issue 15).
        "76.9231"
    );
}

#[test]
fn errors_are_rendered_and_the_session_survives() {
    let mut s = session("errors");
    s.handle("let a = 5;");
    match s.handle("linspace(0, 1, 0)") {
        Outcome::Error(e) => {
            assert!(
                e.starts_with("error: linspace: `n` must be at least 1, got 0"),
                "{e}"
            );
            assert!(e.contains("<repl 2>:1:1"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(text(s.handle("a + 1")), "6");
}

#[test]
fn commands_help_vars_load_quit() {
    let mut s = session("commands");
    let help = text(s.handle(":help"));
    assert!(
        help.contains(":load FILE") && help.contains("linspace"),
        "{help}"
    );
    let one = text(s.handle(":help linspace"));
    assert!(
        one.contains("linspace(a: number, b: number, n: int) -> array"),
        "{one}"
    );
    s.handle("let z1 = 28;");
    assert!(text(s.handle(":vars")).contains("let z1 = 28"));
    let file = common::root().join("scripts/00_quickstart.rhai");
    assert_eq!(
        s.handle(&format!(":load {}", file.display())),
        Outcome::Nothing
    );
    assert!(
        text(s.handle(":vars")).contains("f_mesh"),
        "loaded script's variables stay"
    );
    assert!(matches!(s.handle(":frob"), Outcome::Error(_)));
    assert_eq!(s.handle(":quit"), Outcome::Quit);
}

#[test]
fn completion_names_include_functions_variables_and_units() {
    let mut s = session("completion");
    s.handle("let pinion_teeth = 28;");
    let names = s.names();
    for n in ["linspace", "pinion_teeth", "rpm", ":help"] {
        assert!(names.iter().any(|x| x == n), "{n} missing from completions");
    }
}

#[test]
fn piped_stdin_runs_multi_line_input_without_a_terminal() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .arg("repl")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let input = "let k = [\n  1,\n  2, // a comment with a ( bracket\n];\nk.len()\nfn twice(x) {\n  x * 2\n}\ntwice(21)\nundefined_name\n\"still alive\"\n:quit\nprint(\"not reached\")\n";
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let stdout = String::from_utf8(o.stdout).unwrap();
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert_eq!(stdout, "2\n42\nstill alive\n", "no banner, values only");
    assert!(
        stderr.contains("`undefined_name` is not defined"),
        "{stderr}"
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "an input failed, so the exit code says so"
    );
}

#[test]
fn help_is_grouped_by_object_and_reaches_the_standard_library() {
    let mut s = session("help-groups");
    let help = text(s.handle(":help"));
    for group in [
        "\ngear:",
        "\npair:",
        "\nSTE:",
        "\n1D:",
        "\ngearbox:",
        "\nresults:",
        "\nsignals:",
        "\nplots:",
        "\ndata:",
    ] {
        assert!(help.contains(group), "group {group:?} missing:\n{help}");
    }
    assert!(
        help.contains("std/bearings: deep_groove skf_6203 skf_6205"),
        "{help}"
    );
    let one = text(s.handle(":help skf_6203"));
    assert!(
        one.contains("SKF 6203 (17 mm bore)"),
        "the doc comment: {one}"
    );
    s.handle("import \"std/bearings\" as brg;");
    let q = text(s.handle(":help brg::skf_6203"));
    assert_eq!(q, one, "the alias finds the same entry");
    let names = s.names();
    assert!(
        names.iter().any(|n| n == "brg::skf_6203"),
        "qualified completion"
    );
    let (start, hits) = s.complete("let k = brg::sk", 15);
    assert_eq!(start, 8);
    assert_eq!(hits, ["brg::skf_6203", "brg::skf_6205"]);
    match s.handle(":help spectrogam") {
        Outcome::Error(e) => assert!(e.contains("did you mean `spectrogram`?"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_functions_get_suggestions_and_wrong_calls_the_signatures() {
    let mut s = session("did-you-mean");
    s.handle("let x = series([0.0, 1.0], [1.0, 2.0]);");
    match s.handle("spectrogam(x)") {
        Outcome::Error(e) => {
            assert!(
                e.contains("no function `spectrogam (series)`; did you mean `spectrogram`?"),
                "{e}"
            );
            assert!(e.contains("spectrogram(signal: series, opts: map)"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    match s.handle("linspace(0, 1)") {
        Outcome::Error(e) => assert!(
            e.contains("`linspace` takes `linspace(a: number, b: number, n: int) -> array`"),
            "{e}"
        ),
        other => panic!("{other:?}"),
    }
    s.handle("fn area(b, h) { b * h }");
    match s.handle("area(2)") {
        Outcome::Error(e) => assert!(e.contains("`area` takes `area(b, h)`"), "{e}"),
        other => panic!("{other:?}"),
    }
}

fn repl_lines(n: usize) -> String {
    let mut input = String::from("let v0 = 0;\n");
    for i in 1..n {
        input.push_str(&format!("let v{i} = v{} + 1;\n", i - 1));
    }
    input.push_str("let k = [\n  1,\n  2];\n");
    input.push_str(&format!("print(\"total \" + (v{} + k.len()))\n", n - 1));
    input
}

#[test]
fn two_hundred_piped_lines_all_execute_and_save_reports_its_path_once() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["repl", "--out"])
        .arg(common::scratch("repl-pipe-200"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = repl_lines(200);
    input.push_str("plot(series([0.0, 1.0], [1.0, 2.0])).save(\"once.svg\")\n");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let stdout = String::from_utf8(o.stdout).unwrap();
    let stderr = String::from_utf8(o.stderr).unwrap();
    // 0 + 199 increments, plus the 2 elements of the multi-line array.
    assert_eq!(stdout, "total 201\n", "{stderr}");
    assert_eq!(stderr.matches("once.svg").count(), 1, "{stderr}");
    assert_eq!(o.status.code(), Some(0));
}

/// A paste without bracketed paste through a real terminal: `script` runs the REPL on a pty
/// and copies our pipe into it as fast as it can, 200 lines at once. Every line must run, a
/// continuation line gets the `...>` prompt, and the history file holds the inputs before the
/// REPL exits.
#[test]
fn two_hundred_lines_pasted_into_a_terminal_all_execute_and_history_is_appended() {
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("skipped: util-linux `script` (a pty) is not installed");
        return;
    }
    let dir = common::scratch("repl-pty-200");
    let history = dir.join("history.txt");
    let cmd = format!(
        "{} repl --out {}",
        env!("CARGO_BIN_EXE_geardyn"),
        dir.join("out").display()
    );
    let mut child = Command::new("script")
        .args(["-qfec", &cmd, "/dev/null"])
        .env("GEARDYN_HISTORY", &history)
        .env("TERM", "xterm")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(repl_lines(200).as_bytes()).unwrap();
    stdin.flush().unwrap();
    // The history is appended after every input: it is complete while the REPL still runs.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let mut text = String::new();
    while std::time::Instant::now() < deadline {
        text = std::fs::read_to_string(&history).unwrap_or_default();
        if text.contains("print(\"total \"") {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let entries = text.lines().filter(|l| l.starts_with("let v")).count();
    assert_eq!(entries, 200, "history before exit:\n{text}");
    assert!(
        text.contains("let k = [\\n  1,\\n  2];"),
        "one multi-line entry"
    );
    stdin.write_all(b":quit\n").unwrap();
    drop(stdin);
    let o = child.wait_with_output().unwrap();
    let screen = String::from_utf8_lossy(&o.stdout);
    assert!(screen.contains("total 201"), "all 200 lines ran:\n{screen}");
    assert!(screen.contains("...>"), "continuation prompt:\n{screen}");
}
