// Quick start: units, series, plots and a self-check.
//
// The paper's run-up sweeps the 28-tooth pinion from 1000 to 15000 rpm in 10 s. The mesh
// frequency is f_m = z·n/60, so the pinion's mesh excitation sweeps 467 Hz → 7000 Hz.
// Run it with:   geardyn run scripts/00_quickstart.rhai      (plots go to out/)

import "std/units" as u;

let z1 = param("teeth", 28);            // pinion teeth (override: --set teeth=30)
let n_start = 1000 * rpm;
let n_end = 15000 * rpm;
let duration = 10 * s;

let t = linspace(0, duration, 201);
let f = [];
for ti in t {
    let speed = n_start + (n_end - n_start) * ti / duration;   // a rotation speed, constant acceleration
    f.push(u::mesh_frequency(z1, speed));
}
let f_mesh = series(t, f, #{ name: "mesh frequency", unit: "Hz" });
print(f_mesh);

plot([f_mesh, f_mesh * 2], #{ title: "Mesh orders over the paper's run-up",
                              labels: ["1st mesh order", "2nd mesh order"] }).save("quickstart_mesh_orders.svg");

// f_m = z·n/60 at the top speed: 28 × 15000 / 60 = 7000 Hz (exact arithmetic, roundoff only).
assert_close(f_mesh.max(), z1 * 15000.0 / 60.0 * Hz, 1e-12, "mesh frequency at 15000 rpm");
