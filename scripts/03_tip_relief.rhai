// Tutorial 3 — tip relief against load: the Harris map.
//
// A spur version of the paper's pair. Without modifications the STE jumps each time a tooth
// pair enters or leaves contact. A long linear tip relief on both gears whose amount equals the
// single-pair deflection at the design load removes that jump exactly at that load; at lighter
// loads the relief itself dominates and the STE fluctuates more. Harris's map shows both.

import "std/ste" as ste;

let design = 100 * Nm;
let data = #{ module: 3.175*mm, face_width: 26*mm, rack: "A", bore: 20*mm };
let pair = mesh(gear(data + #{ name: "pinion", teeth: 28 }), gear(data + #{ name: "wheel", teeth: 53 }));

let plain = pair.ste(#{ torque: design, label: "unmodified" });
// The single-pair deflection at the design load (m): the largest STE less the twist of the two
// gear bodies about their hubs, which is the same in single and double contact (THEORY §A.10)
// and so is no part of the step the relief must remove.
let parts = plain.components;
let amount = plain.curve.max() - parts.hub_pinion[0] - parts.hub_wheel[0];
print(`relief amount = ${fmt(amount / um)} µm`);
let relieved = pair.ste(#{ torque: design, label: "long tip relief" } + ste::long_tip_relief(pair, amount));
print(plain);
print(relieved);
plot([plain, relieved]).save("03_ste_with_tip_relief.svg");

let torques = [20*Nm, 40*Nm, 60*Nm, 80*Nm, 100*Nm, 120*Nm, 150*Nm, 200*Nm];
ste::harris_map(pair, torques, [0.0, amount / 2, amount], #{}).save("03_harris_map.svg");

// --- checks ---------------------------------------------------------------------------------
// At its design load the relief takes out most of the fluctuation (the single/double contact
// step disappears): below a fifth of the unmodified peak to peak.
assert(relieved.ptp < 0.2 * plain.ptp, "tip relief smooths the STE at its design load");
// Far below the design load the relief dominates and the STE fluctuates more than unmodified.
let light = design / 5;
let light_plain = pair.ste(#{ torque: light });
let light_relieved = pair.ste(#{ torque: light } + ste::long_tip_relief(pair, amount));
assert(light_relieved.ptp > light_plain.ptp, "far from its design load the relief raises the STE ripple");
// The relief only removes material: the STE (approach) can only grow.
assert(relieved.mean > plain.mean, "relief raises the mean STE");
