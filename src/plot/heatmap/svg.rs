//! The small SVG writer shared by the heatmap, line-chart and waterfall renderers: number
//! formatting, escaping, round ticks, the plot frame with its axes, clipped labelled lines.

use super::PlotError;
use std::fmt::Write;

/// Number with at most 2 decimals, trailing zeros dropped (pixel coordinates).
pub(super) fn n2(v: f64) -> String {
    let s = format!("{:.2}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// XML-escaped text.
pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// "name (unit)" or "name".
pub(super) fn label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// Ticks at 1, 2 or 5 × 10^k inside [lo, hi], about `target` of them; returns (ticks, step).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let raw = (hi - lo) / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return (vec![lo], 1.0);
    }
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|k| k as f64 * step).collect(), step)
}

/// Tick label for `v` on a grid of `step`: fixed decimals, or an exponent for very large/small values.
pub fn tick_label(v: f64, step: f64) -> String {
    let v = if v.abs() < 1e-9 * step { 0.0 } else { v };
    let mag = v.abs().max(step);
    if mag >= 1e6 || step < 1e-3 {
        let digits = (mag.log10().floor() - step.log10().floor()).max(0.0) as usize;
        format!("{:.*e}", digits, v)
    } else {
        format!("{:.*}", (-step.log10().floor()).max(0.0) as usize, v)
    }
}

/// A line to draw: (label, points, colour, SVG dash pattern — empty for a solid line).
pub(super) type Styled<'a> = (&'a str, &'a [(f64, f64)], &'a str, &'a str);

/// Linear map from data to pixels.
#[derive(Clone, Copy, Debug)]
pub(super) struct Scale {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) p0: f64,
    pub(super) p1: f64,
}

impl Scale {
    pub(super) fn map(&self, v: f64) -> f64 {
        self.p0 + (v - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0)
    }
}

/// The plot area and its axes (shared by heatmaps and line charts).
pub(super) struct Frame {
    pub(super) left: f64,
    pub(super) top: f64,
    pub(super) width: f64,
    pub(super) height: f64,
    pub(super) x: Scale,
    pub(super) y: Scale,
    pub(super) clip_id: String,
}

impl Frame {
    pub(super) fn new(
        size: (u32, u32),
        margins: (f64, f64, f64, f64),
        xr: (f64, f64),
        yr: (f64, f64),
        clip_id: String,
    ) -> Frame {
        let (l, r, t, b) = margins;
        let (w, h) = (size.0 as f64 - l - r, size.1 as f64 - t - b);
        Frame {
            left: l,
            top: t,
            width: w,
            height: h,
            x: Scale {
                lo: xr.0,
                hi: xr.1,
                p0: l,
                p1: l + w,
            },
            y: Scale {
                lo: yr.0,
                hi: yr.1,
                p0: t + h,
                p1: t,
            },
            clip_id,
        }
    }

    pub(super) fn contains(&self, (x, y): (f64, f64)) -> bool {
        let (a, b) = (self.x.lo.min(self.x.hi), self.x.lo.max(self.x.hi));
        let (c, d) = (self.y.lo.min(self.y.hi), self.y.lo.max(self.y.hi));
        x >= a && x <= b && y >= c && y <= d
    }

