//! Speed and torque profiles: `constant`, `runup`, `profile`, `torque_ramp`, `torque_table`
//! (`crate::sweep`), used by the 1D and 3D run-ups.

use super::args::{engine_err, fail, qnum, type_of, RResult};
use super::quantity_ops::qv;
use super::{def, qgetters, Ctx, QRow};
use crate::series::fmt_num;
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::RPM;
use rhai::{Array, Dynamic, Engine};

/// `[[t, value], …]` pairs in SI: each time a quantity in s, each value in `unit` ("rpm",
/// "Nm"), the fix of an error written in those units.
fn points(v: &Dynamic, what: &str, unit: &str) -> RResult<Vec<(f64, f64)>> {
    let Some(arr) = v.read_lock::<Array>() else {
        return fail(format!(
            "{what}: points must be an array of [time, value] pairs, e.g. [[0*s, 1000*{unit}], [1*s, 3000*{unit}]], got {}",
            type_of(v)
        ));
    };
    arr.iter()
        .enumerate()
        .map(|(i, p)| {
            let pair = p.read_lock::<Array>().map(|a| a.clone());
            match pair.as_deref() {
                Some([t, y]) => Ok((
                    qnum(t, &format!("{what}: point {i} time"), "s")?,
                    qnum(y, &format!("{what}: point {i} value"), unit)?,
                )),
                Some(xy) => fail(format!(
                    "{what}: point {i} must be [time, value], got {} numbers",
                    xy.len()
                )),
                None => fail(format!(
                    "{what}: point {i} must be an array [time, value], got {}",
                    type_of(p)
                )),
            }
        })
        .collect()
}

fn checked(p: SpeedProfile) -> RResult<SpeedProfile> {
    p.validate().map_err(engine_err)?;
    Ok(p)
}

fn checked_torque(p: TorqueProfile) -> RResult<TorqueProfile> {
    p.validate().map_err(engine_err)?;
    Ok(p)
}

/// Summary shown by `print(sweep)`.
pub fn sweep_summary(p: &SpeedProfile) -> String {
    match p {
        SpeedProfile::Constant { speed, duration } => format!(
            "constant {} rpm for {} s",
            fmt_num(speed / RPM),
            fmt_num(*duration)
        ),
        SpeedProfile::Runup { from, to, duration } => {
            let kind = if to >= from { "run-up" } else { "coast-down" };
            format!(
                "{kind} {} → {} rpm in {} s (constant acceleration)",
                fmt_num(from / RPM),
                fmt_num(to / RPM),
                fmt_num(*duration)
            )
        }
        SpeedProfile::Table { points } => format!(
            "speed profile of {} points over {} s, {} … {} rpm",
            points.len(),
            fmt_num(p.duration()),
            fmt_num(p.min_speed() / RPM),
            fmt_num(p.max_speed() / RPM)
        ),
    }
}

/// A torque profile from a torque (a quantity, e.g. `100*Nm`) or a `torque_profile` value.
pub fn torque_of(v: &Dynamic, what: &str) -> RResult<TorqueProfile> {
    if let Some(t) = v.read_lock::<TorqueProfile>() {
        return Ok(t.clone());
    }
    checked_torque(TorqueProfile::Constant(qnum(v, what, "Nm")?))
}

/// Register the speed and torque profiles.
pub fn register(engine: &mut Engine, _ctx: &Ctx) {
    engine.register_type_with_name::<SpeedProfile>("sweep");
    engine.register_type_with_name::<TorqueProfile>("torque_profile");
    register_speed_profiles(engine);
    register_torque_profiles(engine);
    register_sweep_properties(engine);
    engine.register_fn("to_string", |p: &mut SpeedProfile| sweep_summary(p));
    engine.register_fn("to_debug", |p: &mut SpeedProfile| sweep_summary(p));
    engine.register_fn("to_string", |p: &mut TorqueProfile| {
        format!(
            "torque profile {} … {} N·m",
            fmt_num(p.min_torque()),
            fmt_num(p.max_torque())
        )
    });
}

