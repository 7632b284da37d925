//! Physical quantities written as strings ("25 psi", "0.058 1/(kPa m)") and their
//! conversion to SI.
//!
//! A dimension is a vector of exponents over length, mass, time and plane angle.
//! Angles get their own axis so that "120" can never be read as radians by accident
//! and a length can never be given where an angle is expected.

use std::fmt;

/// Exponents of (length, mass, time, angle).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dim(pub [i8; 4]);

impl Dim {
    pub const NONE: Dim = Dim([0, 0, 0, 0]);
    pub const LENGTH: Dim = Dim([1, 0, 0, 0]);
    pub const MASS: Dim = Dim([0, 1, 0, 0]);
    pub const TIME: Dim = Dim([0, 0, 1, 0]);
    pub const ANGLE: Dim = Dim([0, 0, 0, 1]);
    pub const FREQUENCY: Dim = Dim([0, 0, -1, 0]);
    pub const PRESSURE: Dim = Dim([-1, 1, -2, 0]);
    pub const DENSITY: Dim = Dim([-3, 1, 0, 0]);
    pub const LINE_DENSITY: Dim = Dim([-1, 1, 0, 0]);
    pub const ACCELERATION: Dim = Dim([1, 0, -2, 0]);
    /// Bending stiffness E·I, N·m².
    pub const FLEXURAL_RIGIDITY: Dim = Dim([3, 1, -2, 0]);
    /// Force per unit length per unit deflection (K_c of eq 6.11), N/m².
    pub const STIFFNESS_DENSITY: Dim = Dim([-1, 1, -2, 0]);
    /// Curvature per unit pressure (K_b of eq 4.6), 1/(Pa·m).
    pub const CURVATURE_PER_PRESSURE: Dim = Dim([0, -1, 2, 0]);

    fn mul(self, o: Dim) -> Dim {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0) {
            *a = a.saturating_add(b);
        }
        Dim(r)
    }

    fn pow(self, n: i8) -> Dim {
        let mut r = self.0;
        for a in r.iter_mut() {
            *a = a.saturating_mul(n);
        }
        Dim(r)
    }

    /// A plain-words name for error messages.
    pub fn describe(self) -> String {
        match NAMED.iter().find(|n| n.0 == self) {
            Some(n) => n.1.to_string(),
            None => format!("a quantity in {}", self.si_unit()),
        }
    }

    /// The SI unit, as written in the schema and in JSON outputs.
    pub fn si_unit(self) -> String {
        if let Some(n) = NAMED.iter().find(|n| n.0 == self) {
            return n.2.to_string();
        }
        let names = ["m", "kg", "s", "rad"];
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (n, &e) in names.iter().zip(self.0.iter()) {
            match e {
                0 => {}
                1 => num.push(n.to_string()),
                e if e > 1 => num.push(format!("{n}^{e}")),
                -1 => den.push(n.to_string()),
                e => den.push(format!("{n}^{}", -e)),
            }
        }
        let num = if num.is_empty() { "1".to_string() } else { num.join(" ") };
        if den.is_empty() {
            num
        } else {
            format!("{num}/({})", den.join(" "))
        }
    }

    /// The unit a person would most likely write, for hints.
    pub fn example_unit(self) -> &'static str {
        NAMED.iter().find(|n| n.0 == self).map_or("", |n| n.3)
    }
}

/// (dimension, description, SI unit, everyday unit).
const NAMED: &[(Dim, &str, &str, &str)] = &[
    (Dim::NONE, "a plain number", "1", ""),
    (Dim::LENGTH, "a length", "m", "mm"),
    (Dim::MASS, "a mass", "kg", "g"),
    (Dim::TIME, "a time", "s", "s"),
    (Dim::ANGLE, "an angle", "rad", "deg"),
    (Dim::FREQUENCY, "a frequency", "Hz", "Hz"),
    (Dim::PRESSURE, "a pressure", "Pa", "kPa"),
    (Dim::DENSITY, "a density", "kg/m^3", "g/cm^3"),
    (Dim::LINE_DENSITY, "a line density", "kg/m", "kg/m"),
    (Dim::ACCELERATION, "an acceleration", "m/s^2", "m/s^2"),
    (Dim::FLEXURAL_RIGIDITY, "a bending stiffness", "N m^2", "N m^2"),
    (Dim::STIFFNESS_DENSITY, "a stiffness per length", "N/m^2", "N/m^2"),
    (Dim::CURVATURE_PER_PRESSURE, "a curvature per pressure", "1/(Pa m)", "1/(kPa m)"),
];

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.si_unit())
    }
}

/// One unit symbol: its scale to SI and its dimension.
struct Atom {
    names: &'static [&'static str],
    scale: f64,
    dim: Dim,
}

const PSI: f64 = 6_894.757_293_168_361;
const INCH: f64 = 0.0254;

