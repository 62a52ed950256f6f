// Tutorial 7 — the paper's 1D run-up: 1000 → 15000 rpm in 10 s.
//
// The paper's first model with its inertias (I1 = I2 = 0.0115 kg·m²), the TVMS from the STE of
// the 28/53 helical pair (eq. 4), backlash 50 µm, 5 % damping, 100 N·m (the paper leaves torque,
// backlash and damping open: these are our choices). 32 steps per mesh period at 15000 rpm:
// 2.24 million steps, a fraction of a second.

let torque = param("torque", 100 * Nm);
let data = #{ module: 3.175*mm, pressure_angle: 20*deg, face_width: 26*mm, rack: "A", bore: 20*mm };
let pair = mesh(gear(data + #{ name: "pinion", teeth: 28, helix_angle: 20*deg }),
                gear(data + #{ name: "wheel", teeth: 53, helix_angle: -20*deg }), #{ backlash: 50*um });
let ste = pair.ste(#{ torque: torque });
let model = oned(pair, #{ stiffness: ste, inertia1: 0.0115*kg*m**2, inertia2: 0.0115*kg*m**2, damping_ratio: 0.05 });
let r = model.simulate(runup(1000*rpm, 15000*rpm, 10*s), #{ steps_per_mesh: 32 });
print(model);
print(r);
r.plot("envelope").save("07_paper_1d_envelope.svg");
r.mesh_force.slice_x(4*s, 5*s).rename("mesh force", "N").to_csv("07_mesh_force_4_to_5s.csv");

// --- checks -------------------------------------------------------------------------------------
// The mean force over the run is the static force T/r_b1: the dynamic part averages out
// (0.5 %: the response is not symmetric about the mean near resonance).
assert_close(r.mesh_force.mean(), torque / pair.pinion.base_radius, 0.005, "mean mesh force");
// 32 steps per mesh period at 15000 rpm: Δt = 60/(32·28·15000) s, exactly.
assert_close(r.step, 60.0 / (32.0 * 28.0 * 15000.0) * s, 1e-12, "time step");
// The dynamic factor peaks at the primary resonance, within 4 % of f_n/z1 revolutions per
// second (see tutorial 5).
let peak_speed = r.envelope("force_max").x_at_max();
assert_close(peak_speed, model.natural_frequency / 28.0 * rev, 0.04, "resonance speed of the run-up");
assert(r.dynamic_factor > 1.1, "the resonance raises the mesh force above static");
