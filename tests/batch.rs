//! Batch runs (issue 18): the example tolerance study through `geardyn batch` gives exactly
//! the in-process `doe` results; bad case tables and foreign run folders are refused; killed,
//! torn and failed cases are found and resumed without losing or duplicating a record; and,
//! when a SLURM controller answers, a real job array runs, reports its state and merges.
//!
//! The SLURM test is skipped (with a message) when `scontrol ping` finds no controller, and
//! fails instead when `GEARDYN_REQUIRE_SLURM=1` (CI starts one with `.ci/slurm.sh start`).

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const GEARDYN: &str = env!("CARGO_BIN_EXE_geardyn");

fn geardyn(args: &[&str]) -> Output {
    Command::new(GEARDYN)
        .args(args)
        .output()
        .expect("geardyn runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn ok(args: &[&str]) -> String {
    let o = geardyn(args);
    assert!(o.status.success(), "geardyn {args:?} failed:\n{}", text(&o));
    text(&o)
}

fn script() -> PathBuf {
    common::root().join("scripts/12_batch_tolerances.rhai")
}

fn cases() -> PathBuf {
    common::root().join("scripts/12_batch_cases.csv")
}

/// The example's results from the in-process `doe` (the script's final value), as JSON.
fn in_process() -> &'static Vec<Value> {
    static ROWS: OnceLock<Vec<Value>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let out = common::scratch("batch-doe");
        let file = script();
        let ctx = common::quiet_context(&out, file.parent().unwrap());
        let engine = geardyn::script::engine(&ctx);
        let name = file.display().to_string();
        let ast = geardyn::script::compile(
            &engine,
            &ctx,
            &name,
            &std::fs::read_to_string(&file).unwrap(),
        )
        .unwrap();
        let rows = geardyn::script::run_ast(&engine, &ctx, &mut rhai::Scope::new(), &ast)
            .unwrap_or_else(|e| panic!("{e}"));
        match geardyn::script::batch::to_json(&rows, "rows").unwrap() {
            Value::Array(a) => a,
            other => panic!("the script should end with its rows, got {other}"),
        }
    })
}

/// Every output of every merged case equals the in-process value exactly (same f64 bits).
fn assert_merged_equals_doe(dir: &Path) {
    let merged: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("merged.json")).unwrap()).unwrap();
    let rows = in_process();
    assert_eq!(merged.len(), rows.len(), "one merged row per case");
    for (i, (m, r)) in merged.iter().zip(rows).enumerate() {
        assert_eq!(m["case"], Value::from(i));
        let r = r.as_object().unwrap();
        assert!(r.len() >= 6);
        for (k, v) in r {
            assert_eq!(&m[k], v, "case {i}, `{k}`: batch {} vs doe {v}", m[k]);
        }
    }
}

fn read_record(dir: &Path, case: usize) -> Value {
    let t = std::fs::read_to_string(dir.join(format!("records/case-{case:04}.json"))).unwrap();
    assert_eq!(t.lines().count(), 1, "a record is one JSON line");
    serde_json::from_str(&t).unwrap()
}

