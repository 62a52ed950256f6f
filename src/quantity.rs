//! Quantities: an SI value with its physical dimension, the unit table, printing in a sensible
//! unit and parsing of unit expressions (`80*Nmm`, `2.5e8 N/m`) — the engine side of the
//! script layer's dimension checks (issue 15, docs/DESIGN.md §2 "Dimensions").
//!
//! # The rule for angles, rotation speeds and frequencies
//!
//! An angle is a dimension of its own (`rad`, `deg`, `rev` = 2π rad), a rotation speed is an
//! angle per time (`rpm` = rev/min) and a frequency is cycles per time (`Hz` = 1/s, the cycle is
//! a count). So `1500*rpm == 25*Hz` is an error, not `false` or a silent factor 2π: the two
//! meet through the revolution, `speed / rev` is a frequency (25 Hz) and `f * rev` a speed
//! (1500 rpm). The angle survives only in quantities built from angle and time alone (angles,
//! rotation speeds, angular accelerations): as soon as a product or quotient carries a length or
//! a mass, the angle exponent is dropped, as SI does when it counts the radian as 1. Torque ×
//! speed is a power in W, torque / angle a torsional stiffness in N·m, speed × radius a
//! velocity in m/s, inertia × angular acceleration a torque.

use std::fmt;

/// Number of base dimensions: length, mass, time, angle, temperature.
const BASES: usize = 5;
/// Symbols of the base dimensions in SI units, in [`Dim`]'s order.
const BASE_UNITS: [&str; BASES] = ["m", "kg", "s", "rad", "K"];

/// A physical dimension: integer exponents of length (m), mass (kg), time (s), angle (rad) and
/// temperature (K).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim(pub [i8; BASES]);

impl Dim {
    /// A plain number (no unit).
    pub const NONE: Dim = Dim([0, 0, 0, 0, 0]);
    /// Length (m).
    pub const LENGTH: Dim = Dim([1, 0, 0, 0, 0]);
    /// Mass (kg).
    pub const MASS: Dim = Dim([0, 1, 0, 0, 0]);
    /// Time (s).
    pub const TIME: Dim = Dim([0, 0, 1, 0, 0]);
    /// Angle (rad).
    pub const ANGLE: Dim = Dim([0, 0, 0, 1, 0]);
    /// Temperature (K).
    pub const TEMPERATURE: Dim = Dim([0, 0, 0, 0, 1]);
    /// Rotation speed (rad/s).
    pub const SPEED: Dim = Dim([0, 0, -1, 1, 0]);
    /// Angular acceleration (rad/s²).
    pub const ANGULAR_ACCELERATION: Dim = Dim([0, 0, -2, 1, 0]);
    /// Frequency (Hz = 1/s).
    pub const FREQUENCY: Dim = Dim([0, 0, -1, 0, 0]);
    /// Force (N).
    pub const FORCE: Dim = Dim([1, 1, -2, 0, 0]);
    /// Torque, energy and torsional stiffness (N·m; the radian counts as 1).
    pub const TORQUE: Dim = Dim([2, 1, -2, 0, 0]);
    /// Power (W).
    pub const POWER: Dim = Dim([2, 1, -3, 0, 0]);
    /// Translational stiffness (N/m).
    pub const STIFFNESS: Dim = Dim([0, 1, -2, 0, 0]);
    /// Translational damping coefficient (N·s/m).
    pub const DAMPING: Dim = Dim([0, 1, -1, 0, 0]);
    /// Pressure, stress, elastic modulus (Pa).
    pub const PRESSURE: Dim = Dim([-1, 1, -2, 0, 0]);
    /// Mass moment of inertia (kg·m²).
    pub const INERTIA: Dim = Dim([2, 1, 0, 0, 0]);
    /// Density (kg/m³).
    pub const DENSITY: Dim = Dim([-3, 1, 0, 0, 0]);
    /// Velocity (m/s).
    pub const VELOCITY: Dim = Dim([1, 0, -1, 0, 0]);
    /// Acceleration (m/s²).
    pub const ACCELERATION: Dim = Dim([1, 0, -2, 0, 0]);

    /// True for a plain number.
    pub fn is_none(self) -> bool {
        self == Dim::NONE
    }

