//! Case tables: one row per case, one column per script parameter, read from CSV or JSON.
//!
//! A column carries its unit in the header (`torque [N*m]`, values `50`, `150`) or each value
//! carries its own (`torque`, values `50*Nm`); a value becomes the text a `--set` would get
//! (`50*(N*m)` or `50*Nm`), so a case runs exactly as `geardyn run --set` would run it. The
//! script layer turns that text into a value with the `--set` rules; this module only checks
//! what it can without evaluating: names, empty cells, units given twice, unit names that are
//! not prelude units, and repeated rows. Cases are numbered from 0 in table order.

use super::BatchError;
use std::path::Path;

/// One column of a case table: a script parameter and its unit, if the header gives one.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Column {
    /// The parameter name, as the script reads it (`torque`).
    pub name: String,
    /// The unit from the header (`N*m` from `torque [N*m]`), if any.
    pub unit: Option<String>,
}

/// A case table: columns and raw cell texts, row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseTable {
    /// The columns in table order.
    pub columns: Vec<Column>,
    /// Cell texts per case (trimmed), in column order.
    pub rows: Vec<Vec<String>>,
    /// Line (CSV) or element number (JSON, from 1) of each case, for messages.
    pub lines: Vec<usize>,
}

/// One case: its number and the `--set` text of every parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Case number (from 0, in table order).
    pub index: usize,
    /// Line of the table the case came from (for messages).
    pub line: usize,
    /// (parameter, `--set` value text) in column order, e.g. ("torque", "50*(N*m)").
    pub values: Vec<(String, String)>,
}

/// True when `s` is a script name: letters, digits and `_`, not starting with a digit.
pub fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The names of the prelude units (`mm`, `Nm`, …), the only names a unit may use.
fn unit_names() -> impl Iterator<Item = &'static str> {
    crate::quantity::UNITS.iter().map(|u| u.name)
}

/// True when `text` has the shape of a number-and-unit expression (`20*um`, `1e-3*m`): the
/// test `--set` uses before it evaluates a value.
pub fn looks_like_expression(text: &str) -> bool {
    text.chars()
        .all(|c| c.is_ascii_alphanumeric() || "+-*/.()_ eE".contains(c))
        && text.chars().any(|c| c.is_ascii_digit())
}

/// True when `text` starts like a number (a digit, sign, point or parenthesis): a value that
/// is meant as a number with units (`20*um`), not a string (`run7`).
pub fn starts_numeric(text: &str) -> bool {
    text.chars()
        .next()
        .is_some_and(|c| c.is_ascii_digit() || "+-.(".contains(c))
}

/// Identifiers in an expression (`Nm` in `50*Nm`), skipping number literals such as `1e-3`.
fn identifiers(text: &str) -> Vec<&str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| {
            w.chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        })
        .collect()
}

/// A unit name that is not a prelude unit in `text`, if any.
fn unknown_unit(text: &str) -> Option<&str> {
    identifiers(text)
        .into_iter()
        .find(|w| !unit_names().any(|u| u == *w))
}

fn unit_error(column: &str, line: usize, text: &str, unit: &str) -> BatchError {
    let names: Vec<&str> = unit_names().collect();
    let hint = names
        .iter()
        .find(|n| n.eq_ignore_ascii_case(unit))
        .map(|n| format!(" (did you mean `{n}`?)"))
        .unwrap_or_default();
    BatchError::Table(format!(
        "line {line}, column `{column}`: `{unit}` in `{text}` is not a unit{hint}; units: {}",
        names.join(", ")
    ))
}

/// Split a header cell `torque [N*m]` into name and unit.
fn parse_header(cell: &str, line: usize) -> Result<Column, BatchError> {
    let cell = cell.trim();
    let (name, unit) = match cell.split_once('[') {
        Some((n, rest)) => {
            let Some(u) = rest.trim().strip_suffix(']') else {
                return Err(BatchError::Table(format!(
                    "line {line}: header `{cell}` opens `[` but does not end with `]`; write `name [unit]`, e.g. `torque [N*m]`"
                )));
            };
            (n.trim(), Some(u.trim().to_string()))
        }
        None => (cell, None),
    };
    if !is_name(name) {
        return Err(BatchError::Table(format!(
            "line {line}: column `{name}` is not a script name (letters, digits, _; not starting with a digit)"
        )));
    }
    if let Some(u) = &unit {
        if u.is_empty() || !looks_like_expression(&format!("1*{u}")) {
            return Err(BatchError::Table(format!(
                "line {line}: column `{name}` has the unit `[{u}]`; write units as prelude names with * and /, e.g. `[N*m]`, `[um]`"
            )));
        }
        if let Some(bad) = unknown_unit(u) {
            return Err(unit_error(name, line, u, bad));
        }
    }
    Ok(Column {
        name: name.to_string(),
        unit,
    })
}

