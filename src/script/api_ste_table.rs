//! STE table bindings: `pair.ste_table(#{ torques, … })` (LTCA over several torques),
//! `ste_table("file.csv", #{ … })` (CSV import), and the `ste_table` object.

use super::api_ste::ste_options;
use super::args::{count, engine_err, fail, Opts, RResult};
use super::quantity_ops::qv;
use super::{def, getter, warn_call, Ctx};
use crate::finite::NonFinite;
use crate::geometry::{Gear, Pair};
use crate::series::{fmt_num, Series};
use crate::stiffness::{self, AngleUnit, ImportOptions, LengthUnit, SteTable};
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext};
use std::sync::Arc;

/// The script's STE table: k(φ, T) and STE(φ, T) over several torques.
#[derive(Clone)]
pub struct SteTab {
    /// The tables.
    pub table: Arc<SteTable>,
    /// Where it came from, for summaries.
    pub origin: String,
}

fn tab_summary(t: &SteTab) -> String {
    let tq: Vec<String> = t.table.ste.torques.iter().map(|x| fmt_num(*x)).collect();
    let means: Vec<String> = t.table.k_means().into_iter().map(fmt_num).collect();
    format!(
        "STE table ({}): {} phases × torques [{}] N·m; mean k [{}] N/m",
        t.origin,
        t.table.ste.n,
        tq.join(", "),
        means.join(", ")
    )
}

/// The options of `ste_table(path, #{ … })` and the pinion they name.
fn import_options(map: &Map) -> RResult<(Gear, ImportOptions)> {
    let o = Opts::new("ste_table", map, STE_TABLE_IMPORT_OPTIONS)?;
    let Some(pinion) = o
        .get("pinion")
        .and_then(|g| g.read_lock::<Gear>().map(|g| g.clone()))
    else {
        if let Some(v) = o.get("pinion") {
            return fail(format!("ste_table: option `pinion` must be a gear (the driving gear, for its teeth and base radius), got {}; for a mesh `p` give p.pinion", super::args::type_of(v)));
        }
        return fail("ste_table: option `pinion` (the driving gear, for its teeth and base radius) is required");
    };
    let mut opts = ImportOptions {
        torque: o.f64("torque")?,
        ..ImportOptions::default()
    };
    opts.angle_unit = match o.str("angle_unit")?.as_deref() {
        None => None,
        Some("rad") => Some(AngleUnit::Rad),
        Some("deg") => Some(AngleUnit::Deg),
        Some(s) => {
            return fail(format!(
                "ste_table: angle_unit \"{s}\" is unknown; use \"rad\" or \"deg\""
            ))
        }
    };
    opts.ste_unit = match o.str("ste_unit")?.as_deref() {
        None => None,
        Some("m") => Some(LengthUnit::M),
        Some("mm") => Some(LengthUnit::Mm),
        Some("um") => Some(LengthUnit::Um),
        Some(s) => {
            return fail(format!(
                "ste_table: ste_unit \"{s}\" is unknown; use \"m\", \"mm\" or \"um\""
            ))
        }
    };
    if let Some(p) = o.get("positions") {
        opts.positions = count(p, "ste_table: positions", 4)?;
    }
    opts.non_finite =
        super::api_io::non_finite_option(&o, "ste_table", &[NonFinite::Refuse, NonFinite::Skip])?;
    Ok((pinion, opts))
}

/// Register the `ste_table` type.
pub(super) fn register_type(engine: &mut Engine) {
    engine.register_type_with_name::<SteTab>("ste_table");
}

/// `pair.ste_table(#{ … })`, `ste_table(path, #{ … })` and the table's methods.
pub(super) fn register_tables(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(engine, "ste_table", &["pair: &mut mesh", "opts: map", "ste_table"],
        "STE and mesh stiffness tables k(φ, T) over mesh phase and #{ torques: [torques, ascending, e.g. [25*Nm, 50*Nm, 100*Nm]], … } (other options as ste) for models whose torque varies.",
        move |nc: NativeCallContext, p: &mut Pair, map: Map| -> RResult<SteTab> {
            let (opts, _, torques) = ste_options(&map)?;
            let Some(torques) = torques else {
                return fail("ste_table: option `torques` (an array of torques, ascending, e.g. [25*Nm, 50*Nm, 100*Nm]) is required");
            };
            let table = stiffness::ste_table(p, &torques, &opts).map_err(engine_err)?;
            let _ = (&nc, &c);
            Ok(SteTab { table: Arc::new(table), origin: format!("LTCA of `{}/{}`", p.pinion.spec.name, p.wheel.spec.name) })
        });
    let c = Arc::clone(ctx);
    def(engine, "ste_table", &["path: string", "opts: map", "ste_table"],
        "Import an STE table from CSV (path relative to the script): columns phase | angle_rad | angle_deg | angle, optional torque (N·m), ste_m | ste_mm | ste_um | ste; #{ pinion: gear (required), torque (a torque, if no column), angle_unit \"rad\"|\"deg\", ste_unit \"m\"|\"mm\"|\"um\", positions, non_finite \"refuse\" (default: NaN, inf, 1e400 are errors naming line and column) | \"skip\" (drop such rows, with a warning) }.",
        move |nc: NativeCallContext, path: &str, map: Map| -> RResult<SteTab> {
            let (pinion, opts) = import_options(&map)?;
            let full = c.input_path(path).map_err(|e| format!("ste_table: {e}"))?;
            let text = std::fs::read_to_string(&full)
                .map_err(|e| format!("ste_table: cannot read `{}`: {e}", full.display()))?;
            let (table, skipped) = stiffness::import_ste_rows(&text, &pinion, &opts)
                .map_err(|e| format!("ste_table: `{path}`: {e}"))?;
            if let Some(first) = skipped.first() {
                warn_call(&c, &nc, &format!("ste_table: skipped {} rows of `{path}` holding non-finite values (the first on line {first}); the periodic resampling bridges them", skipped.len()));
            }
            Ok(SteTab { table: Arc::new(table), origin: format!("imported from `{path}`") })
        });
    register_table_methods(engine, ctx);
    engine.register_fn("to_string", |t: &mut SteTab| tab_summary(t));
    engine.register_fn("to_debug", |t: &mut SteTab| tab_summary(t));
}

