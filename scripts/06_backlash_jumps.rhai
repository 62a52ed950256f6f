// Tutorial 6 — backlash, contact loss and the jump.
//
// With backlash the mesh force law has a dead zone: drive contact, no contact, back contact
// (the paper's Table 1). At light load the dynamic transmission error near resonance can exceed
// the static deflection, the teeth separate, and the response jumps: sweeping the speed up and
// down gives two different branches (hysteresis), a softening nonlinearity (Kahraman & Singh 1990).
//
// We drive the model by the STE (displacement excitation, Özgüven–Houser) at a light 10 N·m.

let data = #{ module: 3.175*mm, face_width: 26*mm, rack: "A", bore: 20*mm };
let pair = mesh(gear(data + #{ name: "pinion", teeth: 28 }), gear(data + #{ name: "wheel", teeth: 53 }),
                #{ backlash: 50*um });
let light = 10 * Nm;
let ste = pair.ste(#{ torque: light });
let model = oned(pair, #{ stiffness: ste, excitation: "ste", inertia1: 0.0115*kg*m**2, inertia2: 0.0115*kg*m**2,
                          damping_ratio: 0.03 });
print(model);
let w_res = model.resonance_speed;                    // the pinion speed with f_m = f_n

// Sweep up, then back down, through the primary resonance; each point continues from the last.
let up = linspace(0.55 * w_res, 1.2 * w_res, 27);
let down = [];
for i in 0..up.len() { down.push(up[up.len() - 1 - i]); }
let opts = #{ settle_cycles: 300, measure_cycles: 60, steps_per_mesh: 64 };
let r_up = steady(model, up, opts);
let r_down = steady(model, down, opts);
plot([against_rpm(r_up.force_max), against_rpm(r_down.force_max), against_rpm(r_up.force_min), against_rpm(r_down.force_min)],
     #{ title: "steady-state mesh force, speed up vs down", y_label: "mesh force (N)",
        labels: ["max, up", "max, down", "min, up", "min, down"] })
    .save("06_hysteresis.svg");

// --- checks -------------------------------------------------------------------------------------
// The linear response at resonance would be e/(2ζ) with e the STE harmonic: far above the static
// deflection F/k, so the teeth must separate somewhere in the sweep.
let static_deflection = light / pair.pinion.base_radius / ste.k_mean;
let e1 = ste.harmonics(1)[0].amplitude;
print(`static deflection ${fmt(static_deflection / um)} µm, linear resonant amplitude ${fmt(e1 / (2 * 0.03) / um)} µm`);
assert(e1 / (2 * 0.03) > static_deflection, "resonant amplitude exceeds the static deflection");
assert(r_up.contact_loss_share.max() > 0.0, "contact is lost near resonance");
// Hysteresis: somewhere in the band the two branches differ by more than 20 % of the static force.
let f_static = light / pair.pinion.base_radius;
let largest_gap = 0.0;
let n = up.len();
for i in 0..n {
    let gap = abs(r_up.force_max[i] - r_down.force_max[n - 1 - i]);
    if gap > largest_gap { largest_gap = gap; }
}
print(`largest up/down difference ${fmt(largest_gap)} (static force ${fmt(f_static)})`);
assert(largest_gap > 0.2 * f_static, "up and down sweeps differ inside the hysteresis band");
// Above the band both branches agree (the response is unique there): 1 % of the static force.
assert_close(r_up.force_max[n - 1], r_down.force_max[0], 0.01, "unique response above the hysteresis band");
// The softening jump: the down sweep holds the high branch well below the speed where the up
// sweep jumped onto it (contact loss lowers the effective stiffness).
// (Band 0.875–0.95 of resonance since the gear bodies' hub twist is in series with the mesh,
// THEORY §A.10: the softer mesh has less relative ripple, so the band is narrower; it was
// 0.65–0.95.)
assert(r_down.force_max[n - 1 - 13] > 1.5 * r_up.force_max[13], "down sweep stays on the high branch at 0.875 of resonance");
