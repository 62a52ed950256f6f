// Tutorial 5 — the single-degree-of-freedom gear model and its resonances.
//
// The paper's 1D model (its eq. 3): both gears as rigid inertias coupled by the mesh spring
// along the line of action,  m_eq·ẍ + c·ẋ + k(φ)·x = T/r_b1,  m_eq = I1·I2/(I1·r_b2² + I2·r_b1²).
// The time-varying mesh stiffness k(φ) excites it at the mesh frequency f_m = z1·n/60. A run-up
// rings where f_m = f_n (primary resonance) and, more weakly, where 2·f_m = f_n and 3·f_m = f_n
// (superharmonics at 1/2 and 1/3 of the resonance speed).

let data = #{ module: 3.175*mm, face_width: 26*mm, rack: "A", bore: 20*mm };
let pair = mesh(gear(data + #{ name: "pinion", teeth: 28, helix_angle: 20*deg }),
                gear(data + #{ name: "wheel", teeth: 53, helix_angle: -20*deg }));
let ste = pair.ste(#{ torque: 100*Nm });

// The paper's inertias (Table 2): 0.0115 kg·m² for both gears; 5 % damping on the mean stiffness.
let inertia = 0.0115 * kg*m**2;
let model = oned(pair, #{ stiffness: ste, inertia1: inertia, inertia2: inertia, damping_ratio: 0.05 });
print(model);

// --- the natural frequency by hand -----------------------------------------------------------
let rb1 = pair.pinion.base_radius;
let rb2 = pair.wheel.base_radius;
let m_eq = inertia * inertia / (inertia * rb2 * rb2 + inertia * rb1 * rb1);   // a mass
// √(k/m) is an angular frequency (1/s); one cycle is 2π of it.
let f_n = sqrt(ste.k_mean / m_eq) / (2.0 * PI());
let n_res = f_n / 28 * rev;                          // pinion speed with f_m = f_n: one revolution per 28 mesh cycles
print(`f_n = ${fmt(f_n / Hz)} Hz; primary resonance at ${fmt(n_res)}, superharmonics at ${fmt(n_res / 2)} and ${fmt(n_res / 3)}`);
assert_close(model.equivalent_mass, m_eq, 1e-12, "equivalent mass");
assert_close(model.natural_frequency, f_n, 1e-9, "natural frequency");

// --- a run-up through all three ----------------------------------------------------------------
let r = model.simulate(runup(1000*rpm, 8000*rpm, 6*s));
print(r);
r.plot("envelope").save("05_runup_envelope.svg");
let peak = r.envelope("force_max");

// The envelope peaks near the primary resonance. Tolerance 4 %: the TVMS itself shifts the
// parametric resonance up by about 1 % (its mean is not its effective stiffness), and a
// run-up passes the peak late by a fraction of the half-power band (ζ = 5 %).
assert_close(peak.x_at_max(), n_res, 0.04, "primary resonance speed");
// Superharmonics: local peaks in the bands around n_res/2 and n_res/3, weaker than the primary.
let half = peak.slice_x(0.4 * n_res, 0.6 * n_res);
assert_close(half.x_at_max(), n_res / 2, 0.06, "2nd superharmonic (f_m = f_n/2)");
let third = peak.slice_x(0.28 * n_res, 0.39 * n_res);
assert_close(third.x_at_max(), n_res / 3, 0.06, "3rd superharmonic (f_m = f_n/3)");
assert(half.max() < peak.max() && third.max() < peak.max(), "the primary resonance is the strongest");
// Far below resonance the mesh force is quasi-static: its mean is T/r_b1 (1 % for the TVMS ripple).
let slow = r.mesh_force.slice_x(0.0, 0.2*s);
assert_close(slow.mean(), 100.0*Nm / rb1, 0.01, "quasi-static mean force");