    /// The angle rule of the module docs: an angle exponent survives only without length or mass.
    fn settle(mut self) -> Dim {
        if self.0[0] != 0 || self.0[1] != 0 {
            self.0[3] = 0;
        }
        self
    }

    /// The dimension of an integer power (angle rule applied).
    pub fn powi(self, n: i32) -> Dim {
        Dim(std::array::from_fn(|i| (self.0[i] as i32 * n) as i8)).settle()
    }

    /// The dimension of a square root, if every exponent is even.
    pub fn sqrt(self) -> Option<Dim> {
        self.0
            .iter()
            .all(|e| e % 2 == 0)
            .then(|| Dim(std::array::from_fn(|i| self.0[i] / 2)))
    }

    /// What the dimension is called in the field, with its SI unit: "length (m)",
    /// "torque (N·m)", or the SI composition for dimensions without a name ("kg·m/s³").
    pub fn describe(self) -> String {
        match NAMED.iter().find(|(d, ..)| *d == self) {
            Some((_, name, unit)) => format!("{name} ({unit})"),
            None if self.is_none() => "a plain number".into(),
            None => self.si_symbol(),
        }
    }

    /// The SI unit a value of this dimension is stated in: the named one ("N·m", "Hz", "rad/s")
    /// or the composition of the bases; "" for a plain number.
    pub fn unit_text(self) -> String {
        match NAMED.iter().find(|(d, ..)| *d == self) {
            Some((_, _, unit)) => (*unit).to_string(),
            None if self.is_none() => String::new(),
            None => self.si_symbol(),
        }
    }

    /// The SI unit symbol of the dimension composed from the bases ("kg·m²/s²").
    pub fn si_symbol(self) -> String {
        let mut num = Vec::new();
        let mut den = Vec::new();
        // Mass first, as SI writes compositions (kg·m²/s²).
        for k in [1, 0, 2, 3, 4] {
            let e = self.0[k];
            let part = |e: i8| match e {
                1 => BASE_UNITS[k].to_string(),
                2 => format!("{}²", BASE_UNITS[k]),
                3 => format!("{}³", BASE_UNITS[k]),
                e => format!("{}^{e}", BASE_UNITS[k]),
            };
            match e.cmp(&0) {
                std::cmp::Ordering::Greater => num.push(part(e)),
                std::cmp::Ordering::Less => den.push(part(-e)),
                std::cmp::Ordering::Equal => {}
            }
        }
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("·")
        };
        match den.len() {
            0 => num,
            1 => format!("{num}/{}", den[0]),
            _ => format!("{num}/({})", den.join("·")),
        }
    }
}

impl std::ops::Mul for Dim {
    type Output = Dim;
    /// The dimension of a product (angle rule of the module docs).
    fn mul(self, o: Dim) -> Dim {
        Dim(std::array::from_fn(|i| self.0[i] + o.0[i])).settle()
    }
}

impl std::ops::Div for Dim {
    type Output = Dim;
    /// The dimension of a quotient (angle rule of the module docs).
    fn div(self, o: Dim) -> Dim {
        Dim(std::array::from_fn(|i| self.0[i] - o.0[i])).settle()
    }
}

/// Dimensions with a name in the field: (dimension, name, SI unit as printed).
const NAMED: &[(Dim, &str, &str)] = &[
    (Dim::LENGTH, "length", "m"),
    (Dim::MASS, "mass", "kg"),
    (Dim::TIME, "time", "s"),
    (Dim::ANGLE, "angle", "rad"),
    (Dim::TEMPERATURE, "temperature", "K"),
    (Dim::SPEED, "rotation speed", "rad/s"),
    (Dim::ANGULAR_ACCELERATION, "angular acceleration", "rad/s²"),
    (Dim::FREQUENCY, "frequency", "Hz"),
    (Dim::FORCE, "force", "N"),
    (Dim::TORQUE, "torque", "N·m"),
    (Dim::POWER, "power", "W"),
    (Dim::STIFFNESS, "stiffness", "N/m"),
    (Dim::DAMPING, "damping coefficient", "N·s/m"),
    (Dim::PRESSURE, "pressure", "Pa"),
    (Dim::INERTIA, "moment of inertia", "kg·m²"),
    (Dim::DENSITY, "density", "kg/m³"),
    (Dim::VELOCITY, "velocity", "m/s"),
    (Dim::ACCELERATION, "acceleration", "m/s²"),
];

