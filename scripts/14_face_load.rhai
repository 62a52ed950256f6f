// Tutorial 14 — the face-load distribution and the mesh tilt under misalignment, in 3D.
//
// Tutorial 8 fed the shafts' static deflection into the tooth contact (the LTCA "with flexible
// shafts"): the 3D model there had one mesh spring at the face centre, which the gears can tilt
// against without resistance. Here the mesh itself is cut into slice springs across the face
// (`slices: n`, THEORY.md §D.6), each tied to both gears at its own axial position: the mesh
// now has a tilt stiffness, the shafts and the mesh share the tilt, and the load distribution
// across the face comes straight out of the 3D statics and the 3D run.

let torque = param("torque", 100 * Nm);
let n = param("slices", 10);
import "std/paper" as paper;
let pair = paper::pair(50*um);
let box = paper::gearbox(pair, torque, #{});
let b = pair.face_width;

// --- statics: the load across the face -------------------------------------------------------
// Aligned gears (the shafts bend under load and tilt the gears: the load goes to the low-z end),
// a 10 µm lead correction that opens the low-z end against that tilt, and the same with 3 µm of
// lead crowning on top.
let aligned = box.face_load(pair, #{ slices: n });
let skewed = box.face_load(pair, #{ slices: n, misalignment: -10*um });
let crowned = box.face_load(pair, #{ slices: n, misalignment: -10*um, crowning: 3*um });
for c in [["aligned", aligned], ["misaligned 10 µm", skewed], ["misaligned + crowned", crowned]] {
    let f = c[1];
    print(`${c[0]}: load centroid ${fmt((f.centroid - 0.5 * b) / mm)} mm off the face centre, tilt ${fmt(f.tilt / rad / 1e-6)} µrad, ${f.in_contact} of ${n} slices in contact`);
}

// The LTCA with the flexible shafts' misalignment (tutorial 8), averaged over a mesh period and
// gathered into the same n slices, as shares of the total load.
let ltca_slices = 50;
let flexible = box.ste(pair, #{ torque: torque, shafts: "flexible", slices: ltca_slices });
let per = ltca_slices / n;
let sum = flexible.face_load(0);
for i in 1..flexible.k.len { sum = sum + flexible.face_load(i); }
let lt = sum.to_array();
let ltca = [];
for j in 0..n {
    let s = 0.0;
    for q in 0..per { s += lt[j * per + q]; }
    ltca.push(s);
}
let share = |a| { let t = 0.0; for v in a { t += v; } a.map(|v| v / t) };
let z = aligned.load.x.to_array().map(|v| v / mm);
let sliced_share = share.call(aligned.load.to_array());
let ltca_share = share.call(ltca);
plot([series(z, sliced_share, #{ name: "sliced 3D statics", x_name: "face position z", x_unit: "mm" }),
      series(z, ltca_share, #{ name: "LTCA, flexible-shaft misalignment", x_name: "face position z", x_unit: "mm" }),
      series(z, share.call(skewed.load.to_array()), #{ name: "sliced, 10 µm lead correction", x_name: "face position z", x_unit: "mm" }),
      series(z, share.call(crowned.load.to_array()), #{ name: "sliced, lead correction + 3 µm crowning", x_name: "face position z", x_unit: "mm" })],
     #{ title: "Load share per slice across the face (100 N·m)", y_label: "share of the mesh load (–)" }).save("14_face_load.svg");

// --- a short run-up: the dynamic face load ------------------------------------------------------
// 1000 → 6000 rpm in 0.5 s on the reduced model with the lead correction, every slice's load,
// the load centroid, the mesh moment and the tilt recorded.
// The mesh law is the rigid-shaft STE (the aligned LTCA); the slices add the tilt themselves.
let rigid = box.ste(pair, #{ torque: torque, shafts: "rigid" });
let sweep = runup(1000*rpm, 6000*rpm, 0.5*s);
let run = box.simulate(sweep, #{ stiffness: rigid, slices: n, misalignment: -10*um, reduction: modes(30), damping_ratio: 0.02,
                                 mesh_damping_ratio: 0.05, every: 8,
                                 probes: [#{ mesh: "pinion/wheel", quantity: "slice_load" },
                                          #{ mesh: "pinion/wheel", quantity: "load_centroid" },
                                          #{ mesh: "pinion/wheel", quantity: "mesh_moment" },
                                          #{ mesh: "pinion/wheel", quantity: "tilt" }] });
print(run);
let centroid = run.probe("load centroid `pinion/wheel`");
let rpm_axis = run.speed.to_array().map(|w| w / rpm);
plot(series(rpm_axis, centroid.to_array().map(|v| (v - 0.5 * b) / mm), #{ name: "load centroid − face centre", unit: "mm", x_name: "input speed", x_unit: "rpm" }),
     #{ title: "Dynamic load centroid over the run-up (10 µm lead correction)" }).save("14_centroid_vs_speed.svg");

// --- checks -------------------------------------------------------------------------------------
// The slice loads carry the mesh force: F_n = T/(r_b1 cos β_b) (torque balance; 1e-6 covers
// the brake's penalty compliance, as in tutorial 8).
let total = 0.0;
for v in aligned.load.to_array() { total += v; }
assert_close(total, torque / (pair.pinion.base_radius * cos(pair.base_helix_angle)), 1e-6, "Σ slice loads = normal mesh force");
// The sliced statics against the LTCA, slice by slice. The slice springs carry the tooth pairs'
// stiffness and the gear bodies' hub twist (THEORY.md §A.10) sits in series with all of them —
// it moves the whole face alike and gives no tilt (THEORY.md §D.6) — as in the LTCA. Fed with
// the sliced statics' own tilt (misalignment −τ·b) the LTCA gives the same load shares to
// 0.01 (a tenth of a share; what is left is the LTCA's phase-dependent slice stiffness of the
// helical contact lines against the uniform slices).
let own = pair.ste(#{ torque: torque, slices: ltca_slices, misalignment: -aligned.tilt * b });
let sum_own = own.face_load(0);
for i in 1..own.k.len { sum_own = sum_own + own.face_load(i); }
let lo = sum_own.to_array();
let own_ltca = [];
for j in 0..n {
    let s = 0.0;
    for q in 0..per { s += lo[j * per + q]; }
    own_ltca.push(s);
}
let own_share = share.call(own_ltca);
let worst = |x, y| { let w = 0.0; for j in 0..n { w = max(w, abs(x[j] - y[j])); } w };
print(`largest share difference, sliced statics against the LTCA at the same tilt: ${fmt(worst.call(sliced_share, own_share))}`);
assert(worst.call(sliced_share, own_share) < 0.01, "the sliced statics and the LTCA at the same tilt agree on the face load");
// The flexible-shaft LTCA takes the tilt of the single-spring statics, which has no mesh tilt
// stiffness (17.9 µm against the sliced b·τ ≈ 10.5 µm): its load is more skewed, by what that
// larger tilt makes in the LTCA itself (the two LTCA runs against each other), to 0.01.
let flex_gap = worst.call(sliced_share, ltca_share);
print(`largest share difference, sliced statics against the flexible-shaft LTCA: ${fmt(flex_gap)}; sliced tilt × b ${fmt(-aligned.tilt * b / um)} µm`);
assert(abs(flex_gap - worst.call(ltca_share, own_share)) < 0.01, "the flexible-shaft LTCA differs by its larger tilt");
assert(sliced_share[0] > sliced_share[n - 1] && ltca_share[0] > ltca_share[n - 1], "both load the same end of the face");
// A gap that opens the low-z end moves the centroid towards the high-z end.
assert(skewed.centroid > aligned.centroid, "the lead correction moves the load towards the closed end");
// Symmetric crowning with every slice in contact leaves the moment and the total, hence the
// centroid, where they were (Σ k_j C_j ζ_j = 0 by symmetry; roundoff, 1e-9), but unloads both
// face ends.
assert(crowned.in_contact == n, "3 µm of crowning keeps every slice in contact");
assert_close(crowned.centroid, skewed.centroid, 1e-9, "crowning keeps the centroid while all slices touch");
let ends = |f| { let a = f.load.to_array(); a[0] + a[a.len() - 1] };
assert(ends.call(crowned) < ends.call(skewed), "crowning unloads the face ends");
// Slow speeds are quasi-static: over the first 5 % of the run the dynamic centroid stays within
// 0.5 mm of the static one (the 5 % band is below the first resonance; 0.5 mm is 2 % of the face).
let n5 = centroid.len / 20;
for i in 1..n5 { assert_close(centroid[i], skewed.centroid, 0.5*mm / skewed.centroid, "quasi-static centroid"); }
