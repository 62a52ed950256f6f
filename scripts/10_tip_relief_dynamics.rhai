// Tutorial 10 — tip relief against dynamic factor, as a design-of-experiments loop.
//
// Tutorial 3 showed that a long tip relief of the right amount flattens the STE at its design
// load. Does it also lower the dynamic overload in a run-up? We sweep the relief amount and
// run the 1D model through the resonance for each, with `doe`, which runs the cases in
// parallel on the machine's cores.

import "std/ste" as ste_lib;
import "std/doe" as doe_lib;

let design = 100 * Nm;

// Each case builds its own pair: cases run on different threads and share nothing. The
// backlash matters: without it the unmodified spur pair's strong stiffness step drives the
// linear model into a parametric instability near f_m = f_n (the teeth would have to pull).
fn study(p) {
    import "std/ste" as ste_lib;
    let data = #{ module: 3.175*mm, face_width: 26*mm, rack: "A", bore: 20*mm };
    let pair = mesh(gear(data + #{ name: "pinion", teeth: 28 }), gear(data + #{ name: "wheel", teeth: 53 }),
                    #{ backlash: 50*um });
    let opts = #{ torque: p.torque };
    if p.relief > 0.0 { opts += ste_lib::long_tip_relief(pair, p.relief); }
    let ste = pair.ste(opts);
    let r = oned(pair, #{ stiffness: ste, inertia1: 0.0115*kg*m**2, inertia2: 0.0115*kg*m**2, damping_ratio: 0.05 })
              .simulate(runup(3000*rpm, 8000*rpm, 2*s));
    #{ relief_um: p.relief / um, ste_ptp_um: ste.ptp / um, dynamic_factor: r.dynamic_factor }
}

let reliefs = [0*um, 3*um, 6*um, 9*um, 12*um];
let cases = doe_lib::grid(#{ relief: reliefs, torque: [design] });
let rows = doe(cases, Fn("study"));
print(doe_lib::table(rows, ["relief_um", "ste_ptp_um", "dynamic_factor"]));

let x = []; let k = []; let e = [];
for r in rows { x.push(r.relief_um); k.push(r.dynamic_factor); e.push(r.ste_ptp_um); }
plot(series(x, k, #{ name: "dynamic factor", unit: "", x_name: "tip relief", x_unit: "µm" }),
     #{ title: "dynamic factor against tip relief at 100 N·m" }).save("10_dynamic_factor_vs_relief.svg");

// --- checks -------------------------------------------------------------------------------------
// The parallel loop gives exactly what a sequential call gives (each case is independent and
// the engine is deterministic).
assert_close(study(cases[2]).dynamic_factor, rows[2].dynamic_factor, 0.0, "doe = sequential");
// The relief that flattens the STE (about 6 µm, tutorial 3: the single-pair deflection without
// the hub twist, THEORY §A.10) also cuts the dynamic factor: less STE ripple, less parametric
// excitation at the mesh resonance.
let best = rows[2];
assert(best.ste_ptp_um < 0.3 * rows[0].ste_ptp_um, "the 6 µm relief flattens the STE");
assert(best.dynamic_factor < rows[0].dynamic_factor, "and lowers the dynamic factor");
