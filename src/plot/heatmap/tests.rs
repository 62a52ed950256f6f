//! Tests of the heatmap, line-chart and waterfall renderers.

use super::lines::*;
use super::svg::{nice_ticks, tick_label};
use super::waterfall::*;
use super::xmlcheck::check_xml;
use super::*;
use crate::control::Control;
use crate::series::Series;
use crate::signal::stft::{spectrogram, FrameLength, SpectrogramParams, XAxis};
use crate::units::RPM;

#[test]
fn the_checker_rejects_broken_xml() {
    // The checker itself must be able to fail, or the SVG tests prove nothing.
    assert!(check_xml("<svg><g></svg>").is_err());
    assert!(check_xml("<svg><g/></svg><svg/>").is_err());
    assert!(check_xml("<svg a=\"1\" a=\"2\"/>").is_err());
    assert!(check_xml("<svg><text>a & b</text></svg>").is_err());
    assert!(check_xml("<svg a=1/>").is_err());
    assert_eq!(
        check_xml("<svg><text x=\"1\">a &amp; b</text><g/></svg>").unwrap(),
        ["svg", "text", "g"]
    );
}

/// A run-up 600 → 3000 rpm in 4 s, 16 kHz, with orders 28 and 56 of a 28-tooth pinion.
fn runup_sg() -> crate::signal::stft::Spectrogram {
    let fs = 16_384.0;
    let n = (4.0 * fs) as usize;
    let (w0, w1) = (600.0 * RPM, 3000.0 * RPM);
    let a = (w1 - w0) / 4.0;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let y = t.iter().map(|&t| {
        let th = w0 * t + 0.5 * a * t * t;
        (28.0 * th).sin() + 0.3 * (56.0 * th).sin()
    });
    let s = Series::time("mesh force", "N", t.clone(), y.collect()).unwrap();
    let speed = crate::signal::synth::linear_speed(t.clone(), w0, a);
    let params = SpectrogramParams {
        length: FrameLength::Samples(1024),
        db_reference: Some(1.0),
        f_max: Some(3000.0),
        ..Default::default()
    };
    spectrogram(&s, &params, &Control::none())
        .unwrap()
        .with_speed(&speed)
        .unwrap()
}

/// The run-up's spectrogram grid over speed, and its 28× and 56× order lines.
fn runup_spectrogram() -> (Grid, Vec<Overlay>) {
    let sg = runup_sg();
    let lines = sg.order_lines(&[28.0, 56.0], XAxis::Speed).unwrap();
    (
        sg.grid(XAxis::Speed).unwrap(),
        lines.iter().map(Overlay::from).collect(),
    )
}

