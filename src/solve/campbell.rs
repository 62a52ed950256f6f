//! Campbell data: natural frequencies over a speed range, order lines and their crossings.
//!
//! Without gyroscopic terms each mode's frequency is constant over speed. With
//! `gyroscopic: true` the spin of every shaft (at its own speed ratio) adds Ω G₁ q̇
//! (`crate::fe::gyroscopic`), and the frequencies come from the state-space eigenproblem of the
//! model reduced to the computed (elastic, undamped) modes Φ: q = Φ η,
//! η̈ + Φᵀ G(Ω) Φ η̇ + Ω_n² η = 0 — so compute some modes beyond the highest frequency of
//! interest (e.g. twice as many). Branches are the sorted frequencies at each speed (forward
//! and backward whirl are not tracked or labelled). Crossings are found by sign changes of
//! f_branch(Ω) − order·Ω/2π on the speed grid with linear interpolation (exact when the
//! branch is constant). Speeds are those of a reference shaft (rad/s). The
//! speed of every other shaft follows from the meshes, ω2 = −ω1 r_b1/r_b2 (external pairs),
//! through any chain of meshes. Order lines are f = order·ω_ref/2π: mesh orders
//! h·z1·|ω_pinion/ω_ref| for harmonics h = 1..H, and shaft orders h·|ω_s/ω_ref|.

use super::modal::ModalResults;
use crate::fe::gyroscopic::shaft_gyroscopic;
use crate::fe::sparse::mul_vec;
use crate::fe::{FeError, System};
use faer::Mat;

/// An excitation line f = order · ω_ref / 2π.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrderLine {
    /// Name, e.g. "mesh `m1` ×2" or "shaft `output` ×1".
    pub name: String,
    /// Events per revolution of the reference shaft (–).
    pub order: f64,
}

/// Settings of [`campbell`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CampbellParams {
    /// Reference shaft index (its speed is the abscissa).
    pub reference_shaft: usize,
    /// Lowest reference speed (rad/s).
    pub speed_min: f64,
    /// Highest reference speed (rad/s).
    pub speed_max: f64,
    /// Number of speed points (–).
    pub points: usize,
    /// Mesh harmonics per mesh (–).
    pub mesh_harmonics: usize,
    /// Shaft-order harmonics per shaft (–).
    pub shaft_harmonics: usize,
    /// Include gyroscopic terms (reduced to the computed modes).
    #[serde(default)]
    pub gyroscopic: bool,
}

/// A crossing of an order line with a mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Crossing {
    /// Reference-shaft speed at the crossing (rad/s).
    pub speed: f64,
    /// Order line name.
    pub line: String,
    /// Order (–).
    pub order: f64,
    /// Branch index (the mode index of the elastic modes when not gyroscopic).
    pub mode: usize,
    /// Label of the mode with that index at zero speed.
    pub label: String,
    /// Frequency at the crossing (Hz).
    pub frequency: f64,
}

/// Campbell diagram data.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CampbellResults {
    /// Reference speeds (rad/s).
    pub speeds: Vec<f64>,
    /// Frequency of each branch at each speed (Hz): `frequencies[branch][speed]`; branches are
    /// the elastic modes in ascending order.
    pub frequencies: Vec<Vec<f64>>,
    /// Order lines.
    pub lines: Vec<OrderLine>,
    /// Crossings within the speed range, by ascending speed.
    pub crossings: Vec<Crossing>,
    /// Whether gyroscopic terms were included.
    pub gyroscopic: bool,
}

impl CampbellResults {
    /// The distinct positive orders of the order lines, ascending (–); orders within 1e-9
    /// relative of each other count once.
    pub fn distinct_orders(&self) -> Vec<f64> {
        let mut orders: Vec<f64> = self
            .lines
            .iter()
            .map(|l| l.order.abs())
            .filter(|k| *k > 0.0)
            .collect();
        orders.sort_by(|a, b| a.total_cmp(b));
        orders.dedup_by(|a, b| (*a - *b).abs() < 1e-9 * b.abs());
        orders
    }

    /// One legend label per branch: "<f> Hz <mode>" with the mode label shortened
    /// ("shaft `output` torsion (99 %)" → "output torsion") and the frequency (Hz) written by
    /// `fmt`.
    pub fn legend_labels(&self, modal: &ModalResults, fmt: impl Fn(f64) -> String) -> Vec<String> {
        modal
            .modes
            .iter()
            .filter(|m| !m.rigid)
            .take(self.frequencies.len())
            .map(|m| {
                let short = m
                    .label
                    .split(" (")
                    .next()
                    .unwrap_or("")
                    .replace("shaft ", "")
                    .replace('`', "");
                format!("{} Hz {short}", fmt(m.frequency))
            })
            .collect()
    }
}