/// Speed profiles: `constant`, `runup` and `profile`.
fn register_speed_profiles(engine: &mut Engine) {
    def(
        engine,
        "constant",
        &["speed: quantity (rpm)", "duration: quantity (s)", "sweep"],
        "Constant pinion speed (a rotation speed, e.g. 3000*rpm) for a duration (a time, e.g. 0.5*s).",
        |w: Dynamic, d: Dynamic| {
            checked(SpeedProfile::Constant {
                speed: qnum(&w, "constant: speed", "rpm")?,
                duration: qnum(&d, "constant: duration", "s")?,
            })
        },
    );
    def(engine, "runup", &["from: quantity (rpm)", "to: quantity (rpm)", "duration: quantity (s)", "sweep"],
        "Constant-acceleration sweep of the pinion speed from `from` to `to` (rotation speeds, e.g. 1000*rpm) in `duration` (a time, e.g. 2*s); from > to is a coast-down.",
        |a: Dynamic, b: Dynamic, d: Dynamic| checked(SpeedProfile::Runup { from: qnum(&a, "runup: from", "rpm")?, to: qnum(&b, "runup: to", "rpm")?, duration: qnum(&d, "runup: duration", "s")? }));
    def(
        engine,
        "profile",
        &["points: array", "sweep"],
        "Piecewise-linear pinion speed through [[t (a time, e.g. 0*s), speed (a rotation speed, e.g. 1500*rpm)], …] starting at t = 0.",
        |p: Dynamic| {
            checked(SpeedProfile::Table {
                points: points(&p, "profile", "rpm")?,
            })
        },
    );
}

/// Torque profiles: `torque_ramp` and `torque_table`.
fn register_torque_profiles(engine: &mut Engine) {
    def(
        engine,
        "torque_ramp",
        &[
            "from: quantity (Nm)",
            "to: quantity (Nm)",
            "duration: quantity (s)",
            "torque_profile",
        ],
        "Input torque ramping linearly from `from` to `to` (torques, e.g. 50*Nm) over `duration` (a time, e.g. 0.1*s), then held.",
        |a: Dynamic, b: Dynamic, d: Dynamic| {
            checked_torque(TorqueProfile::Ramp {
                from: qnum(&a, "torque_ramp: from", "Nm")?,
                to: qnum(&b, "torque_ramp: to", "Nm")?,
                duration: qnum(&d, "torque_ramp: duration", "s")?,
            })
        },
    );
    def(
        engine,
        "torque_table",
        &["points: array", "torque_profile"],
        "Piecewise-linear input torque through [[t (a time, e.g. 0*s), torque (e.g. 100*Nm)], …], held outside.",
        |p: Dynamic| {
            checked_torque(TorqueProfile::Table {
                points: points(&p, "torque_table", "Nm")?,
            })
        },
    );
}

/// The sweep's properties and `speed_at(t)`.
fn register_sweep_properties(engine: &mut Engine) {
    #[rustfmt::skip]
    let numbers: [QRow<SpeedProfile>; 3] = [
        ("duration", "s", "Duration of the sweep (s).", |p| p.duration()),
        ("max_speed", "rad/s", "Top pinion speed (a rotation speed, prints in rpm).", |p| p.max_speed()),
        ("min_speed", "rad/s", "Lowest pinion speed (a rotation speed, prints in rpm).", |p| p.min_speed()),
    ];
    qgetters(engine, "sweep", &numbers);
    def(
        engine,
        "speed_at",
        &["sweep: &mut sweep", "t: quantity (s)", "quantity (rad/s)"],
        "Pinion speed at time t (a time, e.g. 0.5*s), as a rotation speed (prints in rpm).",
        |p: &mut SpeedProfile, t: Dynamic| -> RResult<Dynamic> {
            Ok(qv(p.speed(qnum(&t, "speed_at: t", "s")?), "rad/s"))
        },
    );
}