#[test]
fn spectrogram_svg_is_well_formed_and_holds_its_elements() {
    let (grid, overlays) = runup_spectrogram();
    let opts = HeatmapOptions {
        title: "run-up".into(),
        span: Some(80.0),
        overlays,
        ..Default::default()
    };
    let svg = render(&grid, &opts).unwrap();
    let names = check_xml(&svg).unwrap_or_else(|e| panic!("{e}"));
    for class in [
        "cells",
        "x-axis",
        "y-axis",
        "colour-bar",
        "overlays",
        "title",
    ] {
        assert!(
            svg.contains(&format!("class=\"{class}\"")),
            "missing {class}"
        );
    }
    for text in [
        ">run-up<",
        ">speed (rpm)<",
        ">frequency (Hz)<",
        ">mesh force amplitude (dB re 1 N)<",
        ">28×<",
        ">56×<",
    ] {
        assert!(svg.contains(text), "missing text {text}");
    }
    // Colour bar: one rectangle per level (64) plus its frame; order lines as polylines.
    let bar = &svg[svg.find("class=\"colour-bar\"").unwrap()..];
    assert_eq!(bar.matches("<rect").count(), 65);
    assert_eq!(names.iter().filter(|n| *n == "polyline").count(), 2);
    assert!(names.iter().filter(|n| *n == "path").count() >= 10);
    // Deterministic: the same input, analysed again from scratch and rendered through the
    // one-call path, gives the same bytes.
    let again = spectrogram_svg(
        &runup_sg(),
        XAxis::Speed,
        &[28.0, 56.0],
        &HeatmapOptions {
            title: "run-up".into(),
            span: Some(80.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(svg, again);
}

#[test]
fn binning_keeps_a_single_peak_and_merges_equal_cells() {
    // 1000 × 1000 cells, all 0 but one at 1: after MAX-binning to ≤ 300 × 256 the top colour
    // still appears, as exactly one one-cell rectangle; every row of 0s is one merged run.
    let n = 1000;
    let mut values = vec![0.0; n * n];
    values[537 * n + 421] = 1.0;
    let edges: Vec<f64> = (0..=n).map(|i| i as f64).collect();
    let grid = Grid {
        name: "test".into(),
        unit: "".into(),
        x_name: "x".into(),
        x_unit: "m".into(),
        y_name: "y".into(),
        y_unit: "m".into(),
        x_edges: edges.clone(),
        y_edges: edges,
        values,
    };
    let opts = HeatmapOptions {
        levels: 16,
        ..Default::default()
    };
    let svg = render(&grid, &opts).unwrap();
    check_xml(&svg).unwrap();
    let top = format!("<path fill=\"{}\" d=\"", viridis(15.5 / 16.0));
    let i = svg.find(&top).expect("the peak's colour is drawn");
    let d = &svg[i + top.len()..svg[i..].find("\"/>").unwrap() + i];
    assert_eq!(d.matches('z').count(), 1, "{d}");
    let bottom = format!("<path fill=\"{}\" d=\"", viridis(0.5 / 16.0));
    let j = svg.find(&bottom).unwrap();
    let runs = svg[j..].split("\"/>").next().unwrap().matches('z').count();
    let rows = grid.bin_max(300, 256).ny();
    assert!(runs <= rows + 2, "{runs} runs for {rows} rows");
}

#[test]
fn a_two_million_sample_spectrogram_stays_under_two_megabytes() {
    // Worst case for run merging: white noise (every cell differs from its neighbour) plus a
    // chirp, 2 M samples, full bandwidth, in dB.
    let n = 2_000_000;
    let fs = 200_000.0;
    let mut state = 7u64;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let y = t.iter().map(|&t| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            + (2.0 * std::f64::consts::PI * (100.0 + 1000.0 * t) * t).sin()
    });
    let s = Series::time("noise", "N", t.clone(), y.collect()).unwrap();
    let sg = spectrogram(
        &s,
        &SpectrogramParams {
            db_reference: Some(1.0),
            ..Default::default()
        },
        &Control::none(),
    )
    .unwrap();
    assert!(sg.frames() > 900 && sg.bins() == 2049);
    let svg = render(
        &sg.grid(XAxis::Time).unwrap(),
        &HeatmapOptions {
            levels: 256,
            ..Default::default()
        },
    )
    .unwrap();
    println!("SVG of a 2 M-sample noise spectrogram: {} bytes", svg.len());
    assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
    check_xml(&svg).unwrap();
}

#[test]
fn ticks_are_round_numbers() {
    assert_eq!(
        nice_ticks(0.0, 15000.0, 6),
        (vec![0.0, 5000.0, 10000.0, 15000.0], 5000.0)
    );
    assert_eq!(nice_ticks(-1.0, 1.0, 4).0, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    assert_eq!(tick_label(0.5, 0.5), "0.5");
    assert_eq!(tick_label(1e-9 * 0.1, 0.5), "0.0");
    assert_eq!(tick_label(2e-6, 1e-6), "2e-6");
    assert_eq!(tick_label(12000.0, 2000.0), "12000");
    assert_eq!(viridis(0.0), "#440154");
    assert_eq!(viridis(1.0), "#fde725");
}

#[test]
fn campbell_and_waterfall_render() {
    // Campbell: two modes (solid), the 28× mesh order (dashed), one crossing marked.
    let speeds: Vec<f64> = (0..=15).map(|i| 1000.0 * i as f64).collect();
    let chart = LineChart {
        title: "Campbell".into(),
        x_name: "speed".into(),
        x_unit: "rpm".into(),
        y_name: "frequency".into(),
        y_unit: "Hz".into(),
        lines: vec![
            ChartLine {
                label: "mode 1".into(),
                points: speeds.iter().map(|&n| (n, 2000.0)).collect(),
                dashed: false,
            },
            ChartLine {
                label: "mode 2".into(),
                points: speeds.iter().map(|&n| (n, 4500.0 + 0.01 * n)).collect(),
                dashed: false,
            },
            ChartLine {
                label: "28×".into(),
                points: speeds.iter().map(|&n| (n, 28.0 * n / 60.0)).collect(),
                dashed: true,
            },
        ],
        markers: vec![Marker {
            x: 60.0 * 2000.0 / 28.0,
            y: 2000.0,
            label: "4286 rpm".into(),
            weight: 0.0,
        }],
        ..Default::default()
    };
    let svg = render_lines(&chart).unwrap();
    let names = check_xml(&svg).unwrap();
    assert_eq!(names.iter().filter(|n| *n == "circle").count(), 1);
    assert!(svg.contains(">mode 2<") && svg.contains(">28×<") && svg.contains(">speed (rpm)<"));
    let (grid, _) = runup_spectrogram();
    let w = render_waterfall(
        &grid,
        &WaterfallOptions {
            span: Some(60.0),
            ..Default::default()
        },
    )
    .unwrap();
    let names = check_xml(&w).unwrap();
    // 127 frames MAX-binned in groups of ⌈127/40⌉ = 4 give 32 traces.
    assert_eq!(
        names.iter().filter(|n| *n == "polygon").count(),
        grid.bin_max(40, 1).nx()
    );
    assert_eq!(grid.bin_max(40, 1).nx(), 32);
    assert!(w.contains(">frequency (Hz)<") && w.contains(">speed (rpm)<"));
}

#[test]
fn bad_options_are_refused() {
    let (grid, _) = runup_spectrogram();
    assert_eq!(
        render(
            &grid,
            &HeatmapOptions {
                levels: 1,
                ..Default::default()
            }
        ),
        Err(PlotError::Levels(1))
    );
    assert!(matches!(
        render(
            &grid,
            &HeatmapOptions {
                width: 100,
                ..Default::default()
            }
        ),
        Err(PlotError::Size { .. })
    ));
    assert!(matches!(
        render(
            &grid,
            &HeatmapOptions {
                range: Some((1.0, 1.0)),
                ..Default::default()
            }
        ),
        Err(PlotError::Range { .. })
    ));
    let mut empty = grid.clone();
    empty.values.iter_mut().for_each(|v| *v = f64::NAN);
    assert!(matches!(
        render(&empty, &HeatmapOptions::default()),
        Err(PlotError::NoData(_))
    ));
    let mut broken = grid;
    broken.values.pop();
    assert!(matches!(
        render(&broken, &HeatmapOptions::default()),
        Err(PlotError::Grid(_))
    ));
}

/// Golden file of a small heatmap; regenerate with `UPDATE_GOLDEN=1 cargo test --release --lib golden`
/// after a deliberate change of the renderer, and look at the new picture before committing it.
#[test]
fn small_heatmap_matches_its_golden_file() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/src/plot/heatmap/golden/small_heatmap.svg"
    );
    // 6 × 4 cells: value = ix + 10·iy on uneven x edges, one missing cell, one order line.
    let x_edges = vec![0.0, 1.0, 2.5, 3.0, 4.0, 6.0, 7.0];
    let y_edges = vec![0.0, 100.0, 200.0, 300.0, 400.0];
    let mut values: Vec<f64> = (0..24)
        .map(|i| (i / 4) as f64 + 10.0 * (i % 4) as f64)
        .collect();
    values[9] = f64::NAN;
    let grid = Grid {
        name: "amplitude".into(),
        unit: "N".into(),
        x_name: "time".into(),
        x_unit: "s".into(),
        y_name: "frequency".into(),
        y_unit: "Hz".into(),
        x_edges,
        y_edges,
        values,
    };
    let opts = HeatmapOptions {
        title: "golden <small> & simple".into(),
        levels: 8,
        overlays: vec![Overlay {
            label: "2×".into(),
            points: vec![(0.0, 0.0), (7.0, 500.0)],
        }],
        ..Default::default()
    };
    let svg = render(&grid, &opts).unwrap();
    check_xml(&svg).unwrap();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(std::path::Path::new(path).parent().unwrap()).unwrap();
        std::fs::write(path, &svg).unwrap();
    }
    let golden =
        std::fs::read_to_string(path).expect("golden file; create it with UPDATE_GOLDEN=1");
    assert_eq!(
        svg, golden,
        "the heatmap SVG changed; see the test doc to regenerate"
    );
}

