//! The paper case's 3D model reduction against the full model (issue 6: "the reduced model
//! matches the full one"). The study (`scripts/paper_case.rhai`) integrates a pseudo-modal basis
//! of 40 modes; here the same gearbox runs a short sweep through its mesh resonance with the
//! full model and with that basis, and the mesh forces must agree.

mod common;

const STUDY: &str = r#"
import "std/paper" as paper;
let pair = paper::pair(50*um);
let box = paper::gearbox(pair, 100*Nm, #{});
let ste = box.ste(pair, #{ torque: 100*Nm, shafts: "rigid" });
// Through the 3D mesh resonance (about 8400 rpm since the gear bodies' hub twist is in series
// with the mesh, THEORY §A.10; it was 10 100): 7400 → 9400 rpm in 0.3 s.
let sweep = runup(7400*rpm, 9400*rpm, 0.3*s);
let opts = #{ stiffness: ste, damping_ratio: 0.02, mesh_damping_ratio: 0.05 };
let full = box.simulate(sweep, opts);
let reduced = box.simulate(sweep, opts + #{ reduction: modes(40) });
print(full); print(reduced);
// 40 modes reach 37 kHz, far above the 4.4 kHz mesh frequency and its 2nd harmonic: the
// truncated modes respond quasi-statically, which the static corrections carry. The peak and
// the RMS of the mesh force then agree to well within 1 % (DESIGN.md §6's target).
assert_close(reduced.mesh_force.max(), full.mesh_force.max(), 0.01, "peak mesh force, 40 modes vs full");
assert_close(reduced.mesh_force.rms(), full.mesh_force.rms(), 0.01, "RMS mesh force, 40 modes vs full");
assert_close(reduced.dynamic_factor, full.dynamic_factor, 0.01, "dynamic factor, 40 modes vs full");
"#;

#[test]
fn pseudo_modal_40_modes_match_the_full_paper_gearbox_through_resonance() {
    let dir = common::scratch("paper-reduction");
    let file = dir.join("reduction.rhai");
    std::fs::write(&file, STUDY).unwrap();
    let ctx = common::quiet_context(&dir, &dir);
    if let Err(e) = geardyn::script::run_file(&ctx, &file) {
        panic!("{e}");
    }
}

const ROTORS: &str = r#"
import "std/paper" as paper;
let pair = paper::pair(50*um);
let kc = 1e4*Nm_per_rad;
let i_add = 0.0115*kg*m**2;
let opts = #{ drive_inertia: i_add, load_inertia: i_add, coupling: kc, shaft_modulus: 2e14*Pa,
              k_radial: 1e12*N_per_m, k_axial: 1e12*N_per_m };
let box = paper::gearbox(pair, 100*Nm, opts);
// The rigid rotor of each shaft: the added inertia, the blank and the 120 mm, 20 mm shaft's own
// ρ·π·d⁴/32·L (closed form; the sum is exact, 1e-12).
let shaft = 7850.0*kg/m**3 * 3.141592653589793 * (20*mm) ** 4 / 32.0 * 120*mm;
let i_in = box.polar_inertia("input");
let i_out = box.polar_inertia("output");
assert_close(i_in, i_add + pair.pinion.polar_inertia + shaft, 1e-12, "input rotor");
assert_close(i_out, i_add + pair.wheel.polar_inertia + shaft, 1e-12, "output rotor");
// With near-rigid shafts the train rolls as one body on the load coupling: the lowest mode is
// √(k_c/I_eq)/2π with I_eq = I_out + I_in·(r_b2/r_b1)² at the load (THEORY §I.2). 1 %: the
// mesh compliance in series shifts it by about (f/f_mesh)²/2 ≈ 0.2 % and the stiffened shafts'
// torsion by 0.03 %.
let u = pair.wheel.base_radius / pair.pinion.base_radius;
let f_roll = sqrt(kc / (i_out + i_in * u * u)) / (2.0 * 3.141592653589793);
let m = box.modes(2);
print(m);
assert_close(m.frequencies[0], f_roll, 0.01, "rolling mode on the coupling");
// A rigid brake holds the load inertia: the rolling mode is gone and the lowest mode is far
// above it (more than 3 times: the brake-held train's first mode is a shaft's torsion).
let rigid = opts;
rigid.remove("coupling");
let held = paper::gearbox(pair, 100*Nm, rigid);
assert(held.modes(1).frequencies[0] > 3.0 * f_roll, "a rigid brake removes the rolling mode");
"#;

#[test]
fn the_paper_rotors_roll_on_the_load_coupling_at_the_closed_form_frequency() {
    let dir = common::scratch("paper-rotors");
    let file = dir.join("rotors.rhai");
    std::fs::write(&file, ROTORS).unwrap();
    let ctx = common::quiet_context(&dir, &dir);
    if let Err(e) = geardyn::script::run_file(&ctx, &file) {
        panic!("{e}");
    }
}
