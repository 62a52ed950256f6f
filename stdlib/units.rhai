//! Unit conversions beyond the prelude units. Every prelude unit is a quantity (`3*mm` is a
//! length); dividing by a unit gives a plain number (`x / mm`), `to_unit(x, mm)` the text.
//!
//! ```rhai
//! import "std/units" as u;
//! print(u::to_rpm(1500.0 * rpm));   // 1500
//! ```

/// Speed in rpm (a plain number) from a rotation speed.
fn to_rpm(omega) { omega / rpm }
/// Angle in degrees (a plain number) from an angle.
fn to_deg(angle) { angle / deg }
/// Length in millimetres (a plain number) from a length.
fn to_mm(x) { x / mm }
/// Length in micrometres (a plain number) from a length.
fn to_um(x) { x / um }
/// Mesh frequency (Hz) of a pinion with z teeth turning at the rotation speed omega.
fn mesh_frequency(z, omega) { z * omega / rev }
/// Stiffness per unit face width in ISO 6336's N/(mm·µm) (a plain number) from a stiffness
/// and a face width.
fn per_mm_um(k, face_width) { k / face_width / N_per_mm_um }