#[test]
fn order_map_renders_over_speed_and_order() {
    // Order map of a 1200 → 2400 rpm run-up with order 10: speed (rpm) × order heatmap whose
    // hottest colour sits on the 10th-order row.
    use crate::signal::order::{order_map, OrderParams};
    use crate::signal::Reference;
    let fs = 20_000.0;
    let (w0, w1) = (1200.0 * RPM, 2400.0 * RPM);
    let a = (w1 - w0) / 2.0;
    let t: Vec<f64> = (0..40_000).map(|i| i as f64 / fs).collect();
    let y = t
        .iter()
        .map(|&t| (10.0 * (w0 * t + 0.5 * a * t * t)).sin())
        .collect();
    let s = Series::time("probe", "m", t.clone(), y).unwrap();
    let speed = crate::signal::synth::linear_speed(t.clone(), w0, a);
    let params = OrderParams {
        revolutions: 4,
        max_order: Some(20.0),
        ..Default::default()
    };
    let grid = order_map(&s, Reference::Speed(&speed), &params, &Control::none())
        .unwrap()
        .grid()
        .unwrap();
    let svg = render(&grid, &HeatmapOptions::default()).unwrap();
    check_xml(&svg).unwrap();
    assert!(
        svg.contains(">speed (rpm)<")
            && svg.contains(">order<")
            && svg.contains(">probe order map (m)<")
    );
    let hot = format!("<path fill=\"{}\" d=\"", viridis(63.5 / 64.0));
    let i = svg.find(&hot).expect("peak colour drawn");
    // Every run of the peak colour lies in the pixel row of order 10: y from the map of 10 ± 1/8.
    let d = &svg[i + hot.len()..i + svg[i..].find("\"/>").unwrap()];
    let y0: i64 = d[1..].split(['h', ' ']).nth(1).unwrap().parse().unwrap();
    let row_top = 44.0 + 420.0 * (1.0 - (10.0 + 0.125) / grid.y_edges[grid.ny()]);
    assert!(
        (y0 as f64 - row_top).abs() <= 1.0,
        "peak row at y = {y0}, order 10 at {row_top}"
    );
}