    /// SVG header, clip path and white background.
    pub(super) fn open(&self, s: &mut String, size: (u32, u32)) {
        let (w, h) = size;
        let _ = write!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
             <defs><clipPath id=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>\n\
             <rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
            self.clip_id,
            n2(self.left),
            n2(self.top),
            n2(self.width),
            n2(self.height)
        );
    }

    /// Title, frame, ticks, tick labels and axis labels.
    /// `y_ticks` replaces the nice y ticks by (pixel y, label) pairs (the waterfall's trace labels).
    pub(super) fn axes(
        &self,
        s: &mut String,
        title: &str,
        x_label: &str,
        y_label: &str,
        y_ticks: Option<Vec<(f64, String)>>,
    ) {
        let (l, t, w, h) = (self.left, self.top, self.width, self.height);
        let _ = writeln!(s, "<text class=\"title\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"15\">{}</text>", n2(l + w / 2.0), n2(t - 14.0), esc(title));
        let _ = writeln!(s, "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#000000\"/>", n2(l), n2(t), n2(w), n2(h));
        let (xt, xs) = nice_ticks(self.x.lo, self.x.hi, ((w / 90.0) as usize).max(2));
        s.push_str("<g class=\"x-axis\">\n");
        for v in xt {
            let px = n2(self.x.map(v));
            let _ = writeln!(s, "<line x1=\"{px}\" y1=\"{}\" x2=\"{px}\" y2=\"{}\" stroke=\"#000000\"/><text x=\"{px}\" y=\"{}\" text-anchor=\"middle\">{}</text>", n2(t + h), n2(t + h + 5.0), n2(t + h + 18.0), esc(&tick_label(v, xs)));
        }
        let _ = writeln!(
            s,
            "<text class=\"x-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n</g>",
            n2(l + w / 2.0),
            n2(t + h + 38.0),
            esc(x_label)
        );
        let ticks = y_ticks.unwrap_or_else(|| {
            let (yt, ys) = nice_ticks(self.y.lo, self.y.hi, ((h / 60.0) as usize).max(2));
            yt.into_iter()
                .map(|v| (self.y.map(v), tick_label(v, ys)))
                .collect()
        });
        s.push_str("<g class=\"y-axis\">\n");
        for (py, text) in ticks {
            let py = n2(py);
            let _ = writeln!(s, "<line x1=\"{}\" y1=\"{py}\" x2=\"{}\" y2=\"{py}\" stroke=\"#000000\"/><text x=\"{}\" y=\"{py}\" dy=\"0.35em\" text-anchor=\"end\">{}</text>", n2(l - 5.0), n2(l), n2(l - 8.0), esc(&text));
        }
        let (yx, yy) = (l - 58.0, t + h / 2.0);
        let _ = writeln!(s, "<text class=\"y-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 {} {})\">{}</text>\n</g>", n2(yx), n2(yy), n2(yx), n2(yy), esc(y_label));
    }

    /// Polylines clipped to the plot area, each labelled at its last visible point.
    /// Draw `lines` and their end labels; returns the end labels' boxes (px: left, top, right,
    /// bottom) so that other labels can keep off them.
    pub(super) fn lines(&self, s: &mut String, lines: &[Styled<'_>]) -> Vec<(f64, f64, f64, f64)> {
        let _ = writeln!(
            s,
            "<g class=\"overlays\" clip-path=\"url(#{})\">",
            self.clip_id
        );
        for (_, pts, colour, dash) in lines {
            let step = pts.len().div_ceil(1000).max(1);
            let mut p = String::new();
            for (i, &(x, y)) in pts.iter().enumerate() {
                if (i % step == 0 || i + 1 == pts.len()) && x.is_finite() && y.is_finite() {
                    let _ = write!(p, "{},{} ", n2(self.x.map(x)), n2(self.y.map(y)));
                }
            }
            let dash = if dash.is_empty() {
                String::new()
            } else {
                format!(" stroke-dasharray=\"{dash}\"")
            };
            let _ = writeln!(s, "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"{dash} points=\"{}\"/>", p.trim_end());
        }
        s.push_str("</g>\n<g class=\"overlay-labels\">\n");
        // (x, y, text, colour) of each end label, then moved apart vertically.
        let mut placed: Vec<(f64, f64, &str, &str)> = Vec::new();
        for (text, pts, colour, _) in lines.iter().filter(|l| !l.0.is_empty()) {
            if let Some(i) = pts.iter().rposition(|p| self.contains(*p)) {
                // Label where the line leaves the plot: bisect the segment to the next point.
                let (mut a, mut b) = (pts[i], pts.get(i + 1).copied().unwrap_or(pts[i]));
                for _ in 0..40 {
                    let m = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
                    if self.contains(m) {
                        a = m
                    } else {
                        b = m
                    }
                }
                let (px, py) = (self.x.map(a.0), self.y.map(a.1));
                let py = if py < self.top + 14.0 {
                    py + 14.0
                } else {
                    py - 4.0
                };
                placed.push((px, py, text, colour));
            }
        }
        separate_end_labels(&mut placed, self.top + 12.0, self.top + self.height - 4.0);
        // Bold 10–11 px text: about 7 px per character, the label ending 4 px left of the edge.
        let boxes = placed
            .iter()
            .map(|&(px, py, text, _)| {
                let w = 7.0 * text.chars().count() as f64;
                (px - 4.0 - w, py - 11.0, px - 4.0, py + 2.0)
            })
            .collect();
        for (px, py, text, colour) in placed {
            // A halo of the contrasting colour keeps the label readable over any cell colour.
            let halo = if colour == "#ffffff" {
                "#000000"
            } else {
                "#ffffff"
            };
            let _ = writeln!(s, "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" fill=\"{colour}\" stroke=\"{halo}\" stroke-width=\"2\" paint-order=\"stroke\" font-weight=\"bold\">{}</text>", n2(px - 4.0), n2(py), esc(text));
        }
        s.push_str("</g>\n");
        boxes
    }
}

