//! Fixed float formatting for deterministic outputs.

/// Rounds to 9 significant digits, so that outputs do not depend on the last bits of
/// libm, and maps non-finite values to null-friendly zero.
pub fn r(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return 0.0;
    }
    format!("{x:.8e}").parse().unwrap_or(0.0)
}

/// Degrees, rounded to 1e-6.
pub fn deg(x: f64) -> f64 {
    (x.to_degrees() * 1e6).round() / 1e6
}

/// Pretty JSON with a trailing newline.
pub fn json<T: serde::Serialize>(v: &T) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_else(|_| "null".into());
    s.push('\n');
    s
}
