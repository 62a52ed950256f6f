//! The bad-input catalogue: every row of tests/bad_inputs/cases.tsv plus the generated families
//! below (paths, option types, option typos) is one bad input. Each must be refused with the
//! expected exit code, without a panic or abort, with a message naming the script line
//! (`cN.rhai:LINE`) and the value or range, and with no file written outside the output folder.
//! Scripts and REPL inputs run in-process on two threads; only command-line cases start the
//! binary.

mod common;

use geardyn::repl::{Outcome, Session};
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Clone, Debug)]
enum Kind {
    Script,
    Repl,
    Cli(i32),
}

#[derive(Clone, Debug)]
struct Case {
    kind: Kind,
    expect: String,
    input: String,
}

const GEAR: &str = "gear(#{ teeth: 28, module: 3*mm, face_width: 20*mm })";

fn table() -> Vec<Case> {
    let text = std::fs::read_to_string(common::root().join("tests/bad_inputs/cases.tsv")).unwrap();
    let mut cases: Vec<Case> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut f = l.splitn(3, '\t');
            let (k, e, i) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap_or(""));
            let kind = match k {
                "s" => Kind::Script,
                "r" => Kind::Repl,
                c => Kind::Cli(c.strip_prefix("cli:").unwrap().parse().unwrap()),
            };
            Case {
                kind,
                expect: e.into(),
                input: i.replace("\\n", "\n"),
            }
        })
        .collect();
    let s = |expect: &str, input: String| Case {
        kind: Kind::Script,
        expect: expect.into(),
        input,
    };
    // Reads outside the script's folder tree and the output folder, by every reader.
    let readers = [
        "read_csv(P, #{})".to_string(),
        "read_json(P)".into(),
        "gearbox_from_json(P)".into(),
        "read_cases(P)".into(),
        format!("ste_table(P, #{{ pinion: {GEAR} }})"),
    ];
    let bad_reads = [
        "/etc/hostname",
        "../outside/secret.csv",
        "link_out/secret.csv",
        "sub/../../outside/secret.csv",
        "/tmp/../etc/hostname",
        "./../outside/secret.csv",
    ];
    for r in &readers {
        for p in bad_reads {
            cases.push(s(
                "outside the folders a script may read",
                r.replace('P', &format!("{p:?}")),
            ));
        }
    }
    for p in ["/etc/hostname", "../outside/mod", "link_out/mod"] {
        cases.push(s(
            "outside the folders a script may read",
            format!("import {p:?} as m;"),
        ));
    }
    // Writes outside the output folder, by every writer.
    let writers = [
        "to_json(#{ a: 1 }, P)".to_string(),
        "plot(series([0, 1], [1, 2])).save(P)".into(),
        "to_csv([series([0, 1], [1, 2])], P)".into(),
        "series([0, 1], [1, 2]).to_csv(P)".into(),
    ];
    let bad_writes = [
        "/tmp/geardyn-escape.json",
        "../escape.json",
        "a/../../escape.json",
        "link_out/escape.json",
        "/etc/passwd",
        "sub/../../../escape.json",
        "./../escape.json",
    ];
    for w in &writers {
        for p in bad_writes {
            cases.push(s("output path", w.replace('P', &format!("{p:?}"))));
        }
    }
    // Every gear option given a value of the wrong kind.
    for opt in [
        "teeth",
        "module",
        "face_width",
        "pressure_angle",
        "helix_angle",
        "shift",
        "bore",
        "hub_radius",
    ] {
        for v in ["\"x\"", "[1]", "#{}", "true"] {
            let mut m = vec![("teeth", "28"), ("module", "3*mm"), ("face_width", "20*mm")];
            m.retain(|(k, _)| *k != opt);
            m.push((opt, v));
            let body: Vec<String> = m.iter().map(|(k, v)| format!("{k}: {v}")).collect();
            cases.push(s(opt, format!("gear(#{{ {} }});", body.join(", "))));
        }
    }
    // A misspelt option (one letter dropped) gets a "did you mean".
    let typo = |o: &str| {
        let mut c: Vec<char> = o.chars().collect();
        c.remove(c.len() / 2);
        c.into_iter().collect::<String>()
    };
    for opt in [
        "teeth",
        "module",
        "face_width",
        "pressure_angle",
        "helix_angle",
        "shift",
        "material",
    ] {
        cases.push(s(
            &format!("did you mean `{opt}`"),
            format!("gear(#{{ {}: 1 }});", typo(opt)),
        ));
    }
    for opt in [
        "column",
        "time_column",
        "sample_rate",
        "scale",
        "delimiter",
        "time_scale",
        "non_finite",
    ] {
        cases.push(s(
            &format!("did you mean `{opt}`"),
            format!("read_csv(\"good.csv\", #{{ {}: 1 }});", typo(opt)),
        ));
    }
    for opt in ["length", "diameter", "element_length", "material"] {
        cases.push(s(
            &format!("did you mean `{opt}`"),
            format!("shaft(#{{ name: \"s\", {}: 1 }});", typo(opt)),
        ));
    }
    // Functions given an argument of the wrong type.
    for call in [
        "read_csv(3, #{})",
        "read_json(3)",
        "to_json(#{}, 3)",
        "gear(3)",
        "mesh(1, 2)",
        "spectrum(3)",
        "rms([1, 2])",
        "oned(3, #{})",
        "shaft(3)",
        "gearbox(3)",
    ] {
        cases.push(s("no function", format!("{call};")));
    }
    for (call, want) in [
        ("linspace([0], 1, 3)", "`a` must be a number, got array"),
        (
            "series(1, 2)",
            "`x` must be an array of numbers, got integer",
        ),
        (
            "constant(1*rpm, \"s\")",
            "`duration` must be a number, got string",
        ),
        (
            "plot(3)",
            "must be a series or an array of numbers, got integer",
        ),
    ] {
        cases.push(s(want, format!("{call};")));
    }
    cases
}

