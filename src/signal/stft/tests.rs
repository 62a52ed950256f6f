//! Tests of the spectrogram: ridge on a chirp, frame lengths, speed axis and order lines.
use super::*;
use std::f64::consts::PI;

fn chirp(fs: f64, duration: f64, f0: f64, f1: f64) -> (Series, f64) {
    let n = (fs * duration) as usize;
    let k = (f1 - f0) / duration;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let y = t
        .iter()
        .map(|&t| 0.8 * (2.0 * PI * (f0 * t + 0.5 * k * t * t)).sin())
        .collect();
    (Series::time("chirp", "N", t, y).unwrap(), k)
}

#[test]
fn chirp_ridge_is_on_the_instantaneous_frequency() {
    // Linear chirp f(t) = f0 + k·t: at a symmetric window's centre the frame's spectrum is
    // centred on f(t_c), so the ridge must sit within one bin (16 Hz) of it in every frame.
    let (fs, f0, f1) = (8192.0, 200.0, 3500.0);
    let (s, k) = chirp(fs, 4.0, f0, f1);
    let p = SpectrogramParams {
        length: FrameLength::Samples(512),
        overlap: 0.75,
        ..Default::default()
    };
    let sg = spectrogram(&s, &p, &Control::none()).unwrap();
    let df = sg.resolution();
    assert_eq!(df, 16.0);
    assert_eq!(sg.frames(), 1 + (s.len() - 512) / 128);
    let ridge = sg.ridge();
    let mut worst: f64 = 0.0;
    for (t, f) in sg.time.iter().zip(&ridge) {
        let expected = f0 + k * t;
        worst = worst.max((f - expected).abs() / df);
    }
    println!(
        "chirp ridge: worst error {worst:.3} bins over {} frames",
        sg.frames()
    );
    assert!(worst <= 1.0, "worst ridge error {worst} bins");
    // Peak amplitude: a chirp sweeping ~3 bins per frame under Hann loses under 15 %.
    let peak = sg.values.iter().cloned().fold(0.0, f64::max);
    assert!(peak > 0.8 * 0.85 && peak <= 0.8 * 1.0001, "{peak}");
}

#[test]
fn frame_length_in_seconds_and_f_max() {
    let (s, _) = chirp(1000.0, 2.0, 50.0, 150.0);
    let p = SpectrogramParams {
        length: FrameLength::Seconds(0.256),
        f_max: Some(200.0),
        overlap: 0.0,
        ..Default::default()
    };
    let sg = spectrogram(&s, &p, &Control::none()).unwrap();
    assert_eq!(sg.frame_length, 256);
    assert_eq!(sg.hop, 256);
    // 1000/256 Hz bins up to 200 Hz: floor(200·0.256) + 1 = 52 bins.
    assert_eq!(sg.bins(), 52);
    assert!((sg.time[0] - 0.128).abs() < 1e-12);
    // One bad parameter at a time on otherwise valid options; each message names the
    // analysis and parameter, the value and the allowed range.
    let ok = SpectrogramParams {
        length: FrameLength::Samples(256),
        ..Default::default()
    };
    assert!(spectrogram(&s, &ok, &Control::none()).is_ok());
    for (bad, msg) in [
        (
            SpectrogramParams {
                overlap: 0.99,
                ..ok.clone()
            },
            "spectrogram: overlap 0.99 is outside 0–0.95",
        ),
        (
            SpectrogramParams {
                length: FrameLength::Samples(4),
                ..ok.clone()
            },
            "spectrogram: window length 4 is outside 8–2000 samples (the signal's length)",
        ),
        (
            SpectrogramParams {
                length: FrameLength::Samples(4096),
                ..ok.clone()
            },
            "spectrogram: window length 4096 is outside 8–2000 samples (the signal's length)",
        ),
        (
            SpectrogramParams {
                length: FrameLength::Seconds(-1.0),
                ..ok.clone()
            },
            "spectrogram: window length -1 is outside 8 samples to the signal's 2 s",
        ),
        (
            SpectrogramParams {
                f_max: Some(0.0),
                ..ok.clone()
            },
            "spectrogram: f_max 0 is outside 3.90625–500 Hz (one bin to Nyquist)",
        ),
    ] {
        assert_eq!(
            spectrogram(&s, &bad, &Control::none())
                .unwrap_err()
                .to_string(),
            msg
        );
    }
}

#[test]
fn speed_axis_and_order_lines_follow_the_runup() {
    // A run-up 600 → 3000 rpm in 2 s with a 20th-order component: the ridge follows the
    // 20× line within one bin, and the order line is exactly 20·n/60.
    let fs = 8192.0;
    let n = (2.0 * fs) as usize;
    let (w0, w1) = (600.0 * RPM, 3000.0 * RPM);
    let a = (w1 - w0) / 2.0;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let y = t
        .iter()
        .map(|&t| (20.0 * (w0 * t + 0.5 * a * t * t)).sin())
        .collect();
    let s = Series::time("probe", "m", t.clone(), y).unwrap();
    let speed = crate::signal::synth::linear_speed(t.clone(), w0, a);
    let sg = spectrogram(
        &s,
        &SpectrogramParams {
            length: FrameLength::Samples(1024),
            ..Default::default()
        },
        &Control::none(),
    )
    .unwrap()
    .with_speed(&speed)
    .unwrap();
    let lines = sg.order_lines(&[20.0, 40.0], XAxis::Speed).unwrap();
    assert_eq!(lines[0].label, "20×");
    let ridge = sg.ridge();
    for ((x, f), r) in lines[0].points.iter().zip(&ridge) {
        assert!((f - 20.0 * x / 60.0).abs() < 1e-9);
        assert!(
            (r - f).abs() <= sg.resolution(),
            "ridge {r} Hz vs order line {f} Hz"
        );
    }
    let g = sg.grid(XAxis::Speed).unwrap();
    g.validate().unwrap();
    assert_eq!(g.x_unit, "rpm");
    // Linear profile: the interpolated edges are the profile at centre ∓ half a hop (roundoff).
    let half_hop = 0.5 * sg.hop as f64 / fs;
    let rpm_at = |t: f64| (w0 + a * t) / RPM;
    assert!((g.x_edges[0] - rpm_at(sg.time[0] - half_hop)).abs() < 1e-9);
    assert!((g.x_edges[g.nx()] - rpm_at(sg.time[sg.frames() - 1] + half_hop)).abs() < 1e-9);
    // A coast-down gives an increasing speed axis too (frames reversed).
    let down = sg.clone().with_speed_fn(|t| w1 - a * t);
    let gd = down.grid(XAxis::Speed).unwrap();
    gd.validate().unwrap();
    assert_eq!(gd.values[..gd.ny()], g.values[(g.nx() - 1) * g.ny()..]);
    // No speed: a clear error, not a panic.
    let plain = spectrogram(&s, &SpectrogramParams::default(), &Control::none()).unwrap();
    assert!(plain.grid(XAxis::Speed).is_err());
    assert!(plain.grid(XAxis::Time).is_ok());
}
