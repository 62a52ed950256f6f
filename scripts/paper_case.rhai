// The paper's study end to end: a 1D and a 3D model of the 28/53 helical pair swept
// 1000 → 15000 rpm in 10 s, for two excitations — the STE with rigid shafts (case 1) and the
// STE with flexible shafts, i.e. with the misalignment the loaded shafts cause (case 2) — each
// with two mesh laws side by side, the paper's claims checked one by one, and a small
// parameter study of the inputs the paper does not give. Figures refer to the paper
// (shared/reference); the report numbers its figures once. Run:  geardyn run scripts/paper_case.rhai
//
// Choices the paper leaves open, stated here (override any with --set NAME=VALUE):
let torque      = param("torque", 100 * Nm);      // pinion torque
let backlash    = param("backlash", 50 * um);     // total, along the transverse line of action
let zeta_1d     = param("zeta_1d", 0.05);         // 1D mesh damping ratio on the mean stiffness
let zeta_mesh   = param("zeta_mesh", 0.05);       // 3D mesh damping ratio (mesh modal mass)
let zeta_modal  = param("zeta_modal", 0.02);      // 3D structural modal damping
let span        = param("span", 120 * mm);        // shaft length, bearings at both ends
let gear_at     = param("gear_at", 40 * mm);      // the gear 40 mm from the nearest bearing (paper)
let k_radial    = param("k_radial", 5e8*N_per_m); // per bearing
let k_axial     = param("k_axial", 1e8*N_per_m);  // on the bearing at 0 of each shaft
let modes_kept  = param("modes_kept", 40);        // 3D pseudo-modal reduction (see note below)
let steps       = param("steps_per_mesh", 0);     // 0: chosen from the model (1D 32, 3D 32 at 15000 rpm)
// The rotors (THEORY §I.1). The paper's Table 2 gives I1 = I2 = 0.0115 kg·m² for its 1D model
// and says they come from the 3D model. Here the 3D model carries them as a drive inertia at
// the input's start and a load inertia at the output's end (`rotor_inertia`; 0: the gear
// blanks alone), and the 1D model takes the same 0.0115 (`inertia_1d`; 0: the whole rotors
// of the 3D model, box.polar_inertia — drive or load + gear blank + shaft).
let rotor_inertia = param("rotor_inertia", 0.0115*kg*m**2);   // 3D drive and load inertias
let inertia_1d    = param("inertia_1d", 0.0115*kg*m**2);      // 1D I1 = I2 (0: from the 3D rotors)
// The load reacts the torque through a torsional coupling to ground (0: a rigid brake
// at the output's end, which holds the load inertia still). 1e4 N·m/rad puts the rig's rolling
// mode at 45 Hz (mode 1 of the table), below the lowest mesh frequency of the sweep (467 Hz).
let coupling      = param("coupling", 1e4*Nm_per_rad);
// Mesh laws side by side: the paper's secant law (eq. 4) and the force–deflection law (FDF,
// THEORY §A.9) in both models; "tangent" here runs the 3D model at the FDF's stiffness about
// the operating torque instead.
let law_3d = "fdf";
let law_3d_name = if law_3d == "fdf" { "FDF" } else { law_3d };
// The spectrograms' response: "theta_z" (the input's torsion at the pinion, rad) or
// "tangential" (r_b1·θz, the tangential displacement on the base circle the paper plots, m).
let sg_of = param("spectrogram_of", "tangential");
// Note: the 3D runs integrate a pseudo-modal basis (40 modes with the mean mesh stiffness plus
// static corrections); tests/paper_case.rs checks it against the full model on a short sweep
// through the mesh resonance.

// --- gears, pair, gearbox (Table 2; std/paper builds them) -------------------------------
import "std/paper" as paper;
import "std/compare" as cmp;
import "std/doe" as doe;
let pair = paper::pair(backlash);
let box_opts = #{ span: span, gear_at: gear_at, k_radial: k_radial, k_axial: k_axial,
                  drive_inertia: rotor_inertia, load_inertia: rotor_inertia };
