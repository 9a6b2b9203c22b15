//! `freedrop-shared` — what the firmware, the ground station and the simulator must agree on,
//! written once: the axis systems and transfer math of AEDC-TR-96-7 (Eqs. 3–7, 10–20), the 1976
//! standard atmosphere, and the dynamic scaling laws of its Appendix A.
//!
//! `#![no_std]`, no `alloc`. The transfer math is generic over the float type
//! (`T: nalgebra::RealField + Copy`): `f64` for host-side reduction and simulation, `f32` in the
//! firmware — one implementation, never two hand-kept copies. Angles are radians, rates rad/s,
//! lengths ft, accelerometer readings g; see `docs/nomenclature.md` for every name.
//!
//! Modules, named for the domain:
//! - [`axes`]: Euler angles (yaw-pitch-roll, pitch-yaw-roll) ↔ Euler parameters (Eq. 3) ↔
//!   direction-cosine matrices (TRNBI, TRNIE, TRNBE); body rates (Eq. 4) and their inverse; the
//!   skew operator (Eq. 7).
//! - [`kinematics`]: accelerometer readings ↔ velocity derivatives (Eq. 19), cg ↔ off-cg
//!   points (Eq. 20), angular acceleration from a pair of accelerometers.
//! - [`airdata`]: store velocity relative to the air mass, ALPHAS, BETAS, VTOTBW, QA (Eqs. 11–16).
//! - [`coefficients`]: aerodynamic loads ↔ coefficients with damping removal (Eqs. 17–18).
//! - [`counters`]: the firmware core's counters since arming (the core's, the HIL report's).
//! - [`atmosphere`]: the U.S. Standard Atmosphere, 1976, to 65,617 ft, English units.
//! - [`scaling`]: Froude, heavy and light scaling laws, both directions (Appendix A).
//! - [`dynamics`]: the equations of motion about the cg (Eqs. 5, 6, 10).
//! - [`hil`]: the HIL sensor port (host stands in for the sensors of a QEMU or board build).
//! - [`units`]: g0 and the few unit conversions the report's users work in.
//! - [`wire`]: the telemetry wire format (frames, COBS, CRC-32, raw and Rice-coded samples).
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]

#[cfg(test)]
extern crate std;

pub mod airdata;
pub mod atmosphere;
pub mod axes;
pub mod coefficients;
pub mod counters;
pub mod dynamics;
// The HIL sensor port runs in the firmware's receive interrupt: no panicking constructs either.
#[cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable
    )
)]
pub mod hil;
pub mod kinematics;
pub mod scaling;
pub mod units;
// The wire format runs in the firmware's sample path: no panicking constructs outside tests.
#[cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable
    )
)]
pub mod wire;

/// The float types the transfer math runs on (`f32` in the firmware, `f64` on the host).
pub trait Real: nalgebra::RealField + Copy {}
impl<T: nalgebra::RealField + Copy> Real for T {}

/// Convert an `f64` constant into the working float type.
#[inline]
pub(crate) fn c<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}