/// One unit of the table: the name a script writes, its value in SI, its dimension and what it
/// is.
#[derive(Clone, Copy, Debug)]
pub struct Unit {
    /// The name in scripts and `--set` values (`mm`, `Nm`, `N_per_mm`).
    pub name: &'static str,
    /// The unit's value in SI units of its dimension (mm: 1e-3).
    pub si: f64,
    /// Its dimension.
    pub dim: Dim,
    /// What it is, for `geardyn doc` ("millimetre = 1e-3 m").
    pub what: &'static str,
}

const TAU: f64 = std::f64::consts::TAU;

macro_rules! unit {
    ($name:expr, $si:expr, $dim:expr, $what:expr) => {
        Unit {
            name: $name,
            si: $si,
            dim: $dim,
            what: $what,
        }
    };
}

/// The unit table: every unit a script or a `--set` value may name (docs/DESIGN.md §2).
#[rustfmt::skip]
pub const UNITS: &[Unit] = &[
    unit!("m", 1.0, Dim::LENGTH, "metre"),
    unit!("cm", 1e-2, Dim::LENGTH, "centimetre = 1e-2 m"),
    unit!("mm", 1e-3, Dim::LENGTH, "millimetre = 1e-3 m"),
    unit!("um", 1e-6, Dim::LENGTH, "micrometre = 1e-6 m (also µm)"),
    unit!("µm", 1e-6, Dim::LENGTH, "micrometre = 1e-6 m"),
    unit!("kg", 1.0, Dim::MASS, "kilogram"),
    unit!("g", 1e-3, Dim::MASS, "gram = 1e-3 kg"),
    unit!("s", 1.0, Dim::TIME, "second"),
    unit!("ms", 1e-3, Dim::TIME, "millisecond = 1e-3 s"),
    unit!("us", 1e-6, Dim::TIME, "microsecond = 1e-6 s (also µs)"),
    unit!("µs", 1e-6, Dim::TIME, "microsecond = 1e-6 s"),
    unit!("min", 60.0, Dim::TIME, "minute = 60 s"),
    unit!("h", 3600.0, Dim::TIME, "hour = 3600 s"),
    unit!("rad", 1.0, Dim::ANGLE, "radian"),
    unit!("deg", TAU / 360.0, Dim::ANGLE, "degree = pi/180 rad"),
    unit!("rev", TAU, Dim::ANGLE, "revolution = 2*pi rad"),
    unit!("rpm", TAU / 60.0, Dim::SPEED, "revolution per minute = 2*pi/60 rad/s"),
    unit!("Hz", 1.0, Dim::FREQUENCY, "hertz = one cycle per second"),
    unit!("kHz", 1e3, Dim::FREQUENCY, "kilohertz = 1e3 Hz"),
    unit!("N", 1.0, Dim::FORCE, "newton"),
    unit!("kN", 1e3, Dim::FORCE, "kilonewton = 1e3 N"),
    unit!("Nm", 1.0, Dim::TORQUE, "newton-metre (torque, energy)"),
    unit!("Nmm", 1e-3, Dim::TORQUE, "newton-millimetre = 1e-3 N·m"),
    unit!("kNm", 1e3, Dim::TORQUE, "kilonewton-metre = 1e3 N·m"),
    unit!("J", 1.0, Dim::TORQUE, "joule = 1 N·m"),
    unit!("W", 1.0, Dim::POWER, "watt"),
    unit!("kW", 1e3, Dim::POWER, "kilowatt = 1e3 W"),
    unit!("N_per_m", 1.0, Dim::STIFFNESS, "newton per metre (stiffness)"),
    unit!("N_per_mm", 1e3, Dim::STIFFNESS, "newton per millimetre = 1e3 N/m"),
    unit!("N_per_um", 1e6, Dim::STIFFNESS, "newton per micrometre = 1e6 N/m"),
    unit!("Nm_per_rad", 1.0, Dim::TORQUE, "newton-metre per radian (torsional stiffness)"),
    unit!("Ns_per_m", 1.0, Dim::DAMPING, "newton-second per metre (damping)"),
    unit!("Nms_per_rad", 1.0, Dim([2, 1, -1, 0, 0]), "newton-metre-second per radian (torsional damping)"),
    unit!("N_per_mm_um", 1e9, Dim::PRESSURE, "newton per millimetre face width and micrometre = 1e9 N/m² (ISO 6336's c′, c_γ)"),
    unit!("mm_um_per_N", 1e-9, Dim([1, -1, 2, 0, 0]), "millimetre face width × micrometre per newton = 1e-9 m²/N (ISO 6336's q′)"),
    unit!("Pa", 1.0, Dim::PRESSURE, "pascal"),
    unit!("kPa", 1e3, Dim::PRESSURE, "kilopascal = 1e3 Pa"),
    unit!("MPa", 1e6, Dim::PRESSURE, "megapascal = 1e6 Pa"),
    unit!("GPa", 1e9, Dim::PRESSURE, "gigapascal = 1e9 Pa"),
    unit!("bar", 1e5, Dim::PRESSURE, "bar = 1e5 Pa"),
    unit!("K", 1.0, Dim::TEMPERATURE, "kelvin (a temperature difference)"),
];

