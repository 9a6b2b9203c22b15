//! The reduced columns (reduced.csv), in the report's names (Section 2.3, Figs. 8–15), and
//! where each sits in a reduced row: `row[col::CA]`, never `row[27]`.

macro_rules! columns {
    ($($name:ident: $what:literal),* $(,)?) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]
        #[repr(usize)]
        enum Position {
            $($name),*
        }

        /// Where each column sits in a [`Row`] (and in [`COLUMNS`]).
        pub mod col {
            $(
                #[doc = concat!("`", stringify!($name), "`: ", $what, ".")]
                pub const $name: usize = super::Position::$name as usize;
            )*
        }

        /// The reduced columns, in the report's names, in [`Row`] order.
        pub const COLUMNS: [&str; [$(stringify!($name)),*].len()] = [$(stringify!($name)),*];
    };
}

columns! {
    TIME: "time from the release command, s",
    XFBF: "cg position, flight axes, ft",
    YFBF: "cg position, flight axes, ft",
    ZFBF: "cg position, flight axes, ft",
    PSIBF: "yaw angle, deg",
    THABF: "pitch angle, deg",
    PHIBF: "roll angle, deg",
    E0BI: "Euler parameter (Eq. 3)",
    E1BI: "Euler parameter (Eq. 3)",
    E2BI: "Euler parameter (Eq. 3)",
    E3BI: "Euler parameter (Eq. 3)",
    UBBI: "body-axis velocity, ft/s",
    VBBI: "body-axis velocity, ft/s",
    WBBI: "body-axis velocity, ft/s",
    PBBI: "roll rate, rad/s",
    QBBI: "pitch rate, rad/s",
    RBBI: "yaw rate, rad/s",
    DUBBI: "body-axis velocity derivative, ft/s²",
    DVBBI: "body-axis velocity derivative, ft/s²",
    DWBBI: "body-axis velocity derivative, ft/s²",
    DPBBI: "roll acceleration, rad/s²",
    DQBBI: "pitch acceleration, rad/s²",
    DRBBI: "yaw acceleration, rad/s²",
    ALPHAS: "angle of attack (Eq. 14), deg",
    BETAS: "sideslip (Eq. 15), deg",
    VTOTBW: "velocity relative to the air (Eq. 13), ft/s",
    QA: "dynamic pressure (Eq. 16), lb/ft²",
    CA: "axial-force coefficient (Eq. 17)",
    CY: "side-force coefficient (Eq. 17)",
    CN: "normal-force coefficient (Eq. 17)",
    CLL: "rolling-moment coefficient (Eq. 18)",
    CLM: "pitching-moment coefficient (Eq. 18)",
    CLN: "yawing-moment coefficient (Eq. 18)",
}

/// One reduced frame: a value per column of [`COLUMNS`] (NaN where it does not exist, e.g.
/// the coefficients on the pivot).
pub type Row = [f64; COLUMNS.len()];

/// The scaling property of each of [`COLUMNS`] (for the re-scaling to full scale).
pub(crate) fn column_property(name: &str) -> freedrop_shared::scaling::Property {
    use freedrop_shared::scaling::Property::*;
    match name {
        "TIME" => Time,
        "XFBF" | "YFBF" | "ZFBF" => Position,
        "PSIBF" | "THABF" | "PHIBF" | "ALPHAS" | "BETAS" => Angle,
        "UBBI" | "VBBI" | "WBBI" => Velocity,
        "PBBI" | "QBBI" | "RBBI" => AngularRate,
        "DUBBI" | "DVBBI" | "DWBBI" => Acceleration,
        "DPBBI" | "DQBBI" | "DRBBI" => AngularAcceleration,
        "VTOTBW" => FreeStreamVelocity,
        "QA" => DynamicPressure,
        _ => Dimensionless,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_index_names_its_column() {
        assert_eq!(COLUMNS.len(), 33);
        assert_eq!(COLUMNS[col::TIME], "TIME");
        assert_eq!(COLUMNS[col::DQBBI], "DQBBI");
        assert_eq!(COLUMNS[col::QA], "QA");
        assert_eq!(COLUMNS[col::CA], "CA");
        assert_eq!(col::CA, 27);
        assert_eq!(COLUMNS[col::CLN], "CLN");
        assert_eq!(col::CLN, COLUMNS.len() - 1);
    }
}
