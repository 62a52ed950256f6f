//! Signal-analysis bindings through the script engine: the pictures parse as XML and hold their
//! axes, labels, colour bar and order lines; the report inlines every kind of plot and is
//! reproducible; CSV and JSON round trips are exact; `read_csv` errors name the line and column;
//! amplitudes come back against their synthesis.

mod common;

use std::path::{Path, PathBuf};

/// Run `script` as `t.rhai` in a fresh folder that is both the output and the input folder.
fn run_in(name: &str, script: &str) -> (PathBuf, Result<(), String>) {
    run_with(name, &[], script)
}

/// Run `script` after writing the input `files` (name, text) beside it.
fn run_with(name: &str, files: &[(&str, &str)], script: &str) -> (PathBuf, Result<(), String>) {
    let dir = common::scratch(&format!("signals-{name}"));
    for (f, text) in files {
        std::fs::write(dir.join(f), text).unwrap();
    }
    let file = dir.join("t.rhai");
    std::fs::write(&file, script).unwrap();
    let ctx = common::quiet_context(&dir, &dir);
    let r = geardyn::script::run_file(&ctx, &file);
    (dir, r)
}

fn run_ok(name: &str, script: &str) -> PathBuf {
    let (dir, r) = run_in(name, script);
    if let Err(e) = r {
        panic!("script failed:\n{e}");
    }
    dir
}

fn run_err(name: &str, script: &str) -> String {
    let (dir, r) = run_in(name, script);
    let _ = std::fs::remove_dir_all(dir);
    r.expect_err("the script should fail")
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// Minimal XML well-formedness check (no XML dependency): tags balanced and nested, attribute
/// values quoted and unique per element, entity references valid, one root. Returns the names
/// of the elements in document order.
fn check_xml(s: &str) -> Result<Vec<String>, String> {
    let entities_ok = |text: &str| {
        text.split('&').skip(1).all(|rest| {
            let name = rest.split(';').next().unwrap_or("");
            rest.contains(';')
                && (matches!(name, "amp" | "lt" | "gt" | "quot" | "apos")
                    || name
                        .strip_prefix("#x")
                        .is_some_and(|h| !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()))
                    || name
                        .strip_prefix('#')
                        .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit())))
        })
    };
    let (mut stack, mut names, mut roots) = (Vec::<String>::new(), Vec::new(), 0);
    let mut rest = s;
    while let Some(i) = rest.find('<') {
        if !entities_ok(&rest[..i]) || (stack.is_empty() && !rest[..i].trim().is_empty()) {
            return Err(format!(
                "bad text before `{}`",
                &rest[i..(i + 30).min(rest.len())]
            ));
        }
        rest = &rest[i..];
        let close = |pat: &str| {
            rest.find(pat)
                .ok_or_else(|| format!("unterminated `{}`", &rest[..20.min(rest.len())]))
        };
        if rest.starts_with("<!--") {
            rest = &rest[close("-->")? + 3..];
            continue;
        }
        if rest.starts_with("<?") {
            rest = &rest[close("?>")? + 2..];
            continue;
        }
        let end = close(">")?;
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            if stack.pop().as_deref() != Some(name.trim()) {
                return Err(format!("closing `{name}` does not match"));
            }
            continue;
        }
        let empty = tag.ends_with('/');
        let body = tag.trim_end_matches('/');
        let name: String = body.chars().take_while(|c| !c.is_whitespace()).collect();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_alphanumeric() || "-_:.".contains(c))
        {
            return Err(format!("bad element name in `<{tag}>`"));
        }
        let mut attrs = body[name.len()..].trim();
        let mut seen = std::collections::HashSet::new();
        while !attrs.is_empty() {
            let eq = attrs
                .find('=')
                .ok_or(format!("attribute without value in `<{tag}>`"))?;
            let key = attrs[..eq].trim();
            let q = attrs[eq + 1..]
                .chars()
                .next()
                .filter(|c| *c == '"' || *c == '\'')
                .ok_or(format!("unquoted attribute in `<{tag}>`"))?;
            let val_end = attrs[eq + 2..]
                .find(q)
                .ok_or(format!("unterminated attribute in `<{tag}>`"))?;
            if !seen.insert(key.to_string()) || !entities_ok(&attrs[eq + 2..eq + 2 + val_end]) {
                return Err(format!("duplicate attribute or bad entity in `<{tag}>`"));
            }
            attrs = attrs[eq + 2 + val_end + 1..].trim_start();
        }
        if stack.is_empty() {
            roots += 1;
        }
        names.push(name.clone());
        if !empty {
            stack.push(name);
        }
    }
    if !stack.is_empty() || roots != 1 || !rest.trim().is_empty() {
        return Err(format!("unclosed elements {stack:?} or {roots} roots"));
    }
    Ok(names)
}

