//! The Arduino Mega 2560's pins, the one place snakec states them: which pins have
//! hardware PWM, where the analog inputs start, and how a pin is named ("A0" is
//! digital 54). The reader, the pin check and the firmware all ask here.

/// Pins with hardware PWM.
pub const PWM: &[u8] = &[2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 44, 45, 46];
/// First analog input as a digital number (A0 = 54).
pub const A0: u8 = 54;
/// Number of analog inputs, A0..A15.
pub const ANALOG_INPUTS: u8 = 16;
/// Pins 0 and 1 carry the Serial port (RX0/TX0).
pub const SERIAL: &[u8] = &[0, 1];

/// A pin as the Arduino core names it: `A3` for analog inputs, the number otherwise.
pub fn pin_name(p: u8) -> String {
    if p >= A0 {
        format!("A{}", p - A0)
    } else {
        p.to_string()
    }
}

/// "A0".."A15" as digital numbers 54..69.
pub fn analog_pin(s: &str) -> Option<u8> {
    let n: u8 = s.strip_prefix('A')?.parse().ok()?;
    (n < ANALOG_INPUTS).then_some(A0 + n)
}

pub fn is_analog(p: u8) -> bool {
    (A0..A0 + ANALOG_INPUTS).contains(&p)
}