impl CaseTable {
    /// Read a case table from a `.csv` or `.json` file.
    pub fn read(path: &Path) -> Result<CaseTable, BatchError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            BatchError::Table(format!("cannot read case table `{}`: {e}", path.display()))
        })?;
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let table = match ext {
            "csv" => CaseTable::from_csv(&text),
            "json" => CaseTable::from_json(&text),
            _ => Err(BatchError::Table(
                "a case table is a .csv or a .json file".into(),
            )),
        };
        table.map_err(|e| match e {
            BatchError::Table(m) => BatchError::Table(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// Parse CSV: a header of parameter names (`torque [N*m]`), one row per case; `#` starts
    /// a comment line; cells are trimmed.
    pub fn from_csv(text: &str) -> Result<CaseTable, BatchError> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let mut columns: Option<Vec<Column>> = None;
        let (mut rows, mut lines) = (Vec::new(), Vec::new());
        for record in reader.records() {
            let record = record.map_err(|e| BatchError::Table(format!("bad CSV: {e}")))?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            if record.iter().all(str::is_empty) {
                continue;
            }
            match &columns {
                None => {
                    columns = Some(
                        record
                            .iter()
                            .map(|c| parse_header(c, line))
                            .collect::<Result<_, _>>()?,
                    );
                }
                Some(cols) => {
                    if record.len() != cols.len() {
                        return Err(BatchError::Table(format!(
                            "line {line}: {} values for {} columns ({})",
                            record.len(),
                            cols.len(),
                            names(cols)
                        )));
                    }
                    rows.push(record.iter().map(str::to_string).collect());
                    lines.push(line);
                }
            }
        }
        let columns = columns.ok_or_else(|| BatchError::Table("the table is empty".into()))?;
        CaseTable {
            columns,
            rows,
            lines,
        }
        .checked()
    }

    /// Parse JSON: an array of objects, one per case, keyed by column header (`"torque [N*m]"`);
    /// values are numbers, booleans or strings (`"50*Nm"`).
    pub fn from_json(text: &str) -> Result<CaseTable, BatchError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| BatchError::Table(format!("bad JSON: {e}")))?;
        let Some(items) = value.as_array() else {
            return Err(BatchError::Table(
                "a JSON case table is an array of objects, one per case".into(),
            ));
        };
        let mut headers: Option<Vec<String>> = None;
        let (mut rows, mut lines) = (Vec::new(), Vec::new());
        for (i, item) in items.iter().enumerate() {
            let Some(obj) = item.as_object() else {
                return Err(BatchError::Table(format!(
                    "element {}: a case is an object of parameters",
                    i + 1
                )));
            };
            let keys: Vec<String> = obj.keys().cloned().collect();
            let heads = headers.get_or_insert_with(|| keys.clone());
            if let Some(k) = heads.iter().find(|k| !obj.contains_key(*k)) {
                return Err(BatchError::Table(format!(
                    "element {}: no value for column `{k}` (element 1 has it)",
                    i + 1
                )));
            }
            if let Some(k) = keys.iter().find(|k| !heads.contains(k)) {
                return Err(BatchError::Table(format!(
                    "element {}: column `{k}` is not in element 1",
                    i + 1
                )));
            }
            let row = heads
                .iter()
                .map(|k| match &obj[k] {
                    serde_json::Value::String(s) => Ok(s.trim().to_string()),
                    serde_json::Value::Number(n) => Ok(n.to_string()),
                    serde_json::Value::Bool(b) => Ok(b.to_string()),
                    other => Err(BatchError::Table(format!(
                        "element {}, column `{k}`: {other} is not a number, boolean or string",
                        i + 1
                    ))),
                })
                .collect::<Result<_, _>>()?;
            rows.push(row);
            lines.push(i + 1);
        }
        let headers = headers.ok_or_else(|| BatchError::Table("the table has no case".into()))?;
        let columns = headers
            .iter()
            .map(|h| parse_header(h, 1))
            .collect::<Result<_, _>>()?;
        CaseTable {
            columns,
            rows,
            lines,
        }
        .checked()
    }

    /// Check names, empty cells, units and repeated rows.
    fn checked(self) -> Result<CaseTable, BatchError> {
        for (i, c) in self.columns.iter().enumerate() {
            if self.columns[..i].iter().any(|o| o.name == c.name) {
                return Err(BatchError::Table(format!(
                    "column `{}` appears twice",
                    c.name
                )));
            }
        }
        if self.rows.is_empty() {
            return Err(BatchError::Table("the table has no case".into()));
        }
        for (row, &line) in self.rows.iter().zip(&self.lines) {
            for (cell, col) in row.iter().zip(&self.columns) {
                check_cell(cell, col, line)?;
            }
        }
        let mut seen = std::collections::HashMap::new();
        for (i, row) in self.rows.iter().enumerate() {
            if let Some(j) = seen.insert(row, i) {
                return Err(BatchError::Table(format!(
                    "cases {j} and {i} (lines {} and {}) are the same row; each case must differ (a repeated row would be run and recorded twice)",
                    self.lines[j], self.lines[i]
                )));
            }
        }
        Ok(self)
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when the table has no case (never, once read).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Case `index` (from 0); an error names the allowed range.
    pub fn case(&self, index: usize) -> Result<Case, BatchError> {
        let row = self.rows.get(index).ok_or_else(|| {
            BatchError::Table(format!(
                "there is no case {index}: the table has cases 0..={}",
                self.rows.len() - 1
            ))
        })?;
        let values = self
            .columns
            .iter()
            .zip(row)
            .map(|(col, cell)| {
                let text = match &col.unit {
                    Some(u) => format!("{cell}*({u})"),
                    None => cell.clone(),
                };
                (col.name.clone(), text)
            })
            .collect();
        Ok(Case {
            index,
            line: self.lines[index],
            values,
        })
    }

    /// Every case in table order.
    pub fn cases(&self) -> Vec<Case> {
        (0..self.len()).filter_map(|i| self.case(i).ok()).collect()
    }
}

