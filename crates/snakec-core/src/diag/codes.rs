//! The catalogue of diagnostic codes, each with a short name and a long explanation.
//!
//! Codes are stable: tests, editors and users refer to them. Add new ones at the end.

use serde::Serialize;

macro_rules! codes {
    ($($variant:ident = $code:literal, $name:literal, $explain:literal;)*) => {
        /// A stable diagnostic code.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
        pub enum Code { $($variant,)* }

        impl Code {
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];

            /// The code as printed, e.g. `E0004`.
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$variant => $code,)* }
            }

            /// A kebab-case name, e.g. `missing-unit`.
            pub fn name(self) -> &'static str {
                match self { $(Code::$variant => $name,)* }
            }

            /// The long explanation shown by `snakec explain`.
            pub fn explanation(self) -> &'static str {
                match self { $(Code::$variant => $explain,)* }
            }
        }
    };
}

codes! {
    Syntax = "E0001", "syntax",
"The design file is not valid TOML.\n\nThe caret points where the TOML parser gave up. Common causes are a missing\nquote around a quantity (write `amplitude = \"25 psi\"`, not `amplitude = 25 psi`),\na missing `=`, or a table header written twice.";
    UnknownField = "E0002", "unknown-field",
"The design has a field or table that the design language does not define.\n\nsnakec rejects unknown fields instead of ignoring them, because a misspelt field\nwould otherwise silently fall back to its default. The hint names the closest known\nfield. `snakec schema` prints every field; docs/design-language.md documents them.";
    WrongType = "E0003", "wrong-type",
"A field has the wrong kind of value: for example a string where a whole number is\nexpected, or a table where a list is expected.";
    MissingUnit = "E0004", "missing-unit",
"A dimensioned field was given a bare number.\n\nNumbers in designs carry units, so that \"25\" can never be read as 25 Pa when 25 psi\nwas meant. Write the value as a string with its unit, for example\n`amplitude = \"25 psi\"`, `module_length = \"83 mm\"`, `twist = \"120 deg\"`.";
    WrongDimension = "E0005", "wrong-dimension",
"A quantity has a unit of the wrong kind, for example a pressure given in mm.\n\nThe message says what kind of quantity the field takes and what was found.";
    BadQuantity = "E0006", "bad-quantity",
"A quantity string could not be read: the unit is unknown or the expression is\nmalformed.\n\nKnown units: m mm cm um in ft, kg g, s ms min, Hz kHz, N, Pa kPa MPa GPa bar psi,\nrad deg rev. Combine them with spaces, `*`, `/`, `^` and parentheses, for example\n`\"0.058 1/(kPa m)\"` or `\"1.12 g/cm^3\"`.";
    MissingField = "E0007", "missing-field",
"A required field is missing. The hint shows a line to add.";
    OutOfRange = "E0008", "out-of-range",
"A value is outside the range the field allows: a zero or negative count or length,\na twist outside (0 deg, 180 deg], a pressure no soft actuator survives, and so on.\nThe message gives the allowed range.";
    RoutingNotPermutation = "E0009", "routing-not-permutation",
"A routing table row does not assign the air paths to the chambers one-to-one.\n\nIn every module each air path feeds exactly one chamber and every chamber is fed by\nexactly one path (DESIGN §1, Table 2.1). A row in which one path appears twice feeds\ntwo chambers of one module from the same path and leaves another chamber without a\npath. Each row must be a permutation of 1..paths, with one entry per chamber.";
    TooManyPaths = "E0010", "too-many-paths",
"The robot has more air paths than the firmware has valve channels.\n\nEach air path needs its own valve and pressure sensor. Add valve and sensor pins in\n[firmware], or reduce the number of paths.";
    PinConflict = "E0011", "pin-conflict",
"Two functions of the firmware use the same Arduino pin, or a pin is reserved.\n\nPins 0 and 1 carry the Serial port that the telemetry uses. Every valve, sensor,\nstep and direction pin must be distinct.";
    AboveSensorRange = "E0012", "above-sensor-range",
"The maximum pressure is above what the pressure sensor can measure.\n\nThe controller could not see the pressure it is asked to reach, so the PID would\ndrive the valve fully open. The ASDXAVX100PGAA5 measures 0-100 psi gauge.";
    UnsafeName = "E0013", "unsafe-name",
"The robot name cannot be used as a folder or file name.\n\nThe name becomes the firmware folder and sketch name, so it may only contain ASCII\nletters, digits, `_` and `-`, must start with a letter, and is at most 48 characters.\nThis also keeps a name such as `../x` from writing outside the output folder.";
    BadOverride = "E0014", "bad-override",
"A `--set dotted.path=value` override could not be applied: it has no `=`, the path\nis empty, or the value is not a TOML value. Quantities need quotes inside the shell\nargument, for example `--set 'waveform.amplitude=\"20 psi\"'`; a value that is not\nvalid TOML is taken as a string, so `--set waveform.amplitude=20psi` also works.";
    NoTravelingWave = "E0015", "no-traveling-wave",
"The air-path map does not make a traveling wave under the drive, or no routing\ntable can.\n\nA traveling wave needs every half-module to bend with the same amplitude and a\nconstant phase step from module to module that is neither 0 nor half a period.\nWith `routing = \"auto\"` the message explains why no table exists.";
    FamilyMismatch = "E0016", "family-mismatch",
"A section does not belong to the robot's family, or the family's own section is\nmissing. A planar robot is described in [planar], a spiral one in [spiral], an arm\nin [arm]; `robot.family` chooses which.";
    LengthMismatch = "E0017", "length-mismatch",
"Lists that must have matching lengths do not: for example fewer sensor pins than\nvalve pins, a pose with a bend angle for each of 3 sections on a 2-section arm, or a\nfriction table with more angles than coefficients.";
    UnknownSubstrate = "E0018", "unknown-substrate",
"The skin's substrate has no friction table. Add a [skin.friction.<substrate>]\ntable or pick one of the substrates that have a table.";
    PinNotCapable = "E0019", "pin-not-capable",
"A pin cannot do what it is used for on the chosen board: a valve pin must support\nhardware PWM (Mega 2560: 2-13 and 44-46), a sensor pin must be an analog input\n(A0-A15).";
    DriveAboveMax = "E0020", "drive-above-max",
"The drive asks for more pressure than the firmware's maximum pressure allows, so\nthe firmware would clamp the waveform and the robot would not do what the design\nsays. Lower the amplitude or bias, or raise firmware.max_pressure (within the\nsensor's range).";
    Geometry = "E0021", "inconsistent-geometry",
"Dimensions contradict each other: for example a chamber's inner radius is not\nbelow its outer radius, a cable offset lies outside the body, or a wall is thicker\nthan the body it belongs to.";
    LoopTooFast = "E0022", "loop-too-fast",
"The firmware's control loop cannot run at firmware.loop_rate: one tick reads every\npressure sensor (about 0.12 ms each on the Mega's ADC) and runs a PID per channel,\nabout 0.87 ms per channel in all as measured in simavr. A loop that overruns its\nperiod is no longer fixed-rate, so its PID gains and waveform timing would be wrong.\nLower loop_rate, or drive fewer channels from one board.";
    PipeTooNarrow = "E0023", "pipe-too-narrow",
"The robot's body is wider than the pipe it is meant for, so it cannot enter it.\nThe spiral snake's body is 2r across (spiral.radius); the pipe's inner diameter is\nenvironment.pipe_diameter.";
    PipeNoContact = "E0024", "pipe-no-contact",
"The spiral's encapsulating cylinder (eq 5.24) is narrower than the pipe, so the\nsection midpoints never touch the wall and the spiral wave cannot push the robot\nalong the pipe (§5.2.3). Raise the bend angle or lengthen the sections.";
    NoStaticSolution = "E0025", "no-static-solution",
"The cable statics (eq 6.13-6.21) have no solution for a requested bend: for\nexample the bend is so large that a cable would pass the centre of curvature\n(κ·d ≥ 1), or the bending plane cannot be reached with the cables there are.";
    Unreachable = "E0026", "unreachable",
"The inverse kinematics (eq 6.25-6.27) cannot keep the arm's tip on [arm.trajectory]:\nthe path leaves the arm's workspace, or its start cannot be reached. The message\ngives the largest miss. It is an error, not a warning, because the firmware plays the\nIK's cable lengths: the real arm would go somewhere else. Move the path inside the\nworkspace, or raise arm.trajectory.tolerance if the arm may stray that far.";
    TooThinToPrint = "E0027", "too-thin-to-print",
"A wall, web or gap of a part that snakec meshes would be thinner than can be made.\n\nFDM walls need at least two extrusion widths (2 x 0.45 mm = 0.9 mm, Table 2.2):\na thinner wall prints with gaps and the chamber leaks. The same limit holds for the\nsilicone webs of cast parts, which tear when thinner, and a jetted snakeskin needs\n0.2 mm of base under and over each scale's anchor. The message names the wall and\nits thickness; thicken it, or make the part larger.";
    StepTableOffPath = "E0028", "step-table-off-path",
"The arm's firmware plays its stepper tables, whole steps at each table sample, not the\nIK's exact cable lengths. snakec turns every sample's steps back into cable lengths,\nfinds the pose they hold under the immersed-cable statics, and compares its tip with\nthe trajectory's target at that time. The message gives the largest miss. Finer\nsteps (more microsteps, a smaller pulley), more firmware samples, or a looser\narm.trajectory.tolerance bring it within bounds.";
    TelemetryTooFast = "E0029", "telemetry-too-fast",
"firmware.telemetry_rate asks for more telemetry than the firmware can send. A line\nis sent at most once per loop tick, and each line must take at most half of its\ninterval on the wire at firmware.baud (10 bits per character), so that replies to\ncommands still get through. The message gives the fastest rate the line length,\nthe baud and the loop rate allow; lower the rate, raise the baud, or leave the field\nout for the fastest rate.";
    Internal = "E0999", "internal",
"snakec met a state it did not expect. This is a bug in snakec, not in the design;\nplease report it with the design that caused it.";
}

impl Code {
    /// Looks a code up by its printed form or its name.
    pub fn parse(s: &str) -> Option<Code> {
        let s = s.trim();
        Code::ALL.iter().copied().find(|c| c.as_str().eq_ignore_ascii_case(s) || c.name() == s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_explained() {
        let mut seen = std::collections::HashSet::new();
        for c in Code::ALL {
            assert!(seen.insert(c.as_str()), "duplicate {}", c.as_str());
            assert!(c.explanation().len() > 40, "{} is not explained", c.as_str());
            assert_eq!(Code::parse(c.as_str()), Some(*c));
            assert_eq!(Code::parse(c.name()), Some(*c));
        }
    }
}