const ATOMS: &[Atom] = &[
    Atom { names: &["m"], scale: 1.0, dim: Dim::LENGTH },
    Atom { names: &["mm"], scale: 1e-3, dim: Dim::LENGTH },
    Atom { names: &["cm"], scale: 1e-2, dim: Dim::LENGTH },
    Atom { names: &["um", "µm"], scale: 1e-6, dim: Dim::LENGTH },
    Atom { names: &["in", "inch", "\""], scale: INCH, dim: Dim::LENGTH },
    Atom { names: &["ft"], scale: 0.3048, dim: Dim::LENGTH },
    Atom { names: &["kg"], scale: 1.0, dim: Dim::MASS },
    Atom { names: &["g"], scale: 1e-3, dim: Dim::MASS },
    Atom { names: &["s"], scale: 1.0, dim: Dim::TIME },
    Atom { names: &["ms"], scale: 1e-3, dim: Dim::TIME },
    Atom { names: &["min"], scale: 60.0, dim: Dim::TIME },
    Atom { names: &["Hz"], scale: 1.0, dim: Dim::FREQUENCY },
    Atom { names: &["kHz"], scale: 1e3, dim: Dim::FREQUENCY },
    Atom { names: &["N"], scale: 1.0, dim: Dim([1, 1, -2, 0]) },
    Atom { names: &["Pa"], scale: 1.0, dim: Dim::PRESSURE },
    Atom { names: &["kPa"], scale: 1e3, dim: Dim::PRESSURE },
    Atom { names: &["MPa"], scale: 1e6, dim: Dim::PRESSURE },
    Atom { names: &["GPa"], scale: 1e9, dim: Dim::PRESSURE },
    Atom { names: &["bar"], scale: 1e5, dim: Dim::PRESSURE },
    Atom { names: &["psi"], scale: PSI, dim: Dim::PRESSURE },
    Atom { names: &["rad"], scale: 1.0, dim: Dim::ANGLE },
    Atom { names: &["deg", "°"], scale: std::f64::consts::PI / 180.0, dim: Dim::ANGLE },
    Atom { names: &["rev", "turn"], scale: std::f64::consts::TAU, dim: Dim::ANGLE },
];

/// All unit symbols, for "did you mean" hints.
pub fn unit_names() -> impl Iterator<Item = &'static str> {
    ATOMS.iter().flat_map(|a| a.names.iter().copied())
}

/// A parsed quantity in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    pub si: f64,
    pub dim: Dim,
}

/// Why a quantity string could not be read. `offset` is a byte offset into the string.
#[derive(Clone, Debug, PartialEq)]
pub enum QtyError {
    NoNumber,
    NoUnit,
    UnknownUnit { unit: String, offset: usize },
    Malformed { offset: usize, what: String },
}

/// Parses "<number> <unit expression>".
pub fn parse_quantity(text: &str) -> Result<Quantity, QtyError> {
    let t = text.trim_start();
    let lead = text.len() - t.len();
    let num_len = number_prefix_len(t);
    if num_len == 0 {
        return Err(QtyError::NoNumber);
    }
    let number: f64 = t[..num_len].replace('_', "").parse().map_err(|_| QtyError::NoNumber)?;
    let rest = &t[num_len..];
    if rest.trim().is_empty() {
        return Err(QtyError::NoUnit);
    }
    let mut p = UnitParser { s: rest, pos: 0, base: lead + num_len };
    let (scale, dim) = p.expr()?;
    p.skip_ws();
    if p.pos < p.s.len() {
        return Err(QtyError::Malformed { offset: p.base + p.pos, what: format!("unexpected `{}`", &p.s[p.pos..]) });
    }
    Ok(Quantity { si: number * scale, dim })
}

fn number_prefix_len(t: &str) -> usize {
    let b = t.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits_start = i;
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'_' || b[i] == b'.') {
        i += 1;
    }
    if i == digits_start {
        return 0;
    }
    // Exponent, only when followed by digits, so that "5 e" stays an error about the unit.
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

struct UnitParser<'a> {
    s: &'a str,
    pos: usize,
    base: usize,
}

