//! STE tables imported from CSV text (measured, or from another tool).
//!
//! The header names the columns (case-insensitive; other columns are ignored):
//! * mesh position: `phase` (fraction of a mesh period), or pinion angle `angle_rad`,
//!   `angle_deg` or `angle` (unit from [`ImportOptions::angle_unit`]); φ = z1 θ / (2π);
//! * optional `torque` / `torque_nm` (N·m); without it [`ImportOptions::torque`] is used;
//! * STE: `ste_m`, `ste_mm`, `ste_um` or `ste` (unit from [`ImportOptions::ste_unit`], default m),
//!   along the transverse line of action.
//!
//! Rows are grouped by torque. Each group must be strictly ascending in phase, span one mesh
//! period (a final row one period after the first is dropped as the closing duplicate; the gap
//! that wraps round may not exceed twice the largest interior spacing) and have positive STE.
//! Each group is resampled periodically onto `positions` equal phases; torque interpolation is
//! linear ([`PhaseTable`]). The mesh stiffness table is k = T/(STE r_b1).
//!
//! A field that is NaN, infinite or beyond the range of a double (`1e400`) is refused with its
//! line, column and column name ([`crate::finite`]), unless [`ImportOptions::non_finite`] says
//! to skip its row; skipped rows leave a gap that the periodic resampling bridges (and the
//! coverage check still applies).

use super::SteTable;
use crate::finite::{classify, Field, NonFinite, Problem};
use crate::geometry::Gear;
use crate::table::{PhaseTable, TableError};

/// Unit of an angle column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleUnit {
    /// Radians.
    Rad,
    /// Degrees.
    Deg,
}

/// Unit of an STE column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthUnit {
    /// Metres.
    M,
    /// Millimetres.
    Mm,
    /// Micrometres.
    Um,
}

/// Options of [`import_ste`] (serde spec).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ImportOptions {
    /// Torque of every row when the file has no torque column (N·m).
    pub torque: Option<f64>,
    /// Unit of an `angle` column without suffix.
    pub angle_unit: Option<AngleUnit>,
    /// Unit of an `ste` column without suffix (default m).
    pub ste_unit: Option<LengthUnit>,
    /// Phases per mesh period of the resulting table (–), default 64.
    pub positions: usize,
    /// Rows holding NaN, ±inf or a number beyond the range of a double: refused (default) or
    /// skipped ([`NonFinite::Skip`]; [`import_ste_rows`] reports their lines). Keep is refused:
    /// a table cannot be interpolated through NaN.
    pub non_finite: NonFinite,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            torque: None,
            angle_unit: None,
            ste_unit: None,
            positions: 64,
            non_finite: NonFinite::Refuse,
        }
    }
}

/// A CSV STE table that cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ImportError {
    /// Malformed CSV.
    #[error("ste csv line {line}: {message}")]
    Csv {
        /// Line number (1 = header).
        line: u64,
        /// What the CSV reader reported.
        message: String,
    },
    /// A required column is missing.
    #[error("ste csv: no {what} column; expected one of {expected}, found {found:?}")]
    MissingColumn {
        /// Which column.
        what: &'static str,
        /// Accepted names.
        expected: &'static str,
        /// Header names found.
        found: Vec<String>,
    },
    /// An `angle` column without unit.
    #[error("ste csv: column `angle` has no unit; name it `angle_rad` or `angle_deg`, or set the angle unit option")]
    AngleUnit,
    /// No torque column and no torque option.
    #[error("ste csv: no `torque` column and no torque option; the mesh stiffness k = T/(STE r_b1) needs the torque (N·m)")]
    MissingTorque,
    /// A field is not a number.
    #[error("ste csv line {line}: column `{column}` holds `{text}`, which is not a number")]
    Number {
        /// Line number.
        line: u64,
        /// Column name.
        column: String,
        /// Text found.
        text: String,
    },
    /// A field is NaN, infinite or beyond the range of a double.
    #[error("ste csv line {line}, column {index} (`{column}`): `{text}` {}; set `non_finite: \"skip\"` to drop such rows", problem.describe())]
    NonFinite {
        /// Line number.
        line: u64,
        /// Column number (1 = first).
        index: usize,
        /// Column name.
        column: String,
        /// Text found.
        text: String,
        /// Why it is not finite.
        problem: Problem,
    },
    /// A policy the importer does not offer.
    #[error("ste csv: non_finite \"keep\" is not offered (a table cannot be interpolated through NaN); use \"refuse\" or \"skip\"")]
    KeepNonFinite,
    /// Torque not positive.
    #[error("ste csv line {line}: torque {value} N·m must be positive")]
    Torque {
        /// Line number.
        line: u64,
        /// Value (N·m).
        value: f64,
    },
    /// STE not positive.
    #[error("ste csv line {line}: STE {value_um} µm must be positive (a loaded mesh compresses)")]
    NegativeSte {
        /// Line number.
        line: u64,
        /// Value (µm).
        value_um: f64,
    },
    /// Phase not strictly ascending.
    #[error("ste csv line {line}: mesh phase {phase} does not increase (previous {prev}); rows of one torque must be in ascending order")]
    PhaseOrder {
        /// Line number.
        line: u64,
        /// Phase (fraction of a mesh period).
        phase: f64,
        /// Previous phase.
        prev: f64,
    },
    /// More than one period.
    #[error("ste csv line {line}: mesh phase {phase} lies more than one mesh period after the first row of torque {torque} N·m")]
    BeyondPeriod {
        /// Line number.
        line: u64,
        /// Phase (fraction of a mesh period, relative to the first row).
        phase: f64,
        /// Torque (N·m).
        torque: f64,
    },
    /// Less than one period.
    #[error("ste csv: the rows of torque {torque} N·m (lines {first_line}–{last_line}) cover only {span:.3} of a mesh period; one full period is needed")]
    Coverage {
        /// Torque (N·m).
        torque: f64,
        /// Span covered (mesh periods).
        span: f64,
        /// First line of the group.
        first_line: u64,
        /// Last line of the group.
        last_line: u64,
    },
    /// The resulting table is invalid.
    #[error("ste csv: {0}")]
    Table(#[from] TableError),
}

