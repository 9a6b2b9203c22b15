//! The flight condition at release ([`Flight`]) and the free stream a case runs in
//! ([`FreeStream`]: flight for a full-scale case, the tunnel for a model-scale one).
use super::quantity;
use super::{Case, CaseError};
use freedrop_shared::atmosphere;
use freedrop_shared::scaling::Property;
use freedrop_shared::units::G0;
use serde::{Deserialize, Serialize};

/// The flight condition at release (conventions §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Flight {
    /// Free-stream Mach number.
    #[serde(deserialize_with = "quantity::number_pos")]
    pub mach: f64,
    /// H, pressure altitude, ft.
    #[serde(deserialize_with = "quantity::length")]
    pub h: f64,
    /// ALPHA, aircraft angle of attack, deg.
    #[serde(deserialize_with = "quantity::angle")]
    pub alpha: f64,
    /// GAMMA, flight-path angle (climb positive), deg.
    #[serde(deserialize_with = "quantity::angle")]
    pub gamma: f64,
    /// IP, store pitch incidence relative to the aircraft at carriage, deg.
    #[serde(default, deserialize_with = "quantity::angle")]
    pub ip: f64,
    /// GG, local gravitational acceleration, ft/s².
    #[serde(default = "default_gg", deserialize_with = "quantity::accel_pos")]
    pub gg: f64,
}

fn default_gg() -> f64 {
    G0
}

/// Free-stream conditions the case runs in: flight for a full-scale case, the tunnel for a
/// model-scale one (same Mach under heavy and light laws, static temperature T'/T times flight,
/// density such that the dynamic pressure is Q'/Q times flight; conventions §3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeStream {
    /// Mach number.
    pub mach: f64,
    /// Velocity V∞ (UIIW), ft/s.
    pub vinf: f64,
    /// Static temperature, °R.
    pub tinf: f64,
    /// Density, slug/ft³.
    pub rhoinf: f64,
    /// Static pressure, lb/ft².
    pub pinf: f64,
    /// Dynamic pressure Q∞, lb/ft².
    pub qinf: f64,
    /// Gravitational acceleration acting on the store, ft/s² (the light law requires g').
    pub gg: f64,
}

impl Case {
    /// Free-stream conditions at the case's own scale.
    pub fn free_stream(&self) -> Result<FreeStream, CaseError> {
        let atm = atmosphere::standard(self.flight.h)?;
        let vinf = self.flight.mach * atm.speed_of_sound;
        let full = FreeStream {
            mach: self.flight.mach,
            vinf,
            tinf: atm.temperature,
            rhoinf: atm.density,
            pinf: atm.pressure,
            qinf: 0.5 * atm.density * vinf * vinf,
            gg: self.flight.gg,
        };
        Ok(match self.scaling() {
            None => full,
            Some(s) => FreeStream {
                mach: s.to_model(Property::Mach, full.mach),
                vinf: s.to_model(Property::FreeStreamVelocity, full.vinf),
                tinf: s.to_model(Property::Temperature, full.tinf),
                rhoinf: s.to_model(Property::Density, full.rhoinf),
                pinf: s.to_model(Property::StaticPressure, full.pinf),
                qinf: s.to_model(Property::DynamicPressure, full.qinf),
                gg: s.to_model(Property::Gravity, full.gg),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::builtin;
    use approx::assert_relative_eq;

    #[test]
    fn tunnel_conditions_of_a_heavy_model() {
        let full = builtin("101").unwrap().free_stream().unwrap();
        let m = builtin("202").unwrap().free_stream().unwrap();
        assert_relative_eq!(m.mach, 0.9, epsilon = 1e-12);
        assert_relative_eq!(m.vinf, full.vinf, max_relative = 1e-12);
        assert_relative_eq!(m.qinf, 0.3 * full.qinf, max_relative = 1e-12);
        assert_relative_eq!(m.rhoinf, 0.3 * full.rhoinf, max_relative = 1e-12);
        assert_relative_eq!(m.gg, G0, epsilon = 0.0);
    }
}