/// The unit named `name`, if the table has it.
pub fn unit(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}

/// A value in SI units with its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// The value in SI units of `dim` (m, kg, s, rad, K and their products).
    pub value: f64,
    /// Its dimension.
    pub dim: Dim,
    /// A per-time quantity counted in cycles (given in `Hz`, or an engine frequency), printed
    /// in Hz; other per-time quantities (√(k/m) is an angular frequency) print in 1/s.
    pub cyclic: bool,
}

/// A dimension mismatch: what was being done, the two dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// The operation ("add", "compare", …).
    pub op: &'static str,
    /// The left operand's dimension.
    pub left: Dim,
    /// The right operand's dimension.
    pub right: Dim,
}

impl Mismatch {
    /// The likely fix for a pair of dimensions that are often confused (": … `speed / rev` …"),
    /// or "".
    pub fn hint(&self) -> String {
        let pair = |a: Dim, b: Dim| {
            (self.left == a && self.right == b) || (self.left == b && self.right == a)
        };
        if pair(Dim::SPEED, Dim::FREQUENCY) {
            ": a rotation speed meets a frequency through the revolution, `speed / rev` is in Hz and `f * rev` in rpm".into()
        } else if pair(Dim::ANGLE, Dim::NONE) {
            ": give the angle a unit, e.g. `20*deg`".into()
        } else if pair(Dim::TORQUE, Dim::FORCE) {
            ": a torque is a force times a lever arm (`F * r_b`)".into()
        } else {
            String::new()
        }
    }
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot {} {} and {}{}",
            self.op,
            self.left.describe(),
            self.right.describe(),
            self.hint()
        )
    }
}

impl Quantity {
    /// A quantity of `value` SI units of `dim`.
    pub fn new(value: f64, dim: Dim) -> Self {
        Quantity {
            value,
            dim,
            cyclic: false,
        }
    }

    /// A frequency of `value` Hz (cycles per second).
    pub fn hz(value: f64) -> Self {
        Quantity {
            value,
            dim: Dim::FREQUENCY,
            cyclic: true,
        }
    }

    /// `value` in the unit `u` (`Quantity::of(3.0, mm)` is 0.003 m).
    pub fn of(value: f64, u: &Unit) -> Self {
        Quantity {
            value: value * u.si,
            dim: u.dim,
            cyclic: u.dim == Dim::FREQUENCY,
        }
    }

    /// Whether a product or quotient stays counted in cycles: only a cyclic frequency scaled by
    /// a plain number does.
    fn cyclic_with(self, o: Quantity, dim: Dim) -> bool {
        dim == Dim::FREQUENCY
            && ((self.cyclic && o.dim.is_none()) || (o.cyclic && self.dim.is_none()))
    }

    /// The sum; the dimensions must agree.
    pub fn try_add(self, o: Quantity) -> Result<Quantity, Mismatch> {
        self.same(o, "add")?;
        Ok(Quantity {
            value: self.value + o.value,
            cyclic: self.cyclic && o.cyclic,
            ..self
        })
    }

    /// The difference; the dimensions must agree.
    pub fn try_sub(self, o: Quantity) -> Result<Quantity, Mismatch> {
        self.same(o, "subtract")?;
        Ok(Quantity {
            value: self.value - o.value,
            cyclic: self.cyclic && o.cyclic,
            ..self
        })
    }