/// One data row: (line, phase, STE).
type Row = (u64, f64, f64);

fn column(headers: &[String], names: &[&str]) -> Option<usize> {
    headers.iter().position(|h| names.contains(&h.as_str()))
}

/// Parse CSV `text` into STE and stiffness tables for the pinion `pinion` (its teeth turn angles
/// into phases, its base radius gives k).
pub fn import_ste(
    text: &str,
    pinion: &Gear,
    opts: &ImportOptions,
) -> Result<SteTable, ImportError> {
    import_ste_rows(text, pinion, opts).map(|(t, _)| t)
}

/// [`import_ste`], and the lines of the rows skipped for non-finite values (with
/// [`NonFinite::Skip`]; empty otherwise).
pub fn import_ste_rows(
    text: &str,
    pinion: &Gear,
    opts: &ImportOptions,
) -> Result<(SteTable, Vec<u64>), ImportError> {
    if opts.non_finite == NonFinite::Keep {
        return Err(ImportError::KeepNonFinite);
    }
    let mut skipped = Vec::new();
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| ImportError::Csv {
            line: 1,
            message: e.to_string(),
        })?
        .iter()
        .map(|h| h.to_ascii_lowercase())
        .collect();
    let two_pi = 2.0 * std::f64::consts::PI;
    let z = pinion.teeth as f64;
    let (pos_col, pos_scale) = if let Some(c) = column(&headers, &["phase", "phi"]) {
        (c, 1.0)
    } else if let Some(c) = column(&headers, &["angle_rad", "theta_rad"]) {
        (c, z / two_pi)
    } else if let Some(c) = column(&headers, &["angle_deg", "theta_deg"]) {
        (c, z / 360.0)
    } else if let Some(c) = column(&headers, &["angle", "theta"]) {
        match opts.angle_unit {
            Some(AngleUnit::Rad) => (c, z / two_pi),
            Some(AngleUnit::Deg) => (c, z / 360.0),
            None => return Err(ImportError::AngleUnit),
        }
    } else {
        return Err(ImportError::MissingColumn {
            what: "mesh position",
            expected: "phase, angle_rad, angle_deg, angle",
            found: headers,
        });
    };
    let (ste_col, ste_scale) = if let Some(c) = column(&headers, &["ste_m"]) {
        (c, 1.0)
    } else if let Some(c) = column(&headers, &["ste_mm"]) {
        (c, 1e-3)
    } else if let Some(c) = column(&headers, &["ste_um"]) {
        (c, 1e-6)
    } else if let Some(c) = column(&headers, &["ste"]) {
        let s = match opts.ste_unit.unwrap_or(LengthUnit::M) {
            LengthUnit::M => 1.0,
            LengthUnit::Mm => 1e-3,
            LengthUnit::Um => 1e-6,
        };
        (c, s)
    } else {
        return Err(ImportError::MissingColumn {
            what: "STE",
            expected: "ste_m, ste_mm, ste_um, ste",
            found: headers,
        });
    };
    let torque_col = column(&headers, &["torque", "torque_nm"]);
    if torque_col.is_none() && opts.torque.is_none() {
        return Err(ImportError::MissingTorque);
    }
    // Rows grouped by torque.
    let mut groups: Vec<(f64, Vec<Row>)> = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| ImportError::Csv {
            line: e.position().map_or(0, |p| p.line()),
            message: e.to_string(),
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        // Ok(None): a non-finite field in a row to be skipped.
        let num = |c: usize| -> Result<Option<f64>, ImportError> {
            let t = rec.get(c).unwrap_or("");
            match classify(t) {
                Field::Finite(v) => Ok(Some(v)),
                Field::NonFinite(..) if opts.non_finite == NonFinite::Skip => Ok(None),
                Field::NonFinite(_, problem) => Err(ImportError::NonFinite {
                    line,
                    index: c + 1,
                    column: headers[c].clone(),
                    text: t.to_string(),
                    problem,
                }),
                Field::Invalid => Err(ImportError::Number {
                    line,
                    column: headers[c].clone(),
                    text: t.to_string(),
                }),
            }
        };
        let fields = [
            num(pos_col)?,
            num(ste_col)?,
            match torque_col {
                Some(c) => num(c)?,
                None => Some(opts.torque.unwrap_or(0.0)),
            },
        ];
        let [Some(phase), Some(ste), Some(torque)] = fields else {
            skipped.push(line);
            continue;
        };
        let (phase, ste) = (phase * pos_scale, ste * ste_scale);
        if !(torque > 0.0 && torque.is_finite()) {
            return Err(ImportError::Torque {
                line,
                value: torque,
            });
        }
        if ste <= 0.0 {
            return Err(ImportError::NegativeSte {
                line,
                value_um: ste * 1e6,
            });
        }
        match groups.iter_mut().find(|g| g.0 == torque) {
            Some(g) => g.1.push((line, phase, ste)),
            None => groups.push((torque, vec![(line, phase, ste)])),
        }
    }
    if groups.is_empty() {
        return Err(ImportError::Table(TableError::Empty { n: 0, torques: 0 }));
    }
    groups.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = opts.positions;
    let rb = pinion.base_radius;
    let (mut ste_v, mut k_v, mut torques) = (Vec::new(), Vec::new(), Vec::new());
    for (torque, mut rows) in groups {
        let p0 = rows[0].1.floor();
        for r in rows.iter_mut() {
            r.1 -= p0;
        }
        for w in rows.windows(2) {
            if w[1].1 <= w[0].1 {
                return Err(ImportError::PhaseOrder {
                    line: w[1].0,
                    phase: w[1].1,
                    prev: w[0].1,
                });
            }
        }
        let first = rows[0].1;
        if let Some(last) = rows.last() {
            if (last.1 - first - 1.0).abs() < 1e-9 && rows.len() > 2 {
                rows.pop();
            }
        }
        if let Some(r) = rows.iter().find(|r| r.1 - first >= 1.0) {
            return Err(ImportError::BeyondPeriod {
                line: r.0,
                phase: r.1 - first,
                torque,
            });
        }
        let last = rows[rows.len() - 1].1;
        let max_gap = rows.windows(2).map(|w| w[1].1 - w[0].1).fold(0.0, f64::max);
        let wrap = first + 1.0 - last;
        if rows.len() < 2 || wrap > 2.0 * max_gap + 1e-9 {
            return Err(ImportError::Coverage {
                torque,
                span: last - first,
                first_line: rows[0].0,
                last_line: rows[rows.len() - 1].0,
            });
        }
        // Wrap into [0, 1) keeping the periodic order.
        let mut pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.1 - r.1.floor(), r.2)).collect();
        let cut = pts.iter().position(|p| p.0 < pts[0].0).unwrap_or(0);
        pts.rotate_left(cut);
        let (ph, vals): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        let row = PhaseTable::resample(&ph, &vals, n)?;
        k_v.extend(row.iter().map(|d| torque / (d * rb)));
        ste_v.extend(row);
        torques.push(torque);
    }
    let table = SteTable {
        ste: PhaseTable::new(torques.clone(), n, ste_v)?,
        k: PhaseTable::new(torques, n, k_v)?,
        base_radius: rb,
        face: None,
    };
    Ok((table, skipped))
}

#[cfg(test)]
mod tests;
