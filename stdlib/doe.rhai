//! Design of experiments: parameter grids, run in parallel with `doe`, and a result table.
//!
//! ```rhai
//! import "std/doe" as doe;
//! fn study(p) { let s = pair.ste(#{ torque: p.torque }); #{ torque: p.torque, ptp: s.ptp } }
//! let rows = doe(doe::grid(#{ torque: [50*Nm, 100*Nm, 200*Nm] }), Fn("study"));
//! print(doe::table(rows, ["torque", "ptp"]));
//! ```

/// Every combination of the listed values: grid(#{ a: [1, 2], b: [10, 20] }) gives
/// [#{ a: 1, b: 10 }, #{ a: 1, b: 20 }, #{ a: 2, b: 10 }, #{ a: 2, b: 20 }] (keys in name order).
fn grid(levels) {
    let cases = [#{}];
    for key in levels.keys() {
        let next = [];
        for c in cases {
            for v in levels[key] {
                let d = c;
                d[key] = v;
                next.push(d);
            }
        }
        cases = next;
    }
    cases
}

/// `text` padded with spaces to `width` characters, and at least one space after it.
fn pad(text, width) {
    let s = text;
    while s.len() < width { s += " "; }
    if text.len() >= width { s += " "; }
    s
}

/// A text table of result maps, one row per result, the given columns (numbers with 4
/// significant digits, quantities with their unit).
fn table(rows, columns) {
    let out = "";
    for c in columns { out += pad(c, 14); }
    out += "\n";
    for r in rows {
        for c in columns {
            let v = r[c];
            if type_of(v) == "f64" || type_of(v) == "i64" || type_of(v) == "quantity" { out += pad(fmt(v), 14); } else { out += pad(`${v}`, 14); }
        }
        out += "\n";
    }
    out
}
