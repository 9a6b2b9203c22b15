//! `freedrop-firmware` — the drop model's onboard software: samples the accelerometers and
//! rate gyros on a hardware timer, packs the samples into frames and streams them over the
//! serial radio link.
//!
//! `#![no_std]`, no heap. This foundation release holds only the sensor-frame conventions the
//! sampling core will build on; the sampling core, the wire format and the board and QEMU
//! builds arrive with issues #4 and #5.
#![no_std]
#![deny(unsafe_code)]

use freedrop_shared::units::G0;

/// Converts a body-measured acceleration in g (GAXMBBI…) to ft/s², the unit of the velocity
/// derivatives (Eq. 19).
#[inline]
pub fn g_to_ft_s2(g: f32) -> f32 {
    g * G0 as f32
}

#[cfg(test)]
mod tests {
    #[test]
    fn one_g() {
        assert!((super::g_to_ft_s2(1.0) - 32.174).abs() < 1e-5);
    }
}
