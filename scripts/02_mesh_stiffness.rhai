// Tutorial 2 — mesh stiffness and static transmission error (STE) of the paper's pair.
//
// geardyn's loaded tooth contact analysis cuts the face into slices, gives each slice in
// contact a stiffness from the potential-energy method (Hertz, bending, shear, axial,
// fillet foundation) and shares the load so that Σ k_j·max(δ − g_j, 0) = F at every mesh
// position; the twist of each gear body about its hub turns all its teeth alike, so it is one
// compliance in series with all pairs (THEORY §A.10). The STE is the approach δ along the
// transverse line of action and the mesh stiffness is the paper's eq. 4, k = T / (STE · r_b1).
//
// Choices the paper leaves open: the gear bores are the 20 mm shaft diameter, so each body is
// held at a 10 mm hub radius; 100 N·m on the pinion; the misalignment case is 20 µm across the
// face.

let torque = param("torque", 100 * Nm);
let gear_data = #{ module: 3.175*mm, pressure_angle: 20*deg, face_width: 26*mm, rack: "A", bore: 20*mm };
let pinion = gear(gear_data + #{ name: "pinion", teeth: 28, helix_angle: 20*deg });
let wheel  = gear(gear_data + #{ name: "wheel", teeth: 53, helix_angle: -20*deg });
let pair = mesh(pinion, wheel);

let rigid = pair.ste(#{ torque: torque, label: "rigid shafts" });
let misaligned = pair.ste(#{ torque: torque, misalignment: 20*um, label: "20 µm misalignment" });
print(rigid);
print(misaligned);

plot([rigid, misaligned]).save("02_ste_rigid_vs_misaligned.svg");
rigid.plot("k").save("02_mesh_stiffness.svg");
misaligned.plot("face_load").save("02_face_load_misaligned.svg");
// The STE split by compliance: Hertz, bending, shear, axial, foundation and hub twist of each
// gear (the wheel's 10 mm hub on its 171 mm body is the largest share).
rigid.plot("components").save("02_ste_components.svg");
rigid.to_csv("02_ste.csv");

// ISO 6336-1 method B, the standard's estimate of the same stiffness.
let iso = pair.iso6336();
print(`ISO 6336: c' = ${fmt(iso.c_prime / N_per_mm_um)} N/(mm·µm), c_γα = ${fmt(iso.c_gamma_alpha / N_per_mm_um)} N/(mm·µm), n_E1 = ${iso.n_e1}`);

// --- checks ---------------------------------------------------------------------------------
// Eq. 4 by hand at the first mesh position: k = T / (STE · r_b1) (definition, roundoff only).
assert_close(rigid.k[0], torque / (rigid.curve[0] * pinion.base_radius), 1e-12, "eq. 4");
// Statics: the slice loads at a position add up to the base-tangent force F = T / r_b1
// (the load-sharing equation is solved exactly; 1e-9 allows for the summation).
let loads = misaligned.face_load(10);
let total = 0.0;
for f in loads.to_array() { total += f; }
assert_close(total, torque / pinion.base_radius, 1e-9, "slice loads balance F");
// Without modifications the contact is linear: twice the torque, twice the STE.
let doubled = pair.ste(#{ torque: 2 * torque });
assert_close(doubled.mean, 2 * rigid.mean, 1e-9, "linear STE without gaps");
// A misalignment opens gaps across the face: the flanks must close them, so the mean STE
// rises and the stiffness falls.
assert(misaligned.mean > rigid.mean, "misalignment raises the mean STE");
assert(misaligned.k_mean < rigid.k_mean, "misalignment lowers the secant mesh stiffness");
// The shares of the STE add up to it (an identity of the load sharing, roundoff only), and
// each hub share is the body's twist compliance times F.
let parts = rigid.components;
let sum = 0.0;
for name in parts.keys() { sum += parts[name][10]; }
assert_close(sum, rigid.curve[10], 1e-9, "the STE is the sum of its compliance shares");
// ISO's c′_th models the body as a local foundation under each tooth, without the hub twist,
// so it is compared with the tooth pairs alone: ISO/pairs ≈ 0.74 (THEORY §B and §A.10; ±35 %
// as for the TVMS-1 pair). With the 10 mm hubs' twist in series the PE mesh is about 2.3×
// softer than ISO: the wheel's thin hub, which ISO's solid-disk value does not see.
let ratio = iso.mesh_stiffness / rigid.k_mean_pairs;
print(`ISO/PE: ${fmt(ratio)} against the tooth pairs, ${fmt(iso.mesh_stiffness / rigid.k_mean)} with the hub twist`);
assert(ratio > 0.65 && ratio < 1.35, "ISO 6336 and the PE tooth-pair stiffness agree within 35 %");
assert(rigid.k_mean < rigid.k_mean_pairs, "the hub twist in series softens the mesh");
