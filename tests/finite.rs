//! Issue 13, "numbers you can trust": non-finite values never pass silently. Every reader
//! refuses NaN, ±inf and out-of-range numbers with file, line and column unless `non_finite`
//! says otherwise; series statistics agree with each other; plots break at non-finite points
//! and say how many; JSON round-trips NaN and ±inf through its documented string encoding.
//! Aliasing: spectrogram and spectrum warn exactly when an order's frequency z·n/60 passes the
//! Nyquist frequency fs/2, and not below.

mod common;

use std::path::PathBuf;

/// Run `script` as `t.rhai` beside the input `files`; returns the folder, the result and the warnings.
fn run(
    name: &str,
    files: &[(&str, &str)],
    script: &str,
) -> (PathBuf, Result<(), String>, Vec<String>) {
    let dir = common::scratch(&format!("finite-{name}"));
    for (f, text) in files {
        std::fs::write(dir.join(f), text).unwrap();
    }
    let file = dir.join("t.rhai");
    std::fs::write(&file, script).unwrap();
    let ctx = common::quiet_context(&dir, &dir);
    let r = geardyn::script::run_file(&ctx, &file);
    let w = ctx.warnings.lock().unwrap().clone();
    (dir, r, w)
}

fn ok(name: &str, files: &[(&str, &str)], script: &str) -> (PathBuf, Vec<String>) {
    let (dir, r, w) = run(name, files, script);
    if let Err(e) = r {
        panic!("script failed:\n{e}");
    }
    (dir, w)
}

fn err(name: &str, files: &[(&str, &str)], script: &str) -> String {
    let (dir, r, _) = run(name, files, script);
    let _ = std::fs::remove_dir_all(dir);
    r.expect_err("the script should fail")
}

