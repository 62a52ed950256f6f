//! Campbell-style line charts (natural frequencies against speed, order lines, crossings) on the heatmap's axes.

use super::svg::{check_size, esc, fnv, label, n2, Frame, Styled};
use super::PlotError;
use std::fmt::Write;

/// A line of a [`LineChart`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChartLine {
    /// Legend label.
    pub label: String,
    /// Points (x, y) in the chart's units.
    pub points: Vec<(f64, f64)>,
    /// Dashed (e.g. order lines) rather than solid (e.g. natural frequencies).
    pub dashed: bool,
}

/// A marked point of a [`LineChart`], e.g. a Campbell crossing.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Marker {
    /// x (chart unit).
    pub x: f64,
    /// y (chart unit).
    pub y: f64,
    /// Text next to the marker (may be empty).
    pub label: String,
    /// Label priority (–): labels are placed by descending weight and dropped where they would
    /// overlap a placed one, so the strongest crossings keep theirs.
    #[serde(default)]
    pub weight: f64,
}

/// A Campbell-style chart: solid and dashed lines, marked points, same axes as the heatmap.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// Name of x, e.g. "speed".
    pub x_name: String,
    /// Unit of x, e.g. "rpm".
    pub x_unit: String,
    /// Name of y, e.g. "frequency".
    pub y_name: String,
    /// Unit of y, e.g. "Hz".
    pub y_unit: String,
    /// Lines, drawn in order with the palette's colours.
    pub lines: Vec<ChartLine>,
    /// Marked points (drawn as circles).
    pub markers: Vec<Marker>,
    /// x range (chart unit); `None` = the data's.
    pub x_range: Option<(f64, f64)>,
    /// y range (chart unit); `None` = from 0 (or the minimum if negative) to the maximum of the solid lines (all lines if none is solid).
    pub y_range: Option<(f64, f64)>,
    /// Picture width (px).
    pub width: u32,
    /// Picture height (px).
    pub height: u32,
}

impl Default for LineChart {
    fn default() -> Self {
        LineChart {
            title: String::new(),
            x_name: String::new(),
            x_unit: String::new(),
            y_name: String::new(),
            y_unit: String::new(),
            lines: Vec::new(),
            markers: Vec::new(),
            x_range: None,
            y_range: None,
            width: 820,
            height: 520,
        }
    }
}

/// Colours of the solid lines (the modes): Tableau 10 and ten darker hues of Tableau 20b/c, so
/// twenty modes get twenty colours; beyond that a colour comes back dotted.
const PALETTE: [&str; 20] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#3182bd",
    "#e6550d", "#31a354", "#756bb1", "#636363",
];

/// Colours of the dashed lines (the orders, labelled at their ends): dark, apart from the modes'.
const ORDER_PALETTE: [&str; 6] = [
    "#000000", "#4d4d4d", "#8b0000", "#00008b", "#006400", "#8b008b",
];

/// Width of a character of the legend text (px, 12 px sans-serif, a little over the average so
/// that the legend never runs off the picture).
const LEGEND_CHAR: f64 = 7.0;
/// Width of a character of a crossing label (px, 10 px sans-serif).
const MARKER_CHAR: f64 = 6.0;

/// Colour and dash pattern of every line: modes and orders counted apart.
fn line_styles(lines: &[ChartLine]) -> Vec<(&'static str, &'static str)> {
    let (mut solid, mut dashed) = (0usize, 0usize);
    lines
        .iter()
        .map(|l| {
            if l.dashed {
                dashed += 1;
                (ORDER_PALETTE[(dashed - 1) % ORDER_PALETTE.len()], "6 3")
            } else {
                solid += 1;
                let i = solid - 1;
                let dash = if i < PALETTE.len() { "" } else { "1.5 2.5" };
                (PALETTE[i % PALETTE.len()], dash)
            }
        })
        .collect()
}