    /// The ordering of two values of one dimension; a plain zero compares with anything
    /// (`force > 0`).
    pub fn compare(self, o: Quantity) -> Result<Option<std::cmp::Ordering>, Mismatch> {
        let zero = |q: Quantity| q.dim.is_none() && q.value == 0.0;
        if !(zero(self) || zero(o)) {
            self.same(o, "compare")?;
        }
        Ok(self.value.partial_cmp(&o.value))
    }

    /// An integer power.
    pub fn powi(self, n: i32) -> Quantity {
        Quantity {
            value: self.value.powi(n),
            dim: self.dim.powi(n),
            cyclic: self.cyclic && n == 1,
        }
    }

    /// The square root; every exponent of the dimension must be even.
    pub fn sqrt(self) -> Result<Quantity, Mismatch> {
        let dim = self.dim.sqrt().ok_or(Mismatch {
            op: "take the square root of",
            left: self.dim,
            right: self.dim,
        })?;
        Ok(Quantity::new(self.value.sqrt(), dim))
    }

    /// The value in the unit `u`, when the dimensions agree (`x.in_unit(mm)` of 3 mm is 3).
    pub fn in_unit(self, u: &Unit) -> Result<f64, Mismatch> {
        self.same(Quantity::of(1.0, u), "convert")?;
        Ok(self.value / u.si)
    }

    fn same(self, o: Quantity, op: &'static str) -> Result<(), Mismatch> {
        if self.dim == o.dim {
            Ok(())
        } else {
            Err(Mismatch {
                op,
                left: self.dim,
                right: o.dim,
            })
        }
    }
}

impl std::ops::Mul for Quantity {
    type Output = Quantity;
    /// The product (angle rule of the module docs).
    fn mul(self, o: Quantity) -> Quantity {
        let dim = self.dim * o.dim;
        let cyclic = self.cyclic_with(o, dim);
        Quantity {
            value: self.value * o.value,
            dim,
            cyclic,
        }
    }
}

impl std::ops::Div for Quantity {
    type Output = Quantity;
    /// The quotient (angle rule of the module docs); a rotation speed per angle is cyclic.
    fn div(self, o: Quantity) -> Quantity {
        let dim = self.dim / o.dim;
        let cyclic = dim == Dim::FREQUENCY
            && ((self.cyclic && o.dim.is_none())
                || (self.dim == Dim::SPEED && o.dim == Dim::ANGLE));
        Quantity {
            value: self.value / o.value,
            dim,
            cyclic,
        }
    }
}

/// Units a dimension prints in, largest first; the first whose value is ≥ 1 in magnitude is
/// taken (the last one below that). Dimensions not listed print in SI with an exponent.
const DISPLAY: &[(Dim, &[(&str, f64)])] = &[
    (
        Dim::LENGTH,
        &[("m", 1.0), ("mm", 1e-3), ("µm", 1e-6), ("nm", 1e-9)],
    ),
    (Dim::MASS, &[("kg", 1.0), ("g", 1e-3)]),
    (Dim::TIME, &[("s", 1.0), ("ms", 1e-3), ("µs", 1e-6)]),
    (Dim::ANGLE, &[("deg", TAU / 360.0)]),
    (Dim::SPEED, &[("rpm", TAU / 60.0)]),
    (Dim::FREQUENCY, &[("Hz", 1.0)]),
    (Dim::FORCE, &[("kN", 1e3), ("N", 1.0)]),
    (Dim::TORQUE, &[("N·m", 1.0)]),
    (Dim::POWER, &[("kW", 1e3), ("W", 1.0)]),
    (Dim::STIFFNESS, &[("N/m", 1.0)]),
    (Dim::DAMPING, &[("N·s/m", 1.0)]),
    (
        Dim::PRESSURE,
        &[("GPa", 1e9), ("MPa", 1e6), ("kPa", 1e3), ("Pa", 1.0)],
    ),
    (Dim::INERTIA, &[("kg·m²", 1.0)]),
    (Dim::DENSITY, &[("kg/m³", 1.0)]),
    (Dim::VELOCITY, &[("m/s", 1.0)]),
    (Dim::ACCELERATION, &[("m/s²", 1.0)]),
    (Dim::ANGULAR_ACCELERATION, &[("rad/s²", 1.0)]),
];

