//! Core script functions: self-checks (`assert_close`), `--set` parameters, output folder.

use super::args::{fail, num, RResult};
use super::{def, Ctx};
use rhai::{Dynamic, Engine, NativeCallContext};
use std::sync::Arc;

/// `actual` and `expected` as SI numbers of one dimension, with their texts for the message.
fn close_pair(a: &Dynamic, e: &Dynamic) -> RResult<(f64, f64, String, String)> {
    use crate::quantity::{Dim, Quantity};
    let q = |v: &Dynamic, what: &str| -> RResult<Quantity> {
        match v.clone().try_cast::<Quantity>() {
            Some(q) => Ok(q),
            None => Ok(Quantity::new(num(v, what)?, Dim::NONE)),
        }
    };
    let (qa, qe) = (
        q(a, "assert_close: actual")?,
        q(e, "assert_close: expected")?,
    );
    if qa.dim != qe.dim {
        return fail(format!(
            "assert_close: `actual` is {} ({qa}), `expected` {} ({qe}); compare like with like, e.g. expected `4722.1*Hz`",
            qa.dim.describe(),
            qe.dim.describe()
        ));
    }
    let text = |x: Quantity| {
        if x.dim.is_none() {
            format!("{:e}", x.value)
        } else {
            x.to_string()
        }
    };
    Ok((qa.value, qe.value, text(qa), text(qe)))
}

#[cfg(test)]
fn assert_close_impl(actual: f64, expected: f64, rtol: f64, what: &str) -> RResult<()> {
    let texts = (format!("{actual:e}"), format!("{expected:e}"));
    assert_close_texts(actual, expected, rtol, what, texts)
}

fn assert_close_texts(
    actual: f64,
    expected: f64,
    rtol: f64,
    what: &str,
    (shown_a, shown_e): (String, String),
) -> RResult<()> {
    if rtol.is_nan() || rtol < 0.0 {
        return fail(format!("assert_close: rtol = {rtol} must be ≥ 0"));
    }
    let err = (actual - expected).abs();
    let scale = expected.abs();
    let ok = if scale > 0.0 {
        err <= rtol * scale
    } else {
        err <= rtol
    };
    if ok && actual.is_finite() {
        return Ok(());
    }
    let what = if what.is_empty() {
        String::new()
    } else {
        format!(" for `{what}`")
    };
    let rel = if scale > 0.0 { err / scale } else { err };
    fail(format!(
        "assert_close failed{what}: got {shown_a}, expected {shown_e}; relative error {rel:.3e} exceeds rtol {rtol:.1e}"
    ))
}

/// Register the core functions.
pub fn register(engine: &mut Engine, ctx: &Ctx) {
    register_checks(engine);
    register_params(engine, ctx);
    register_run_info(engine, ctx);
}

/// `assert_close`, `assert` and `fmt`.
fn register_checks(engine: &mut Engine) {
    def(
        engine,
        "assert_close",
        &["actual: quantity", "expected: quantity", "rtol: number", "what: string", "()"],
        "Fail the script unless |actual − expected| ≤ rtol·|expected| (≤ rtol when expected is 0); actual and expected have one dimension (`assert_close(f, 4722.1*Hz, 1e-3, \"f_mesh\")`); `what` names the checked quantity.",
        |a: Dynamic, e: Dynamic, r: Dynamic, what: &str| -> RResult<()> {
            let (a, e, ta, te) = close_pair(&a, &e)?;
            assert_close_texts(a, e, num(&r, "assert_close: rtol")?, what, (ta, te))
        },
    );
    def(
        engine,
        "assert_close",
        &["actual: quantity", "expected: quantity", "rtol: number", "()"],
        "Fail the script unless |actual − expected| ≤ rtol·|expected| (≤ rtol when expected is 0); actual and expected have one dimension.",
        |a: Dynamic, e: Dynamic, r: Dynamic| -> RResult<()> {
            let (a, e, ta, te) = close_pair(&a, &e)?;
            assert_close_texts(a, e, num(&r, "assert_close: rtol")?, "", (ta, te))
        },
    );
    def(
        engine,
        "assert",
        &["condition: bool", "what: string", "()"],
        "Fail the script with `what` unless `condition` is true (for checks that are not a closeness, e.g. an ordering).",
        |cond: bool, what: &str| -> RResult<()> {
            if cond {
                Ok(())
            } else {
                fail(format!("assertion failed: {what}"))
            }
        },
    );
    def(
        engine,
        "fmt",
        &["x: number", "string"],
        "A number as text with 4 significant digits (plain for 0.001 ≤ |x| < 1e6, else scientific); a quantity as print shows it, 6 significant digits in the unit of its size (`136.84 mm`); `to_unit(x, mm)` for a chosen unit.",
        |x: Dynamic| -> RResult<String> {
            if let Some(q) = x.clone().try_cast::<crate::quantity::Quantity>() {
                return Ok(q.to_string());
            }
            Ok(crate::series::fmt_num(num(&x, "fmt: x")?))
        },
    );
}