/// `table.to_csv(path)`, `table.torques`, `table.k_at(T)`, `table.ste_at(T)`.
fn register_table_methods(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(
        engine,
        "to_csv",
        &["t: &mut ste_table", "path: string", "string"],
        "Write the table as CSV rows phase, torque, ste_m, k; returns the path written.",
        move |t: &mut SteTab, path: &str| {
            super::api_plot::save_bytes(&c, path, t.table.to_csv().as_bytes())
        },
    );
    getter(
        engine,
        "ste_table",
        "torques",
        "array",
        "Torques of the rows (torques).",
        |t: &mut SteTab| -> Array { t.table.ste.torques.iter().map(|x| qv(*x, "N*m")).collect() },
    );
    def(engine, "k_at", &["t: &mut ste_table", "torque: quantity (Nm)", "series"],
        "Mesh stiffness over mesh phase at `torque` (a torque), interpolated linearly between rows (N/m).",
        |t: &mut SteTab, torque: Dynamic| -> RResult<Series> {
            let tq = super::args::qnum(&torque, "k_at: torque", "Nm")?;
            let n = t.table.k.n;
            let phase = (0..n).map(|i| i as f64 / n as f64).collect();
            Series::new(&format!("k at {} N·m", fmt_num(tq)), "N/m", "mesh phase", "cycles", phase, t.table.k.at_torque(tq)).map_err(engine_err)
        });
    def(engine, "fdf_at", &["t: &mut ste_table", "phase: number", "series"],
        "The force–deflection law F(δ) of the table at mesh `phase` (fraction of a period): its knots, the origin and one per row, mesh force (N) over approach (m) (law \"fdf\", THEORY.md §A.9).",
        |t: &mut SteTab, phase: Dynamic| -> RResult<Series> {
            let ph = super::args::num(&phase, "fdf_at: phase")?;
            let law = stiffness::ForceDeflection::new(&t.table.ste, t.table.base_radius).map_err(engine_err)?;
            let c = law.cell(ph);
            let x = (0..=law.rows()).map(|i| law.knot(i, c).0).collect();
            let y = std::iter::once(0.0).chain(law.forces.iter().copied()).collect();
            Series::new(&format!("F(δ) at φ = {}", fmt_num(ph)), "N", "approach", "m", x, y).map_err(engine_err)
        });
    def(
        engine,
        "ste_at",
        &["t: &mut ste_table", "torque: quantity (Nm)", "series"],
        "STE over mesh phase at `torque` (a torque), interpolated linearly between rows (m).",
        |t: &mut SteTab, torque: Dynamic| -> RResult<Series> {
            let tq = super::args::qnum(&torque, "ste_at: torque", "Nm")?;
            let tqs = &t.table.ste.torques;
            if let (Some(lo), Some(hi)) = (tqs.first(), tqs.last()) {
                if !(tq >= lo * (1.0 - 1e-9) && tq <= hi * (1.0 + 1e-9)) {
                    return fail(format!("ste_at: torque {} N·m is outside the table's rows [{}, {}] N·m; the table is not extrapolated", fmt_num(tq), fmt_num(*lo), fmt_num(*hi)));
                }
            }
            let n = t.table.ste.n;
            let phase = (0..n).map(|i| i as f64 / n as f64).collect();
            Series::new(
                &format!("STE at {} N·m", fmt_num(tq)),
                "m",
                "mesh phase",
                "cycles",
                phase,
                t.table.ste.at_torque(tq),
            )
            .map_err(engine_err)
        },
    );
}

/// Options of `ste_table` (units in brackets, DESIGN.md §2).
pub const STE_TABLE_IMPORT_OPTIONS: &[&str] = &[
    "pinion",
    "torque [Nm]",
    "angle_unit",
    "ste_unit",
    "positions",
    "non_finite",
];