#[test]
fn read_csv_refuses_non_finite_values_and_times_with_line_and_column() {
    // Each field spelling that parses to a non-finite double: NaN, inf, and 1e400 (a decimal
    // beyond f64::MAX that the parser rounds to +inf) — in the value column and in the time
    // column. The message names file, line, column number and column name, and the way out.
    let cases = [
        (
            "time (s),force (N)\n0,1\n0.1,NaN\n",
            "line 3, column 2 (`force`): `NaN` is NaN",
        ),
        (
            "time (s),force (N)\n0,1\n0.1,-inf\n",
            "line 3, column 2 (`force`): `-inf` is infinite",
        ),
        (
            "time (s),force (N)\n0,1\n0.1,2\n0.2,1e400\n",
            "line 4, column 2 (`force`): `1e400` is outside the range of a double",
        ),
        (
            "time (s),force (N)\n0,1\ninf,2\n",
            "line 3, column 1 (`time`): `inf` is infinite",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let e = err(
            &format!("csv-{i}"),
            &[("f.csv", text)],
            "let s = read_csv(\"f.csv\");\n",
        );
        assert!(
            e.contains(&format!("read_csv: `f.csv` {expected}")),
            "case {i}: {e}"
        );
        assert!(
            e.contains("non_finite: \"skip\""),
            "case {i} names the option: {e}"
        );
        assert!(
            e.contains("t.rhai:1:9"),
            "case {i} names the script line: {e}"
        );
    }
    // `keep` keeps a value but never a time: a non-finite time has no place on the axis.
    let e = err(
        "csv-keep-time",
        &[("f.csv", cases[3].0)],
        "let s = read_csv(\"f.csv\", #{ non_finite: \"keep\" });\n",
    );
    assert!(e.contains("times must be finite"), "{e}");
    let e = err(
        "csv-bad-policy",
        &[("f.csv", cases[0].0)],
        "let s = read_csv(\"f.csv\", #{ non_finite: \"zero\" });\n",
    );
    assert!(
        e.contains("non_finite \"zero\" is unknown; use \"refuse\" or \"skip\" or \"keep\""),
        "{e}"
    );
}

#[test]
fn read_csv_skip_and_keep_say_what_they_did() {
    // Rows: 0→1, 0.1→NaN, 0.2→4, 0.3→1e400, 0.4→-2. Skip drops lines 3 and 5 (3 rows left,
    // finite mean (1+4−2)/3 = 1); keep holds all 5, and the statistics over the 3 finite
    // samples are the same numbers, with the count stated.
    let csv = "time (s),force (N)\n0,1\n0.1,NaN\n0.2,4\n0.3,1e400\n0.4,-2\n";
    let (dir, w) = ok(
        "csv-policies",
        &[("f.csv", csv)],
        r#"
let sk = read_csv("f.csv", #{ non_finite: "skip" });
assert(sk.len == 3 && sk.x[1] == 0.2*s && sk.mean() == 1*N, "skip drops the rows");
let k = read_csv("f.csv", #{ non_finite: "keep" });
assert(k.len == 5 && k.non_finite() == 2, "keep holds the values");
assert(k.max() == 4*N && k.min() == -2*N && k.mean() == 1*N && k.ptp() == 6*N, "finite statistics");
assert(k.x_at_max() == 0.2*s, "x_at_max over finite samples");
"#,
    );
    let joined = w.join("\n");
    assert!(
        joined.contains("read_csv: dropped 2 of 5 rows of `f.csv` holding non-finite values (the first at line 3, column 2 (`force`): `NaN` is NaN"),
        "{joined}"
    );
    assert!(
        joined.contains("read_csv: kept 2 non-finite values of `f.csv`"),
        "{joined}"
    );
    assert!(
        joined.contains("series `force` has 2 non-finite samples of 5 (the first, NaN, at time = 0.1 s); its statistics are over the 3 finite ones"),
        "{joined}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn statistics_of_a_series_with_nan_agree_and_print_the_count() {
    // Issue 13: `mean NaN` but `max 4`. Over the finite samples [1, 4, 2]: min 1, max 4,
    // mean 7/3, rms √7 — consistent, and the summary says 2 samples were skipped.
    let (dir, w) = ok(
        "stats",
        &[],
        r#"
let f = series([0.0, 1.0, 2.0, 3.0, 4.0], [1.0, 0.0 / 0.0, 4.0, 1.0 / 0.0, 2.0], #{ name: "f", unit: "N" });
assert(f.non_finite() == 2, "count");
assert_close(f.mean(), 7.0 / 3.0 * N, 1e-15, "mean of the finite samples");
assert_close(f.rms(), sqrt(7.0) * N, 1e-15, "rms of the finite samples");
assert(f.min() <= f.mean() && f.mean() <= f.max() && f.max() == 4*N, "consistent");
let p = peak(f);
assert(p.y == 4*N && p.x == 2*s && p.index == 2, "peak agrees with max and x_at_max");
let text = `${f}`;
assert(text.contains("2 non-finite samples skipped, statistics over the 3 finite ones"), text);
"#,
    );
    // One warning per series, not one per statistic (peak included).
    let n = w
        .iter()
        .filter(|m| m.contains("series `f` has 2 non-finite samples"))
        .count();
    assert_eq!(n, 1, "{w:?}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_plot_with_non_finite_points_draws_gaps_and_warns_with_the_count() {
    // plot([1, inf, NaN, 2, 3]): the curve's polylines (colour #1F77B4) are [1] and [2, 3];
    // the SVG note and the warning both count 2 of 5 points.
    let (dir, w) = ok(
        "plot",
        &[],
        r#"
plot([1.0, 1.0 / 0.0, 0.0 / 0.0, 2.0, 3.0], #{ title: "holed" }).save("p.svg");
"#,
    );
    let svg = std::fs::read_to_string(dir.join("p.svg")).unwrap();
    let strokes: Vec<usize> = svg
        .lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke=\"#1F77B4\""))
        .map(|l| {
            let pts = l.split("points=\"").nth(1).unwrap();
            pts.split('"').next().unwrap().split_whitespace().count()
        })
        .collect();
    assert_eq!(
        strokes,
        vec![1, 2],
        "the path is broken at the non-finite points"
    );
    assert!(svg.contains("gaps: 2 of 5 points"), "note in the picture");
    let joined = w.join("\n");
    assert!(
        joined.contains("plot `holed`: gaps: 2 of 5 points of `plot: data` are not finite (NaN or ±inf); they are drawn as gaps in the line"),
        "{joined}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn json_round_trips_nan_and_infinities_through_the_string_encoding() {
    // to_json writes NaN, +inf, −inf as "NaN", "Infinity", "-Infinity" (previously all null);
    // read_json refuses them by default with line and column, and `keep` restores the same
    // values (NaN is NaN, each infinity with its sign) next to exact finite ones; the file
    // itself holds the strings, checked with serde_json below.
    let (dir, w) = ok(
        "json",
        &[],
        r#"
let s = series([0.0, 1.0, 2.0, 3.0], [1.0 / 3.0, 0.0 / 0.0, 1.0 / 0.0, -1.0 / 0.0], #{ name: "f", unit: "N" });
to_json(#{ f: s, x: -1.0 / 0.0 }, "a.json");
let back = read_json("a.json", #{ non_finite: "keep" });
let y = back.f.y;
assert(y[0] == 1.0 / 3.0, "finite value exact");
assert(type_of(y[1]) == "f64" && y[1].is_nan(), `NaN back as NaN, got ${type_of(y[1])}`);
// (Rhai's float comparisons are false for infinities, so compare their printed form.)
assert(`${y[2]}` == "inf" && `${y[3]}` == "-inf", "infinities back with their signs");
assert(`${back.x}` == "-inf", "a bare number too");
"#,
    );
    let text = std::fs::read_to_string(dir.join("a.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["f"]["y"][1], "NaN");
    assert_eq!(v["f"]["y"][2], "Infinity");
    assert_eq!(v["f"]["y"][3], "-Infinity");
    let joined = w.join("\n");
    assert!(
        joined.contains("to_json: wrote 4 non-finite numbers as the strings"),
        "{joined}"
    );
    assert!(joined.contains("(the first at `f.y[1]`)"), "{joined}");
    assert!(
        joined.contains("read_json: kept 4 non-finite values"),
        "{joined}"
    );
    // By default the reader refuses, naming line, column and the member.
    let e = err(
        "json-b",
        &[("b.json", "{\n  \"y\": [1, \"NaN\"]\n}\n")],
        "let v = read_json(\"b.json\");\n",
    );
    assert!(
        e.contains("read_json: `b.json` line 2, column 12 (in `y`): `\"NaN\"` encodes a non-finite number (NaN) as `to_json` writes it; give `non_finite: \"keep\"`"),
        "{e}"
    );
    let e = err(
        "json-c",
        &[("c.json", "{\"y\": [1e400]}")],
        "let v = read_json(\"c.json\");\n",
    );
    assert!(
        e.contains("line 1, column 8 (in `y`): `1e400` is outside the range of a double"),
        "{e}"
    );
    // The writer refuses instead when asked, naming the value's path.
    let e = err(
        "json-refuse",
        &[],
        "to_json(#{ a: [1.0, 0.0 / 0.0] }, \"r.json\", #{ non_finite: \"refuse\" });\n",
    );
    assert!(
        e.contains("to_json: `a[1]` is NaN, and JSON has no non-finite numbers"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn ste_tables_and_gearbox_json_refuse_non_finite_numbers_with_line_and_column() {
    let ste = "phase,ste_um\n0,1\n0.25,2\n0.5,NaN\n0.75,2\n";
    let script = r#"
import "std/paper" as paper;
let pair = paper::pair(50*um);
let t = ste_table("s.csv", #{ pinion: pair.pinion, torque: 100*Nm });
"#;
    let e = err("ste", &[("s.csv", ste)], script);
    assert!(
        e.contains("ste_table: `s.csv`: ste csv line 4, column 2 (`ste_um`): `NaN` is NaN, not a finite number"),
        "{e}"
    );
    let (dir, w) = ok(
        "ste-skip",
        &[("s.csv", ste)],
        &script.replace("torque: 100*Nm }", "torque: 100*Nm, non_finite: \"skip\" }"),
    );
    assert!(
        w.join("\n").contains(
            "ste_table: skipped 1 rows of `s.csv` holding non-finite values (the first on line 4)"
        ),
        "{w:?}"
    );
    let _ = std::fs::remove_dir_all(dir);
    // A gearbox description with an overflowing number: refused before it reaches the model.
    let (dir, _) = ok(
        "box-write",
        &[],
        r#"
import "std/paper" as paper;
let b = paper::gearbox(paper::pair(50*um), 100*Nm, #{});
b.to_json("box.json");
"#,
    );
    let text = std::fs::read_to_string(dir.join("box.json")).unwrap();
    // Replace the first number after a `"length"` key by 1e400 and find its line and column.
    let k = text
        .find("\"length\"")
        .expect("a length member in the gearbox JSON");
    let start = k + text[k..].find(|c: char| c.is_ascii_digit()).unwrap();
    let end = start
        + text[start..]
            .find(|c: char| !(c.is_ascii_digit() || ".eE-+".contains(c)))
            .unwrap();
    let bad = format!("{}1e400{}", &text[..start], &text[end..]);
    let line = bad[..start].matches('\n').count() + 1;
    let col = start - bad[..start].rfind('\n').map_or(0, |i| i + 1) + 1;
    std::fs::write(dir.join("bad.json"), bad).unwrap();
    std::fs::write(
        dir.join("t.rhai"),
        "let b = gearbox_from_json(\"bad.json\");\n",
    )
    .unwrap();
    let ctx = common::quiet_context(&dir, &dir);
    let e = geardyn::script::run_file(&ctx, &dir.join("t.rhai")).expect_err("refused");
    assert!(
        e.contains(&format!("gearbox_from_json: `bad.json` line {line}, column {col} (in `length`): `1e400` is outside the range of a double")),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn aliasing_warns_exactly_when_an_order_passes_nyquist_and_not_below() {
    // 2048 samples at fs = 1000 Hz; order 28 reaches fs/2 = 500 Hz at n = 30·fs/28 = 1071.4 rpm
    // (f = z·n/60). At (1 − 1e-6)·n no warning, at (1 + 1e-6)·n one, from spectrogram and from
    // spectrum alike; order 14 stays below Nyquist at both speeds. 1e-6 is far above the
    // roundoff of o·ω/2π (1e-16 relative) and far below any real margin.
    let script = |factor: f64| {
        format!(
            r#"
let t = linspace(0.0, 2047.0 / 1000.0, 2048);
let y = [];
for ti in t {{ y.push(sin(2.0 * PI() * 50.0 * ti)); }}
let x = series(t, y, #{{ name: "torsion", unit: "N*m" }});
let w = (30.0 * 1000.0 / 28.0) * {factor} * rpm;
let sg = spectrogram(x, #{{ speed: w, orders: [14, 28], length: 256 }});
let sp = spectrum(x, #{{ speed: w, orders: [14, 28] }});
"#
        )
    };
    let (dir, below) = ok("alias-below", &[], &script(1.0 - 1e-6));
    let _ = std::fs::remove_dir_all(dir);
    assert!(below.is_empty(), "no warning below Nyquist: {below:?}");
    let (dir, above) = ok("alias-above", &[], &script(1.0 + 1e-6));
    let _ = std::fs::remove_dir_all(dir);
    assert_eq!(
        above.len(),
        2,
        "one warning each from spectrogram and spectrum: {above:?}"
    );
    for (w, func) in above.iter().zip(["spectrogram", "spectrum"]) {
        assert!(
            w.contains(&format!("{func}: order 28× of `torsion` passes the Nyquist frequency 500 Hz (sampled at 1000 Hz) from 1071 rpm on")),
            "{w}"
        );
        // Needed rate: 2 × 28 × n/60 = 1000 Hz × (1 + 1e-6), printed with 4 digits.
        assert!(
            w.contains("sample above 1000 Hz (time step below 1.000e-3 s)"),
            "{w}"
        );
        assert!(!w.contains("order 14×"), "{w}");
    }
}

#[test]
fn a_spectrogram_without_speed_works_on_a_time_axis() {
    // Issue 13: `spectrogram(series)` of a series without speed failed with "has no speed
    // attached". A 100 Hz sine at 1 kHz, 256-sample frames: the ridge sits within one bin
    // (1000/256 = 3.9 Hz) of 100 Hz, and the picture renders.
    let (dir, w) = ok(
        "sg-nospeed",
        &[],
        r#"
let t = linspace(0.0, 2047.0 / 1000.0, 2048);
let y = [];
for ti in t { y.push(sin(2.0 * PI() * 100.0 * ti)); }
let sg = spectrogram(series(t, y, #{ name: "x" }), #{ length: 256 });
let r = sg.ridge();
assert(abs(r[3] - 100*Hz) < 1000*Hz / 256.0, `ridge ${r[3]}`);
sg.save("sg.svg");
let sg2 = spectrogram(series(t, y, #{ name: "x" }));
assert(sg2.frames >= 1, "default options");
"#,
    );
    assert!(w.is_empty(), "{w:?}");
    assert!(std::fs::read_to_string(dir.join("sg.svg"))
        .unwrap()
        .starts_with("<svg"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn order_tracking_above_nyquist_is_refused_with_the_crossing_speed_and_the_rate_needed() {
    let e = err(
        "track-alias",
        &[],
        r#"
let t = linspace(0.0, 2047.0 / 1000.0, 2048);
let y = [];
for ti in t { y.push(sin(2.0 * PI() * 50.0 * ti)); }
let x = series(t, y, #{ name: "torsion" });
let tr = order_track(x, #{ speed: 1200*rpm, orders: [28], revolutions: 4 });
"#,
    );
    // 28 × 1200 rpm / 60 = 560 Hz > 500 Hz; crossing at 1071 rpm; needed 2 × 560 = 1120 Hz.
    assert!(e.contains("from 1071 rpm on"), "{e}");
    assert!(e.contains("sample above 1120 Hz"), "{e}");
}

#[test]
fn oned_results_json_goes_through_the_checked_writer_and_reads_back() {
    // The 1D run's own to_json uses the same writer as to_json(value, path): read back, the
    // dynamic factor and the recorded force agree exactly with the run's (serde_json's
    // float_roundtrip keeps every f64).
    let (dir, w) = ok(
        "oned-json",
        &[],
        r#"
        let data = #{ module: 3.175*mm, face_width: 26*mm, rack: "A", bore: 20*mm };
        let pair = mesh(gear(data + #{ name: "p", teeth: 28, helix_angle: 20*deg }),
                        gear(data + #{ name: "w", teeth: 53, helix_angle: -20*deg }));
        let model = oned(pair, #{ stiffness: pair.ste(#{ torque: 100*Nm }), inertia1: 0.0115*kg*m**2,
                                  inertia2: 0.0115*kg*m**2, damping_ratio: 0.05 });
        let r = model.simulate(runup(1000*rpm, 2000*rpm, 0.05*s));
        r.to_json("run.json");
        let back = read_json("run.json");
        if back.dynamic_factor != r.dynamic_factor { throw `dynamic factor ${back.dynamic_factor} vs ${r.dynamic_factor}`; }
        "#,
    );
    assert!(dir.join("run.json").exists());
    assert!(w.iter().all(|m| !m.contains("non-finite")), "{w:?}");
}