/// A Campbell chart of 14 constant modes 5 Hz apart and one at 2000 Hz crossed by orders 1, 2,
/// 3 and 28 of a 0–6000 rpm sweep: the low crossings crowd within a few pixels, as in the
/// paper gearbox's diagram.
fn crowded_campbell() -> LineChart {
    let mut chart = LineChart {
        title: "crowded".into(),
        x_name: "speed".into(),
        x_unit: "rpm".into(),
        y_name: "frequency".into(),
        y_unit: "Hz".into(),
        ..Default::default()
    };
    let mut modes: Vec<f64> = (1..=14).map(|i| 5.0 * i as f64).collect();
    modes.push(2000.0);
    for (i, f) in modes.iter().enumerate() {
        chart.lines.push(ChartLine {
            label: format!("{f} Hz mode {} with a long descriptive label", i + 1),
            points: vec![(0.0, *f), (6000.0, *f)],
            dashed: false,
        });
    }
    for k in [1.0, 2.0, 3.0, 28.0] {
        chart.lines.push(ChartLine {
            label: format!("{k}×"),
            points: vec![(0.0, 0.0), (6000.0, k * 100.0)],
            dashed: true,
        });
        for f in &modes {
            let rpm = 60.0 * f / k;
            if rpm <= 6000.0 {
                chart.markers.push(Marker {
                    x: rpm,
                    y: *f,
                    label: format!("{rpm:.0} rpm"),
                    weight: *f,
                });
            }
        }
    }
    chart
}

/// (x, y, anchor, text) of every crossing label (`font-size="10"` texts) of a chart's SVG.
fn marker_labels(svg: &str) -> Vec<(f64, f64, String, String)> {
    let attr = |line: &str, name: &str| -> String {
        let key = format!("{name}=\"");
        let i = line.find(&key).unwrap() + key.len();
        line[i..i + line[i..].find('"').unwrap()].to_string()
    };
    svg.lines()
        .filter(|l| l.starts_with("<text") && l.contains("font-size=\"10\""))
        .map(|l| {
            let text = l[l.find('>').unwrap() + 1..l.rfind("</text>").unwrap()].to_string();
            (
                attr(l, "x").parse().unwrap(),
                attr(l, "y").parse().unwrap(),
                attr(l, "text-anchor"),
                text,
            )
        })
        .collect()
}

