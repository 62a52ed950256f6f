// Tutorial 4 — signals: spectrogram, order tracking, FFT and envelopes of a run-up.
//
// Engineers read run-ups as waterfalls and order plots, not as raw series. These analyses work
// on any time series — a probe of a simulation or a measured signal from `read_csv` — so here a
// synthetic run-up stands in for one, and every number is checked against its synthesis.
//
// A 28-tooth pinion runs up 600 → 1800 rpm in 3 s. Its "probe" carries the 1st and 2nd mesh
// orders (28×, 56×) with amplitudes 1 N and 0.3 N; its "mesh force" is 1000 N static with a
// 150 N ripple at the mesh frequency. Speeds are rad/s and frequencies Hz throughout; only the
// plots show rpm.

import "std/signals" as sig;

let z = 28;
let fs = 16384 * Hz;
let n0 = 600 * rpm;
let n1 = 1800 * rpm;
let speed = sig::runup(n0, n1, 3 * s);
let probe = order_signal(speed, #{ sample_rate: fs, orders: [z, 2 * z], amplitudes: [1.0, 0.3],
                                   name: "probe", unit: "N" });
let force = order_signal(speed, #{ sample_rate: fs, orders: [z], amplitudes: [150.0], offset: 1000.0,
                                   name: "mesh force", unit: "N" });
print(probe);

// --- 1. Spectrogram over speed with the mesh-order lines ------------------------------------
// 1024-sample Hann frames (62.5 ms, 16 Hz bins) every 256 samples, in dB re 1 N. The lines
// f = k·z·n/60 are drawn from the speed profile and labelled "28×", "56×".
let sg = spectrogram(probe, #{ length: 1024, overlap: 0.75, f_max: 2000 * Hz, db: true,
                               speed: speed, orders: sig::mesh_orders(z, 2),
                               title: "probe during the run-up" });