impl UnitParser<'_> {
    fn skip_ws(&mut self) {
        while let Some(c) = self.s[self.pos..].chars().next() {
            if c == ' ' || c == '\t' {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    fn peek(&self) -> Option<char> {
        self.s[self.pos..].chars().next()
    }

    /// expr := term (('*' | '·' | ' ' | '/') term)*
    fn expr(&mut self) -> Result<(f64, Dim), QtyError> {
        self.skip_ws();
        // "/kPa/m" reads as "1/kPa/m".
        let (mut scale, mut dim) = if self.peek() == Some('/') { (1.0, Dim::NONE) } else { self.term()? };
        loop {
            let before = self.pos;
            self.skip_ws();
            match self.peek() {
                Some('*') | Some('·') => {
                    self.pos += self.peek().map_or(1, char::len_utf8);
                    self.skip_ws();
                    let (s, d) = self.term()?;
                    scale *= s;
                    dim = dim.mul(d);
                }
                Some('/') => {
                    self.pos += 1;
                    self.skip_ws();
                    let (s, d) = self.term()?;
                    scale /= s;
                    dim = dim.mul(d.pow(-1));
                }
                Some(c) if self.pos > before && (c.is_alphabetic() || c == '(' || c == '°') => {
                    let (s, d) = self.term()?;
                    scale *= s;
                    dim = dim.mul(d);
                }
                _ => {
                    self.pos = before;
                    return Ok((scale, dim));
                }
            }
        }
    }

    /// term := (atom | '1' | '(' expr ')') ('^' int)?
    fn term(&mut self) -> Result<(f64, Dim), QtyError> {
        let start = self.pos;
        let (scale, dim) = match self.peek() {
            Some('(') => {
                self.pos += 1;
                let r = self.expr()?;
                self.skip_ws();
                if self.peek() != Some(')') {
                    return Err(QtyError::Malformed { offset: self.base + self.pos, what: "missing `)`".into() });
                }
                self.pos += 1;
                r
            }
            Some('1') => {
                self.pos += 1;
                (1.0, Dim::NONE)
            }
            Some(c) if c.is_alphabetic() || c == '°' || c == 'µ' || c == '"' => {
                let rest = &self.s[self.pos..];
                let len = rest
                    .char_indices()
                    .find(|&(_, c)| !(c.is_alphabetic() || c == '°' || c == 'µ' || c == '"'))
                    .map_or(rest.len(), |(i, _)| i);
                let name = &rest[..len];
                self.pos += len;
                let atom = ATOMS
                    .iter()
                    .find(|a| a.names.contains(&name))
                    .ok_or_else(|| QtyError::UnknownUnit { unit: name.to_string(), offset: self.base + start })?;
                (atom.scale, atom.dim)
            }
            _ => return Err(QtyError::Malformed { offset: self.base + self.pos, what: "expected a unit".into() }),
        };
        if self.peek() == Some('^') {
            self.pos += 1;
            let rest = &self.s[self.pos..];
            let len = rest
                .char_indices()
                .find(|&(i, c)| !(c.is_ascii_digit() || (i == 0 && c == '-')))
                .map_or(rest.len(), |(i, _)| i);
            let e: i8 = rest[..len].parse().map_err(|_| QtyError::Malformed {
                offset: self.base + self.pos,
                what: "expected a whole-number exponent after `^`".into(),
            })?;
            self.pos += len;
            return Ok((scale.powi(e as i32), dim.pow(e)));
        }
        Ok((scale, dim))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(s: &str) -> Quantity {
        parse_quantity(s).unwrap()
    }

    #[test]
    fn converts_to_si() {
        assert!((q("25 psi").si - 172_368.93).abs() < 0.01);
        assert_eq!(q("172 kPa").si, 172_000.0);
        assert!((q("83 mm").si - 0.083).abs() < 1e-15);
        assert!((q("120 deg").si - 2.0 * std::f64::consts::PI / 3.0).abs() < 1e-15);
        assert_eq!(q("1 s").dim, Dim::TIME);
        assert!((q("2 in").si - 0.0508).abs() < 1e-15);
        assert!((q("1.12 g/cm^3").si - 1120.0).abs() < 1e-9);
    }

    #[test]
    fn compound_units() {
        let k = q("0.058 1/(kPa m)");
        assert_eq!(k.dim, Dim::CURVATURE_PER_PRESSURE);
        assert!((k.si - 0.058e-3).abs() < 1e-18);
        assert_eq!(q("0.058 /kPa/m").dim, Dim::CURVATURE_PER_PRESSURE);
        assert_eq!(q("3 N m^2").dim, Dim::FLEXURAL_RIGIDITY);
        assert_eq!(q("3 N*m^2").dim, Dim::FLEXURAL_RIGIDITY);
        assert_eq!(q("900 N/m^2").dim, Dim::STIFFNESS_DENSITY);
        assert_eq!(q("9.81 m/s^2").dim, Dim::ACCELERATION);
    }

    #[test]
    fn errors_are_specific() {
        assert_eq!(parse_quantity("25"), Err(QtyError::NoUnit));
        assert_eq!(parse_quantity("psi"), Err(QtyError::NoNumber));
        assert!(matches!(parse_quantity("25 pzi"), Err(QtyError::UnknownUnit { offset: 3, .. })));
        assert!(matches!(parse_quantity("25 (kPa"), Err(QtyError::Malformed { .. })));
        assert!(matches!(parse_quantity("25 kPa^x"), Err(QtyError::Malformed { .. })));
    }

    #[test]
    fn si_unit_names() {
        assert_eq!(Dim::PRESSURE.si_unit(), "Pa");
        assert_eq!(Dim::ANGLE.si_unit(), "rad");
        assert_eq!(Dim([2, 0, -1, 0]).si_unit(), "m^2/(s)");
    }
}