/// Speed of every shaft relative to `reference` (–), signed; `None` if not linked by meshes.
pub fn shaft_speed_ratios(sys: &System, reference: usize) -> Vec<Option<f64>> {
    let mut r: Vec<Option<f64>> = vec![None; sys.shafts.len()];
    if reference >= r.len() {
        return r;
    }
    r[reference] = Some(1.0);
    let mut changed = true;
    while changed {
        changed = false;
        for m in &sys.meshes {
            let s1 = sys.nodes[m.nodes[0]].shaft;
            let s2 = sys.nodes[m.nodes[1]].shaft;
            let q = -m.base_radius1 / m.base_radius2;
            match (r[s1], r[s2]) {
                (Some(a), None) => {
                    r[s2] = Some(a * q);
                    changed = true;
                }
                (None, Some(b)) => {
                    r[s1] = Some(b / q);
                    changed = true;
                }
                _ => {}
            }
        }
    }
    r
}

/// Mesh-order and shaft-order lines relative to shaft `reference`.
pub fn order_lines(
    sys: &System,
    reference: usize,
    mesh_harmonics: usize,
    shaft_harmonics: usize,
) -> Vec<OrderLine> {
    let ratios = shaft_speed_ratios(sys, reference);
    let mut lines = Vec::new();
    for m in &sys.meshes {
        if let Some(r) = ratios[sys.nodes[m.nodes[0]].shaft] {
            for h in 1..=mesh_harmonics {
                lines.push(OrderLine {
                    name: format!("mesh `{}` ×{h}", m.name),
                    order: h as f64 * m.pinion_teeth as f64 * r.abs(),
                });
            }
        }
    }
    for (s, sh) in sys.shafts.iter().enumerate() {
        if let Some(r) = ratios[s] {
            for h in 1..=shaft_harmonics {
                lines.push(OrderLine {
                    name: format!("shaft `{}` ×{h}", sh.name),
                    order: h as f64 * r.abs(),
                });
            }
        }
    }
    lines
}

/// Campbell data of computed modes (rigid modes are left out of the branches).
pub fn campbell(
    sys: &System,
    modal: &ModalResults,
    p: &CampbellParams,
) -> Result<CampbellResults, FeError> {
    let np = p.points.max(2);
    let speeds: Vec<f64> = (0..np)
        .map(|i| p.speed_min + (p.speed_max - p.speed_min) * i as f64 / (np - 1) as f64)
        .collect();
    let elastic: Vec<&crate::solve::modal::Mode> =
        modal.modes.iter().filter(|m| !m.rigid).collect();
    let nb = elastic.len();
    let mut frequencies = vec![vec![0.0; np]; nb];
    if p.gyroscopic && nb > 0 {
        let ratios = shaft_speed_ratios(sys, p.reference_shaft);
        let g1 = shaft_gyroscopic(sys);
        let mut gv = vec![0.0; sys.n_dof];
        // reduced G per unit reference speed: Σ_s ratio_s Φᵀ G₁,s Φ
        let mut gr = Mat::<f64>::zeros(nb, nb);
        for (s, g) in g1.iter().enumerate() {
            let r = ratios[s].unwrap_or(0.0);
            if r == 0.0 {
                continue;
            }
            for j in 0..nb {
                mul_vec(g, &elastic[j].shape, &mut gv);
                for i in 0..nb {
                    gr[(i, j)] += r * elastic[i]
                        .shape
                        .iter()
                        .zip(&gv)
                        .map(|(a, b)| a * b)
                        .sum::<f64>();
                }
            }
        }
        for (k, &w) in speeds.iter().enumerate() {
            // balanced state x = [Ω_n η; η̇]: A = [[0, Ω_n], [−Ω_n, −Ω G_r]] (similar to the
            // plain [[0, I], [−Ω_n², −Ω G_r]] but with entries ~ω instead of ω², which keeps
            // the eigenvalues accurate when stiff modes reach 1e6 rad/s)
            let a = Mat::<f64>::from_fn(2 * nb, 2 * nb, |i, j| {
                if i < nb {
                    if j == i + nb {
                        elastic[i].omega
                    } else {
                        0.0
                    }
                } else if j < nb {
                    if i - nb == j {
                        -elastic[j].omega
                    } else {
                        0.0
                    }
                } else {
                    -w * gr[(i - nb, j - nb)]
                }
            });
            let ev = a.eigenvalues().map_err(|_| {
                FeError::Numeric("the state-space eigensolver did not converge".into())
            })?;
            let mut f: Vec<f64> = ev
                .iter()
                .filter(|z| z.im > 0.0)
                .map(|z| z.im / (2.0 * std::f64::consts::PI))
                .collect();
            f.sort_by(|x, y| x.total_cmp(y));
            for (b, row) in frequencies.iter_mut().enumerate() {
                row[k] = f.get(b).copied().unwrap_or(f64::NAN);
            }
        }
    } else {
        for (b, m) in elastic.iter().enumerate() {
            frequencies[b] = vec![m.frequency; np];
        }
    }
    let lines = order_lines(sys, p.reference_shaft, p.mesh_harmonics, p.shaft_harmonics);
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut crossings = Vec::new();
    for l in &lines {
        if l.order <= 0.0 {
            continue;
        }
        for (b, fr) in frequencies.iter().enumerate() {
            for speed in crossing_speeds(&speeds, fr, l.order) {
                crossings.push(Crossing {
                    speed,
                    line: l.name.clone(),
                    order: l.order,
                    mode: b,
                    label: elastic[b].label.clone(),
                    frequency: l.order * speed / two_pi,
                });
            }
        }
    }
    crossings.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    Ok(CampbellResults {
        speeds,
        frequencies,
        lines,
        crossings,
        gyroscopic: p.gyroscopic,
    })
}

