//! The model-scale mapping: how a model-scale case relates to full scale ([`ModelScale`]: law,
//! Λ, Q'/Q, T'/T), and a case carried between full and model scale by the laws of Appendix A
//! ([`Case::to_model`], [`Case::to_full`]).
use super::quantity;
use super::{Case, CaseError, Ejector, Geometry, Pivot, SensorPoint, Sensors, Simulation, Store};
use freedrop_shared::scaling::{EjectorSegment, Law, Property, Scaling, ScalingError};
use serde::{Deserialize, Serialize};

/// How a model-scale case relates to full scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct ModelScale {
    /// The law.
    pub law: Law,
    /// Λ (a number or a fraction such as "1/15").
    #[serde(deserialize_with = "quantity::ratio")]
    pub lambda: f64,
    /// Q'/Q.
    #[serde(deserialize_with = "quantity::number_pos")]
    pub qratio: f64,
    /// T'/T.
    #[serde(default = "one", deserialize_with = "quantity::number_pos")]
    pub tratio: f64,
    /// Report this model run's results re-scaled to full scale (runs 301–306).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub rescale: bool,
}

fn one() -> f64 {
    1.0
}

impl ModelScale {
    /// The scaling these parameters define.
    pub fn scaling(&self) -> Result<Scaling, ScalingError> {
        Scaling::new(self.law, self.lambda, self.qratio, self.tratio)
    }
}

impl Case {
    /// The scaling this model-scale case was made with, if it is one.
    pub fn scaling(&self) -> Option<Scaling> {
        self.scale.as_ref().and_then(|s| s.scaling().ok())
    }

    /// Whether the case is at full scale.
    pub fn is_full_scale(&self) -> bool {
        self.scale.is_none()
    }

    /// This full-scale case at model scale by `s` (Appendix A). The flight condition stays the
    /// full-scale one the model represents; the tunnel condition follows from it and `s`.
    pub fn to_model(&self, s: &Scaling) -> Result<Case, CaseError> {
        if let Some(m) = &self.scale {
            return Err(CaseError::NotApplicable(format!(
                "run {} is already a model-scale case ({} law, Λ = {}); scale its full-scale source, or use --inverse",
                self.run, m.law, m.lambda
            )));
        }
        let mut c = self.map(|p, x| s.to_model(p, x), |seg| s.ejector_to_model(seg));
        c.scale = Some(ModelScale {
            law: s.law(),
            lambda: s.lambda(),
            qratio: s.q_ratio(),
            tratio: s.t_ratio(),
            rescale: false,
        });
        Ok(c)
    }

    /// This model-scale case back at full scale, by its own law or the one given.
    pub fn to_full(&self, s: Option<&Scaling>) -> Result<Case, CaseError> {
        let s = match (s, self.scaling()) {
            (Some(s), _) => *s,
            (None, Some(own)) => own,
            (None, None) => {
                return Err(CaseError::NotApplicable(format!(
                    "run {} is a full-scale case: --inverse needs a model-scale case, or give --law and --lambda",
                    self.run
                )));
            }
        };
        let mut c = self.map(|p, x| s.to_full(p, x), |seg| s.ejector_to_full(seg));
        c.scale = None;
        Ok(c)
    }

    fn map(
        &self,
        f: impl Fn(Property, f64) -> f64,
        ej: impl Fn(&EjectorSegment) -> EjectorSegment,
    ) -> Case {
        use Property::*;
        let st = &self.store;
        let opt = |p, x: Option<f64>| x.map(|v| f(p, v));
        Case {
            run: self.run.clone(),
            description: self.description.clone(),
            store: Store {
                s: f(Area, st.s),
                xll: f(Length, st.xll),
                xlm: f(Length, st.xlm),
                xln: f(Length, st.xln),
                wt: f(Weight, st.wt),
                xcg: f(Length, st.xcg),
                zcg: f(Length, st.zcg),
                ixx: opt(Inertia, st.ixx),
                iyy: f(Inertia, st.iyy),
                izz: opt(Inertia, st.izz),
                ixy: f(Inertia, st.ixy),
                ixz: f(Inertia, st.ixz),
                iyz: f(Inertia, st.iyz),
                clp: st.clp,
                cmq: st.cmq,
                cnr: st.cnr,
            },
            pivot: self.pivot.as_ref().map(|p| Pivot {
                xbbh: f(Length, p.xbbh),
                ybbh: f(Length, p.ybbh),
                zbbh: f(Length, p.zbbh),
                thabpr: p.thabpr,
            }),
            ejector: self.ejector.as_ref().map(|e| Ejector {
                xfe: f(Length, e.xfe),
                stroke: f(Length, e.stroke),
                law: e.law.iter().map(&ej).collect(),
            }),
            flight: self.flight.clone(),
            simulation: Simulation {
                dt: f(Time, self.simulation.dt),
                dtout: f(Time, self.simulation.dtout),
                duration: f(Time, self.simulation.duration),
            },
            sensors: Sensors {
                accel: self.sensors.accel,
                point: self
                    .sensors
                    .point
                    .iter()
                    .map(|p| SensorPoint {
                        name: p.name.clone(),
                        xbnb: f(Length, p.xbnb),
                        ybnb: f(Length, p.ybnb),
                        zbnb: f(Length, p.zbnb),
                    })
                    .collect(),
                model: self.sensors.model.clone(),
            },
            geometry: self.geometry.as_ref().map(|g| Geometry {
                profile: g
                    .profile
                    .iter()
                    .map(|p| [f(Length, p[0]), f(Length, p[1])])
                    .collect(),
            }),
            aero: self.aero.clone(),
            scale: self.scale.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::case::builtin;
    use approx::assert_relative_eq;

    #[test]
    fn rescaled_runs_are_their_full_scale_sources() {
        let c = builtin("302").unwrap();
        assert!(c.scale.as_ref().unwrap().rescale);
        let back = c.to_full(None).unwrap();
        let src = builtin("101").unwrap();
        assert_relative_eq!(back.store.wt, src.store.wt, max_relative = 1e-12);
        assert_relative_eq!(back.store.iyy, src.store.iyy, max_relative = 1e-12);
        assert_relative_eq!(back.simulation.dt, src.simulation.dt, max_relative = 1e-12);
    }
}
