//! Signal-analysis recipes built on `spectrogram`, `order_track`, `envelope` and `plot`
//! (SI in and out; the plots show speed in rpm).
//!
//! ```rhai
//! import "std/signals" as sig;
//! let speed = sig::runup(1000*rpm, 15000*rpm, 10*s);
//! let a = sig::runup_analysis(probe, speed, 28, 2);
//! report("runup.html", a.plots, #{ title: "run-up" });
//! ```

/// Speed series (rad/s over s) of a constant-acceleration run-up from `from` to `to` (speeds)
/// in `duration` (a time); a coast-down has from > to.
fn runup(from, to, duration) {
    series([0*s, duration], [from, to], #{ name: "speed", unit: "rad/s", x_unit: "s" })
}

/// Speed series (rad/s over s) through [[t (a time), speed], …], linear between the points.
fn profile(points) {
    let t = [];
    let w = [];
    for p in points {
        t.push(p[0]);
        w.push(p[1]);
    }
    series(t, w, #{ name: "speed", unit: "rad/s", x_unit: "s" })
}

/// The first `count` mesh orders of a gear with `teeth` teeth: [z, 2z, …] (multiples of its shaft speed).
fn mesh_orders(teeth, count) {
    let o = [];
    for k in 1..=count {
        o.push(k * teeth);
    }
    o
}

/// Plot of order tracks (the array `order_track` returns) against speed in rpm.
fn order_plot(tracks, title) {
    let curves = [];
    for t in tracks {
        curves.push(against_rpm(t));
    }
    plot(curves, #{ title: title })
}

/// Plot of an envelope's per-cycle max, RMS and min against speed in rpm.
fn envelope_plot(env, title) {
    plot([against_rpm(env.max), against_rpm(env.rms), against_rpm(env.min)],
         #{ title: title, labels: ["max", "rms", "min"] })
}

/// Run-up post-processing of `signal` for a gear with `teeth` teeth on the shaft turning at
/// `speed` (a speed series): spectrogram over speed in dB with the first `count` mesh orders,
/// their order tracks and the per-mesh-cycle envelope. Returns #{ spectrogram, tracks,
/// envelope, plots } with `plots` ready for `report`.
fn runup_analysis(signal, speed, teeth, count) {
    let orders = mesh_orders(teeth, count);
    let sg = spectrogram(signal, #{ speed: speed, orders: orders, db: true,
                                    title: `${signal.name}: spectrogram` });
    let tracks = order_track(signal, #{ speed: speed, orders: orders });
    let env = envelope(signal, #{ speed: speed, teeth: teeth });
    #{
        spectrogram: sg,
        tracks: tracks,
        envelope: env,
        plots: [sg, order_plot(tracks, `${signal.name}: mesh orders`),
                envelope_plot(env, `${signal.name}: per mesh cycle`)]
    }
}