#[test]
fn the_xml_checker_rejects_broken_svg() {
    // The checker must be able to fail, or the SVG tests below prove nothing.
    assert!(check_xml("<svg><g></g></svg>").is_ok());
    assert!(check_xml("<svg><g></svg>").is_err());
    assert!(check_xml("<svg a=\"1\" a=\"2\"/>").is_err());
    assert!(check_xml("<svg>&nbsp;</svg>").is_err());
    assert!(check_xml("<svg/><svg/>").is_err());
}

/// A 600 → 1800 rpm run-up in 3 s of a 28-tooth pinion; orders 28× (1 N) and 56× (0.3 N).
const RUNUP: &str = r#"
let speed = series([0.0, 3.0], [600 * rpm, 1800 * rpm], #{ name: "speed", unit: "rad/s" });
let probe = order_signal(speed, #{ sample_rate: 16384*Hz, orders: [28, 56], amplitudes: [1.0, 0.3], name: "probe", unit: "N" });
"#;

#[test]
fn spectrogram_svg_holds_axes_colour_bar_and_order_lines_and_stays_small() {
    // 400 k samples, 1024-sample frames at 50 % overlap: 780 frames × 513 bins before the
    // renderer MAX-bins them to at most 300 × 256 cells.
    let script = r#"
let speed = series([0.0, 4.0], [600 * rpm, 3000 * rpm], #{ name: "speed", unit: "rad/s" });
let probe = order_signal(speed, #{ sample_rate: 100000*Hz, orders: [28, 56], amplitudes: [1.0, 0.3], name: "probe", unit: "N" });
let sg = spectrogram(probe, #{ length: 1024, db: true, speed: speed, orders: [28, 56], title: "run-up" });
assert(sg.frames == 780 && sg.bins == 513, "frames and bins");
sg.save("sg.svg");
spectrogram(probe, #{ frame: 0.01 * s, x: "time", speed: 1500 * rpm, orders: [28] }).save("sg_time.svg");
"#;
    let dir = run_ok("spectrogram", script);
    let svg = read(&dir, "sg.svg");
    assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
    let names = check_xml(&svg).unwrap();
    assert!(names.iter().filter(|n| *n == "path").count() > 10);
    for needle in [
        "class=\"colour-bar\"",
        "class=\"x-axis\"",
        "class=\"y-axis\"",
        "class=\"overlays\"",
        ">speed (rpm)<",
        ">frequency (Hz)<",
        ">28×<",
        ">56×<",
        ">run-up<",
        "dB re 1 N",
    ] {
        assert!(svg.contains(needle), "spectrogram SVG lacks {needle}");
    }
    let t = read(&dir, "sg_time.svg");
    check_xml(&t).unwrap();
    assert!(t.contains(">time (s)<") && t.contains(">28×<"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn order_map_campbell_and_waterfall_are_valid_svg() {
    let script = format!(
        "{RUNUP}{}",
        r#"
order_map(probe, #{ speed: speed, max_order: 80, title: "map" }).save("map.svg");
let cd = campbell(#{ speeds: [0.0, 3000 * rpm], frequencies: [700*Hz, 1500*Hz], orders: [28, 56] });
cd.save("campbell.svg");
waterfall(probe, #{ length: 1024, speed: speed, db: true, max_traces: 20 }).save("waterfall.svg");
"#
    );
    let dir = run_ok("figures", &script);
    let map = read(&dir, "map.svg");
    check_xml(&map).unwrap();
    assert!(
        map.contains(">order<")
            && map.contains(">speed (rpm)<")
            && map.contains("class=\"colour-bar\"")
    );
    let cd = read(&dir, "campbell.svg");
    check_xml(&cd).unwrap();
    // Crossings n = 60·f/k inside 0–3000 rpm: 700 Hz × 28 → 1500, × 56 → 750; 1500 Hz × 56 → 1607.
    assert_eq!(cd.matches("<circle").count(), 3, "{cd}");
    for label in [
        ">1500 rpm<",
        ">750 rpm<",
        ">1607 rpm<",
        ">28×<",
        ">56×<",
        ">mode 1<",
    ] {
        assert!(cd.contains(label), "Campbell lacks {label}");
    }
    let wf = read(&dir, "waterfall.svg");
    check_xml(&wf).unwrap();
    assert!(wf.contains(">frequency (Hz)<"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn small_campbell_matches_its_golden_svg() {
    // Regenerate with UPDATE_GOLDEN=1 after a deliberate renderer change; look at it first.
    let dir = run_ok(
        "golden",
        r#"
let cd = campbell(#{ speeds: [0.0, 2000 * rpm], frequencies: [[400*Hz, 380*Hz]], orders: [20], width: 400, height: 300, title: "small" });
cd.save("c.svg");
// A falling mode f = 400 − 0.01·n Hz (n in rpm) meets 20× (f = n/3) at n = 400/(1/3 + 0.01):
// both lines are straight, so the interpolated crossing is exact to roundoff.
assert(cd.crossings.len() == 1, "one crossing");
assert_close(cd.crossings[0].speed / rpm, 400.0 / (1.0 / 3.0 + 0.01), 1e-12, "crossing speed");
assert_close(cd.crossings[0].frequency, 400.0 / (1.0 / 3.0 + 0.01) / 3.0 * Hz, 1e-12, "crossing frequency");
"#,
    );
    common::golden("campbell_small.svg", &read(&dir, "c.svg"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn report_inlines_every_kind_of_plot_and_is_reproducible() {
    let script = format!(
        "{RUNUP}{}",
        r#"
let sg = spectrogram(probe, #{ length: 1024, speed: speed, orders: [28] });
let items = [plot(probe), sg, order_map(probe, #{ speed: speed, max_order: 60 }),
             campbell(#{ speeds: [0.0, 2000 * rpm], frequencies: [700*Hz], orders: [28] }), waterfall(sg)];
let opts = #{ title: "run <7>", numbers: #{ "peak force": [1234.5678, "N"], teeth: 28 }, notes: ["first", "second"] };
report("a.html", items, opts);
report("b.html", items, opts);
report("dated.html", [plot(probe)], #{ date: "2026-12-12" });
"#
    );
    let dir = run_ok("report", &script);
    let a = read(&dir, "a.html");
    assert_eq!(
        a,
        read(&dir, "b.html"),
        "the same report twice gives the same bytes"
    );
    assert!(a.starts_with("<!DOCTYPE html>"));
    assert!(a.contains("<h1>run &lt;7&gt;</h1>"), "title escaped");
    assert!(
        a.contains("<td>peak force</td><td class=\"value\">1235</td><td>N</td>"),
        "number with unit"
    );
    assert!(a.contains("<td>teeth</td><td class=\"value\">28</td>"));
    assert!(a.contains(&format!("geardyn {}", env!("CARGO_PKG_VERSION"))));
    assert!(!a.contains("2026"), "no date unless given");
    assert!(read(&dir, "dated.html").contains("2026-12-12"));
    // Five figures, each a well-formed SVG of its own.
    let figures: Vec<&str> = a
        .split("<svg")
        .skip(1)
        .map(|f| &f[..f.find("</svg>").unwrap() + 6])
        .collect();
    assert_eq!(figures.len(), 5);
    for f in figures {
        check_xml(&format!("<svg{f}")).unwrap();
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn csv_round_trip_is_exact() {
    // Rust's f64 Display is the shortest string that parses back to the same bits, so written
    // and read values must compare equal, not merely close; name and unit come from the header.
    let ms = "# rig export\ntime (ms), a (m), force (kN)\n0, 9, 5\n2, 9, 2\n\n4, 9, 1\n";
    let (dir, r) = run_with(
        "csv",
        &[("ms.csv", ms)],
        r#"
let t = [0.0, 0.1, 0.2, 0.30000000000000004];
let y = [1.0 / 3.0, -2.5e-9, 7e12, PI()];
let f = series(t, y, #{ name: "mesh force", unit: "N" });
f.to_csv("f.csv");
let b = read_csv("f.csv", #{ column: "mesh force" });
assert(b.name == "mesh force" && b.unit == "N", "name and unit from the header");
for i in 0..4 { assert(b[i] / N == y[i] && b.x[i] / s == t[i], `sample ${i}`); }
let c = read_csv("ms.csv", #{ column: "force", scale: 1000.0, unit: "N" });
assert(c.len == 3 && c.x[1] == 0.002*s && c[1] == 2000*N && c.unit == "N", "ms converted to s, kN scaled to N");
let d = read_csv("ms.csv", #{ column: 2, sample_rate: 10*Hz });
assert(d.x[1] == 0.1*s && d[0] == 5*kN && d.unit == "kN", "column by index, time from the sample rate");
"#,
    );
    r.unwrap();
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn read_csv_errors_name_the_line_and_column() {
    let bad = "time (s),force (N)\n0,1\n0.1,2\n0.2,1.2.3\n";
    let short = "time (s),force (N)\n0,1\n0.1\n";
    let back = "0,1\n0.1,2\n0.1,3\n";
    let cases = [
        (
            "bad.csv",
            bad,
            "#{}",
            "read_csv: `bad.csv` line 4, column 2 (`force`): `1.2.3` is not a number",
        ),
        (
            "short.csv",
            short,
            "#{}",
            "read_csv: `short.csv` line 3: column 2 (`force`) is missing; the row has 1 fields",
        ),
        (
            "back.csv",
            back,
            "#{}",
            "read_csv: `back.csv` line 3: time 0.1 s does not increase after 0.1 s",
        ),
        (
            "bad.csv",
            bad,
            "#{ column: \"torque\" }",
            "read_csv: `bad.csv` has no value column `torque`; its header is: time (s), force (N)",
        ),
        (
            "back.csv",
            back,
            "#{ column: \"force\" }",
            "has no header row, so the value column `force` must be given as an index",
        ),
    ];
    for (i, (file, text, opts, expected)) in cases.iter().enumerate() {
        let (dir, r) = run_with(
            &format!("csv-err-{i}"),
            &[(file, text)],
            &format!("let s = read_csv(\"{file}\", {opts});\n"),
        );
        let e = r.expect_err("read_csv should fail");
        assert!(
            e.contains(expected),
            "case {i}: expected `{expected}` in\n{e}"
        );
        // …and the script location of the call, rendered by the engine.
        assert!(
            e.contains("t.rhai:1:9"),
            "case {i}: no script location in\n{e}"
        );
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn json_writes_series_and_maps_and_reads_back() {
    let dir = run_ok(
        "json",
        r#"
let s = series([0.0, 0.5], [1.0 / 3.0, 2.0], #{ name: "force", unit: "N" });
to_json(#{ force: s, teeth: 28, label: "run 7", flags: [true, ()] }, "a.json");
let back = read_json("a.json");
assert(back.force.y[0] == 1.0 / 3.0 && back.force.unit == "N" && back.teeth == 28, "read back");
"#,
    );
    let v: serde_json::Value = serde_json::from_str(&read(&dir, "a.json")).unwrap();
    assert_eq!(v["force"]["y"][0].as_f64(), Some(1.0 / 3.0));
    assert_eq!(v["force"]["x"][1].as_f64(), Some(0.5));
    assert_eq!(v["force"]["x_unit"], "s");
    assert_eq!(v["teeth"], 28);
    assert_eq!(v["label"], "run 7");
    assert_eq!(v["flags"], serde_json::json!([true, null]));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn window_correction_reads_a_sine_amplitude_right() {
    // 2.5 N at 100 Hz, 4096 samples at 4096 Hz: exactly on bin 100, where every window's
    // coherent-gain correction reads the amplitude to roundoff (1e-9 leaves room for the FFT's
    // roundoff over 4096 points); RMS is amplitude/√2.
    run_ok(
        "window",
        r#"
let speed = series([0.0, 4095.0 / 4096.0], [60*rpm, 60*rpm]);
let x = order_signal(speed, #{ sample_rate: 4096*Hz, orders: [100], amplitudes: [2.5], unit: "N" });
assert(x.len == 4096, "4096 samples");
for w in ["hann", "rectangular", "hamming", "blackman", "flat_top"] {
    let p = peak(spectrum(x, #{ window: w }));
    assert_close(p.y, 2.5*N, 1e-9, `${w} amplitude`);
    assert_close(p.x, 100*Hz, 1e-12, `${w} frequency`);
}
assert_close(peak(spectrum(x, #{ kind: "rms" })).y, 2.5 / sqrt(2.0) * N, 1e-9, "rms");
assert_close(peak(spectrum(x, #{ db: true })).y, 20.0 * log(2.5), 1e-9, "dB re 1 N");
"#,
    );
}

#[test]
fn order_tracking_with_a_mesh_phase_reference_recovers_the_amplitude() {
    // The reference is the wrapped mesh phase of the 28-tooth pinion at 1500 rpm (700 mesh
    // cycles/s), sampled at 20 kHz (0.035 cycles a sample, so unwrapping is unambiguous) and
    // interpolated linearly — exact for a constant speed. The tracked 28× amplitude must come
    // back within the issue's 1 %; the envelope per mesh cycle must see the mean speed.
    run_ok(
        "phase",
        r#"
let w = 1500 * rpm;
let speed = series([0.0, 2.0], [w, w]);
let x = order_signal(speed, #{ sample_rate: 20000*Hz, orders: [28], amplitudes: [0.8], name: "dte", unit: "m" });
let t = linspace(0.0, 2.0, 40001);
let ph = [];
for ti in t { ph.push((28.0 * (w / rev / Hz) * ti) % 1.0); }
let phase = series(t, ph, #{ name: "mesh phase", unit: "" });
let tr = order_track(x, #{ phase: phase, teeth: 28, orders: [28], x: "time" });
assert_close(tr[0].min(), 0.8*m, 0.01, "28× amplitude, lowest block");
assert_close(tr[0].max(), 0.8*m, 0.01, "28× amplitude, highest block");
assert(tr[0].x.max() < 2*s && tr[0].x.min() > 0*s, "over time in s");
let env = envelope(x, #{ phase: phase, teeth: 28 });
assert_close(env.max.x.mean(), w, 1e-6, "cycle speed");
assert_close(against_rpm(env.max).x.mean(), 1500*rpm, 1e-6, "the same in rpm");
"#,
    );
}

#[test]
fn bad_options_are_refused_with_a_clear_sentence() {
    let cases = [
        (
            "let g = spectrogram(probe, #{ overlapp: 0.5 });",
            "did you mean `overlap`",
        ),
        (
            "let g = spectrogram(probe, #{ orders: [28] });",
            "order lines need option `speed`",
        ),
        (
            "let g = spectrogram(probe, #{ speed: 100*rpm, x: \"speed\" });",
            "a constant speed cannot span an axis",
        ),
        (
            "let g = spectrogram(probe, #{ length: 4, speed: speed });",
            "window length 4 is outside 8–49153 samples",
        ),
        (
            "let g = spectrogram(probe, #{ overlap: 0.99 });",
            "overlap 0.99 is outside 0–0.95",
        ),
        (
            "let g = spectrum(probe, #{ window: \"kaiser\" });",
            "window `kaiser` is unknown",
        ),
        (
            "let g = order_track(probe, #{ orders: [28] });",
            "give exactly one reference",
        ),
        (
            "let g = order_track(probe, #{ speed: speed, angle: speed, orders: [28] });",
            "got speed, angle",
        ),
        (
            "let g = envelope(probe, #{ phase: speed });",
            "a `phase` reference needs `teeth`",
        ),
        (
            "report(\"r.html\", [probe], #{});",
            "report: item 0 is a series, not a plot",
        ),
        (
            "let c = campbell(#{ speeds: [10*rpm, 5*rpm] });",
            "at least 2 ascending speeds",
        ),
        (
            "let s = against_rpm(probe);",
            "is over time (s), not speed in rad/s",
        ),
    ];
    for (i, (line, expected)) in cases.iter().enumerate() {
        let e = run_err(&format!("bad-{i}"), &format!("{RUNUP}{line}\n"));
        assert!(
            e.contains(expected),
            "case {i}: expected `{expected}` in\n{e}"
        );
    }
}

#[test]
fn std_signals_runup_analysis_feeds_a_report() {
    // The stdlib recipe chains spectrogram, order tracking and the envelope; its tracks must
    // carry the synthesis amplitudes (1 and 0.3 N, exact orthogonality over whole revolutions:
    // 1e-6) and its plots must all be accepted by `report`.
    let script = format!(
        "{RUNUP}{}",
        r#"
import "std/signals" as sig;
let a = sig::runup_analysis(probe, sig::runup(600 * rpm, 1800 * rpm, 3*s), 28, 2);
assert_close(a.tracks[0].mean(), 1*N, 1e-6, "28×");
assert_close(a.tracks[1].mean(), 0.3*N, 1e-6, "56×");
assert(a.envelope.cycles_per_rev == 28.0, "mesh cycles");
report("r.html", a.plots, #{ title: "recipe" });
"#
    );
    let dir = run_ok("recipe", &script);
    assert_eq!(read(&dir, "r.html").matches("<svg").count(), 3);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn report_holds_headed_tables_and_the_runs_warnings() {
    // A table's cells: numbers to 4 significant digits (1234.5678 → 1235), integers as given,
    // text escaped; the run's warnings (a statistic and a plot of a series with a non-finite
    // sample: two) listed with their script lines; `warnings: false` leaves them out; a row of
    // the wrong width is refused.
    let script = r#"
let s = series([0.0, 1.0, 2.0], [1.0, 1.0 / 0.0, 3.0], #{ name: "x", unit: "N" });
let m = s.max();
let t = #{ title: "Claims <1>", columns: ["claim", "value"], rows: [["a & b", 1234.5678], ["n", 28]], note: "why" };
report("t.html", [plot(s)], #{ tables: [t] });
report("quiet.html", [plot(s)], #{ tables: [t], warnings: false });
"#;
    let dir = run_ok("report-tables", script);
    let a = read(&dir, "t.html");
    assert!(a.contains("<h2>Claims &lt;1&gt;</h2>"), "{a}");
    assert!(a.contains("<tr><td>a &amp; b</td><td class=\"value\">1235</td></tr>"));
    assert!(a.contains("<tr><td>n</td><td class=\"value\">28</td></tr>"));
    assert!(a.contains("<p class=\"table-note\">why</p>"));
    assert!(a.contains("<h2>Warnings of the run (2)</h2>"), "{a}");
    assert!(
        a.contains("<pre class=\"warning\">") && a.contains(":3:"),
        "warning with its line"
    );
    assert!(!a.contains('\u{1b}'), "no terminal colour codes in HTML");
    let q = read(&dir, "quiet.html");
    assert!(!q.contains("Warnings of the run") && q.contains("Claims"));
    let e = run_err(
        "report-bad-table",
        r#"report("x.html", [], #{ tables: [#{ columns: ["a", "b"], rows: [[1]] }] });"#,
    );
    assert!(e.contains("has 1 cells for 2 columns"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_spectrogram_of_a_series_without_speed_works_with_the_defaults() {
    // Issue 16, bug 6: spectrogram(series) with no speed and no orders is a time-axis picture.
    // 16384 samples of a 1 kHz tone at 16384 Hz: the documented defaults are 4096-sample frames
    // with 50 % overlap, so (16384 − 4096)/2048 + 1 = 7 frames of 2049 bins at 4 Hz per bin.
    let script = r#"
let t = linspace(0.0, 1.0 - 1.0 / 16384.0, 16384);
let y = t.map(|x| sin(6283.185307179586 * x));
let sig = series(t, y, #{ name: "tone", unit: "N" });
let sg = spectrogram(sig);
sg.save("sg_default.svg");
assert(sg.frames == 7 && sg.frame_length == 4096 && sg.hop == 2048 && sg.bins == 2049, `${sg}`);
assert_close(sg.resolution, 4*Hz, 1e-12, "bin width fs/N");
"#;
    let dir = run_ok("spectrogram-defaults", script);
    let svg = read(&dir, "sg_default.svg");
    check_xml(&svg).unwrap();
    assert!(svg.contains(">time (s)<"), "time axis");
    let _ = std::fs::remove_dir_all(dir);
}
