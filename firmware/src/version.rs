//! The firmware's version as the self-description sends it: [`FIRMWARE`], Cargo's package
//! version, parsed at compile time.
use freedrop_shared::wire::FirmwareVersion;

/// A part of Cargo's version (`CARGO_PKG_VERSION_MAJOR`, …: decimal digits), if it fits a `u8`.
const fn part(digits: &str) -> Option<u8> {
    match u8::from_str_radix(digits, 10) {
        Ok(v) => Some(v),
        Err(_) => None,
    }
}

const MAJOR: Option<u8> = part(env!("CARGO_PKG_VERSION_MAJOR"));
const MINOR: Option<u8> = part(env!("CARGO_PKG_VERSION_MINOR"));
const PATCH: Option<u8> = part(env!("CARGO_PKG_VERSION_PATCH"));

// A part past 255 does not fit the wire format's `u8`: the build stops here (compile time only;
// nothing of it is left in the firmware).
const _: () = assert!(
    MAJOR.is_some() && MINOR.is_some() && PATCH.is_some(),
    "every part of the package version fits a u8"
);

/// `n`, or 0 where the assertion above has already stopped the build.
const fn or_zero(n: Option<u8>) -> u8 {
    match n {
        Some(v) => v,
        None => 0,
    }
}

/// The firmware's version, from Cargo.
pub const FIRMWARE: FirmwareVersion = FirmwareVersion {
    major: or_zero(MAJOR),
    minor: or_zero(MINOR),
    patch: or_zero(PATCH),
};

#[cfg(test)]
mod tests {
    use super::*;
    use std::format;

    #[test]
    fn the_version_is_cargos() {
        let v = FIRMWARE;
        assert_eq!(
            format!("{}.{}.{}", v.major, v.minor, v.patch),
            env!("CARGO_PKG_VERSION")
        );
    }
}
