//! geardyn: a gear-transmission dynamics engine.
//!
//! The engine is plain Rust and usable without the scripting layer. Data flows
//! `script -> model specs -> geometry / stiffness -> assembled system -> solver -> results -> plot / export`;
//! each stage is one module. SI units everywhere inside the engine.
//!
//! Cargo feature `cli` (on by default) adds the Rhai scripting layer ([`script`]), the REPL
//! ([`repl`]) and the `geardyn` binary; `default-features = false` builds the engine alone,
//! without rhai, rustyline, clap or dirs. The engine never calls into `script` or `repl`.
//!
//! ```
//! use geardyn::series::{linspace, Series};
//! // The mesh frequency of a 28-tooth pinion over a 1000 → 15000 rpm run-up (Hz).
//! let t = linspace(0.0, 10.0, 11);
//! let f: Vec<f64> = t.iter().map(|t| 28.0 * (1000.0 + 1400.0 * t) / 60.0).collect();
//! let f_mesh = Series::time("mesh frequency", "Hz", t, f).unwrap();
//! assert!((f_mesh.max() - 7000.0).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

pub mod batch;
pub mod bearings;
pub mod bench;
pub mod control;
pub mod examples;
pub mod export;
pub mod fe;
pub mod finite;
pub mod geometry;
#[cfg(feature = "kernel")]
pub mod kernel;
pub mod limits;
pub mod material;
pub mod model;
pub mod plot;
pub mod quantity;
#[cfg(feature = "cli")]
pub mod repl;
#[cfg(feature = "cli")]
pub mod script;
pub mod series;
pub mod signal;
pub mod solve;
pub mod stiffness;
pub mod sweep;
pub mod table;
pub mod units;
