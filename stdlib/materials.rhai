//! Materials: maps #{ name, E (a pressure), nu (plain), rho (a density) } for gears and shafts.
//!
//! ```rhai
//! import "std/materials" as mat;
//! let g = gear(#{ teeth: 28, module: 3*mm, material: mat::steel });
//! ```
//! Values are typical room-temperature handbook values. Sources: E and nu of steel as used in
//! the paper's case (E = 2·10^5 MPa); steel density 7850 kg/m³ (EN 10025 / Eurocode 3, EN 1993-1-1
//! §3.2.6); grey cast iron EN-GJL-250 (EN 1561: E 103–118 GPa, nu 0.26, rho 7200);
//! nodular iron EN-GJS-600-3 (EN 1563: E 174 GPa, nu 0.275, rho 7200); aluminium 7075-T6
//! (ASM Handbook vol. 2: E 71.7 GPa, nu 0.33, rho 2810); tin bronze CuSn12 (DIN EN 1982,
//! CC483K: E 95 GPa (range 88–100), nu 0.34, rho 8700).

// Through-hardened or case-hardened gear steel (E 200 GPa, ν 0.30, ρ 7850 kg/m³).
export const steel = #{ name: "steel", E: 200.0*GPa, nu: 0.30, rho: 7850.0*kg/m**3 };
// Grey cast iron EN-GJL-250 (E 110 GPa, ν 0.26, ρ 7200 kg/m³).
export const cast_iron = #{ name: "cast iron EN-GJL-250", E: 110.0*GPa, nu: 0.26, rho: 7200.0*kg/m**3 };
// Nodular (ductile) cast iron EN-GJS-600-3 (E 174 GPa, ν 0.275, ρ 7200 kg/m³).
export const nodular_iron = #{ name: "nodular iron EN-GJS-600-3", E: 174.0*GPa, nu: 0.275, rho: 7200.0*kg/m**3 };
// Aluminium alloy 7075-T6 (E 71.7 GPa, ν 0.33, ρ 2810 kg/m³).
export const aluminium = #{ name: "aluminium 7075-T6", E: 71.7*GPa, nu: 0.33, rho: 2810.0*kg/m**3 };
// Tin bronze CuSn12 for worm wheels (E 95 GPa, ν 0.34, ρ 8700 kg/m³).
export const bronze = #{ name: "bronze CuSn12", E: 95.0*GPa, nu: 0.34, rho: 8700.0*kg/m**3 };

/// Shear modulus G = E / (2(1 + ν)) of a material map (a pressure).
fn shear_modulus(material) {
    material.E / (2.0 * (1.0 + material.nu))
}