print(sg);
sg.save("04_spectrogram.svg");
waterfall(sg, #{ title: "probe: waterfall" }).save("04_waterfall.svg");

// --- 2. Order tracking and the order map ----------------------------------------------------
// Angle-domain tracking: blocks of 8 revolutions, each order evaluated exactly (no bins).
let tracks = order_track(probe, #{ speed: speed, orders: [z, 2 * z] });
sig::order_plot(tracks, "probe: mesh orders against speed").save("04_order_tracks.svg");
tracks.to_csv("04_order_tracks.csv");
let omap = order_map(probe, #{ speed: speed, max_order: 80, title: "probe: order map" });
print(omap);
omap.save("04_order_map.svg");

// --- 3. FFT of a steady stretch ---------------------------------------------------------------
// One second at a constant 1500 rpm: the mesh orders sit at 28·25 = 700 Hz and 1400 Hz. The
// flat-top window reads a sine's amplitude within 0.01 dB wherever it falls in a bin; Hann
// resolves better but reads up to 1.42 dB low half a bin off (scalloping).
let steady_speed = sig::profile([[0.0, 1500 * rpm], [1.0 * s, 1500 * rpm]]);
let steady = order_signal(steady_speed, #{ sample_rate: fs, orders: [z, 2 * z], amplitudes: [1.0, 0.3],
                                           name: "probe", unit: "N" });
let flat = spectrum(steady, #{ window: "flat_top", f_max: 2000 * Hz });
let hann = spectrum(steady, #{ f_max: 2000 * Hz });
let power = spectrum(steady, #{ kind: "power" });
plot([hann, flat], #{ title: "probe at 1500 rpm", labels: ["Hann", "flat top"] }).save("04_spectrum.svg");

// --- 4. Per-mesh-cycle envelope and dynamic factor --------------------------------------------
let env = envelope(force, #{ speed: speed, teeth: z });
print(env);
let k_dyn = env.dynamic_factor(1000*N);
sig::envelope_plot(env, "mesh force per mesh cycle").save("04_envelope.svg");
env.to_json("04_envelope.json");

// --- 5. Campbell diagram ----------------------------------------------------------------------
// Two (assumed) natural frequencies against the mesh orders: a constant mode f meets order k
// at n = 60·f/k.
let modes = [700.0 * Hz, 1500.0 * Hz];
let cd = campbell(#{ speeds: [0.0, 3000 * rpm], frequencies: modes, orders: [z, 2 * z],
                     labels: ["mode 1", "mode 2"], title: "Campbell diagram" });
print(cd);
cd.save("04_campbell.svg");

// --- 6. One page with everything --------------------------------------------------------------
report("04_report.html",
       [sg, omap, sig::order_plot(tracks, "mesh orders"), sig::envelope_plot(env, "mesh force"),
        plot(flat, #{ title: "steady 1500 rpm, flat top" }), cd],
       #{ title: "Tutorial 4: signals of a run-up",
          numbers: [["mesh order 28× amplitude", tracks[0].mean(), "N"],
                    ["mesh order 56× amplitude", tracks[1].mean(), "N"],
                    ["largest dynamic factor", k_dyn.max(), ""],
                    ["first crossing", cd.crossings[0].speed / rpm, "rpm"]],
          notes: "A synthetic run-up 600 → 1800 rpm in 3 s of a 28-tooth pinion." });

// --- checks -----------------------------------------------------------------------------------
// Spectrogram: on a linear chirp a symmetric frame's spectrum is centred on the instantaneous
// frequency at the frame centre, so the ridge (the 28× line, the strongest) lies within one
// bin of 28·n/60 in every frame.
let ridge = sg.ridge();
let sp = sg.speed;
let worst = 0.0;
for i in 0..ridge.len {
    let err = abs(ridge[i] - z * sp[i] / rev);
    if err > worst { worst = err; }
}
print(`ridge: worst deviation ${fmt(worst)}, bin ${fmt(sg.resolution)}`);
assert(worst <= sg.resolution, "the spectrogram ridge follows the 28× line within one bin");
assert_close(sg.resolution, fs / 1024, 1e-12, "bin width fs/N");

// Order tracking is an exact angle-domain DFT at each order (a quadrature over the samples, no
// interpolation), and a block of 8 revolutions holds whole periods of both orders, so they are
// orthogonal: the amplitudes come back to roundoff (measured 5e-12). 1e-6 leaves room for
// roundoff over 49 153 samples; the issue asks for 1 %.
for (t, i) in tracks {
    let a = [1.0, 0.3][i] * N;
    assert_close(t.max(), a, 1e-6, `order ${(i + 1) * z} largest amplitude`);
    assert_close(t.min(), a, 1e-6, `order ${(i + 1) * z} smallest amplitude`);
}
// The order map resamples each block in angle (cubic interpolation, < 0.1 % loss above 14
// samples per period; here ≥ 2048/56 = 36) and puts order 28 on bin 28·8 exactly (measured
// 1.3e-4 low).
let m28 = omap.at_order(z);
assert_close(m28.min(), 1.0*N, 1e-3, "order map at 28×, lowest");
assert_close(m28.max(), 1.0*N, 1e-3, "order map at 28×, highest");

// Steady FFT: flat top reads the amplitude within its 0.0098 dB (0.113 %) scalloping; the peak
// is within one bin (1 Hz) of 700 Hz. Hann reads between 10^(−1.42/20) = 0.849 and 1.
let p = peak(flat);
assert_close(p.y, 1.0*N, 0.0012, "28× amplitude, flat-top window");
assert(abs(p.x - 700*Hz) <= 1*Hz, "28× peak at 700 Hz");
let ph = peak(hann);
assert(ph.y <= (1.0 + 1e-9)*N && ph.y >= 0.849*N, "Hann reading within its scalloping loss");
// Energy correction (Parseval): the power bins sum to the mean square (1² + 0.3²)/2 = 0.545 N²
// (the weighted mean square of a stationary signal; over 700 periods the difference is < 1e-3).
assert_close(power.mean() * power.len, 0.545*N**2, 1e-3, "power spectrum sums to the mean square");

// Envelope: per mesh cycle of F = 1000 + 150·sin(28θ) the peak is 1150 N, sampled at
// M = fs/f_mesh ≥ 16384/840 = 19.5 samples per cycle, so it reads within 150·(1 − cos(π/M)).
let m_min = fs / (z * n1 / rev);
let peak_tol = 150.0 * (1.0 - cos(PI() / m_min));
assert(env.max.max() <= (1150.0 + 1e-9)*N && env.max.min() >= (1150.0 - peak_tol)*N, "per-cycle peak");
assert_close(k_dyn.max(), 1.15, peak_tol / 1150.0, "dynamic factor (1000 + 150)/1000");
// RMS √(1000² + 150²/2): a cycle holds m ≥ 19 samples, not a whole number, so the sample means
// of sin and cos 2u are off by up to 1/m: |rms − R| ≤ (2·1000·150 + 150²/2)/(2·m·R) ≈ 8 N.
let r = sqrt(1000.0 * 1000.0 + 150.0 * 150.0 / 2.0) * N;
let rms_tol = (2.0 * 1000.0 * 150.0 + 150.0 * 150.0 / 2.0)*N*N / (2.0 * 19.0 * r) / r;
assert_close(env.rms.max(), r, rms_tol, "per-cycle RMS, highest");
assert_close(env.rms.min(), r, rms_tol, "per-cycle RMS, lowest");
// The envelope's speeds are the mean speed over each cycle: within the run-up's range.
assert(env.max.x.min() >= n0 && env.max.x.max() <= n1, "cycle speeds inside 600–1800 rpm");

// Campbell: 700 Hz meets 28× at 1500 rpm and 56× at 750 rpm; 1500 Hz meets 56× at 1607 rpm
// (and 28× only at 3214 rpm, beyond the 3000 rpm range): three crossings, exact.
assert(cd.crossings.len() == 3, "three crossings inside 0–3000 rpm");
for c in cd.crossings {
    assert_close(c.speed, modes[c.mode] * rev / c.order, 1e-12, "crossing at n = f/k revolutions per second");
}
assert_close(cd.crossings[0].speed / rpm, 1500.0, 1e-12, "mode 1 meets 28× at 1500 rpm");
