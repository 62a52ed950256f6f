//! Ball-bearing presets: internal geometry of common deep-groove bearings, turned into a radial
//! stiffness at the operating load by `ball_bearing` (Stribeck load share, Hertz contact with the
//! Hamrock–Brewe approximations; validated against an ISO/TS 16281 example to 0.3 %).
//!
//! ```rhai
//! import "std/bearings" as brg;
//! box.bearing("input", 0*mm, brg::skf_6205(1000*N) + #{ axial: 1e8*N_per_m });
//! ```
//!
//! Geometry sources: SKF 6205-2RS JEM and 6203-2RS JEM as published by the Case Western Reserve
//! University Bearing Data Center (ball diameter 0.3126 in and 0.2656 in, pitch diameter
//! 1.537 in and 1.122 in, 9 and 8 balls). Groove radii are not published there: these presets
//! take the common conformities r_i = 0.52·D_w and r_e = 0.53·D_w (the ones of the ISO/TS 16281
//! validation example), so treat them as typical, not as the manufacturer's values.

/// A deep-groove ball bearing with `balls` balls of diameter `dw` on pitch diameter `dm` (lengths)
/// and conformities 0.52 / 0.53, at radial load `load` (a force): #{ radial } for box.bearing.
fn deep_groove(name, balls, dw, dm, load) {
    ball_bearing(#{ name: name, balls: balls, ball_diameter: dw, pitch_diameter: dm,
                    inner_groove_radius: 0.52 * dw, outer_groove_radius: 0.53 * dw, load: load })
}

/// SKF 6205 (25 mm bore): 9 balls of 0.3126 in on 1.537 in, at radial load `load` (a force).
fn skf_6205(load) { deep_groove("SKF 6205", 9, 0.3126 * 25.4*mm, 1.537 * 25.4*mm, load) }

/// SKF 6203 (17 mm bore): 8 balls of 0.2656 in on 1.122 in, at radial load `load` (a force).
fn skf_6203(load) { deep_groove("SKF 6203", 8, 0.2656 * 25.4*mm, 1.122 * 25.4*mm, load) }