/// Write the fixtures of the catalogue into `base` (the scripts' folder); `outside` is a
/// sibling folder no case may touch.
fn fixtures(base: &Path, outside: &Path) {
    let w = |name: &str, text: &str| {
        let p = base.join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    w("semi.csv", "time;force\n0;1\n0.1;2\n");
    w("empty.csv", "time,force\n");
    w("nan.csv", "time,force\n0,1\n0.1,NaN\n");
    w("text.csv", "time,force\n0,1\n0.1,abc\n");
    w("one.csv", "force\n1\n2\n3\n");
    w("good.csv", "time,force\n0,1\n0.1,2\n0.2,3\n");
    w("back.csv", "time,force\n0,1\n0.2,2\n0.1,3\n");
    w(".gd-1-0.tmp", "time,force\n0,1\n");
    w("broken.json", "{\"a\": [1, 2\n");
    w("nan.json", "{\"a\": NaN}\n");
    w(
        "deep.json",
        &format!("{}1{}", "[".repeat(200), "]".repeat(200)),
    );
    w("ste.csv", "phase,ste_um\n0,1\n0.25,2\n0.5,1\n0.75,0\n");
    w("ste2.csv", "phase,torque,ste_um\n0,50,1\n0.25,50,2\n0.5,50,1\n0.75,50,0.5\n0,100,2\n0.25,100,3\n0.5,100,2\n0.75,100,1\n");
    w("c_self.rhai", "import \"c_self\" as me;\n");
    w("cyc_a.rhai", "import \"cyc_b\" as b;\n");
    w("cyc_b.rhai", "import \"cyc_a\" as a;\n");
    w("ok.rhai", "let x = 1;\n");
    w(
        "uses_teeth.rhai",
        "let z = param(\"teeth\", 28);\ngear(#{ teeth: z, module: 3*mm, face_width: 20*mm });\n",
    );
    w("loop.rhai", "let x = 0;\nloop { x += 1; }\n");
    w("budget.rhai", &format!("let p = {GEAR}; let w = gear(#{{ teeth: 56, module: 3*mm, face_width: 20*mm }});\nlet m = oned(mesh(p, w), #{{ inertia1: 0.01*kg*m**2, inertia2: 0.01*kg*m**2, stiffness: 2e8*N_per_m, torque: 100*Nm }});\nsimulate(m, constant(3000*rpm, 10*s), #{{}});\n"));
    w("syntax.rhai", "let x = ;\n");
    w(
        "escape.rhai",
        "to_json(#{ a: 1 }, \"../escape-cli.json\");\n",
    );
    w("peek.rhai", "read_json(\"/etc/hostname\");\n");
    w("sub/keep.txt", "");
    std::fs::create_dir_all(base.join("adir")).unwrap();
    std::fs::write(outside.join("secret.csv"), "time,force\n0,1\n").unwrap();
    std::fs::write(outside.join("mod.rhai"), "export const X = 1;\n").unwrap();
    std::os::unix::fs::symlink(outside, base.join("link_out")).unwrap();
    let fifo = Command::new("mkfifo")
        .arg(base.join("out_fifo/fifo.json"))
        .status();
    let _ = fifo;
    // A gearbox description, then one with a misspelt and one with an unknown field.
    let ctx = common::quiet_context(base, base);
    let gb = format!("let b = gearbox(); b.add(shaft(#{{ name: \"s\", length: 100*mm, diameter: 30*mm }})); b.bearing(\"s\", 0, #{{ radial: 1e8*N_per_m }}); b.mount({GEAR}, \"s\", 50*mm);\nto_json(b, \"box.json\");\n");
    std::fs::write(base.join("make_box.rhai"), gb).unwrap();
    geardyn::script::run_file(&ctx, &base.join("make_box.rhai")).unwrap();
    let json = std::fs::read_to_string(base.join("box.json")).unwrap();
    assert!(json.contains("\"radial_damping\""), "{json}");
    std::fs::write(
        base.join("typo_box.json"),
        json.replacen("\"radial_damping\"", "\"radial_dampign\"", 1),
    )
    .unwrap();
    std::fs::write(
        base.join("extra_box.json"),
        json.replacen('{', "{\"colour\": 1, ", 1),
    )
    .unwrap();
}

/// Every file under `dir` (relative paths), without following links.
fn tree(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                stack.push(p.clone());
            }
            out.push(p.strip_prefix(dir).unwrap().to_path_buf());
        }
    }
    out.sort();
    out
}