/// Comma-separated column names.
fn names(cols: &[Column]) -> String {
    cols.iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn check_cell(cell: &str, col: &Column, line: usize) -> Result<(), BatchError> {
    let name = &col.name;
    if cell.is_empty() {
        return Err(BatchError::Table(format!(
            "line {line}: no value for `{name}`; every case needs every column"
        )));
    }
    if let Some(unit) = &col.unit {
        if cell.parse::<f64>().is_err() {
            let what = if identifiers(cell).is_empty() {
                "is not a number"
            } else {
                "has a unit of its own"
            };
            return Err(BatchError::Table(format!(
                "line {line}, column `{name} [{unit}]`: the value `{cell}` {what}; with a unit in the header write plain numbers (or drop the header's unit and write `{cell}`)"
            )));
        }
    } else if starts_numeric(cell) && looks_like_expression(cell) && cell.parse::<f64>().is_err() {
        if let Some(bad) = unknown_unit(cell) {
            return Err(unit_error(name, line, cell, bad));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_value_units_give_set_texts() {
        let t = CaseTable::from_csv("# a study\ntorque [N*m], relief\n50, 4*um\n150, 0\n").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.columns[0].unit.as_deref(), Some("N*m"));
        let c = t.case(1).unwrap();
        assert_eq!(c.line, 4);
        assert_eq!(
            c.values,
            vec![
                ("torque".into(), "150*(N*m)".into()),
                ("relief".into(), "0".into())
            ]
        );
        assert!(t.case(2).unwrap_err().to_string().contains("cases 0..=1"));
    }

    #[test]
    fn slips_are_refused_with_the_line() {
        let e = |text: &str| CaseTable::from_csv(text).unwrap_err().to_string();
        assert!(e("torque\n50*nm\n").contains("`nm` in `50*nm` is not a unit (did you mean `Nm`?)"));
        assert!(e("torque [N*m]\n50*Nm\n").contains("has a unit of its own"));
        assert!(e("torque [Nmn]\n50\n").contains("`Nmn` in `Nmn` is not a unit"));
        // `Nmm` is a table unit since issue 15: the header reads and the value carries it.
        let nmm = CaseTable::from_csv("torque [Nmm]\n50\n").unwrap();
        assert_eq!(
            nmm.case(0).unwrap().values,
            vec![("torque".into(), "50*(Nmm)".into())]
        );
        assert!(e("torque, relief\n50\n").contains("line 2: 1 values for 2 columns"));
        assert!(e("torque, relief\n50,\n").contains("line 2: no value for `relief`"));
        assert!(e("torque\n50\n60\n50\n").contains("cases 0 and 2 (lines 2 and 4) are the same"));
        assert!(e("torque, torque\n1, 2\n").contains("appears twice"));
        assert!(e("2torque\n1\n").contains("not a script name"));
        // Text that does not start like a number is a string value, as with --set.
        assert_eq!(
            CaseTable::from_csv("label\nrun7\nsteel\n").unwrap().len(),
            2
        );
    }

    #[test]
    fn json_tables_read_like_csv() {
        let t = CaseTable::from_json(
            r#"[{"torque [N*m]": 50, "label": "a"}, {"torque [N*m]": 150, "label": "b"}]"#,
        )
        .unwrap();
        assert_eq!(
            t.case(0).unwrap().values[1],
            ("torque".into(), "50*(N*m)".into())
        );
        let e = CaseTable::from_json(r#"[{"torque": 1}, {"torqe": 2}]"#).unwrap_err();
        assert!(
            e.to_string()
                .contains("element 2: no value for column `torque`"),
            "{e}"
        );
    }
}
