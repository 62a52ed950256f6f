//! Quantities with units (issue 15; docs/DESIGN.md §2): unit slips are errors at their line
//! that name the parameter and the fix, `--set` and `param` read by the same rules, and the
//! arithmetic identities of the unit table hold.
//!
//! Every slip case is a two-line script: a setup line and the slip on line 2. The error must
//! name `uN.rhai:2`, the parameter, and the fix (or both dimensions for a wrong unit).

mod common;

use geardyn::script::prelude::parse_param;
use std::path::Path;

/// A gear the slips build on (line 1 of most cases).
const SETUP: &str =
    "let g = gear(#{ teeth: 28, module: 3*mm, face_width: 20*mm }); let p = mesh(g, gear(#{ teeth: 53, module: 3*mm, face_width: 20*mm }));";

/// (the slip on line 2, texts the error must contain).
const SLIPS: &[(&str, &[&str])] = &[
    // --- a plain number where a dimension is expected: the fix in the declared unit
    ("gear(#{ teeth: 20, module: 2, face_width: 15*mm });", &["gear: `module` is a length (m): write `2*mm`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15 });", &["`face_width` is a length (m): write `15*mm`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, pressure_angle: 20 });", &["`pressure_angle` is an angle (rad): write `20*deg`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, helix_angle: 0.3 });", &["`helix_angle`", "write `0.3*deg`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, bore: 20 });", &["`bore` is a length (m): write `20*mm`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, hub_radius: 10 });", &["`hub_radius`", "write `10*mm`"]),
    ("mesh(g, g, #{ backlash: 50 });", &["mesh: `backlash` is a length (m): write `50*um`"]),
    ("mesh(g, g, #{ center_distance: 120 });", &["`center_distance`", "write `120*mm`"]),
    ("p.ste(#{ torque: 100 });", &["ste: `torque` is a torque (N·m): write `100*Nm`"]),
    ("p.ste(#{ torque: 100*Nm, misalignment: 20 });", &["`misalignment`", "write `20*um`"]),
    ("p.ste(#{ torque: 100*Nm, crowning: 3 });", &["`crowning`", "write `3*um`"]),
    ("p.ste_table(#{ torques: [50, 100] });", &["`torques[0]`", "write `50*Nm`"]),
    ("p.iso6336(#{ torque: 100 });", &["iso6336: `torque`", "write `100*Nm`"]),
    ("mesh_frequency(p, 1500);", &["mesh_frequency: `speed` is a rotation speed (rad/s): write `1500*rpm`"]),
    ("runup(1000, 15000*rpm, 10*s);", &["runup: `from` is a rotation speed", "write `1000*rpm`"]),
    ("runup(1000*rpm, 15000*rpm, 10);", &["runup: `duration` is a time (s): write `10*s`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, material: #{ E: 210, nu: 0.3, rho: 7850*kg/m**3 } });", &["`E` is a pressure (Pa): write `210*GPa`"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, material: #{ E: 210*GPa, nu: 0.3, rho: 7850 } });", &["`rho` is a density (kg/m³)"]),
    ("shaft(#{ name: \"a\", length: 120, diameter: 20*mm });", &["shaft: `length` is a length (m): write `120*mm`"]),
    ("shaft(#{ name: \"a\", length: 120*mm, diameter: 20 });", &["`diameter`", "write `20*mm`"]),
    ("oned(p, #{ stiffness: 3e8*N_per_m, torque: 100, inertia1: 0.01*kg*m**2, inertia2: 0.01*kg*m**2 });", &["oned: `torque`", "write `100*Nm`"]),
    ("oned(p, #{ stiffness: 3e8*N_per_m, torque: 100*Nm, inertia1: 0.0115, inertia2: 0.01*kg*m**2 });", &["oned: `inertia1` is a moment of inertia (kg·m²)", "0.0115*kg*m**2"]),
    ("oned(p, #{ stiffness: 3e8, torque: 100*Nm, inertia1: 0.01*kg*m**2, inertia2: 0.01*kg*m**2 });", &["oned: `stiffness`", "N_per_m"]),
    ("campbell(#{ speeds: [0, 3000], frequencies: [700*Hz] });", &["campbell: `speeds[1]` is a rotation speed", "write `3000*rpm`"]),
    ("campbell(#{ speeds: [0*rpm, 3000*rpm], frequencies: [700] });", &["campbell: `frequencies[0]` is a frequency (Hz): write `700*Hz`"]),
    // --- a wrong dimension: both named
    ("gear(#{ teeth: 20, module: 2*Nm, face_width: 15*mm });", &["gear: `module` expects length (m), got torque (N·m)"]),
    ("p.ste(#{ torque: 80*N });", &["ste: `torque` expects torque (N·m), got force (N) (80 N)", "lever arm"]),
    ("mesh_frequency(p, 25*Hz);", &["expects rotation speed (rad/s), got frequency (Hz)", "`f * rev`"]),
    ("runup(1000*rpm, 15000*rpm, 10*mm);", &["runup: `duration` expects time (s), got length (m)"]),
    ("gear(#{ teeth: 20*mm, module: 2*mm, face_width: 15*mm });", &["`teeth`", "length"]),
    ("p.ste(#{ torque: 100*Nm, positions: 64*mm });", &["`positions`", "length"]),
    ("mesh(g, g, #{ backlash: 50*deg });", &["`backlash` expects length (m), got angle (rad)"]),
    ("gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm, pressure_angle: 20*mm });", &["`pressure_angle` expects angle (rad), got length (m)"]),
    // --- arithmetic slips
    ("let x = 3*mm + 2*Nm;", &["cannot add length (m) and torque (N·m)"]),
    ("let x = 1500*rpm > 25*Hz;", &["cannot compare rotation speed (rad/s) and frequency (Hz)", "`speed / rev`"]),
    ("let x = 3*mm > 2;", &["length (m) and a plain number"]),
    ("let x = sqrt(4*mm);", &["sqrt"]),
    ("let x = sin(3*mm);", &["sin takes an angle"]),
    ("let x = g.base_radius + g.mass;", &["cannot add length (m) and mass (kg)"]),
    ("let x = to_unit(3*mm, N);", &["length (m)", "force (N)"]),
    ("let x = assert_close(p.center_distance, 120.0, 1e-3);", &["assert_close", "length (m)", "a plain number"]),
    // --- near-miss unit names
    ("gear(#{ teeth: 20, module: 2*mn, face_width: 15*mm });", &["`mn` is not defined (did you mean the unit `mm`?)"]),
    ("p.ste(#{ torque: 100*Nmm2 });", &["`Nmm2` is not defined"]),
    ("runup(1000*rmp, 15000*rpm, 10*s);", &["`rmp` is not defined (did you mean the unit `rpm`?)"]),
    ("let k = 3e8*N_per_mn;", &["`N_per_mn` is not defined (did you mean the unit `N_per_mm`?)"]),
];

fn run(i: usize, src: &str) -> String {
    let base = common::scratch(&format!("units{i}"));
    let path = base.join(format!("u{i}.rhai"));
    std::fs::write(&path, src).unwrap();
    let ctx = common::quiet_context(&base.join("out"), &base);
    match geardyn::script::run_file(&ctx, &path) {
        Ok(()) => "accepted".into(),
        Err(e) => e,
    }
}

#[test]
fn unit_slips_are_errors_at_their_line_naming_the_parameter_and_the_fix() {
    let mut failed = Vec::new();
    for (i, (slip, want)) in SLIPS.iter().enumerate() {
        let msg = run(i, &format!("{SETUP}\n{slip}\n"));
        let line = format!("u{i}.rhai:2");
        let missing: Vec<&&str> = want.iter().filter(|w| !msg.contains(**w)).collect();
        if !msg.contains(&line) || !missing.is_empty() {
            failed.push(format!(
                "{slip}\n  wanted {line} and {missing:?}\n  got: {msg}"
            ));
        }
    }
    assert!(
        SLIPS.len() >= 40,
        "issue 15 asks for at least 40 unit-slip cases"
    );
    assert!(failed.is_empty(), "{}", failed.join("\n\n"));
}

/// A script reading `param("torque", 100*Nm)` run with `--set torque=TEXT`.
fn with_set(name: &str, text: &str, script: &str) -> String {
    let base = common::scratch(&format!("set-{name}-{}", text.len()));
    let path = base.join("s.rhai");
    std::fs::write(&path, script).unwrap();
    let mut c = geardyn::script::Context::new(base.join("out"), &base);
    c.echo_warnings = false;
    let v = match parse_param(name, text) {
        Ok(v) => v,
        Err(e) => return e,
    };
    c.params.insert(name.into(), v);
    match geardyn::script::run_file(&std::sync::Arc::new(c), &path) {
        Ok(()) => "accepted".into(),
        Err(e) => e,
    }
}

#[test]
fn set_values_follow_the_same_rules() {
    let script =
        "let t = param(\"torque\", 100*Nm);\nassert(t > 150*Nm, \"the --set value arrives\");\n";
    // Accepted: the same dimension in any unit of the table.
    assert_eq!(with_set("torque", "200*Nm", script), "accepted");
    assert_eq!(with_set("torque", "0.2*kNm", script), "accepted");
    assert_eq!(with_set("torque", "200000*Nmm", script), "accepted");
    // Refused: a plain number for a torque, with the fix, at the param line.
    let e = with_set("torque", "200", script);
    assert!(
        e.contains("s.rhai:1")
            && e.contains("--set torque=200")
            && e.contains("write `--set torque=200*Nm`"),
        "{e}"
    );
    // A wrong dimension names both.
    let e = with_set("torque", "200*N", script);
    assert!(
        e.contains("expects torque (N·m)") && e.contains("got force (N)"),
        "{e}"
    );
    // A near-miss unit is refused before the run, naming --set, the unit and the likely one.
    let e = with_set("torque", "80*Nmn", script);
    assert!(
        e.contains("--set torque=80*Nmn: unknown unit `Nmn` (did you mean `Nmm`?)"),
        "{e}"
    );
    let e = with_set("torque", "80 Nm m", script);
    assert!(e.contains("--set torque=80 Nm m"), "{e}");
    // An option read from a --set value is checked by the option's declared unit.
    let e = with_set(
        "module",
        "3",
        "let m = param(\"module\", 3*mm);\nlet g = gear(#{ teeth: 20, module: m, face_width: 10*mm });\n",
    );
    assert!(e.contains("write `--set module=3*mm`"), "{e}");
    let e = with_set(
        "bore",
        "20",
        "let g = gear(#{ teeth: 20, module: 3*mm, face_width: 10*mm, bore: bore });\n",
    );
    assert!(
        e.contains("s.rhai:1") && e.contains("`bore` is a length (m): write `20*mm`"),
        "{e}"
    );
}

fn truth(src: &str) -> bool {
    let base = common::scratch(&format!("id-{}", src.len()));
    let path = base.join("t.rhai");
    std::fs::write(
        &path,
        format!("assert({src}, \"{}\");\n", src.replace('"', "'")),
    )
    .unwrap();
    let ctx = common::quiet_context(&base.join("out"), &base);
    geardyn::script::run_file(&ctx, &path)
        .map_err(|e| eprintln!("{src}: {e}"))
        .is_ok()
}

#[test]
fn the_arithmetic_identities_hold() {
    // Exact in binary floating point for these decimal factors.
    for id in [
        "1*m == 1000*mm",
        "1*Nm / (1*m) == 1*N",
        "1*kN * 1*mm == 1*Nm",
        "1*N / (1*mm) == 1*N_per_mm",
        "1*kW == 1000*W",
        "60*s == 1*min",
        "1*bar == 0.1*MPa",
        // rpm ↔ rad/s ↔ Hz as DESIGN.md §2 documents: 60 rpm is one revolution per second,
        // 2π rad/s; one revolution per second is 1 Hz through `speed / rev` (one rounding of 2π).
        "abs(60*rpm - 2*PI()*rad/s) < 1e-12*rpm",
        "abs((1500*rpm) / rev - 25*Hz) < 1e-12*Hz",
        "abs(25*Hz * rev - 1500*rpm) < 1e-9*rpm",
        "abs(180*deg - PI()*rad) < 1e-15*rad",
        // Torque × speed is a power; a torque per angle a torsional stiffness.
        "abs(100*Nm * (1500*rpm) - 15707.963267948966*W) < 1e-9*W",
        "type_of(3*mm / mm) == \"f64\"",
        "(136.84*mm).to_string() == \"136.84 mm\"",
        "(3.0147e8*N_per_m).to_string() == \"3.0147e8 N/m\"",
        "(4722.1*Hz).to_string() == \"4722.1 Hz\"",
        "(1500*rpm).to_string() == \"1500 rpm\"",
        "to_unit(3*mm, um) == \"3000 um\"",
        "(7000.000000000001).to_string() == \"7000\"",
        "mesh_frequency(mesh(gear(#{ teeth: 28, module: 3*mm, face_width: 20*mm }), gear(#{ teeth: 53, module: 3*mm, face_width: 20*mm })), 15000*rpm) - 7000*Hz < 1e-9*Hz",
    ] {
        assert!(truth(id), "{id}");
    }
}

#[test]
fn a_student_slip_from_the_issue_is_caught() {
    // The issue's first example: `module: 2` read as 2 m gave a 148-tonne blank; now it is an
    // error with the fix, and the right input prints with units.
    let e = run(
        900,
        "let g = gear(#{ teeth: 20, module: 2, face_width: 15*mm });\n",
    );
    assert!(
        e.contains("u900.rhai:1") && e.contains("write `2*mm`"),
        "{e}"
    );
    let base = common::scratch("student");
    let path = base.join("ok.rhai");
    std::fs::write(
        &path,
        "let g = gear(#{ teeth: 20, module: 2*mm, face_width: 15*mm });\nprint(g.pitch_radius);\nprint(g.mass);\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(Path::new(&base).join("out"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    // r = z·m_n/2 = 20 mm; the blank, a steel disk of 40 mm and 15 mm wide:
    // π·(0.02 m)²·0.015 m·7850 kg/m³ = 0.147969 kg, printed in grams at its size.
    assert!(text.contains("20 mm"), "{text}");
    assert!(text.contains("147.969 g"), "{text}");
}

#[test]
fn every_option_table_declares_readable_units_and_geardyn_doc_shows_them() {
    use geardyn::quantity::parse_unit;
    let tables = geardyn::script::docs::option_tables();
    let mut dimensioned = 0;
    for (func, table) in &tables {
        for entry in table {
            if let Some((_, unit)) = entry.split_once(" [") {
                let unit = unit.trim_end_matches(']');
                assert!(
                    parse_unit(unit).is_ok(),
                    "{func}: `{entry}` does not read as table units"
                );
                dimensioned += 1;
            }
        }
    }
    // The bindings declare well over a hundred dimensioned options (counted 2026-12-18).
    assert!(dimensioned > 100, "{dimensioned} dimensioned options");
    // Every option table the bindings parse with is in the registry `geardyn doc` reads: each
    // function name passed to `Opts::new` as a literal has an entry.
    let heads: Vec<&str> = tables
        .iter()
        .map(|(f, _)| f.split([':', ' ']).next().unwrap())
        .collect();
    for entry in std::fs::read_dir(common::root().join("src/script")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, _) in text.match_indices("Opts::new(") {
            let rest = text[i + 10..].trim_start();
            if let Some(lit) = rest.strip_prefix('"') {
                let name = &lit[..lit.find('"').unwrap()];
                let head = name.split([':', ' ']).next().unwrap();
                assert!(
                    heads.contains(&head),
                    "{}: Opts::new(\"{name}\", …) has no entry in docs::option_tables",
                    path.display()
                );
            }
        }
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["doc", "gear"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("module [mm]") && text.contains("pressure_angle [deg]"),
        "{text}"
    );
}
