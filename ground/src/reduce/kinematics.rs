//! The body's motion per sample as the instruments give it, before the frame-by-frame
//! reduction: rates PBBI, QBBI, RBBI, their derivatives and the cg's specific force — from the
//! gyros and the cg triad ([`super::instrument`]) or from the six accelerometers of the
//! gyro-free layout ([`super::gyro_free`]); the release detection reads it too.
use nalgebra::Vector3;

/// Rates (rad/s), their derivatives (rad/s²) and the cg's specific force (g), per sample.
pub(super) struct Kinematics {
    /// PBBI, QBBI, RBBI.
    pub w: Vec<Vector3<f64>>,
    /// DPBBI, DQBBI, DRBBI.
    pub dw: Vec<Vector3<f64>>,
    /// GAXMBBI, GAYMBBI, GAZMBBI.
    pub ga: Vec<Vector3<f64>>,
}
