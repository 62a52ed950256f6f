// Tutorial 12 — a tolerance study as a batch: misalignment × tip relief × torque on the paper pair.
//
// Tutorial 10 ran its cases with `doe` in one process. A tolerance study grows past one machine:
// thousands of cases, each a process of its own, on a cluster. This script is both:
//
//   geardyn run scripts/12_batch_tolerances.rhai         every case of 12_batch_cases.csv in-process (doe)
//   geardyn batch plan scripts/12_batch_tolerances.rhai --cases scripts/12_batch_cases.csv --dir run12
//   geardyn batch run --local --dir run12                one process per case, records in run12/records/
//   geardyn batch submit --slurm --dir run12             the same cases as a SLURM job array
//   geardyn batch merge --dir run12 --plot misalignment,dynamic_factor
//
// In a batch case (`batch_case()` ≥ 0) the script computes the one case whose columns arrive as
// `--set` values (`misalignment`, `relief`, `torque`) and returns its results: that map is the
// case's record. The test suite checks that the merged batch results equal the `doe` results
// below bit for bit.

// One case: the LTCA of the misaligned, relieved pair at its torque, then a 1D run-up through
// the mesh resonance with that stiffness. Each case builds its own pair (doe runs cases on
// several threads that share nothing).
fn study(c) {
    import "std/ste" as ste_lib;
    let pair = paper_pair(50*um);
    let opts = #{ torque: c.torque, misalignment: c.misalignment };
    if c.relief > 0.0 { opts += ste_lib::long_tip_relief(pair, c.relief); }
    let ste = pair.ste(opts);
    let model = oned(pair, #{ stiffness: ste, inertia1: 0.0115*kg*m**2, inertia2: 0.0115*kg*m**2, damping_ratio: 0.05 });
    // Through the primary resonance, f_n/z1 revolutions per second (tutorial 5), from 0.7 to
    // 1.3 times it.
    let n_res = model.natural_frequency / 28.0 * rev;
    let r = model.simulate(runup(0.7 * n_res, 1.3 * n_res, 0.4*s), #{ steps_per_mesh: 128 });
    #{ ste_mean: ste.mean, ste_ptp: ste.ptp, k_mean: ste.k_mean, dynamic_factor: r.dynamic_factor,
       resonance_rpm: n_res / rpm, peak_rpm: r.envelope("force_max").x_at_max() / rpm }
}

if batch_case() >= 0 {
    // A batch case: the table's columns are this run's parameters.
    return study(#{ misalignment: misalignment, relief: relief, torque: torque });
}

// In-process: the same table, every case with doe.
import "std/doe" as doe_lib;
let cases = read_cases("12_batch_cases.csv");
let rows = doe(cases, Fn("study"));
let shown = [];
for i in 0..cases.len() {
    let c = cases[i]; let r = rows[i];
    shown.push(#{ mis_um: c.misalignment / um, relief_um: c.relief / um, torque: c.torque,
                  ste_ptp_um: r.ste_ptp / um, k_mean: r.k_mean, dyn_factor: r.dynamic_factor });
}
print(doe_lib::table(shown, ["mis_um", "relief_um", "torque", "ste_ptp_um", "k_mean", "dyn_factor"]));
// The design map at 150 N·m: dynamic factor against misalignment, one curve per tip relief.
// The finding of this tolerance study: the 15 µm relief sized for 150 N·m all but removes the
// STE ripple of the aligned pair (0.05 µm, dynamic factor 1.007), but 10 µm of misalignment
// brings the ripple back (1.6 µm, dynamic factor 1.34): a relief is only as good as the
// alignment it was designed for.
let curves = [];
for relief in [0.0, 5.0, 10.0, 15.0] {
    let x = []; let y = [];
    for s in shown { if abs(s.relief_um - relief) < 1e-9 && s.torque == 150*Nm { x.push(s.mis_um); y.push(s.dyn_factor); } }
    assert(x.len() == 4, "four misalignments per relief");
    curves.push(series(x, y, #{ name: `relief ${relief} µm`, unit: "", x_name: "misalignment", x_unit: "µm" }));
}
plot(curves, #{ title: "dynamic factor at 150 N·m", y_label: "dynamic factor" }).save("12_dynamic_factor_map.svg");

let find = |m, r, t| {
    let i = 0;
    for c in cases {
        if c.misalignment == m && c.relief == r && c.torque == t { return i; }
        i += 1;
    }
    -1
};

// --- checks -------------------------------------------------------------------------------------
assert(cases.len() >= 32, "at least 32 cases");
// doe gives exactly what a sequential call gives (each case is independent, the engine is
// deterministic), and so does a batch process: tests/batch.rs compares the merged records.
let k = find.call(20*um, 10*um, 150*Nm);
assert_close(study(cases[k]).dynamic_factor, rows[k].dynamic_factor, 0.0, "doe = sequential");
// Each run-up peaks at its primary resonance, within 4 % of 60·f_n/z1 (as in tutorial 7).
for r in rows { assert_close(r.peak_rpm, r.resonance_rpm, 0.04, "resonance speed of the run-up"); }
// Misalignment opens a gap growing linearly across the face, 0 → f (normal); while the whole
// face stays in contact the flanks close its mean, f/2, on top of the aligned approach:
// ΔSTE = f/(2·cos β_b) along the transverse line of action, up to how the slice stiffnesses
// weight the gap across the face (measured 2.5e-5 relative here; 1e-3 leaves margin).
let a0 = rows[find.call(0*um, 0*um, 150*Nm)];
let a1 = rows[find.call(10*um, 0*um, 150*Nm)];
let cos_bb = cos(paper_pair(50*um).base_helix_angle);
assert_close(a1.ste_mean - a0.ste_mean, 10*um / (2.0 * cos_bb), 1e-3, "mean STE rise from 10 µm misalignment");
// A tolerance study's finding: misalignment lowers the mean mesh stiffness at every relief.
for r in [0*um, 5*um, 10*um, 15*um] {
    assert(rows[find.call(30*um, r, 150*Nm)].k_mean < rows[find.call(0*um, r, 150*Nm)].k_mean,
           "misalignment lowers the mesh stiffness");
}
rows
