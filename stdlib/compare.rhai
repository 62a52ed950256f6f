//! The paper's central comparison, one call: 1D and 3D mesh forces against speed.
//!
//! ```rhai
//! import "std/compare" as cmp;
//! let c = cmp::one_vs_three(r1, r3, 28, "case 1: STE with rigid shafts");
//! c.plot.save("mesh_force_1d_vs_3d.svg");
//! print(c.numbers);
//! cmp::force_envelopes(r1, r3, 28, "case 1: mesh force").save("mesh_force_n.svg");
//! let both = cmp::laws_side_by_side([r1, r1_fdf], [r3, r3_tangent],
//!                                   ["1D secant", "1D FDF", "3D secant", "3D tangent"], 28, "case 1");
//! print(both.numbers.peak_rpm);
//! ```

/// Per-mesh-cycle peak mesh force over static force, 1D against 3D, against pinion speed (rpm),
/// and the dynamic factors side by side. `teeth` is the pinion's tooth count. Returns
/// #{ plot, numbers } where numbers is compare(r1, r3).
fn one_vs_three(r1, r3, teeth, title) {
    let e1 = r1.envelope("force_max") / r1.static_force;
    let e3 = envelope(r3.mesh_force, #{ speed: r3.speed, teeth: teeth }).max;
    let s3 = r3.mesh_force.mean();        // the 3D normal force's static value (mean over the run)
    let p = plot([against_rpm(e1.rename("1D", "")), against_rpm((e3 / s3).rename("3D", ""))],
                 #{ title: title, y_label: "peak mesh force per mesh cycle / static force (–)" });
    #{ plot: p, numbers: compare(r1, r3) }
}

/// The mesh force in N against pinion speed (rpm): the largest and smallest force of each mesh
/// cycle of the 1D model (along the transverse line of action) and of the 3D model (along the
/// contact normal), with each model's static force as a flat line; a minimum at 0 N is contact
/// loss. `teeth` is the pinion's tooth count.
fn force_envelopes(r1, r3, teeth, title) {
    let e3 = envelope(r3.mesh_force, #{ speed: r3.speed, teeth: teeth });
    let max1 = against_rpm(r1.envelope("force_max"));
    let min1 = against_rpm(r1.envelope("force_min"));
    let max3 = against_rpm(e3.max);
    let min3 = against_rpm(e3.min);
    let static1 = max1 * 0.0 + r1.static_force;
    let static3 = max3 * 0.0 + r3.static_force;
    // From 0 N, so that a minimum reaching the axis reads as contact loss.
    let top = if max1.max() > max3.max() { max1.max() } else { max3.max() };
    plot([max1, min1, static1, max3, min3, static3],
         #{ title: title,
            labels: ["1D max per mesh cycle", "1D min per mesh cycle", "1D static (transverse)",
                     "3D max per mesh cycle", "3D min per mesh cycle", "3D static (normal)"],
            y_label: "mesh force (N)", y_range: [0.0, 1.05 * top] })
}

/// Per-mesh-cycle peak mesh force over static force against pinion speed (rpm) for any number
/// of runs side by side: `runs_1d` (1D results) then `runs_3d` (3D results), named by `labels`
/// in that order (e.g. two mesh laws of each model). `teeth` is the pinion's tooth count.
/// Returns #{ plot, numbers: #{ peak_rpm: [rpm of each curve's peak], peak_ratio: [each
/// curve's largest ratio (–)] } }.
fn laws_side_by_side(runs_1d, runs_3d, labels, teeth, title) {
    let curves = [];
    for r in runs_1d { curves.push(against_rpm(r.envelope("force_max") / r.static_force)); }
    for r in runs_3d {
        let e = envelope(r.mesh_force, #{ speed: r.speed, teeth: teeth }).max;
        curves.push(against_rpm(e / r.mesh_force.mean()));
    }
    let peak_rpm = [];
    let peak_ratio = [];
    for c in curves { peak_rpm.push(c.x_at_max()); peak_ratio.push(c.max()); }
    let p = plot(curves, #{ title: title, labels: labels,
                            y_label: "peak mesh force per mesh cycle / static force (–)" });
    #{ plot: p, numbers: #{ peak_rpm: peak_rpm, peak_ratio: peak_ratio } }
}
