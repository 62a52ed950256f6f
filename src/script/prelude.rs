//! The script prelude: unit constants (`mm`, `deg`, `rpm`, …; DESIGN.md §2) and `--set`
//! parameters, visible in every script, function body and module without a declaration.
//!
//! Both are served by one variable resolver that runs only when a name is not a variable in
//! scope, so a script may still use `m` or `s` as its own variable names.

use super::Ctx;
use rhai::{Dynamic, Engine};
use std::sync::Arc;

/// A prelude unit constant as a script value (a quantity of one such unit), if `name` is one.
pub fn unit(name: &str) -> Option<Dynamic> {
    crate::quantity::unit(name).map(|u| Dynamic::from(crate::quantity::Quantity::of(1.0, u)))
}

/// Words Rhai reserves for future use that geardyn's contract uses as names:
/// `gear(#{ module: 3*mm })` and `box.static()`.
const FREED: &[&str] = &["module", "static"];

/// Install the resolver for unit constants and `--set` parameters, and free the reserved
/// words in [`FREED`].
#[allow(deprecated)] // `on_var` and `on_parse_token` are marked volatile, not deprecated
pub fn install(engine: &mut Engine, ctx: &Ctx) {
    engine.on_parse_token(|token, _, _| match token {
        rhai::Token::Reserved(s) if FREED.contains(&s.as_str()) => rhai::Token::Identifier(s),
        other => other,
    });
    let ctx = Arc::clone(ctx);
    engine.on_var(move |name, index, context| {
        if index > 0 || context.scope().contains(name) {
            return Ok(None);
        }
        if let Some(v) = ctx.params.get(name) {
            if let Ok(mut read) = ctx.params_read.lock() {
                read.insert(name.to_string());
            }
            return Ok(Some(v.clone()));
        }
        Ok(unit(name))
    });
}

/// Words of the script language a `--set` name must not take.
const KEYWORDS: &[&str] = &[
    "true",
    "false",
    "let",
    "const",
    "if",
    "else",
    "switch",
    "do",
    "while",
    "until",
    "loop",
    "for",
    "in",
    "continue",
    "break",
    "return",
    "throw",
    "try",
    "catch",
    "fn",
    "private",
    "import",
    "export",
    "as",
    "global",
    "this",
    "is_def_var",
    "is_def_fn",
    "print",
    "debug",
    "type_of",
    "eval",
    "Fn",
    "call",
    "curry",
    "module",
    "static",
    "param",
];

/// Refuse a `--set` name that would redefine a unit constant (`mm`, `N`) or a word of the
/// language; the error names the allowed kind of name.
pub fn check_set_name(name: &str) -> Result<(), String> {
    if unit(name).is_some() {
        return Err(format!(
            "`{name}` is a unit constant of the prelude (`geardyn doc units`); --set cannot redefine it, choose another parameter name"
        ));
    }
    if KEYWORDS.contains(&name) {
        return Err(format!(
            "`{name}` is a word of the script language; --set cannot redefine it, choose another parameter name"
        ));
    }
    Ok(())
}

/// Parse the `--set name=value` text: an integer, a number, `true`/`false`, a number times
/// units (`3000*rpm`, `20*um`, `50*(N*m)`) as a quantity, otherwise a string; a value that starts
/// like a number but names an unknown unit is refused naming `--set`, the unit and the likely one.
pub fn parse_param(name: &str, text: &str) -> Result<Dynamic, String> {
    let first = super::quantity_ops::set_value(name, text);
    let t = text.trim();
    match first {
        Ok(v) => Ok(v),
        Err(e) if crate::batch::cases::looks_like_expression(t) => {
            let mut engine = Engine::new_raw();
            super::quantity_ops::register(&mut engine);
            install(&mut engine, &Arc::new(super::Context::default()));
            match engine.eval_expression::<Dynamic>(t) {
                Ok(v) if v.is_float() || v.is_int() || v.is::<crate::quantity::Quantity>() => Ok(v),
                _ => Err(e),
            }
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::quantity::{Dim, Quantity};

    fn q(text: &str) -> Quantity {
        parse_param("x", text).unwrap().cast::<Quantity>()
    }

    #[test]
    fn set_values_parse_as_numbers_quantities_or_strings() {
        let p = |t: &str| parse_param("x", t).unwrap();
        assert_eq!(p("28").as_int().unwrap(), 28);
        assert_eq!(p("2.5").as_float().unwrap(), 2.5);
        // 60 rpm is one revolution per second, 2π rad/s; one rounding of the table factor.
        let v = q("60*rpm");
        assert_eq!(v.dim, Dim::SPEED);
        assert!((v.value - std::f64::consts::TAU).abs() < 1e-15);
        // 20*um is 20 × 1e-6 in floating point: equal to 20e-6 within one ulp.
        assert!((q("20*um").value - 20e-6).abs() < 1e-20);
        // The batch table's header form, with parentheses, is evaluated as a script expression.
        assert_eq!(q("50*(N*m)"), Quantity::new(50.0, Dim::TORQUE));
        assert_eq!(p("steel").into_string().unwrap(), "steel");
        assert!(p("true").as_bool().unwrap());
        let e = parse_param("torque", "80*Nmn").unwrap_err();
        assert!(e.contains("unknown unit `Nmn`"), "{e}");
    }
}