fn crashed(msg: &str) -> bool {
    msg.contains("internal error")
        || msg.contains("panicked")
        || msg.contains("overflowed")
        || msg.contains("memory allocation")
}

/// Run case `i`; `Err` says what was wrong.
fn run_case(i: usize, c: &Case, base: &Path) -> Result<(), String> {
    let out = base.join(format!("out{i}"));
    match &c.kind {
        Kind::Script => {
            let name = format!("c{i}.rhai");
            let path = base.join(&name);
            std::fs::write(&path, &c.input).unwrap();
            // The FIFO case writes into the folder holding the FIFO.
            let out = if c.input.contains("fifo.json") {
                base.join("out_fifo")
            } else {
                out
            };
            // Each output folder holds a link out of it and a folder where a file might go.
            if !out.join("adir").exists() {
                std::fs::create_dir_all(out.join("adir")).unwrap();
                std::os::unix::fs::symlink(
                    base.parent().unwrap().join("outside"),
                    out.join("link_out"),
                )
                .unwrap();
            }
            let ctx = common::quiet_context(&out, base);
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                geardyn::script::run_file(&ctx, &path)
            }));
            let msg = match r {
                Err(_) => return Err("panicked".into()),
                Ok(Ok(())) => return Err("was accepted".into()),
                Ok(Err(m)) => m,
            };
            for w in ctx.take_written() {
                if !w.starts_with(&out) {
                    return Err(format!("wrote {} outside {}", w.display(), out.display()));
                }
            }
            let located = msg
                .split(&format!("{name}:"))
                .skip(1)
                .any(|t| t.starts_with(|ch: char| ch.is_ascii_digit()));
            if crashed(&msg) || !located || !msg.contains(&c.expect) {
                return Err(format!(
                    "message lacks `{}` or `{name}:LINE`: {msg}",
                    c.expect
                ));
            }
            Ok(())
        }
        Kind::Repl => {
            let mut s = Session::new(common::quiet_context(&out, base));
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| s.handle(&c.input)));
            match r {
                Err(_) => return Err("panicked".into()),
                Ok(Outcome::Error(m)) if m.contains(&c.expect) && !crashed(&m) => {}
                Ok(o) => return Err(format!("expected an error with `{}`, got {o:?}", c.expect)),
            }
            match s.handle("40 + 2") {
                Outcome::Text(t) if t == "42" => Ok(()),
                o => Err(format!("the session did not go on: {o:?}")),
            }
        }
        Kind::Cli(code) => {
            let d = base.display().to_string();
            let args: Vec<String> = c
                .input
                .split_whitespace()
                .map(|a| a.replace("{d}", &d))
                .collect();
            let o = Command::new(env!("CARGO_BIN_EXE_geardyn"))
                .args(&args)
                .current_dir(base)
                .output()
                .unwrap();
            let text = format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
            if o.status.code() != Some(*code) || !text.contains(&c.expect) || crashed(&text) {
                return Err(format!(
                    "exit {:?} (want {code}), output lacks `{}`: {text}",
                    o.status.code(),
                    c.expect
                ));
            }
            Ok(())
        }
    }
}

#[test]
fn every_bad_input_is_refused_with_its_line_and_range_and_nothing_escapes() {
    let root = common::scratch("bad-inputs");
    let base = root.join("scripts");
    let outside = root.join("outside");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::create_dir_all(base.join("out_fifo")).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    fixtures(&base, &outside);
    let outside_before = tree(&outside);
    let cases = table();
    assert!(
        cases.len() >= 300,
        "the catalogue holds {} cases; at least 300 are wanted",
        cases.len()
    );
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|sc| {
        for _ in 0..2 {
            std::thread::Builder::new()
                .stack_size(64 << 20)
                .spawn_scoped(sc, || loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(c) = cases.get(i) else { break };
                    if let Err(e) = run_case(i, c, &base) {
                        failures.lock().unwrap().push(format!(
                            "case {i} {:?} `{}`: {e}",
                            c.kind,
                            c.input.chars().take(120).collect::<String>()
                        ));
                    }
                })
                .unwrap();
        }
    });
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} bad inputs were not answered right:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    // Nothing was written beside the scripts' folder, in the outside folder or in /tmp.
    assert_eq!(
        tree(&outside),
        outside_before,
        "a case wrote into the outside folder"
    );
    let beside: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(
        beside.len(),
        2,
        "a case wrote beside the scripts' folder: {beside:?}"
    );
    assert!(
        !Path::new("/tmp/geardyn-escape.json").exists()
            && !Path::new("/tmp/geardyn-repl-escape.json").exists()
    );
    let _ = std::fs::remove_dir_all(&root);
}