/// A number with 6 significant digits, trailing zeros trimmed; an exponent outside
/// 1e-3 ≤ |v| < 1e6 ("136.84", "3.0147e8", "7000").
pub fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{v:.5e}");
        let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{exp}", trim(mant));
    }
    let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
    trim(&format!("{v:.decimals$}")).to_string()
}

fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

impl fmt::Display for Quantity {
    /// The value in the display unit of its dimension (`136.84 mm`, `3.0147e8 N/m`, `1500 rpm`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.dim.is_none() {
            return write!(f, "{}", fmt_sig(self.value));
        }
        if self.dim == Dim::FREQUENCY && !self.cyclic {
            return write!(f, "{} 1/s", fmt_sig(self.value));
        }
        match DISPLAY.iter().find(|(d, _)| *d == self.dim) {
            Some((_, units)) => {
                let a = self.value.abs();
                let (name, si) = units
                    .iter()
                    .find(|(_, si)| a >= *si)
                    .or(units.last())
                    .copied()
                    .unwrap_or(("", 1.0));
                write!(f, "{} {name}", fmt_sig(self.value / si))
            }
            None => write!(f, "{} {}", fmt_sig(self.value), self.dim.si_symbol()),
        }
    }
}

/// Why a unit expression could not be read.
#[derive(Clone, Debug, PartialEq)]
pub enum ParseError {
    /// The number in front is not a number.
    Number(String),
    /// A unit name the table does not have.
    UnknownUnit(String),
    /// An operator or power that is not `*`, `/`, `**n` or `^n`.
    Syntax(String),
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseError::Number(s) => write!(f, "`{s}` is not a number"),
            ParseError::UnknownUnit(u) => write!(f, "unknown unit `{u}`"),
            ParseError::Syntax(s) => write!(f, "cannot read `{s}` as number × units"),
        }
    }
}

/// Read "number [*] unit [(*|/) unit]…" with optional integer powers (`**2`, `^2`): "80*Nmm",
/// "3 mm", "1500rpm", "2.5e8*N/m", "0.0115*kg*m**2", "100" (a plain number).
pub fn parse(text: &str) -> Result<Quantity, ParseError> {
    let s = text.trim();
    let split = number_end(s);
    let (num, rest) = s.split_at(split);
    let value: f64 = num.parse().map_err(|_| ParseError::Number(s.to_string()))?;
    let mut q = Quantity::new(value, Dim::NONE);
    let mut rest = rest.trim_start();
    if let Some(r) = rest.strip_prefix('*') {
        rest = r.trim_start();
    } else if rest.starts_with('/') {
        // "1/s"-style is not a number followed by units; read as written below.
    }
    let mut divide = false;
    let mut first = true;
    while !rest.is_empty() {
        if !first {
            if let Some(r) = rest.strip_prefix('*').or_else(|| rest.strip_prefix('·')) {
                divide = false;
                rest = r.trim_start();
            } else if let Some(r) = rest.strip_prefix('/') {
                divide = true;
                rest = r.trim_start();
            } else {
                return Err(ParseError::Syntax(s.to_string()));
            }
        } else if let Some(r) = rest.strip_prefix('/') {
            divide = true;
            rest = r.trim_start();
        }
        first = false;
        let end = rest
            .find(|c: char| {
                !((c.is_alphanumeric() && c != '²' && c != '³') || c == '_' || c == 'µ')
            })
            .unwrap_or(rest.len());
        let (name, after) = rest.split_at(end);
        if name.is_empty() {
            return Err(ParseError::Syntax(s.to_string()));
        }
        let u = unit(name).ok_or_else(|| ParseError::UnknownUnit(name.to_string()))?;
        let mut rest2 = after.trim_start();
        let mut power = 1;
        if let Some(r) = rest2.strip_prefix('²') {
            power = 2;
            rest2 = r.trim_start();
        } else if let Some(r) = rest2.strip_prefix('³') {
            power = 3;
            rest2 = r.trim_start();
        } else if let Some(r) = rest2.strip_prefix("**").or_else(|| rest2.strip_prefix('^')) {
            let r = r.trim_start();
            let pend = r
                .char_indices()
                .find(|&(i, c)| !(c.is_ascii_digit() || (i == 0 && c == '-')))
                .map(|(i, _)| i)
                .unwrap_or(r.len());
            power = r[..pend]
                .parse()
                .map_err(|_| ParseError::Syntax(s.to_string()))?;
            rest2 = r[pend..].trim_start();
        }
        let term = Quantity::of(1.0, u).powi(power);
        q = if divide { q / term } else { q * term };
        rest = rest2;
    }
    Ok(q)
}

