//! The paper's test case (shared/reference, Table 2): the 28/53 helical pair and its two-shaft
//! gearbox, with every choice the paper leaves open as an option.
//!
//! ```rhai
//! import "std/paper" as paper;
//! let pair = paper::pair(50*um);
//! let box = paper::gearbox(pair, 100*Nm, #{});
//! ```

/// The 28-tooth right-hand pinion and 53-tooth left-hand wheel (β = 20°) with `backlash` (a length):
/// Table 2's normal module 3.175 mm, 20°, face 26 mm, ISO 53 rack A, 20 mm bores (the engine's
/// `geardyn::examples::paper_pair`).
fn pair(backlash) {
    paper_pair(backlash)
}

/// The pair of `pair(backlash)` with both gear bodies' hub radius `hub_radius` (a length; the paper
/// gives no hub or bore, and the hub twist in series with the mesh depends on it, THEORY §A.10).
fn pair_with_hub(backlash, hub_radius) {
    paper_pair(backlash, #{ hub_radius: hub_radius })
}

/// The two-shaft gearbox: solid 20 mm shafts of length `span` (default 120 mm) with bearings at
/// both ends (radial `k_radial`, default 5e8 N/m; axial `k_axial`, default 1e8 N/m on the bearing
/// at 0; stiffnesses, e.g. 5e8*N_per_m), each gear `gear_at` (default 40 mm) from its near bearing, `torque` (a torque) on the input
/// at 0 and a brake at the output's far end; `element_length` default 5 mm; `drive_inertia` and
/// `load_inertia` (kg·m², default 0) at the input's start and the output's end, `coupling`
/// (N·m/rad, the load's torsional coupling to ground; default a rigid brake), `shaft_modulus`
/// (Pa, default 2e11) (the engine's `geardyn::examples::paper_gearbox`, shared with the Rust
/// tests and benchmarks; THEORY §I.1–§I.2).
fn gearbox(pair, torque, opts) {
    paper_gearbox(pair, torque, opts)
}