#[test]
fn local_batch_equals_the_in_process_doe() {
    let dir = common::scratch("batch-local");
    let run = dir.join("run");
    let (s, c, r) = (script(), cases(), run.display().to_string());
    let planned = ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        c.to_str().unwrap(),
        "--dir",
        &r,
    ]);
    assert!(planned.contains("planned 32 case(s)"), "{planned}");
    let out = ok(&["batch", "run", "--local", "--dir", &r, "--jobs", "2"]);
    assert!(out.contains("32 done, 0 failed"), "{out}");
    ok(&[
        "batch",
        "merge",
        "--dir",
        &r,
        "--plot",
        "misalignment,dynamic_factor",
    ]);
    assert_merged_equals_doe(&run);
    assert!(std::fs::read_to_string(run.join("merged.svg"))
        .unwrap()
        .contains("<svg"));
    // `--out FILE` writes that one table (and the plot beside it).
    let table = dir.join("tolerances.json");
    ok(&[
        "batch",
        "merge",
        "--dir",
        &r,
        "--out",
        table.to_str().unwrap(),
        "--plot",
        "torque,ste_ptp",
    ]);
    assert_eq!(
        std::fs::read_to_string(&table).unwrap(),
        std::fs::read_to_string(run.join("merged.json")).unwrap()
    );
    assert!(dir.join("tolerances.svg").exists());
    // The record: inputs as text and SI value, outputs, status, timings, version, hash.
    let rec = read_record(&run, 5);
    assert_eq!(rec["status"], "done");
    assert_eq!(rec["inputs_text"]["misalignment"], "0*(um)");
    assert_eq!(rec["inputs_text"]["relief"], "10*um");
    // 10*um evaluates as 10 × 1e-6 in floating point, as in the script; the record keeps it.
    assert_eq!(rec["inputs"]["relief"].as_f64().unwrap(), 10.0 * 1e-6);
    assert_eq!(rec["geardyn"], env!("CARGO_PKG_VERSION"));
    assert!(rec["script_hash"].as_str().unwrap().starts_with("fnv1a64:"));
    assert!(rec["study_s"].as_f64().unwrap() > 0.0);
    assert!(rec["elapsed_s"].as_f64().unwrap() >= rec["study_s"].as_f64().unwrap());
    // Nothing left to do: resume runs nothing.
    assert!(ok(&["batch", "resume", "--dir", &r]).contains("nothing to resume"));
    // The single-case command on its own, with the record beside its output.
    let single = dir.join("single");
    let o = geardyn(&[
        "run",
        s.to_str().unwrap(),
        "--cases",
        c.to_str().unwrap(),
        "--case",
        "5",
        "--out",
        single.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let one: Value =
        serde_json::from_str(&std::fs::read_to_string(single.join("record-5.json")).unwrap())
            .unwrap();
    assert_eq!(one["outputs"], rec["outputs"]);
    let o = geardyn(&[
        "run",
        s.to_str().unwrap(),
        "--cases",
        c.to_str().unwrap(),
        "--case",
        "32",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("there is no case 32: the table has cases 0..=31"),
        "{}",
        text(&o)
    );
}

/// A cheap study: `torque` is required (a bare name), `relief` has a default, case `x = 3`
/// fails unless `fixed` is true.
const SMALL: &str = r#"
let relief = param("relief", 0.0);
let fixed = param("fixed", false);
if torque > 1000.0 && !fixed { throw "torque too high"; }
#{ doubled: 2.0 * torque + relief }
"#;

fn small_study(dir: &Path, table: &str) -> (PathBuf, PathBuf) {
    let s = dir.join("small.rhai");
    std::fs::write(&s, SMALL).unwrap();
    let t = dir.join("cases.csv");
    std::fs::write(&t, table).unwrap();
    (s, t)
}

fn plan_err(dir: &Path, table: &str) -> String {
    let (s, t) = small_study(dir, table);
    let run = dir.join("run-bad");
    let o = geardyn(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        run.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{table} should be refused:\n{}",
        text(&o)
    );
    text(&o)
}

#[test]
fn bad_case_tables_are_refused_with_the_reason() {
    let dir = common::scratch("batch-bad");
    let cases = [
        ("torqe [N*m]\n50\n", "column `torqe` is not read by"),
        ("torqe [N*m]\n50\n", "(did you mean `torque`?)"),
        (
            "relief\n1\n",
            "uses `torque` without defining or defaulting it",
        ),
        // `100 Nm` is now read as a torque (the printed form of a quantity, issue 15); units
        // side by side without `*` are not a number times units.
        ("torque\n100 N m\n", "`torque`: --set torque=100 N m"),
        (
            "torque\n100 N m\n",
            "write a number times units, e.g. `100*Nm`",
        ),
        (
            "torque\n50*nm\n",
            "`nm` in `50*nm` is not a unit (did you mean `Nm`?)",
        ),
        ("torque [N*m]\n50*Nm\n", "has a unit of its own"),
        (
            "torque\n50*Nm\n60*Nm\n50*Nm\n",
            "cases 0 and 2 (lines 2 and 4) are the same row",
        ),
        (
            "torque\n50*Nm\n0.05*1000*Nm\n",
            "cases 0 and 1 have the same values",
        ),
        (
            "torque\n50*Nm\nfifty\n",
            "case 0 is a torque (N·m) but case 1 (line 3) is text",
        ),
        (
            "torque\n50*Nm\n60\n",
            "case 0 is a torque (N·m) but case 1 (line 3) is a number",
        ),
        ("torque, relief\n50\n", "line 2: 1 values for 2 columns"),
    ];
    for (table, expected) in cases {
        let e = plan_err(&dir, table);
        assert!(
            e.contains(expected),
            "{table:?}: expected `{expected}` in\n{e}"
        );
    }
}

#[test]
fn a_run_folder_belongs_to_one_script_and_one_table() {
    let dir = common::scratch("batch-foreign");
    let (s, t) = small_study(&dir, "torque\n1\n2\n");
    let run = dir.join("run");
    let r = run.to_str().unwrap();
    ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    // Planning the same again is fine (idempotent).
    ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    let other = dir.join("other.rhai");
    std::fs::write(&other, SMALL).unwrap();
    let o = geardyn(&[
        "batch",
        "plan",
        other.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    assert!(
        text(&o).contains("was planned for the script"),
        "{}",
        text(&o)
    );
    std::fs::write(&t, "torque\n1\n3\n").unwrap();
    let o = geardyn(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    assert!(
        text(&o).contains("holds another case table"),
        "{}",
        text(&o)
    );
    let o = geardyn(&["batch", "status", "--dir", dir.to_str().unwrap()]);
    assert!(text(&o).contains("has no plan.json"), "{}", text(&o));
}

fn started(dir: &Path, case: usize) -> f64 {
    read_record(dir, case)["started"].as_f64().unwrap()
}

#[test]
fn killed_torn_and_failed_cases_are_resumed_and_nothing_else() {
    let dir = common::scratch("batch-resume");
    let (s, t) = small_study(
        &dir,
        "torque, relief\n1, 0\n2, 0\n3, 0.5\n2000, 0\n5, 0\n6, 0\n",
    );
    let run = dir.join("run");
    let r = run.to_str().unwrap();
    ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    let o = geardyn(&["batch", "run", "--local", "--dir", r, "--jobs", "2"]);
    assert_eq!(o.status.code(), Some(1), "case 3 fails:\n{}", text(&o));
    assert!(text(&o).contains("5 done, 1 failed (3)"), "{}", text(&o));
    assert_eq!(read_record(&run, 2)["outputs"]["doubled"], 6.5);
    let failed = read_record(&run, 3);
    assert_eq!(failed["status"], "failed");
    assert!(failed["error"]
        .as_str()
        .unwrap()
        .contains("torque too high"));
    // A task killed mid-write leaves its temporary file and no record (case 1); a record torn
    // by something else (case 4) is not trusted; case 5 was never run.
    let rec = |c: usize| run.join(format!("records/case-{c:04}.json"));
    std::fs::remove_file(rec(1)).unwrap();
    std::fs::write(
        run.join("records/.case-0001.json.tmp99999"),
        "{\"case\":1,\"sta",
    )
    .unwrap();
    let torn = std::fs::read_to_string(rec(4)).unwrap();
    std::fs::write(rec(4), &torn[..torn.len() / 2]).unwrap();
    std::fs::remove_file(rec(5)).unwrap();
    let status = ok(&["batch", "status", "--dir", r]);
    for expected in [
        "1 corrupt, 2 done, 1 failed, 2 missing",
        "case    3: failed: ",
        "case-0003.log",
        "case    4: corrupt record",
    ] {
        assert!(status.contains(expected), "`{expected}` in\n{status}");
    }
    let kept = [started(&run, 0), started(&run, 2)];
    let o = geardyn(&["batch", "resume", "--dir", r, "--jobs", "2"]);
    assert!(text(&o).contains("resuming 4 case(s)"), "{}", text(&o));
    assert!(text(&o).contains("3 done, 1 failed (3)"), "{}", text(&o));
    // Done cases were not run again; the torn temporary file is gone; one record per case.
    assert_eq!([started(&run, 0), started(&run, 2)], kept);
    let names: Vec<String> = std::fs::read_dir(run.join("records"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 6, "{names:?}");
    // Merging an incomplete run writes what is done and says what is not (exit 1).
    let o = geardyn(&["batch", "merge", "--dir", r]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("merged 5 of 6") && text(&o).contains("3 (failed)"),
        "{}",
        text(&o)
    );
    // A changed script makes every record stale: resume runs them all.
    std::fs::write(
        &s,
        SMALL.replace("throw \"torque too high\";", "throw \"still too high\";"),
    )
    .unwrap();
    let status = ok(&["batch", "status", "--dir", r]);
    assert!(status.contains("1 failed, 5 stale"), "{status}");
    assert!(ok(&["batch", "status", "--dir", r]).contains("another version of the script"));
}

// --- SLURM ------------------------------------------------------------------------------------

fn slurm_up() -> bool {
    let up = Command::new("scontrol")
        .arg("ping")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("is UP"))
        .unwrap_or(false);
    if !up {
        if std::env::var("GEARDYN_REQUIRE_SLURM").as_deref() == Ok("1") {
            panic!("GEARDYN_REQUIRE_SLURM=1 but no SLURM controller answers `scontrol ping` (start one with .ci/slurm.sh start)");
        }
        eprintln!("skipped: no SLURM controller answers `scontrol ping` (.ci/slurm.sh start runs one; GEARDYN_REQUIRE_SLURM=1 makes this a failure)");
    }
    up
}

fn job_state(id: &str) -> String {
    let o = Command::new("scontrol")
        .args(["-o", "show", "job", id])
        .output()
        .unwrap();
    let t = String::from_utf8_lossy(&o.stdout).into_owned();
    t.split_whitespace()
        .find_map(|w| w.strip_prefix("JobState="))
        .unwrap_or("")
        .to_string()
}

/// Wait until `done()` holds (polling every 0.5 s), at most `limit`.
fn wait_for(limit: Duration, what: &str, mut done: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !done() {
        assert!(
            t0.elapsed() < limit,
            "timed out after {limit:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn submitted_ids(out: &str) -> (String, String) {
    let word_after = |key: &str| {
        out.split(key)
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .to_string()
    };
    (word_after("job array "), word_after("merge job "))
}

#[test]
fn slurm_job_array_runs_reports_and_merges() {
    if !slurm_up() {
        return;
    }
    let dir = common::scratch("batch-slurm");
    let run = dir.join("run");
    let r = run.to_str().unwrap();
    let (s, c) = (script(), cases());
    ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        c.to_str().unwrap(),
        "--dir",
        r,
    ]);
    // 32 cases in 8 array tasks of 4; the merge job runs after all of them succeeded.
    let out = ok(&[
        "batch",
        "submit",
        "--slurm",
        "--dir",
        r,
        "--chunk",
        "4",
        "--time",
        "00:05:00",
        "--plot",
        "misalignment,dynamic_factor",
    ]);
    assert!(out.contains("(8 task(s))"), "{out}");
    let (array, merge) = submitted_ids(&out);
    // While its tasks wait or run, the folder is not submitted (or run here) a second time.
    // (8 tasks of 4 cases on a 2-CPU node take seconds; this check comes milliseconds after.)
    let again = geardyn(&["batch", "run", "--local", "--dir", r]);
    assert!(
        text(&again).contains("still running or pending"),
        "{}",
        text(&again)
    );
    let script_text = std::fs::read_to_string(run.join("slurm/array-1.sh")).unwrap();
    assert!(script_text.contains("#SBATCH --time=00:05:00"));
    wait_for(Duration::from_secs(120), "the merge job", || {
        job_state(&merge) == "COMPLETED"
    });
    assert_eq!(job_state(&array), "COMPLETED");
    let status = ok(&["batch", "status", "--dir", r]);
    assert!(
        status.contains("32 case(s)") && status.contains(": 32 done"),
        "{status}"
    );
    assert!(read_record(&run, 7)["runner"]
        .as_str()
        .unwrap()
        .starts_with(&format!("slurm job {array}_1")));
    assert_merged_equals_doe(&run);

    // A failing task: FAILED with its exit code in scontrol, the case failed with its log,
    // the merge job cancelled (not left pending), and resume --slurm submits that case only.
    // The failure is transient (an input file missing on the node): once the file is there, a
    // local resume of the same run folder completes it.
    let dir = common::scratch("batch-slurm-fail");
    let s = dir.join("transient.rhai");
    let study = "if torque > 1000.0 { let limits = read_cases(\"limits.csv\"); }\n#{ doubled: 2.0 * torque }\n";
    std::fs::write(&s, study).unwrap();
    let t = dir.join("cases.csv");
    std::fs::write(&t, "torque\n1\n2000\n3\n").unwrap();
    let run = dir.join("run");
    let r = run.to_str().unwrap();
    ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    let (array, merge) = submitted_ids(&ok(&["batch", "submit", "--slurm", "--dir", r]));
    wait_for(Duration::from_secs(60), "the failing array", || {
        job_state(&format!("{array}_0")) == "COMPLETED"
            && job_state(&format!("{array}_1")) == "FAILED"
            && job_state(&format!("{array}_2")) == "COMPLETED"
    });
    wait_for(
        Duration::from_secs(30),
        "the merge job to be cancelled",
        || job_state(&merge) == "CANCELLED",
    );
    let status = ok(&["batch", "status", "--dir", r]);
    assert!(
        status.contains("2 done, 1 failed") && status.contains("case-0001.log"),
        "{status}"
    );
    let out = ok(&["batch", "resume", "--slurm", "--dir", r]);
    assert!(
        out.contains("resuming 1 case(s)") && out.contains("(1 task(s))"),
        "{out}"
    );
    let (array2, _) = submitted_ids(&out);
    wait_for(Duration::from_secs(60), "the resumed task", || {
        job_state(&format!("{array2}_0")) == "FAILED"
    });
    let status = ok(&["batch", "status", "--dir", r]);
    assert!(
        status.contains("2 done, 1 failed") && status.contains("cannot read case table"),
        "{status}"
    );
    // The same run folder with the local back-end, once the input is there.
    std::fs::write(dir.join("limits.csv"), "limit\n5000\n").unwrap();
    let out = ok(&["batch", "resume", "--dir", r]);
    assert!(
        out.contains("resuming 1 case(s)") && out.contains("1 done, 0 failed"),
        "{out}"
    );
    assert!(ok(&["batch", "status", "--dir", r]).contains(": 3 done"));
    assert!(ok(&["batch", "merge", "--dir", r]).contains("merged 3 of 3"));
}

#[test]
fn record_calls_merge_with_the_returned_map_and_refuse_what_json_cannot_hold() {
    let dir = common::scratch("batch-record");
    let t = dir.join("cases.csv");
    std::fs::write(&t, "speed [rpm]\n1000\n3000\n").unwrap();
    let run_case = |body: &str, case: &str| {
        let s = dir.join("study.rhai");
        std::fs::write(&s, body).unwrap();
        let rec = dir.join(format!("rec-{case}.json"));
        let o = geardyn(&[
            "run",
            s.to_str().unwrap(),
            "--cases",
            t.to_str().unwrap(),
            "--case",
            case,
            "--record",
            rec.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        let record: Value = serde_json::from_str(&std::fs::read_to_string(&rec).unwrap()).unwrap();
        (o, record)
    };
    let (o, r) = run_case(
        "record(#{ a: 1.5, n: batch_case() }); record(#{ a: speed / rpm, b: \"x\" }); #{ c: true }",
        "1",
    );
    assert!(o.status.success(), "{}", text(&o));
    // 3000 rpm in rad/s and back: (3000·2π/60)/(2π/60) is 3000 up to one rounding each way.
    assert!((r["outputs"]["a"].as_f64().unwrap() - 3000.0).abs() < 1e-9);
    assert_eq!(r["outputs"]["b"], "x");
    assert_eq!(r["outputs"]["c"], true);
    assert_eq!(r["outputs"]["n"], 1);
    assert_eq!(r["inputs_text"]["speed"], "3000*(rpm)");
    let (o, r) = run_case(
        "record(#{ s: series([0.0, 1.0], [speed, speed]) }); #{}",
        "0",
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(r["status"], "failed");
    assert!(
        r["error"]
            .as_str()
            .unwrap()
            .contains("record: `s` is a series"),
        "{r}"
    );
    let (o, r) = run_case("speed * 2.0", "0");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        r["error"]
            .as_str()
            .unwrap()
            .contains("returned a quantity, not a map of results"),
        "{r}"
    );
}

#[test]
fn a_local_case_in_progress_shows_as_running() {
    let dir = common::scratch("batch-running");
    let s = dir.join("slow.rhai");
    // Case 0 waits (the language has no sleep: it polls) until the test has seen it running and
    // writes `go.json`; a bound on the polls keeps a failing test from hanging.
    std::fs::write(
        &s,
        "let waited = 0;\n\
         if n > 100 { loop { let found = true; try { read_json(\"go.json\"); } catch { found = false; }\n\
         if found || waited > 2000000 { break; } waited += 1; } }\n\
         #{ x: n, waited: waited }",
    )
    .unwrap();
    let t = dir.join("cases.csv");
    std::fs::write(&t, "n\n2000000\n10\n").unwrap();
    let run = dir.join("run");
    let r = run.to_str().unwrap();
    ok(&[
        "batch",
        "plan",
        s.to_str().unwrap(),
        "--cases",
        t.to_str().unwrap(),
        "--dir",
        r,
    ]);
    let mut pool = Command::new(GEARDYN)
        .args(["batch", "run", "--local", "--dir", r, "--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut seen = false;
    let go = dir.join("go.json");
    wait_for(Duration::from_secs(60), "case 0 to finish", || {
        let st = ok(&["batch", "status", "--dir", r]);
        seen |= st.contains("case    0: running (pid ");
        if seen && !go.exists() {
            std::fs::write(&go, "{}").unwrap();
        }
        st.contains("case    0: done") || !st.contains("case    0")
    });
    assert!(pool.wait().unwrap().success());
    assert!(seen, "the running case showed in the status");
    assert!(ok(&["batch", "status", "--dir", r]).contains(": 2 done"));
}
