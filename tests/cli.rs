//! The command line: exit codes (0 ok, 1 script error, 2 bad arguments), `--out`, `--set`,
//! `check`, `doc`.

mod common;

use std::process::{Command, Output};

fn geardyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .current_dir(common::root())
        .args(args)
        .env("CI", "1")
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn run_writes_relative_outputs_into_the_out_folder() {
    let out = common::scratch("cli-out");
    let o = geardyn(&[
        "run",
        "scripts/00_quickstart.rhai",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let svg = std::fs::read_to_string(out.join("quickstart_mesh_orders.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
}

#[test]
fn set_overrides_a_parameter_and_unused_ones_are_reported() {
    let dir = common::scratch("cli-set");
    let script = dir.join("p.rhai");
    std::fs::write(
        &script,
        "let z = param(\"teeth\", 28);\nlet n = param(\"speed\", 1000*rpm);\nprint(`${z} ${n / rpm} ${label}`);\n",
    )
    .unwrap();
    let o = geardyn(&[
        "run",
        script.to_str().unwrap(),
        "--set",
        "teeth=30",
        "--set",
        "speed=3000*rpm",
        "--set",
        "label=run7",
        "--set",
        "unused=1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    // 3000 rpm converts to rad/s and back exactly enough to print as 3000 (or 2999.99…).
    let stdout = text(&o.stdout);
    assert!(
        stdout.starts_with("30 ") && stdout.contains(" run7"),
        "{stdout}"
    );
    let speed: f64 = stdout.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!((speed - 3000.0).abs() < 1e-9, "{speed}");
    assert!(
        text(&o.stderr).contains("--set `unused` was never read"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn bad_arguments_exit_with_2() {
    assert_eq!(geardyn(&["run"]).status.code(), Some(2));
    assert_eq!(
        geardyn(&["run", "x.rhai", "--set", "novalue"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(geardyn(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn a_missing_script_is_an_error_not_a_panic() {
    let o = geardyn(&["run", "does/not/exist.rhai"]);
    assert_eq!(o.status.code(), Some(1));
    let e = text(&o.stderr);
    assert!(
        e.starts_with("error: cannot read script `does/not/exist.rhai`"),
        "{e}"
    );
}

#[test]
fn check_compiles_without_running() {
    let o = geardyn(&["check", "scripts/00_quickstart.rhai"]);
    assert_eq!(o.status.code(), Some(0));
    // A script that would fail at run time still passes the check…
    assert_eq!(
        geardyn(&["check", "tests/fixtures/errors/native.rhai"])
            .status
            .code(),
        Some(0)
    );
    // …but a syntax error does not.
    let o = geardyn(&["check", "tests/fixtures/errors/parse.rhai"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("parse.rhai:2:15"));
}

#[test]
fn doc_lists_every_function_with_a_doc_line() {
    let o = geardyn(&["doc"]);
    assert_eq!(o.status.code(), Some(0));
    let all = text(&o.stdout);
    for needle in [
        "linspace(a: number, b: number, n: int) -> array",
        "assert_close",
        "plot(",
        "series.len -> int",
        "rpm",
    ] {
        assert!(all.contains(needle), "doc lacks {needle}:\n{all}");
    }
    let one = text(&geardyn(&["doc", "linspace"]).stdout);
    assert!(one.contains("equally spaced"), "{one}");
    let o = geardyn(&["doc", "linspce"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("did you mean `linspace`"));
}

#[test]
fn every_registered_function_has_a_doc_line() {
    // The reference is generated from the registration metadata; a function registered
    // without a doc line would be missing from `geardyn doc`. Operators and to_string/to_debug
    // are the only undocumented registrations.
    let ctx = std::sync::Arc::new(geardyn::script::Context::default());
    let engine = geardyn::script::engine(&ctx);
    let json: serde_json::Value =
        serde_json::from_str(&engine.gen_fn_metadata_to_json(false).unwrap()).unwrap();
    // All offenders are listed at once, so one run shows every missing doc line.
    let mut bare = Vec::new();
    for f in json["functions"].as_array().unwrap() {
        let name = f["name"].as_str().unwrap();
        let exempt = !name.chars().next().unwrap().is_alphabetic()
            || ["to_string", "to_debug", "index$get$"].contains(&name);
        let has_doc = f["docComments"].as_array().is_some_and(|d| !d.is_empty());
        if !exempt && !has_doc {
            bare.push(f["signature"].as_str().unwrap_or("?").to_string());
        }
    }
    assert!(
        bare.is_empty(),
        "registered without a doc line: {}",
        bare.join("; ")
    );
}

#[test]
fn bench_lists_each_case_with_its_same_run_reference() {
    let o = geardyn(&["bench", "--list"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    // The issue-19 claims: the engine's 1D loop against the hand-written floor loop.
    let line = |case: &str, reference: &str| {
        out.lines()
            .find(|l| l.starts_with(case) && l.contains(reference))
            .unwrap_or_else(|| panic!("no `{case}` against `{reference}`:\n{out}"))
            .to_string()
    };
    assert!(line("oned-runup-paper-summaries ", "oned-floor-summaries").contains("speed ≥ 85 %"));
    assert!(line("oned-runup-paper ", "oned-floor-recording").contains("speed ≥ 75 %"));
    assert!(line(
        "oned-runup-paper-misaligned-fdf ",
        "oned-runup-paper-misaligned-secant"
    )
    .contains("time ≤ 1.50×"));
}

#[test]
fn a_bench_case_prints_its_ratio_the_machine_and_the_load() {
    // One repeat of the 1D run-up without recording against the floor loop (well under a
    // second of work); what it prints, not how fast it is.
    let json = common::scratch("cli-bench").join("bench.json");
    let o = geardyn(&[
        "bench",
        "oned-runup-paper-summaries",
        "--repeats",
        "1",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.starts_with("machine: "), "{out}");
    assert!(out.contains("cores; load average "), "{out}");
    assert!(out.contains(" after"), "{out}");
    let row = out
        .lines()
        .find(|l| l.starts_with("oned-runup-paper-summaries"))
        .unwrap_or_else(|| panic!("no row:\n{out}"));
    let ratio: f64 = row.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!(ratio.is_finite() && ratio > 0.0, "{row}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let r = &v[0]["ratio"];
    assert_eq!(r["reference"], "oned-floor-summaries");
    // The table prints the ratio with 3 decimals: it is the JSON median rounded to 5e-4.
    assert!((r["ratio"]["median"].as_f64().unwrap() - ratio).abs() <= 5.0001e-4);
    // Without a comparison a case is timed alone, and a missing baseline binary is refused.
    let o = geardyn(&["bench", "nothing-is-called-this"]);
    assert_eq!(o.status.code(), Some(1));
    let o = geardyn(&[
        "bench",
        "oned-floor-summaries",
        "--baseline",
        "/nonexistent/geardyn",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
}