/// Speeds (rad/s) where a mode line f(ω) (Hz at the ascending speeds `speeds`) crosses the order
/// line order·ω/2π: on the grid both are piecewise linear, so their difference is too, and each
/// grid point where it is zero and each sign change between two points is one crossing, found
/// exactly by linear interpolation (a constant mode f crosses order k at ω = 2π·f/k). This is
/// the one crossing search of the crate (Campbell data and the script's Campbell diagram).
pub fn crossing_speeds(speeds: &[f64], f: &[f64], order: f64) -> Vec<f64> {
    let d: Vec<f64> = speeds
        .iter()
        .zip(f)
        .map(|(w, f)| f - order * w / (2.0 * std::f64::consts::PI))
        .collect();
    let mut out = Vec::new();
    for i in 0..d.len() {
        if d[i] == 0.0 {
            out.push(speeds[i]);
        } else if i + 1 < d.len() && d[i] * d[i + 1] < 0.0 {
            out.push(speeds[i] + (speeds[i + 1] - speeds[i]) * d[i] / (d[i] - d[i + 1]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{crossing_speeds, CampbellResults, OrderLine};
    use std::f64::consts::PI;

    #[test]
    fn a_constant_mode_crosses_an_order_line_at_the_closed_form_speed() {
        // f = 100 Hz crosses order 2 at ω = 2π·f/2 = 314.159… rad/s (closed form); linear
        // interpolation is exact for straight lines, so only rounding remains (1e-12).
        let w = [0.0, 200.0, 400.0, 600.0];
        let s = crossing_speeds(&w, &[100.0; 4], 2.0);
        assert_eq!(s.len(), 1);
        assert!((s[0] - 100.0 * PI).abs() < 1e-12 * s[0]);
    }

    #[test]
    fn a_crossing_on_a_grid_point_counts_once_even_at_the_ends() {
        // order 1 at 2π·50 rad/s: put that speed on the grid, first inside then at the end.
        let w0 = 2.0 * PI * 50.0;
        assert_eq!(
            crossing_speeds(&[0.0, w0, 2.0 * w0], &[50.0; 3], 1.0),
            vec![w0]
        );
        assert_eq!(crossing_speeds(&[0.0, w0], &[50.0; 2], 1.0), vec![w0]);
        // a line that never reaches the mode gives none; a NaN frequency gives none
        assert!(crossing_speeds(&[0.0, 1.0], &[50.0; 2], 1.0).is_empty());
        assert!(crossing_speeds(&[0.0, 2.0 * w0], &[f64::NAN; 2], 1.0).is_empty());
    }

    #[test]
    fn distinct_orders_drop_zero_sign_and_near_duplicates() {
        let line = |order: f64| OrderLine {
            name: String::new(),
            order,
        };
        let c = CampbellResults {
            speeds: vec![0.0, 1.0],
            frequencies: vec![],
            lines: [28.0, 28.0 * (1.0 + 1e-12), 0.0, -56.0, 1.0]
                .into_iter()
                .map(line)
                .collect(),
            crossings: vec![],
            gyroscopic: false,
        };
        assert_eq!(c.distinct_orders(), vec![1.0, 28.0, 56.0]);
    }
}
