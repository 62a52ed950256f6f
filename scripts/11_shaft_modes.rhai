// Tutorial 11 — shaft bending modes: Timoshenko beam against Euler–Bernoulli.
//
// A 1 m steel shaft of 50 mm diameter on two very stiff radial bearings (pinned ends), held
// axially and torsionally at one end. Its bending frequencies have closed forms:
//   Euler–Bernoulli   ω_n = (nπ/L)² √(EI/ρA)
//   Timoshenko        (ρ²I/κG) ω⁴ − [ρA + ρI k²(1 + E/κG)] ω² + EI k⁴ = 0,  k = nπ/L
// (THEORY.md §C, case C-1). Shear and rotary inertia lower the higher modes: by 1.2 % at n = 2,
// 4.5 % at n = 4 here, and far more on short, thick shafts like the paper's.

let L = 1.0 * m; let d = 50 * mm;
let steel = #{ name: "steel", E: 210*GPa, nu: 0.3, rho: 7850*kg/m**3 };
let box = gearbox();
box.add(shaft(#{ name: "beam", length: L, diameter: d, material: steel, element_length: L / 32 }));
box.bearing("beam", 0*m, #{ radial: 1e14*N_per_m, axial: 1e12*N_per_m });
box.bearing("beam", L, #{ radial: 1e14*N_per_m });
box.brake("beam", 0*m);
let modes = box.modes(12);
print(modes);

// --- the closed forms ----------------------------------------------------------------------------
let E = 210*GPa; let nu = 0.3; let rho = 7850*kg/m**3; let G = E / (2 * (1 + nu));
let A = PI() * d * d / 4; let I = PI() * d * d * d * d / 64;
let kappa = 6 * (1 + nu) / (7 + 6 * nu);                 // Cowper, solid circle (0.886364)
fn timoshenko_hz(n, L, E, G, rho, A, I, kappa) {
    let k = n * PI() / L;
    let a = rho * rho * I / (kappa * G);
    let b = rho * A + rho * I * k * k * (1 + E / (kappa * G));
    let c = E * I * k * k * k * k;
    let w2 = (b - sqrt(b * b - 4 * a * c)) / (2 * a);     // the lower root
    sqrt(w2) / (2 * PI())                                 // √(ω²)/(2π): a frequency
}
let bending = [];
for i in 0..modes.count { if modes.labels[i].contains("bending") { bending.push(modes.frequencies[i]); } }
// Bending modes come in pairs (x and y planes are identical on a round shaft).
for n in 1..=4 {
    let fe = bending[2 * (n - 1)];
    let ft = timoshenko_hz(n, L, E, G, rho, A, I, kappa);
    let feb = (n * PI() / L) ** 2 * sqrt(E * I / (rho * A)) / (2 * PI());
    print(`mode ${n}: FE ${fmt(fe / Hz)} Hz, Timoshenko ${fmt(ft / Hz)} Hz, Euler–Bernoulli ${fmt(feb / Hz)} Hz`);
    // 32 elements: THEORY's C-1 table gives +0.0002, +0.003, +0.014, +0.043 % for n = 1…4; the
    // bearings (1e14 N/m, not infinitely stiff) and the brake change nothing at that level, so
    // 0.1 % bounds the FE error with margin.
    assert_close(fe, ft, 1e-3, `bending mode ${n} vs Timoshenko`);
    assert_close(bending[2 * (n - 1) + 1], fe, 1e-9, `bending mode ${n}: x and y planes`);
}
// THEORY's tabulated Timoshenko frequency of mode 1 (C-1): 101.250 Hz.
assert_close(timoshenko_hz(1, L, E, G, rho, A, I, kappa), 101.250*Hz, 1e-5, "closed form vs THEORY C-1");
modes.plot(0).save("11_first_bending_mode.svg");