if coupling > 0.0 { box_opts.coupling = coupling; }
let box = paper::gearbox(pair, torque, box_opts);
let i1 = if inertia_1d > 0.0 { inertia_1d } else { box.polar_inertia("input") };
let i2 = if inertia_1d > 0.0 { inertia_1d } else { box.polar_inertia("output") };
print(pair);

// --- Fig. 7: STE with rigid and with flexible shafts ---------------------------------------
let ste_rigid = box.ste(pair, #{ torque: torque, shafts: "rigid" });
let ste_flex  = box.ste(pair, #{ torque: torque, shafts: "flexible" });
let misalignment = box.static().misalignment(pair);
// The force–deflection law of each case: the STE over torques (rigid shafts; flexible shafts
// with the operating misalignment held on every row), bracketing the dynamic swing.
let torques = [25*Nm, 50*Nm, 75*Nm, 100*Nm, 150*Nm, 200*Nm, 300*Nm];
let table_rigid = box.ste_table(pair, #{ torques: torques, shafts: "rigid" });
let table_flex  = box.ste_table(pair, #{ torques: torques, torque: torque });
print(ste_rigid);
print(ste_flex);
let fig7 = plot([ste_rigid, ste_flex], #{ title: "STE with rigid and flexible shafts (the paper's Fig. 7)", panels: true });
fig7.save("paper/fig07_ste.svg");

// --- modes and Campbell diagram --------------------------------------------------------------
let modes = box.modes(14);
print(modes);
let campbell_plot = box.campbell(#{ speeds: [1000*rpm, 15000*rpm], modes: 14, f_max: 15000*Hz,
                                    title: "Campbell diagram of the 3D model" });
campbell_plot.save("paper/campbell.svg");
let mesh_mode = 0.0;
for i in 0..modes.count { if modes.labels[i].starts_with("mesh") && mesh_mode == 0.0 { mesh_mode = modes.frequencies[i]; } }

// --- the eight run-ups: two cases × (1D, 3D) × two mesh laws ------------------------------------
let sweep = runup(1000*rpm, 15000*rpm, 10*s);
let step_opts = if steps > 0 { #{ steps_per_mesh: steps } } else { #{} };
let base_1d = #{ torque: torque, inertia1: i1, inertia2: i2, damping_ratio: zeta_1d };
let opts_3d = #{ damping_ratio: zeta_modal, mesh_damping_ratio: zeta_mesh, reduction: modes(modes_kept) } + step_opts;
// A 3D run as a doe study: the four 3D runs go in parallel on the machine's cores.
fn run3(c) { c.box.simulate(c.sweep, c.opts) }
let second_stiffness = |rigid| if law_3d == "fdf" { if rigid { table_rigid } else { table_flex } }
                               else { if rigid { ste_rigid } else { ste_flex } };
let jobs = [];
for rigid in [true, false] {
    let ste = if rigid { ste_rigid } else { ste_flex };
    jobs.push(#{ box: box, sweep: sweep, opts: opts_3d + #{ stiffness: ste } });
    // The second law needs only the mesh force: no node probes.
    jobs.push(#{ box: box, sweep: sweep, opts: opts_3d + #{ stiffness: second_stiffness.call(rigid), law: law_3d, probes: [] } });
}
let runs3 = doe(jobs, Fn("run3"));

let harmonics = [];
for k in 1..=8 { harmonics.push(28 * k); }
let cases = [["case 1", "STE with rigid shafts", ste_rigid, table_rigid, "case1"],
             ["case 2", "STE with flexible shafts", ste_flex, table_flex, "case2"]];
let plots = [fig7, campbell_plot];
let numbers = [];
let fig = 8;
// Figure numbers with two digits, so that the files sort in the paper's order.
fn two(n) { if n < 10 { `0${n}` } else { `${n}` } }
let res = #{};
let k = 0;
for c in cases {
    let name = c[0]; let what = c[1]; let ste = c[2]; let table = c[3]; let tag = c[4];
    let m_sec = oned(pair, base_1d + #{ stiffness: ste });
    let m_fdf = oned(pair, base_1d + #{ stiffness: table, law: "fdf" });
    let r1 = m_sec.simulate(sweep, step_opts);
    let r1f = m_fdf.simulate(sweep, step_opts + #{ record: ["envelopes"] });
    let r3 = runs3[2 * k]; let r3t = runs3[2 * k + 1];
    print(`${name} (${what}):`);
    print(r1); print(r1f); print(r3); print(r3t);
    // Figs. 8 and 11: dynamic mesh force, 1D against 3D, both laws.
    let cmp_ = cmp::laws_side_by_side([r1, r1f], [r3, r3t], ["1D secant", "1D FDF", "3D secant", `3D ${law_3d_name}`], 28,
                                      `Dynamic mesh force, 1D and 3D, two mesh laws, ${what} (the paper's Fig. ${fig})`);
    cmp_.plot.save(`paper/fig${two(fig)}_mesh_force_${tag}.svg`);
    // The same in newtons (secant law): max and min per mesh cycle beside the static force.
    let force_n = cmp::force_envelopes(r1, r3, 28, `Mesh force per mesh cycle in N, secant law, ${what} (the paper's Fig. ${fig})`);
    force_n.save(`paper/fig${two(fig)}_mesh_force_n_${tag}.svg`);
    // Figs. 9 and 12: the dynamic torque the system carries, in the shafts between each gear
    // and its rotor (THEORY §I.2): the input shaft between the drive and the pinion, the
    // output shaft between the wheel and the load.
    let t_in = r3.torque_at("input", 0.5 * gear_at);
    let t_out = r3.torque_at("output", 0.5 * (gear_at + span));
    let e_in = envelope(t_in, #{ speed: r3.speed, teeth: 28 });
    let e_out = envelope(t_out, #{ speed: r3.speed, teeth: 28 });
    // Plotted as the swing about each shaft's mean torque (static input −T, output −T·r_b2/r_b1).
    let m_in = t_in.mean(); let m_out = t_out.mean();
    let fig_t = plot([against_rpm(e_in.max - m_in), against_rpm(e_in.min - m_in),
                      against_rpm(e_out.max - m_out), against_rpm(e_out.min - m_out)],
                     #{ title: `Dynamic torque in the shafts (3D, secant), ${what} (the paper's Fig. ${fig + 1})`,
                        labels: ["input shaft (drive–pinion): max per mesh cycle", "input shaft: min per mesh cycle",
                                 "output shaft (wheel–load): max per mesh cycle", "output shaft: min per mesh cycle"],
                        y_label: "torque − its mean (N·m)" });
    fig_t.save(`paper/fig${two(fig + 1)}_torque_${tag}.svg`);
    // Figs. 10 and 13: spectrogram of the input shaft's torsional response at the pinion, the
    // mesh harmonics k·28 drawn and labelled up to the 8th (224×, in the picture below 4000 rpm;
    // the higher ones are 60 dB and more below the mesh line).
    let theta = r3.probe("input", gear_at, "theta_z");
    let sig = if sg_of == "tangential" { (theta * pair.pinion.base_radius).rename("r_b1·θz at the pinion", "m") }
              else { theta.rename("θz at the pinion", "rad") };
    let sg = spectrogram(sig, #{ speed: r3.speed, orders: harmonics, db: true, f_max: 15000*Hz,
                                 title: `Input ${if sg_of == "tangential" { "tangential displacement" } else { "torsion" }} at the pinion, ${name} (the paper's Fig. ${fig + 2})` });
    sg.save(`paper/fig${two(fig + 2)}_spectrogram_${tag}.svg`);
    plots += [cmp_.plot, force_n, fig_t, sg];
    let overload = |t| (t - t.mean()).abs().max();
    res[tag] = #{ rpm_1d: cmp_.numbers.peak_rpm[0], rpm_1d_fdf: cmp_.numbers.peak_rpm[1],
                  rpm_3d: cmp_.numbers.peak_rpm[2], rpm_3d_2: cmp_.numbers.peak_rpm[3],
                  k_1d: r1.dynamic_factor, k_1d_fdf: r1f.dynamic_factor,
                  k_3d: r3.dynamic_factor, k_3d_2: r3t.dynamic_factor,
                  f_n_1d: m_sec.natural_frequency,
                  t_in: overload.call(t_in), t_out: overload.call(t_out),
                  t_mesh: overload.call(r3.mesh_force * pair.pinion.base_radius * cos(pair.base_helix_angle)),
                  sg_peak: (sig - sig.mean()).abs().max() };
    let n = res[tag];
    numbers += [[`${name}: 1D dynamic factor, secant / FDF`, `${fmt(n.k_1d)} / ${fmt(n.k_1d_fdf)}`, "–"],
                [`${name}: 3D dynamic factor, secant / ${law_3d_name}`, `${fmt(n.k_3d)} / ${fmt(n.k_3d_2)}`, "–"],
                [`${name}: 1D peak at, secant / FDF`, `${fmt(n.rpm_1d / rpm)} / ${fmt(n.rpm_1d_fdf / rpm)}`, "rpm"],
                [`${name}: 3D peak at, secant / ${law_3d_name}`, `${fmt(n.rpm_3d / rpm)} / ${fmt(n.rpm_3d_2 / rpm)}`, "rpm"],
                [`${name}: dynamic torque (largest |T − mean|), input / output shaft`, `${fmt(n.t_in / Nm)} / ${fmt(n.t_out / Nm)}`, "N·m"],
                [`${name}: static output-shaft torque`, abs(t_out.mean()), "N·m"]];
    fig += 3; k += 1;
}

// --- the explanations, checked on variants of the model ---------------------------------------
// Equal inertias and near-rigid shafts (E × 1000, bearings 1e12 N/m): the 3D mesh mode must be
// the 1D model's natural frequency with the 3D rotors' inertias (the only difference left is
// the shafts' residual compliance and the rolling mode on the coupling).
let stiff = paper::gearbox(pair, torque, box_opts + #{ shaft_modulus: 200000*GPa, k_radial: 1e12*N_per_m, k_axial: 1e12*N_per_m,
                                                       coupling: if coupling > 0.0 { coupling } else { 1e4*Nm_per_rad } });
let stiff_modes = stiff.modes(6);
let stiff_mesh = 0.0;
for i in 0..stiff_modes.count { if stiff_modes.labels[i].starts_with("mesh") && stiff_mesh == 0.0 { stiff_mesh = stiff_modes.frequencies[i]; } }
let stiff_1d = oned(pair, #{ torque: torque, stiffness: ste_rigid, inertia1: stiff.polar_inertia("input"),
                             inertia2: stiff.polar_inertia("output") }).natural_frequency;
// The same 1D model with this box's rotors, to show the lateral and torsional compliance.
let rotors_1d = oned(pair, #{ torque: torque, stiffness: ste_rigid, inertia1: box.polar_inertia("input"),
                              inertia2: box.polar_inertia("output") }).natural_frequency;

// --- parameter study: how the claims move with the inputs the paper does not give ------------
// One input at a time about the defaults; each case is the LTCA mean stiffness, the 1D and the
// 3D mesh resonance speeds (60·f/28 of the 1D natural frequency and of the 3D mesh mode) and,
// for the damping, the 1D case-2 dynamic factor. Run in parallel with doe.
fn study(c) {
    let p = if c.hub > 0.0 { paper_pair(c.backlash, #{ hub_radius: c.hub }) } else { paper_pair(c.backlash) };
    let o = c.box_opts + #{ span: c.span, k_radial: c.k_radial };
    let b = paper_gearbox(p, c.torque, o);
    let st = b.ste(p, #{ torque: c.torque, shafts: "rigid" });
    let ms = b.modes(14);
    let f3 = 0.0;
    for i in 0..ms.count { if ms.labels[i].starts_with("mesh") && f3 == 0.0 { f3 = ms.frequencies[i]; } }
    let m1 = oned(p, #{ torque: c.torque, stiffness: st, inertia1: c.i1, inertia2: c.i2, damping_ratio: c.zeta });
    // The pinion speed whose 28th order meets each frequency: f/28 revolutions per second.
    let row = #{ input: c.input, value: c.value, k_mean: st.k_mean, rpm_1d: m1.natural_frequency / 28.0 * rev,
                 rpm_3d: f3 / 28.0 * rev, df_case2_1d: 0.0 };
    if c.zeta_run {
        let sf = b.ste(p, #{ torque: c.torque, shafts: "flexible" });
        let m2 = oned(p, #{ torque: c.torque, stiffness: sf, inertia1: c.i1, inertia2: c.i2, damping_ratio: c.zeta });
        row.df_case2_1d = m2.simulate(runup(1000*rpm, 15000*rpm, 10*s), #{ record: "none" }).dynamic_factor;
    }
    row.ratio = row.rpm_3d / row.rpm_1d;
    row
}
let base_case = #{ backlash: backlash, torque: torque, box_opts: box_opts, span: span, k_radial: k_radial,
                   hub: 0.0, zeta: zeta_1d, i1: i1, i2: i2, zeta_run: false, input: "defaults", value: "" };
let variants = [base_case + #{ zeta_run: true }];
for h in [15*mm, 20*mm] { variants.push(base_case + #{ hub: h, input: "hub radius", value: `${fmt(h / mm)} mm` }); }
for kr in [2e8*N_per_m, 2e9*N_per_m] { variants.push(base_case + #{ k_radial: kr, input: "bearing stiffness", value: fmt(kr) }); }
for sp in [100*mm, 160*mm] { variants.push(base_case + #{ span: sp, input: "span", value: `${fmt(sp / mm)} mm` }); }
for z in [0.02, 0.10] { variants.push(base_case + #{ zeta: z, zeta_run: true, input: "1D damping ratio", value: fmt(z) }); }
let study_rows = doe(variants, Fn("study"));
print("");
print("parameter study (one input at a time; resonance speeds of the mesh mode, rpm):");
let shown = [];
for r in study_rows { let d = r; if d.df_case2_1d == 0.0 { d.df_case2_1d = "–"; } shown.push(d); }
print(doe::table(shown, ["input", "value", "k_mean", "rpm_1d", "rpm_3d", "ratio", "df_case2_1d"]));
let range_of = |key| { let lo = 1e99; let hi = -1e99; for r in study_rows { if r[key] != 0.0 { lo = min(lo, r[key]); hi = max(hi, r[key]); } } [lo, hi] };
let ratio_range = range_of.call("ratio");
let df2_range = range_of.call("df_case2_1d");

// --- the paper's claims against geardyn's numbers ---------------------------------------------
let c1 = res.case1; let c2 = res.case2;
// The bare 3D rotors (gear blank + shaft, no drive or load inertia): what "I1, I2 from the 3D
// model's matrices" gives for the paper's own gearbox.
let bare = paper::gearbox(pair, torque, #{ span: span, gear_at: gear_at, k_radial: k_radial, k_axial: k_axial });
let bare_i1 = bare.polar_inertia("input"); let bare_i2 = bare.polar_inertia("output");
let t1 = max(c1.t_in, c1.t_out); let t2 = max(c2.t_in, c2.t_out);
let claims = [
  ["Table 2: I1 = I2 = 0.0115 kg·m², 'obtained from the 3D model matrices'", "0.0115 kg·m²",
   `3D rotors without drive or load: ${fmt(bare_i1)} (input), ${fmt(bare_i2)} (output)`,
   `the blanks of Table 2 do not give I1 = I2; their mean, ${fmt(0.5 * (bare_i1 + bare_i2))}, is within ${fmt(100.0 * abs(0.5 * (bare_i1 + bare_i2) / (0.0115*kg*m**2) - 1.0))} % of 0.0115, which may be how the paper took it. The study adds the paper's value as drive and load inertias in 3D and keeps it in 1D`],
  ["case 1: 1D and 3D give 'similar results in terms of frequency of resonance'", "similar",
   `3D/1D peak speed ${fmt(c1.rpm_3d / c1.rpm_1d)} (${fmt(c1.rpm_1d)} / ${fmt(c1.rpm_3d)})`,
   `the 3D mesh mode (${fmt(mesh_mode)}) holds the shafts' lateral and torsional compliance the 1D model lacks; with near-rigid shafts the 3D mesh mode is ${fmt(stiff_mesh)} against the 1D ${fmt(stiff_1d)} (the same rotors); over the unknown inputs the ratio spans ${fmt(ratio_range[0])}–${fmt(ratio_range[1])}`],
  ["case 1: similar 'amplitude of variation of the exchanged mesh force'", "similar",
   `dynamic factor 1D ${fmt(c1.k_1d)}, 3D ${fmt(c1.k_3d)} (secant)`, "agrees: both small (the rigid-shaft STE ripple is small); with rigid shafts the STE is proportional to the load, so the FDF law gives the secant's numbers"],
  ["case 2: the 1D dynamic force 'increases almost four times with respect to the mean value'", "≈ 4",
   `1D dynamic factor ${fmt(c2.k_1d)} (secant), ${fmt(c2.k_1d_fdf)} (FDF)`,
   `lower than the paper with either law; the damping ratio (unknown) moves the secant factor over ${fmt(df2_range[0])}–${fmt(df2_range[1])}, and the hub twist in series dilutes the STE ripple`],
  ["case 2: the 3D force oscillation increases 'in a limited and believable amount'", "limited",
   `3D dynamic factor ${fmt(c2.k_3d)} (secant) against ${fmt(c1.k_3d)} in case 1; ${law_3d_name} ${fmt(c2.k_3d_2)}`,
   "agrees: the 3D factor stays below the 1D one in case 2"],
  ["case 1: dynamic torque overload 'less than 5 N·m'", "< 5 N·m",
   `${fmt(c1.t_in)} input shaft, ${fmt(c1.t_out)} output shaft (the mesh torque r_b1·F·cos β_b: up to ${fmt(c1.t_mesh)} from its mean)`,
   `${if t1 < 5*Nm { "agrees (below 5 N·m)" } else { "above the paper" }}: the shafts' torsion between the gears and the rotors filters the mesh frequency; the paper's rotor placement and load reaction are not given`],
  ["case 2: dynamic torque overload 'limited to 12 N·m'", "12 N·m",
   `${fmt(c2.t_in)} input shaft, ${fmt(c2.t_out)} output shaft (the mesh torque r_b1·F·cos β_b: up to ${fmt(c2.t_mesh)} from its mean)`,
   `${fmt(12.0*Nm / t2)} times lower, same order; case 2 / case 1 = ${fmt(t2 / t1)} here, more than ${fmt(12.0 / 5.0)} in the paper: the larger misaligned STE ripple raises the torque, as the paper says`],
  ["case 2: the torsional response grows, 'resonances sharper and with higher amplitudes'", "higher",
   `largest spectrogram signal ×${fmt(c2.sg_peak / c1.sg_peak)} of case 1`, "agrees"],
];
print("");
print("the paper's claims:");
for c in claims {
    print(`  ${c[0]}`);
    print(`     paper: ${c[1]}   geardyn: ${c[2]}`);
    print(`     why: ${c[3]}`);
}

// --- summary and report ----------------------------------------------------------------------
print("");
print("summary");
for row in numbers { print(`  ${row[0]}: ${if type_of(row[1]) == "string" { `${row[1]} ${row[2]}` } else { fmt(row[1]) }}`); }
let inputs = [
  ["pinion / wheel teeth", "28 / 53", "–", "paper (Table 2)"],
  ["normal module, pressure angle, helix angle", "3.175 mm, 20°, 20°", "–", "paper (Table 2)"],
  ["face width, rack", "26 mm, ISO 53 A", "–", "paper (Table 2)"],
  ["shaft diameter, E, density", "20 mm, 200 GPa (2e5 MPa), 7850 kg/m³", "–", "paper (Table 2)"],
  ["gear to near bearing", gear_at / mm, "mm", "paper"],
  ["rotor inertia (1D I1 = I2)", i1 / (kg*m**2), "kg·m²", if inertia_1d == 0.0115*kg*m**2 { "paper (Table 2)" } else { "assumed" }],
  ["3D drive and load inertias", rotor_inertia / (kg*m**2), "kg·m²", if rotor_inertia == 0.0115*kg*m**2 { "paper's I1 = I2, placed at the shaft ends (assumed)" } else { "assumed" }],
  ["sweep", "1000 → 15000 rpm in 10 s", "–", "paper"],
  ["pinion torque", torque / Nm, "N·m", "assumed"],
  ["backlash", backlash / um, "µm", "assumed"],
  ["span", span / mm, "mm", "assumed"],
  ["bearing radial / axial stiffness", `${fmt(k_radial / N_per_m)} / ${fmt(k_axial / N_per_m)}`, "N/m", "assumed"],
  ["gear bores / hub radius", "20 mm / 10 mm", "–", "assumed"],
  ["load coupling", if coupling > 0.0 { coupling / Nm_per_rad } else { "rigid brake" }, "N·m/rad", "assumed"],
  ["damping: 1D mesh, 3D mesh, 3D modal", `${zeta_1d}, ${zeta_mesh}, ${zeta_modal}`, "–", "assumed"],
  ["3D reduction", `${modes_kept} modes + static corrections`, "–", "assumed (checked in tests/paper_case.rs)"],
];
let mode_rows = [];
for i in 0..modes.count { mode_rows.push([i + 1, modes.frequencies[i] / Hz, modes.labels[i]]); }
let ste_rows = [];
for c in [["case 1: rigid shafts", ste_rigid, 0*um], ["case 2: flexible shafts", ste_flex, misalignment]] {
    let s = c[1];
    ste_rows.push([c[0], c[2] / um, s.mean / um, s.ptp / um, s.k_mean / N_per_m, s.k_mean_pairs / N_per_m, s.k_tangent.mean() / N_per_m]);
}
let study_table = [];
for r in study_rows { study_table.push([r.input, r.value, r.k_mean / N_per_m, r.rpm_1d / rpm, r.rpm_3d / rpm, r.ratio, if r.df_case2_1d > 0.0 { r.df_case2_1d } else { "–" }]); }
report("paper/report.html", plots, #{ title: "geardyn — the paper's 1D vs 3D study",
       numbers: numbers,
       notes: ["The figures are numbered once, by this report; each caption names the paper's figure it reproduces.",
               "Choices the paper leaves open are in the inputs table and at the top of scripts/paper_case.rhai.",
               `In case 1 the 1D FDF and 3D ${law_3d_name} curves lie on the secant ones: with rigid shafts the STE is proportional to the load, and all three laws are one straight force–deflection line.`],
       tables: [#{ title: "Inputs", columns: ["quantity", "value", "unit", "source"], rows: inputs },
                #{ title: "The paper's claims", columns: ["claim", "paper", "geardyn", "reason for a difference"], rows: claims },
                #{ title: "STE and mesh stiffness at the pinion torque", columns: ["case", "misalignment (µm)", "mean STE (µm)", "STE peak to peak (µm)", "k mean secant (N/m)", "k of the tooth pairs alone (N/m)", "k mean tangent (N/m)"], rows: ste_rows,
                   note: "The secant stiffness k = T/(STE·r_b1) is the paper's eq. 4; it holds the gear bodies' hub twist in series (THEORY §A.10)." },
                #{ title: "Modes of the 3D model (mean mesh stiffness)", columns: ["mode", "frequency (Hz)", "largest strain-energy share"], rows: mode_rows },
                #{ title: "Parameter study: one unknown input at a time", columns: ["input", "value", "k mean (N/m)", "1D resonance (rpm)", "3D resonance (rpm)", "3D / 1D", "1D case-2 dynamic factor"], rows: study_table,
                   note: "Resonance speeds are those of the mesh mode crossing the 28th order (60·f/28); the dynamic factor is a 1D case-2 run-up with the secant law." }] });

// --- checks: the physics every run must satisfy -------------------------------------------
// Flexible shafts misalign the mesh: more STE and more ripple (Fig. 7).
assert(ste_flex.mean > ste_rigid.mean && ste_flex.ptp > ste_rigid.ptp, "flexible shafts raise the STE");
// Both models ring: the run-up passes the mesh resonance, so every dynamic factor exceeds 1.
for c in [c1, c2] { for key in ["k_1d", "k_1d_fdf", "k_3d", "k_3d_2"] { assert(c[key] > 1.0, `${key} above 1`); } }
// 1D: the force peaks at the primary resonance f_m = f_n, i.e. 60·f_n/z1 rpm (4 %: the TVMS
// shifts the parametric resonance up by about 1 % and the run-up passes the peak late).
assert_close(c1.rpm_1d, c1.f_n_1d / 28.0 * rev, 0.04, "case 1: 1D resonance speed");
// 3D: the force peaks where the 28th order crosses the mesh mode (the mode whose strain energy
// is mostly in the mesh; 4 % for the same reasons, and the mode's stiffness varies with φ).
assert_close(c1.rpm_3d, mesh_mode / 28.0 * rev, 0.04, "case 1: 3D resonance speed at the mesh mode");
// The misaligned mesh is softer (Fig. 7), so both secant resonances move down in speed (case 2).
assert(c2.rpm_1d < c1.rpm_1d && c2.rpm_3d < c1.rpm_3d, "the softer misaligned mesh lowers the resonance speeds");
// The explanation of claim 1: with equal rotors and near-rigid shafts (residual lateral
// compliance ≈ k_mesh/k_shaft ≈ 0.4 %, rolling mode on the coupling (f_roll/f_mesh)² ≈ 0.2 %)
// the 3D mesh mode is the 1D natural frequency within 3 % ("a few %", issue 16; measured −1.3 %,
// of which those two explain about half; the helical mesh's axial and tilt coupling is the
// likely rest, THEORY §I.1).
assert_close(stiff_mesh, stiff_1d, 0.03, "near-rigid shafts: 3D mesh mode = 1D natural frequency");
// The rotors at the shaft ends are isolated by the shafts' torsion (40 mm of 20 mm shaft,
// 3e4 N·m/rad, against the mesh's 3.8e5 N·m/rad at the pinion): the 3D mesh mode sits far
// above the 1D frequency of the same rotors — at least 1.5 times (measured in the claims table).
assert(mesh_mode > 1.5 * rotors_1d, "the shafts' torsion isolates the rotors from the 3D mesh mode");
// The FDF law is stiffer than the secant about the operating point (tangent > secant, THEORY
// §A.9), so its 1D resonance is at a higher speed in the misaligned case.
assert(c2.rpm_1d_fdf > c2.rpm_1d, "case 2: the FDF resonance above the secant one");
// With rigid shafts the unmodified, aligned teeth keep all their contact lines at every load,
// so the LTCA's STE is proportional to the torque and the FDF is the secant line (THEORY §A.9:
// F(δ) linear through the origin): in case 1 both laws give one run, to the table's roundoff
// (1e-3 on the dynamic factor; measured identical to 4 digits).
assert_close(c1.k_1d_fdf, c1.k_1d, 1e-3, "case 1: the FDF law is the secant law of a load-proportional STE");
assert_close(c1.k_3d_2, c1.k_3d, 1e-3, `case 1: the ${law_3d_name} law is the secant law of a load-proportional STE`);
// The paper's direction for the torque: case 2 carries more dynamic torque than case 1.
assert(t2 > t1, "case 2 raises the dynamic torque");
// Step convergence, measured here: the case-1 1D run at twice the steps (the automatic step is
// 32 per mesh period at 15000 rpm, its floor) moves the dynamic factor by less than 0.5 %
// (Newmark is second order, so the 32-step value is within ~1/3 of that of the converged one).
let fine = oned(pair, base_1d + #{ stiffness: ste_rigid })
             .simulate(sweep, #{ steps_per_mesh: if steps > 0 { 2 * steps } else { 64 }, record: "none" });
assert_close(fine.dynamic_factor, c1.k_1d, 0.005, "case 1: 1D dynamic factor converged in the step");
// Regression against the full run of 2026-12-18: the 1D dynamic factor of case 1 is 1.128
// (1.454 before the gear bodies' hub twist went in series with the mesh, THEORY §A.10: the
// mesh is softer, 1.945e8 against 3.015e8 N/m, and the constant twist dilutes the STE ripple).
// With the step error below 0.5 % (above), 2 % flags a change of the physics rather than of
// the numerics.
assert_close(c1.k_1d, 1.128, 0.02, "case 1: 1D dynamic factor (regression)");