#[test]
fn campbell_labels_do_not_overlap_and_the_strongest_keep_theirs() {
    let chart = crowded_campbell();
    let svg = render_lines(&chart).unwrap();
    check_xml(&svg).unwrap();
    let labels = marker_labels(&svg);
    let circles = svg.matches("<circle").count();
    // Every crossing is marked; not every one can be labelled in the crowd (42 crossings of
    // orders 1–3 below 70 Hz, about 15 px of a 420-px-high frame).
    assert_eq!(circles, chart.markers.len());
    assert!(
        !labels.is_empty() && labels.len() < circles,
        "{} of {circles}",
        labels.len()
    );
    // Boxes at the renderer's character width (6 px at 10 px) and 11 px line height must not
    // intersect: the placement rule, re-derived from the drawn coordinates.
    let boxes: Vec<(f64, f64, f64, f64)> = labels
        .iter()
        .map(|(x, y, anchor, t)| {
            let w = 6.0 * t.chars().count() as f64;
            let (l, r) = if anchor == "start" {
                (*x, x + w)
            } else {
                (x - w, *x)
            };
            (l, y - 9.0, r, y + 2.0)
        })
        .collect();
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            let hit = a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
            assert!(!hit, "labels overlap: {a:?} and {b:?}");
        }
    }
    // The heaviest marker (2000 Hz, weight = frequency) is labelled whatever the crowd.
    let top = chart
        .markers
        .iter()
        .max_by(|a, b| a.weight.total_cmp(&b.weight))
        .unwrap();
    assert!(
        labels.iter().any(|l| l.3 == top.label),
        "{} unlabelled",
        top.label
    );
    // The legend says how many went without a label.
    let missing = circles - labels.len();
    assert!(
        svg.contains(&format!(">{missing} crossings unlabelled<")),
        "{svg}"
    );
}

#[test]
fn campbell_legend_fits_the_picture_and_modes_have_distinct_colours() {
    let chart = crowded_campbell();
    let svg = render_lines(&chart).unwrap();
    let legend = &svg[svg.find("<g class=\"legend\">").unwrap()..];
    // Each legend text starts at x and runs at most 7 px per character (the 12 px font's
    // width with margin): the shortened labels must end inside the 820-px picture.
    for line in legend.lines().filter(|l| l.contains("<text")) {
        let x: f64 = {
            let i = line.rfind("<text x=\"").unwrap() + 9;
            line[i..i + line[i..].find('"').unwrap()].parse().unwrap()
        };
        let text = &line[line.rfind("\">").unwrap() + 2..line.rfind("</text>").unwrap()];
        let right = x + 7.0 * text.chars().count() as f64;
        assert!(right <= chart.width as f64, "`{text}` ends at {right} px");
    }
    // 15 modes, 15 different colours.
    let colours: Vec<&str> = legend
        .lines()
        .filter_map(|l| l.find("stroke=\"#").map(|i| &l[i + 8..i + 15]))
        .collect();
    let modes: std::collections::BTreeSet<&str> = colours[..15].iter().copied().collect();
    assert_eq!(modes.len(), 15, "{colours:?}");
}

#[test]
fn campbell_crossing_labels_keep_off_the_order_end_labels() {
    // Issue 16: a crossing label near the right edge was drawn over the "0.528×" end label.
    // Both kinds of label, re-derived from the drawn coordinates at the renderer's widths
    // (crossings 6 px per character, 11 px high; bold end labels 7 px per character, ending at
    // their x), must not intersect.
    let chart = crowded_campbell();
    let svg = render_lines(&chart).unwrap();
    let crossing: Vec<(f64, f64, f64, f64)> = marker_labels(&svg)
        .iter()
        .map(|(x, y, anchor, t)| {
            let w = 6.0 * t.chars().count() as f64;
            let (l, r) = if anchor == "start" {
                (*x, x + w)
            } else {
                (x - w, *x)
            };
            (l, y - 9.0, r, y + 2.0)
        })
        .collect();
    let group = &svg[svg.find("<g class=\"overlay-labels\">").unwrap()..];
    let group = &group[..group.find("</g>").unwrap()];
    let num = |line: &str, name: &str| -> f64 {
        let key = format!(" {name}=\"");
        let i = line.find(&key).unwrap() + key.len();
        line[i..i + line[i..].find('"').unwrap()].parse().unwrap()
    };
    let ends: Vec<(f64, f64, f64, f64)> = group
        .lines()
        .filter(|l| l.starts_with("<text"))
        .map(|l| {
            let text = &l[l.find('>').unwrap() + 1..l.rfind("</text>").unwrap()];
            let (x, y) = (num(l, "x"), num(l, "y"));
            (x - 7.0 * text.chars().count() as f64, y - 11.0, x, y + 2.0)
        })
        .collect();
    assert!(!ends.is_empty() && !crossing.is_empty());
    for a in &crossing {
        for b in &ends {
            let hit = a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
            assert!(!hit, "crossing label {a:?} over end label {b:?}");
        }
    }
}