/// `text` cut to `chars` characters with an ellipsis.
fn shortened(text: &str, chars: usize) -> String {
    if text.chars().count() <= chars {
        text.to_string()
    } else {
        let mut t: String = text.chars().take(chars.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

/// A placed label's box (px): left, top, right, bottom.
type Bbox = (f64, f64, f64, f64);

fn overlaps(a: &Bbox, b: &Bbox) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Where each marker's label goes: `(index, x, y, anchor)` for the labels that fit, tried at
/// four corners around the marker, by descending weight (then descending y); a label that would
/// overlap a placed label, an order line's end label (`taken`), a marker circle or leave the
/// plot area is dropped.
fn place_labels(
    f: &Frame,
    shown: &[(usize, f64, f64)],
    markers: &[Marker],
    taken: &[Bbox],
) -> Vec<(usize, f64, f64, &'static str)> {
    let mut order: Vec<&(usize, f64, f64)> = shown
        .iter()
        .filter(|m| !markers[m.0].label.is_empty())
        .collect();
    order.sort_by(|a, b| {
        let (ma, mb) = (&markers[a.0], &markers[b.0]);
        mb.weight
            .total_cmp(&ma.weight)
            .then(mb.y.total_cmp(&ma.y))
            .then(a.0.cmp(&b.0))
    });
    let circles: Vec<Bbox> = shown
        .iter()
        .map(|&(_, px, py)| (px - 4.5, py - 4.5, px + 4.5, py + 4.5))
        .collect();
    let mut placed: Vec<Bbox> = taken.to_vec();
    let mut out = Vec::new();
    for &&(i, px, py) in &order {
        let w = MARKER_CHAR * markers[i].label.chars().count() as f64;
        let h = 11.0;
        let candidates = [
            (px + 6.0, py - 6.0, "start"),
            (px - 6.0, py - 6.0, "end"),
            (px + 6.0, py + 14.0, "start"),
            (px - 6.0, py + 14.0, "end"),
        ];
        for (x, y, anchor) in candidates {
            let (l, r) = if anchor == "start" {
                (x, x + w)
            } else {
                (x - w, x)
            };
            let bb = (l, y - h + 2.0, r, y + 2.0);
            // The width per character is an estimate: keep 3 px clear of other labels so two
            // that the estimate puts edge to edge do not touch on screen.
            let clear = (bb.0 - 3.0, bb.1 - 1.0, bb.2 + 3.0, bb.3 + 1.0);
            let inside = bb.0 >= f.left
                && bb.2 <= f.left + f.width
                && bb.1 >= f.top
                && bb.3 <= f.top + f.height;
            if inside
                && !placed.iter().any(|p| overlaps(p, &clear))
                && !circles.iter().any(|c| overlaps(c, &bb))
            {
                placed.push(bb);
                out.push((i, x, y, anchor));
                break;
            }
        }
    }
    out.sort_by_key(|p| p.0);
    out
}

fn extent<'a>(pts: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    pts.filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        })
}

/// Render a Campbell-style line chart with legend to SVG.
pub fn render_lines(chart: &LineChart) -> Result<String, PlotError> {
    check_size(chart.width, chart.height)?;
    let all = || chart.lines.iter().flat_map(|l| l.points.iter());
    let xr = chart.x_range.unwrap_or_else(|| extent(all().map(|p| &p.0)));
    let solid: Vec<&ChartLine> = chart.lines.iter().filter(|l| !l.dashed).collect();
    let yr = chart.y_range.unwrap_or_else(|| {
        let (lo, hi) = if solid.is_empty() {
            extent(all().map(|p| &p.1))
        } else {
            extent(solid.iter().flat_map(|l| l.points.iter().map(|p| &p.1)))
        };
        (lo.min(0.0), hi * 1.05)
    });
    for r in [xr, yr] {
        if !(r.0.is_finite() && r.1.is_finite() && r.1 > r.0) {
            return Err(PlotError::Range {
                name: chart.title.clone(),
                lo: r.0,
                hi: r.1,
            });
        }
    }
    let id = format!(
        "clip-{:016x}",
        fnv(&[
            chart.title.as_bytes(),
            &(chart.lines.len() as u64).to_le_bytes(),
            format!("{xr:?}{yr:?}").as_bytes()
        ])
    );
    // The legend sits right of the plot inside the picture: its width follows the longest
    // label, up to 40 % of the picture (longer labels are shortened with an ellipsis).
    let longest = chart
        .lines
        .iter()
        .map(|l| l.label.chars().count())
        .max()
        .unwrap_or(0);
    let max_right = 0.4 * chart.width as f64;
    let right = (14.0 + 28.0 + LEGEND_CHAR * longest as f64 + 10.0).clamp(40.0, max_right);
    let legend_chars = ((right - 14.0 - 28.0 - 10.0) / LEGEND_CHAR)
        .floor()
        .max(4.0) as usize;
    let f = Frame::new(
        (chart.width, chart.height),
        (80.0, right, 44.0, 56.0),
        xr,
        yr,
        id,
    );
    let mut s = String::with_capacity(16 * 1024);
    f.open(&mut s, (chart.width, chart.height));
    let styles = line_styles(&chart.lines);
    let lines: Vec<Styled<'_>> = chart
        .lines
        .iter()
        .zip(&styles)
        .map(|(l, (colour, dash))| {
            (
                if l.dashed { l.label.as_str() } else { "" },
                &l.points[..],
                *colour,
                *dash,
            )
        })
        .collect();
    let end_labels = f.lines(&mut s, &lines);
    s.push_str("<g class=\"markers\">\n");
    let shown: Vec<(usize, f64, f64)> = chart
        .markers
        .iter()
        .enumerate()
        .filter(|(_, m)| f.contains((m.x, m.y)))
        .map(|(i, m)| (i, f.x.map(m.x), f.y.map(m.y)))
        .collect();
    for &(_, px, py) in &shown {
        let _ = writeln!(s, "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1.5\"/>", n2(px), n2(py));
    }
    let labels = place_labels(&f, &shown, &chart.markers, &end_labels);
    for &(i, x, y, anchor) in &labels {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"{anchor}\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\">{}</text>",
            n2(x),
            n2(y),
            esc(&chart.markers[i].label)
        );
    }
    s.push_str("</g>\n");
    let unlabelled = shown
        .iter()
        .filter(|m| !chart.markers[m.0].label.is_empty())
        .count()
        - labels.len();
    f.axes(
        &mut s,
        &chart.title,
        &label(&chart.x_name, &chart.x_unit),
        &label(&chart.y_name, &chart.y_unit),
        None,
    );
    s.push_str("<g class=\"legend\">\n");
    let x = f.left + f.width + 14.0;
    let mut notes: Vec<String> = Vec::new();
    let rows = ((f.height / 18.0) as usize).max(1);
    let fits = chart.lines.len() <= rows;
    let drawn = if fits {
        chart.lines.len()
    } else {
        rows.saturating_sub(1)
    };
    if !fits {
        notes.push(format!("… {} more lines", chart.lines.len() - drawn));
    }
    if unlabelled > 0 {
        notes.push(format!("{unlabelled} crossings unlabelled"));
    }
    for (i, (l, (colour, dash))) in chart.lines.iter().zip(&styles).take(drawn).enumerate() {
        let y = f.top + 8.0 + 18.0 * i as f64;
        let dash = if dash.is_empty() {
            String::new()
        } else {
            format!(" stroke-dasharray=\"{dash}\"")
        };
        let _ = writeln!(s, "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{colour}\" stroke-width=\"2\"{dash}/><text x=\"{}\" y=\"{}\" dy=\"0.35em\">{}</text>", n2(x), n2(y), n2(x + 22.0), n2(y), n2(x + 28.0), n2(y), esc(&shortened(&l.label, legend_chars)));
    }
    for (j, note) in notes.iter().enumerate() {
        let y = f.top + 8.0 + 18.0 * (drawn + j) as f64;
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" font-size=\"11\" fill=\"#555555\">{}</text>",
            n2(x),
            n2(y),
            esc(&shortened(note, legend_chars + 4))
        );
    }
    s.push_str("</g>\n</svg>\n");
    Ok(s)
}