/// Height of an end label's line (px, 10–11 px bold sans-serif with its halo).
const END_LABEL_HEIGHT: f64 = 13.0;

/// Move end labels `(x, y baseline, text, colour)` apart vertically so that labels ending within
/// 60 px of each other keep [`END_LABEL_HEIGHT`] between baselines, inside `[top, bottom]` (px):
/// lines that leave the plot close together (0.528× and 1× near the axis of a Campbell
/// diagram) get stacked labels instead of overprinted ones. Bottom-most labels keep their
/// place first; a stack that would cross `top` is shifted down as a whole.
fn separate_end_labels(labels: &mut [(f64, f64, &str, &str)], top: f64, bottom: f64) {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| labels[b].1.total_cmp(&labels[a].1));
    for &i in &order {
        labels[i].1 = labels[i].1.min(bottom);
    }
    for k in 0..order.len() {
        let i = order[k];
        // Repeated: moving above one placed label can meet the next one up.
        for _ in 0..=k {
            for &j in &order[..k] {
                let near = (labels[i].0 - labels[j].0).abs() < 60.0;
                let clash = (labels[i].1 - labels[j].1).abs() < END_LABEL_HEIGHT;
                if near && clash {
                    labels[i].1 = labels[j].1 - END_LABEL_HEIGHT;
                }
            }
        }
    }
    if let Some(low) = order.iter().map(|&i| labels[i].1).reduce(f64::min) {
        if low < top {
            let shift = top - low;
            for l in labels.iter_mut() {
                l.1 = (l.1 + shift).min(bottom);
            }
        }
    }
}

/// FNV-1a hash of the bytes, for ids that differ between plots but not between runs.
pub(super) fn fnv(parts: &[&[u8]]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for p in parts {
        for b in p.iter() {
            h = (h ^ *b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

pub(super) fn check_size(w: u32, h: u32) -> Result<(), PlotError> {
    if w < 320 || h < 200 || w > 20_000 || h > 20_000 {
        return Err(PlotError::Size {
            width: w,
            height: h,
        });
    }
    Ok(())
}

/// Colour range of `values` from the options: explicit, or the finite min/max limited to the top `span`.
pub(super) fn value_range(
    name: &str,
    values: &[f64],
    range: Option<(f64, f64)>,
    span: Option<f64>,
) -> Result<(f64, f64), PlotError> {
    let (mut lo, mut hi) = match range {
        Some(r) => r,
        None => values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            }),
    };
    if !lo.is_finite() && !hi.is_finite() && range.is_none() {
        return Err(PlotError::NoData(name.to_string()));
    }
    if let Some(sp) = span {
        if !(sp.is_finite() && sp > 0.0) {
            return Err(PlotError::Range {
                name: name.to_string(),
                lo: hi - sp,
                hi,
            });
        }
        lo = lo.max(hi - sp);
    }
    if range.is_none() && hi <= lo {
        // A constant grid: one colour, a unit-wide bar around it.
        lo -= 0.5;
        hi += 0.5;
    }
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(PlotError::Range {
            name: name.to_string(),
            lo,
            hi,
        });
    }
    Ok((lo, hi))
}

#[cfg(test)]
mod end_label_tests {
    use super::*;

    #[test]
    fn end_labels_near_each_other_are_stacked_apart_inside_the_plot() {
        // Two lines leaving the right edge 3 px apart below the bottom limit (the Campbell's
        // 0.528× and 1× near the axis): both end up inside, one label height apart; a label
        // far to the left keeps its (clamped) place. Exact: the rule is arithmetic on pixels.
        let mut l = vec![
            (589.0, 456.3, "0.528×", "#000000"),
            (589.0, 453.0, "1×", "#000000"),
            (200.0, 455.0, "x", "#000000"),
        ];
        separate_end_labels(&mut l, 50.0, 452.0);
        assert_eq!(l[0].1, 452.0);
        assert_eq!(l[1].1, 452.0 - END_LABEL_HEIGHT);
        assert_eq!(l[2].1, 452.0);
        // Three labels near the top: stacked downwards from the top limit instead.
        let mut t = vec![
            (589.0, 55.0, "a", "#000000"),
            (589.0, 54.0, "b", "#000000"),
            (589.0, 53.0, "c", "#000000"),
        ];
        separate_end_labels(&mut t, 50.0, 452.0);
        let mut ys: Vec<f64> = t.iter().map(|x| x.1).collect();
        ys.sort_by(f64::total_cmp);
        assert_eq!(
            ys,
            vec![50.0, 50.0 + END_LABEL_HEIGHT, 50.0 + 2.0 * END_LABEL_HEIGHT]
        );
    }
}
