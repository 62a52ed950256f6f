// Tutorial 8 — the paper's gearbox in 3D: modes, statics, and the STE with flexible shafts.
//
// Two solid 20 mm steel shafts (Timoshenko beams), each carrying one gear 40 mm from its near
// bearing, the helical pair of the paper, four bearings, 100 N·m in and a brake at the output.
// The paper leaves the span and the bearings open: we take 120 mm shafts with bearings at both
// ends, radial 5e8 N/m each, and axial 1e8 N/m on the bearing at position 0 of each shaft.
//
// Under load the shafts bend and tilt the gears: the mesh is misaligned in the plane of action
// and the load moves to one end of the face. Feeding that misalignment back into the tooth
// contact gives the paper's "STE with flexible shafts".

let torque = param("torque", 100 * Nm);
import "std/paper" as paper;       // the gearbox above, built once for every study
let pair = paper::pair(50*um);
let pinion = pair.pinion;
let box = paper::gearbox(pair, torque, #{});
print(box);

let modes = box.modes(12);
print(modes);
modes.plot(0).save("08_mode_1.svg");
let st = box.static();
print(st);
st.plot("deflection").save("08_static_deflection.svg");
st.plot("torque").save("08_shaft_torque.svg");

let rigid = box.ste(pair, #{ torque: torque, shafts: "rigid" });
let flexible = box.ste(pair, #{ torque: torque, shafts: "flexible" });
print(rigid);
print(flexible);
plot([rigid, flexible], #{ title: "STE with rigid and flexible shafts (paper Fig. 7)" }).save("08_ste_rigid_vs_flexible.svg");
flexible.plot("face_load").save("08_face_load_flexible.svg");

// --- checks -------------------------------------------------------------------------------------
// Torque balance through the ratio: the brake reacts T·z2/z1 (helical force components do no
// net work in torsion; 1e-6 covers the brake's penalty compliance).
assert_close(abs(st.brake_torques[0]), torque * 53.0 / 28.0, 1e-6, "brake torque = T·z2/z1");
// The mesh forces are internal: the bearing reactions of both shafts sum to zero in x, y, z.
let sx = 0.0; let sy = 0.0; let sz = 0.0;
for r in st.reactions { sx += r.fx; sy += r.fy; sz += r.fz; }
let f = st.mesh_force(pair);
assert_close(sx / f, 0.0, 1e-9, "Σ bearing Fx"); assert_close(sy / f, 0.0, 1e-9, "Σ bearing Fy");
assert_close(sz / f, 0.0, 1e-9, "Σ bearing Fz");
// The normal mesh force carries the torque: F_n = T / (r_b1 cos β_b) (statics, roundoff).
assert_close(f, torque / (pinion.base_radius * cos(pair.base_helix_angle)), 1e-6, "normal mesh force");
// Flexible shafts misalign the mesh, so the STE rises and its ripple grows.
assert(flexible.mean > rigid.mean && flexible.ptp > rigid.ptp, "flexible shafts raise the STE");
// Mesh convergence: halving the element length moves the 12 lowest frequencies by < 0.3 %
// (Timoshenko elements converge like h²: in THEORY.md's C-1 case the third mode is +0.34 %
// off at 8 elements per span and +0.063 % at 16; 5 mm elements give 24 per 120 mm shaft).
let fine = paper::gearbox(pair, torque, #{ element_length: 2.5*mm }).modes(12);
for i in 0..12 {
    assert_close(modes.frequencies[i], fine.frequencies[i], 3e-3, `mode ${i + 1} converged`);
}

// --- Campbell diagram: where a run-up from 1000 to 15000 rpm will ring -----------------------
let cd = box.campbell(#{ speeds: [1000*rpm, 15000*rpm], modes: 12, mesh_harmonics: 2, f_max: 15000*Hz });
cd.save("08_campbell.svg");
for c in cd.crossings {
    if c.order >= 28.0 { print(`mesh order ${c.order}× crosses mode ${c.mode + 1} at ${fmt(c.speed)} (${fmt(c.frequency)})`); }
}
// Count check: the 28× line sweeps 28·1000/60 … 28·15000/60 Hz, so it must cross exactly the
// modes whose (speed-independent, no gyroscopics) frequency lies in that band.
let expected = 0;
for f in modes.frequencies { if f > 28 * (1000*rpm / rev) && f < 28 * (15000*rpm / rev) { expected += 1; } }
let found = 0;
for c in cd.crossings { if c.order == 28.0 { found += 1; } }
assert_close(found, expected, 0.0, "28× crossings = modes inside the swept mesh-frequency band");

// --- bearing stiffness from bearing geometry ---------------------------------------------------
// Our 5e8 N/m is a stiff choice; std/bearings estimates real ones. The estimate (Stribeck load
// share + Hertz contact) reproduces an ISO/TS 16281 example: Z = 6, D_w = 11.1 mm, d_m = 43.5 mm,
// r_i = 5.772 mm, r_e = 5.883 mm, E = 210 GPa, 1000 N → 16.9905 µm (1 % for the two closed-form
// fits; they give 16.937 µm).
import "std/bearings" as brg;
let ex = ball_bearing(#{ balls: 6, ball_diameter: 11.1*mm, pitch_diameter: 43.5*mm,
                         inner_groove_radius: 5.772*mm, outer_groove_radius: 5.883*mm, load: 1000*N,
                         material: #{ name: "bearing steel", E: 210*GPa, nu: 0.3, rho: 7850*kg/m**3 } });  // the example's E
assert_close(1.5 * 1000.0*N / ex.radial, 16.9905*um, 0.01, "ball-bearing deflection vs ISO/TS 16281 example");
let r_in = 0.0;
for r in st.reactions { if r.name == "input A" { r_in = sqrt(r.fx * r.fx + r.fy * r.fy); } }
print(`an SKF 6205 carrying the ${fmt(r_in)} of bearing "input A" is ${fmt(brg::skf_6205(r_in).radial)} radially`);