/// `param(name, default)` and `doe(…)`.
fn register_params(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(
        engine,
        "param",
        &["name: string", "default: any", "any"],
        "The value of `--set name=value` if given on the command line, else `default`; a `--set` value must have the default's dimension (`param(\"torque\", 100*Nm)` takes `--set torque=0.2*kNm`, refuses `--set torque=200`).",
        move |name: &str, default: Dynamic| -> RResult<Dynamic> {
            match c.params.get(name) {
                Some(v) => {
                    if let Ok(mut read) = c.params_read.lock() {
                        read.insert(name.to_string());
                    }
                    super::quantity_ops::check_param(name, v, &default)?;
                    Ok(v.clone())
                }
                None => Ok(default),
            }
        },
    );
    let c = Arc::clone(ctx);
    def(
        engine,
        "doe",
        &["cases: array", "study: fn(c) -> any", "array"],
        "Design of experiments: call `study(c)` for every case c, in parallel on the machine's cores, and return the results in the cases' order (each call must not depend on the others).",
        move |nc: NativeCallContext, cases: rhai::Array, study: rhai::FnPtr| -> RResult<rhai::Array> {
            use rayon::prelude::*;
            let Some(ast) = c.ast.lock().ok().and_then(|a| a.clone()) else {
                return fail("doe: no script is running");
            };
            let engine = nc.engine();
            let results: Vec<RResult<Dynamic>> = cases
                .par_iter()
                .map(|case| study.call::<Dynamic>(engine, &ast, (case.clone(),)))
                .collect();
            results
                .into_iter()
                .enumerate()
                .map(|(i, r)| {
                    r.map_err(|e| {
                        let msg = super::errors::render_eval(&e, ast.source().unwrap_or("<script>"), &c);
                        format!("doe: case {i} failed:\n{msg}").into()
                    })
                })
                .collect()
        },
    );
}

/// `out_dir()` and `warn(msg)`.
fn register_run_info(engine: &mut Engine, ctx: &Ctx) {
    let c = Arc::clone(ctx);
    def(
        engine,
        "out_dir",
        &["string"],
        "The folder that relative output paths are written into (`out/` unless `--out DIR`).",
        move || -> String { c.out_dir.display().to_string() },
    );
    let c = Arc::clone(ctx);
    def(
        engine,
        "warn",
        &["message: string", "()"],
        "Print a warning with the script location (the run continues).",
        move |nc: NativeCallContext, msg: &str| {
            let src = nc.call_source().unwrap_or("<script>").to_string();
            c.warn(super::errors::render_warning(
                msg,
                &src,
                nc.call_position(),
                &c,
            ));
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assert_close_uses_relative_tolerance() {
        assert!(assert_close_impl(1.005, 1.0, 0.01, "x").is_ok());
        assert!(assert_close_impl(1.02, 1.0, 0.01, "x").is_err());
        assert!(assert_close_impl(1e-9, 0.0, 1e-6, "x").is_ok());
        assert!(assert_close_impl(f64::NAN, 1.0, 0.1, "x").is_err());
        let msg = assert_close_impl(2.0, 1.0, 0.01, "k_mean")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("`k_mean`") && msg.contains("relative error 1.000e0"),
            "{msg}"
        );
    }
}
