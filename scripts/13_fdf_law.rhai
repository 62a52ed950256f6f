// Tutorial 13 — the force–deflection law (FDF) against the secant law, on the paper's
// misaligned case (case 2: the STE with the flexible shafts' misalignment).
//
// The paper's eq. 4 turns the STE at one torque into a stiffness k = T/(STE·r_b1): the secant
// of the force–deflection curve through the origin. When the STE depends on the load — here the
// misaligned contact spreads across the face as the load grows — the mesh is much stiffer for
// the small motions about the operating load (the tangent dF/dδ) than the secant says. The FDF
// law uses the STE table over torques itself as the mesh force F(δ, φ) (THEORY.md §A.9): at
// each phase piecewise linear in the approach δ through the origin and one knot per row.

import "std/paper" as paper;
let torque = param("torque", 100 * Nm);
let pair = paper::pair(50*um);
let box = paper::gearbox(pair, torque, #{});

// The STE with flexible shafts at the operating torque (the paper's case 2), and the table over
// torques with that misalignment held on every row: the mesh's own force–deflection there.
let ste = box.ste(pair, #{ torque: torque, shafts: "flexible" });
let table = box.ste_table(pair, #{ torques: [25*Nm, 50*Nm, 75*Nm, 100*Nm, 150*Nm, 200*Nm, 300*Nm, 400*Nm], torque: torque });
print(ste);
print(table);

// Three laws, the same 1D model (Table 2's inertias, 5 % damping, 50 µm backlash).
let inertia = 0.0115 * kg*m**2;
let base = #{ torque: torque, inertia1: inertia, inertia2: inertia, damping_ratio: 0.05 };
let secant  = oned(pair, base + #{ stiffness: ste });
let tangent = oned(pair, base + #{ stiffness: table, law: "tangent" });
let fdf     = oned(pair, base + #{ stiffness: table, law: "fdf" });
print(secant);
print(fdf);
// A damping ratio is taken on the model's mean stiffness: the secant's for eq. 4, the tangent's
// (the stiffness of the mode) for the FDF. With the secant model's damping coefficient instead
// the FDF is less damped: that is the comparison of issue 12 (about 6470 N at 4452 rpm).
let fdf_c = oned(pair, #{ torque: torque, inertia1: inertia, inertia2: inertia, stiffness: table,
                         law: "fdf", damping: secant.damping_coefficient });

let sweep = runup(1000*rpm, 15000*rpm, 10*s);
let results = #{};
let curves = [];
for c in [["secant", secant], ["tangent", tangent], ["fdf", fdf], ["fdf_c", fdf_c]] {
    let r = c[1].simulate(sweep, #{ record: ["envelopes"] });
    let peak = r.envelope("force_max");
    results[c[0]] = #{ force: peak.max(), speed: peak.x_at_max(), df: r.dynamic_factor };
    curves.push(against_rpm(peak));
}
plot(curves, #{ title: "Case 2 run-up: largest mesh force per mesh cycle", y_label: "mesh force (N)",
                labels: ["secant (eq. 4)", "tangent at 100 N·m", "force–deflection (FDF)",
                         "FDF, the secant's damping coefficient"] })
    .save("13_fdf_runup.svg");

// The FDF curve climbs slowly, jumps up near 4450 rpm and decays slowly above: the swing reaches
// the soft, nearly unloaded end of the law, a softening nonlinearity (tutorial 6), so its peak
// depends on the sweep rate and on the damping, unlike the linear laws' symmetric peaks.

// The law itself at two phases: the secant line through the operating point and the FDF knots.
let f0 = table.fdf_at(0.0);
let f_half = table.fdf_at(0.5);
plot([f0, f_half], #{ title: "force–deflection law of the misaligned mesh", y_label: "mesh force (N)",
                      labels: ["φ = 0", "φ = 0.5"] }).save("13_fdf_law.svg");

print("");
print("law       peak force   at          dynamic factor");
for name in ["secant", "tangent", "fdf", "fdf_c"] {
    let v = results[name];
    print(`${name}   ${fmt(v.force)}   ${fmt(v.speed)}   ${fmt(v.df)}`);
}

// --- checks -------------------------------------------------------------------------------------
// The FDF's stiffness for small motions about the operating load is the tangent: the FDF model's
// mean stiffness (its mean tangent at 100 N·m) is the tangent law's, exactly (the same numbers).
assert_close(fdf.mean_stiffness, tangent.mean_stiffness, 1e-12, "FDF mean stiffness = tangent");
// Misaligned, the contact spreads with load: the tooth pairs' tangent is about twice their
// secant (issue 12: 2.73e8 against 1.35e8 N/m); the bodies' hub twist (THEORY.md §A.10) is a
// linear compliance in series with both, which brings the ratio down to about 1.4 here.
assert(tangent.mean_stiffness > 1.3 * secant.mean_stiffness, "the tangent is well above the secant");
// The resonance follows the stiffness the dynamics sees. The linear laws peak at their own
// 60·f_n/z1 (within 5 %). The FDF's swing (±3400 N about 2267 N) spans the curve from nearly
// unloaded, where it is soft, to 250 N·m: its resonance lies between the secant's and the
// tangent's, well above the secant's (measured 4475 rpm against 3500 and 4924).
let speed_tangent = tangent.natural_frequency / 28.0 * rev;
assert_close(results.tangent.speed, speed_tangent, 0.05, "tangent resonance");
assert_close(results.secant.speed, secant.natural_frequency / 28.0 * rev, 0.05, "secant resonance");
assert(results.fdf.speed > 1.15 * results.secant.speed && results.fdf.speed < speed_tangent,
       "the FDF resonance lies between the secant's and the tangent's");
// Dynamic factor ordering: the FDF, stiffer than the secant and nonlinear, carries the largest
// dynamic force; less damping (the secant's coefficient on a stiffer mode) raises it further.
assert(results.fdf.df > results.secant.df && results.fdf.df > results.tangent.df,
       "the FDF peak force exceeds the linear laws'");
assert(results.fdf_c.df > results.fdf.df, "less damping, a larger peak");
// The table's rows reach 400 N·m, above the run's peak force: no extrapolation warning.
assert(results.fdf.force * pair.pinion.base_radius < 400*Nm, "the run stays inside the table");
// With the misalignment following the load on each row (no `torque` given), gaps and loads
// scale together and the STE is proportional to the torque: every row has the same secant
// stiffness, and the FDF of such a table is the secant law.
let following = box.ste_table(pair, #{ torques: [50*Nm, 100*Nm, 200*Nm] });
let k_means = [];
for t in following.torques { k_means.push(following.k_at(t).mean()); }
assert_close(k_means[0], k_means[2], 1e-6, "load-following misalignment: STE ∝ torque");