/// Read a unit expression without a number ("mm", "N/m", "kg·m²", and the SI texts of
/// reciprocal dimensions such as "1/s") as a quantity of one such unit.
pub fn parse_unit(text: &str) -> Result<Quantity, ParseError> {
    let t = text.trim();
    let t = t
        .strip_prefix('1')
        .filter(|r| r.trim_start().starts_with('/'))
        .unwrap_or(t);
    parse(&format!("1 {t}"))
}

/// The length of the leading floating-point number of `s` (digits, sign, point, exponent).
fn number_end(s: &str) -> usize {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
        i += 1;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            i = j;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ops::{Div, Mul};

    fn q(s: &str) -> Quantity {
        parse(s).unwrap()
    }

    fn u(name: &str) -> Quantity {
        Quantity::of(1.0, unit(name).unwrap())
    }

    #[test]
    fn identities_of_the_unit_table_hold_to_roundoff() {
        // Exact decimal relations of the table; 1e-15 relative is the roundoff of one product.
        let close = |a: Quantity, b: Quantity| {
            assert_eq!(a.dim, b.dim, "{a} vs {b}");
            assert!(
                (a.value - b.value).abs() <= 1e-15 * b.value.abs(),
                "{a} vs {b}"
            );
        };
        close(u("m"), u("mm").mul(Quantity::new(1000.0, Dim::NONE)));
        close(u("Nm").div(u("m")), u("N"));
        close(u("kN").mul(u("mm")), u("Nm"));
        close(u("N").div(u("mm")), u("N_per_mm"));
        close(
            u("kW"),
            u("Nm")
                .mul(u("rpm"))
                .mul(Quantity::new(1e3 * 60.0 / TAU, Dim::NONE)),
        );
        close(u("bar"), Quantity::new(0.1, Dim::NONE).mul(u("MPa")));
        // rpm ↔ rad/s ↔ Hz through the revolution: 60 rpm is 2π rad/s and one cycle per second.
        close(
            Quantity::new(60.0, Dim::NONE).mul(u("rpm")),
            Quantity::new(TAU, Dim::SPEED),
        );
        close(
            Quantity::new(60.0, Dim::NONE).mul(u("rpm")).div(u("rev")),
            u("Hz"),
        );
        close(
            u("Hz").mul(u("rev")),
            Quantity::new(60.0, Dim::NONE).mul(u("rpm")),
        );
    }

    #[test]
    fn a_rotation_speed_is_not_a_frequency_until_it_meets_the_revolution() {
        let speed = q("1500 rpm");
        let f = q("25 Hz");
        let err = speed.compare(f).unwrap_err();
        assert!(
            err.to_string()
                .contains("rotation speed (rad/s) and frequency (Hz)"),
            "{err}"
        );
        assert!(err.to_string().contains("`speed / rev`"), "{err}");
        assert!(speed.try_add(f).is_err());
        // 1500 rpm / rev = 25 Hz (exact within one rounding of 2π).
        let hz = speed.div(u("rev"));
        assert!(hz.cyclic && hz.dim == Dim::FREQUENCY);
        assert!((hz.value - 25.0).abs() < 1e-12);
    }

    #[test]
    fn the_angle_drops_where_a_length_or_mass_enters() {
        // Torque × speed is a power; torque / angle a torque-dimensioned torsional stiffness;
        // speed × radius a velocity; inertia × angular acceleration a torque (SI's radian = 1).
        assert_eq!(u("Nm").mul(u("rpm")).dim, Dim::POWER);
        assert_eq!(u("Nm").div(u("rad")).dim, Dim::TORQUE);
        assert_eq!(u("rpm").mul(u("mm")).dim, Dim::VELOCITY);
        let alpha = u("rad").div(u("s").powi(2));
        assert_eq!(alpha.dim, Dim::ANGULAR_ACCELERATION);
        assert_eq!(u("kg").mul(u("m").powi(2)).mul(alpha).dim, Dim::TORQUE);
        // Angle and time alone keep the angle: rpm × s is an angle.
        assert_eq!(u("rpm").mul(u("s")).dim, Dim::ANGLE);
    }

    #[test]
    fn quantities_print_in_the_unit_of_their_size_with_six_digits() {
        // The examples (issue 15, item 3).
        assert_eq!(Quantity::new(0.13684, Dim::LENGTH).to_string(), "136.84 mm");
        assert_eq!(
            Quantity::new(3.0147e8, Dim::STIFFNESS).to_string(),
            "3.0147e8 N/m"
        );
        assert_eq!(Quantity::hz(4722.1).to_string(), "4722.1 Hz");
        assert_eq!(q("1500 rpm").to_string(), "1500 rpm");
        assert_eq!(
            Quantity::new(7000.000000000001, Dim::NONE).to_string(),
            "7000"
        );
        assert_eq!(Quantity::new(11.8e-6, Dim::LENGTH).to_string(), "11.8 µm");
        assert_eq!(Quantity::new(210e9, Dim::PRESSURE).to_string(), "210 GPa");
        assert_eq!(q("20 deg").to_string(), "20 deg");
        assert_eq!(Quantity::new(-6470.0, Dim::FORCE).to_string(), "-6.47 kN");
        assert_eq!(
            u("kg").mul(u("m")).div(u("s").powi(3)).to_string(),
            "1 kg·m/s³"
        );
    }

    #[test]
    fn unit_expressions_parse_as_written() {
        assert_eq!(q("80*Nmm"), Quantity::new(0.08, Dim::TORQUE));
        assert_eq!(q("3 mm"), Quantity::new(0.003, Dim::LENGTH));
        assert_eq!(q("1500rpm").dim, Dim::SPEED);
        assert_eq!(q("2.5e8*N/m"), Quantity::new(2.5e8, Dim::STIFFNESS));
        let j = q("0.0115*kg*m**2");
        assert_eq!(j.dim, Dim::INERTIA);
        assert!((j.value - 0.0115).abs() < 1e-18);
        assert_eq!(q("1e-3 kg*m^2").dim, Dim::INERTIA);
        assert_eq!(q("100"), Quantity::new(100.0, Dim::NONE));
        assert_eq!(q("-2.5e-3 s").value, -2.5e-3);
        assert_eq!(parse("80*Nmn"), Err(ParseError::UnknownUnit("Nmn".into())));
        assert_eq!(parse("abc"), Err(ParseError::Number("abc".into())));
        assert!(matches!(parse("3 mm + 2"), Err(ParseError::Syntax(_))));
    }

    #[test]
    fn comparisons_with_zero_need_no_unit_and_square_roots_need_even_powers() {
        assert_eq!(
            q("3 N").compare(Quantity::new(0.0, Dim::NONE)),
            Ok(Some(std::cmp::Ordering::Greater))
        );
        assert!(q("3 N").compare(Quantity::new(1.0, Dim::NONE)).is_err());
        // √(k/m) is an angular frequency: per time, not counted in cycles, so it prints in 1/s
        // (20000 1/s is 3183 Hz; printing it in Hz would be the 2π slip).
        let omega = q("4e8 N/m").div(q("1 kg")).sqrt().unwrap();
        assert_eq!(omega.dim, Dim::FREQUENCY);
        assert_eq!(omega.to_string(), "20000 1/s");
        assert_eq!(
            q("25 Hz").mul(Quantity::new(2.0, Dim::NONE)).to_string(),
            "50 Hz"
        );
        assert_eq!(q("1500 rpm").div(u("rev")).to_string(), "25 Hz");
        // √(length) has no dimension with integer exponents.
        assert!(q("4 mm").sqrt().is_err());
        for un in UNITS {
            assert!(un.si > 0.0 && un.si.is_finite(), "{}", un.name);
            // Every unit reads back from its own name.
            assert_eq!(
                parse(&format!("1 {}", un.name)).unwrap().dim,
                un.dim,
                "{}",
                un.name
            );
        }
    }
}
