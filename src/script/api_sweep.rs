//! Speed and torque profiles: `constant`, `runup`, `profile`, `torque_ramp`, `torque_table`
//! (`crate::sweep`), used by the 1D and 3D run-ups.

use super::args::{engine_err, fail, floats, num, type_of, RResult};
use super::{def, getter, Ctx};
use crate::series::fmt_num;
use crate::sweep::{SpeedProfile, TorqueProfile};
use crate::units::RPM;
use rhai::{Array, Dynamic, Engine};

fn points(v: &Dynamic, what: &str) -> RResult<Vec<(f64, f64)>> {
    let Some(arr) = v.read_lock::<Array>() else {
        return fail(format!(
            "{what}: points must be an array of [time, value] pairs, got {}",
            type_of(v)
        ));
    };
    arr.iter()
        .enumerate()
        .map(|(i, p)| {
            let xy = floats(p, &format!("{what}: point {i}"))?;
            match xy.as_slice() {
                [t, y] => Ok((*t, *y)),
                _ => fail(format!(
                    "{what}: point {i} must be [time, value], got {} numbers",
                    xy.len()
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

/// A torque profile from a number or a `torque_profile` value.
pub fn torque_of(v: &Dynamic, what: &str) -> RResult<TorqueProfile> {
    if let Some(t) = v.read_lock::<TorqueProfile>() {
        return Ok(t.clone());
    }
    checked_torque(TorqueProfile::Constant(num(v, what)?))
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
        &["speed: number", "duration: number", "sweep"],
        "Constant pinion speed (rad/s, e.g. 3000*rpm) for a duration (s).",
        |w: Dynamic, d: Dynamic| {
            checked(SpeedProfile::Constant {
                speed: num(&w, "constant: speed")?,
                duration: num(&d, "constant: duration")?,
            })
        },
    );
    def(engine, "runup", &["from: number", "to: number", "duration: number", "sweep"],
        "Constant-acceleration sweep of the pinion speed from `from` to `to` (rad/s) in `duration` (s); from > to is a coast-down.",
        |a: Dynamic, b: Dynamic, d: Dynamic| checked(SpeedProfile::Runup { from: num(&a, "runup: from")?, to: num(&b, "runup: to")?, duration: num(&d, "runup: duration")? }));
    def(
        engine,
        "profile",
        &["points: array", "sweep"],
        "Piecewise-linear pinion speed through [[t (s), speed (rad/s)], …] starting at t = 0.",
        |p: Dynamic| {
            checked(SpeedProfile::Table {
                points: points(&p, "profile")?,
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
            "from: number",
            "to: number",
            "duration: number",
            "torque_profile",
        ],
        "Input torque ramping linearly from `from` to `to` (N·m) over `duration` (s), then held.",
        |a: Dynamic, b: Dynamic, d: Dynamic| {
            checked_torque(TorqueProfile::Ramp {
                from: num(&a, "torque_ramp: from")?,
                to: num(&b, "torque_ramp: to")?,
                duration: num(&d, "torque_ramp: duration")?,
            })
        },
    );
    def(
        engine,
        "torque_table",
        &["points: array", "torque_profile"],
        "Piecewise-linear input torque through [[t (s), torque (N·m)], …], held outside.",
        |p: Dynamic| {
            checked_torque(TorqueProfile::Table {
                points: points(&p, "torque_table")?,
            })
        },
    );
}

/// The sweep's properties and `speed_at(t)`.
fn register_sweep_properties(engine: &mut Engine) {
    getter(
        engine,
        "sweep",
        "duration",
        "number",
        "Duration of the sweep (s).",
        |p: &mut SpeedProfile| p.duration(),
    );
    getter(
        engine,
        "sweep",
        "max_speed",
        "number",
        "Top pinion speed (rad/s).",
        |p: &mut SpeedProfile| p.max_speed(),
    );
    getter(
        engine,
        "sweep",
        "min_speed",
        "number",
        "Lowest pinion speed (rad/s).",
        |p: &mut SpeedProfile| p.min_speed(),
    );
    def(
        engine,
        "speed_at",
        &["sweep: &mut sweep", "t: number", "number"],
        "Pinion speed at time t (s) (rad/s).",
        |p: &mut SpeedProfile, t: Dynamic| -> RResult<f64> { Ok(p.speed(num(&t, "speed_at: t")?)) },
    );
}
