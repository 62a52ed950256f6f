// Tutorial 9 — a two-stage gearbox: three shafts, two meshes, placed by the meshes themselves.
//
// The first stage is the paper's helical pair; the second a spur pair on the intermediate
// shaft, whose line of centres turns 60° from the first. geardyn places each shaft at its
// centre distance along its mesh's line of centres, gives every mesh its own driving sense
// (the intermediate shaft turns backwards), and assembles one model.

let h = #{ module: 3.175*mm, face_width: 26*mm, rack: "A", bore: 30*mm };   // bores: the 30 mm shafts
let s = #{ module: 4*mm, face_width: 30*mm, rack: "A", bore: 30*mm };
let p1 = gear(h + #{ name: "pinion 1", teeth: 28, helix_angle: 20*deg });
let w1 = gear(h + #{ name: "wheel 1", teeth: 53, helix_angle: -20*deg });
let p2 = gear(s + #{ name: "pinion 2", teeth: 21 });
let w2 = gear(s + #{ name: "wheel 2", teeth: 47 });
let stage1 = mesh(p1, w1);
let stage2 = mesh(p2, w2);

fn build(p1, w1, p2, w2, stage1, stage2, element) {
    let box = gearbox();
    for name in ["input", "intermediate", "output"] {
        box.add(shaft(#{ name: name, length: 160*mm, diameter: 30*mm, element_length: element }));
    }
    box.mount(p1, "input", 50*mm);
    box.mount(w1, "intermediate", 50*mm);
    box.mount(p2, "intermediate", 110*mm);
    box.mount(w2, "output", 110*mm);
    for name in ["input", "intermediate", "output"] {
        box.bearing(name, 0*mm, #{ name: `${name} A`, radial: 8e8*N_per_m, axial: 2e8*N_per_m });
        box.bearing(name, 160*mm, #{ name: `${name} B`, radial: 8e8*N_per_m });
    }
    box.connect(stage1);
    box.connect(stage2, #{ psi: 60*deg });
    box.torque("input", 0*mm, 50*Nm);
    box.brake("output", 160*mm);
    box
}
let box = build(p1, w1, p2, w2, stage1, stage2, 10*mm);
print(box);
let st = box.static();
print(st);
let modes = box.modes(10);
print(modes);
st.plot("torque").save("09_two_stage_torque.svg");

// --- checks -------------------------------------------------------------------------------------
// The output brake reacts the input torque times both ratios (statics; 1e-6 for the penalty brake).
assert_close(abs(st.brake_torques[0]), 50.0*Nm * (53.0 / 28.0) * (47.0 / 21.0), 1e-6, "two-stage torque ratio");
// Both meshes carry their share: F_n = T_pinion / (r_b cos β_b) at each stage.
assert_close(st.mesh_force(stage1), 50.0*Nm / (p1.base_radius * cos(stage1.base_helix_angle)), 1e-6, "stage 1 force");
assert_close(st.mesh_force(stage2), 50.0*Nm * 53.0 / 28.0 / p2.base_radius, 1e-6, "stage 2 force");
// Modes converge with mesh refinement: 10 → 5 → 2.5 mm elements, the change shrinks (h²).
let m5 = build(p1, w1, p2, w2, stage1, stage2, 5*mm).modes(10);
let m25 = build(p1, w1, p2, w2, stage1, stage2, 2.5*mm).modes(10);
for i in 0..10 {
    let d1 = abs(modes.frequencies[i] - m5.frequencies[i]);
    let d2 = abs(m5.frequencies[i] - m25.frequencies[i]);
    assert(d2 <= 0.6 * d1 + 1e-6 * m25.frequencies[i], `mode ${i + 1} converges (${fmt(d1)} then ${fmt(d2)})`);
}
