//! The trajectory simulation of a case: builds the store model at the case's scale, integrates
//! from release (at rest relative to the aircraft, pivot-restrained if the case has a pivot),
//! releases the pivot at its angle exactly (a fractional step, then back on the step grid), and
//! produces the output rows the report's plots are made of.
use crate::aero::{Aerodynamics, Crossflow, NoAero, Table, TableError};
use crate::eom::{EjectorModel, Loads, Phase, PivotModel, State, StoreModel};
use crate::limits::check_values;
use freedrop_ground::case::{AeroModel, Case, CaseError, MAX_STEPS};
use freedrop_ground::reduce::rigid_body;
use freedrop_shared::axes::{
    YawPitchRoll, euler_parameters_from_trn, pyr_from_trn, trn_from_euler_parameters, trn_from_ypr,
    trnbe, ypr_from_trn,
};
use freedrop_shared::kinematics::{measured_acceleration, transfer_to_point};
use freedrop_shared::scaling::{Property, Scaling};
use nalgebra::Vector3;

/// Errors setting up a simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The case itself.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The aerodynamic database.
    #[error(transparent)]
    Table(#[from] TableError),
    /// More work than the limits allow ([`crate::limits`]).
    #[error("{0}")]
    TooLarge(String),
    /// The integration left the finite numbers (a case the equations of motion cannot carry:
    /// a body far outside the store's proportions, say): never written out as NaN rows.
    #[error(
        "the simulation diverged at t = {0} s (the state is no longer finite): the case is outside what the model can integrate"
    )]
    Diverged(f64),
    /// Something the case leaves out that the simulation needs.
    #[error("case {run}: {message}")]
    Incomplete {
        /// Run.
        run: String,
        /// What.
        message: String,
    },
}

/// A sensor point: its name letter and position relative to the cg in body axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Name, as in GAXMB<NAME>I.
    pub name: String,
    /// (XBNB, YBNB, ZBNB), ft.
    pub r: Vector3<f64>,
}

/// A simulation in progress.
pub struct Simulation {
    /// The physics.
    pub model: StoreModel,
    /// Current state.
    pub state: State,
    /// Current phase.
    pub phase: Phase,
    /// Time since release, s.
    pub t: f64,
    /// Integration step, s.
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Time the pivot released, if it has.
    pub release_time: Option<f64>,
    /// Sensor points (N, the nose, first).
    pub points: Vec<Point>,
    /// Inverse law to apply to outputs (runs 301–306), if any.
    pub rescale: Option<Scaling>,
}

/// Everything written for one instant.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Phase.
    pub phase: Phase,
    /// State.
    pub state: State,
    /// Loads.
    pub loads: Loads,
    /// (UBBI, VBBI, WBBI), ft/s.
    pub v_b: Vector3<f64>,
    /// (DUBBI, DVBBI, DWBBI), ft/s².
    pub dv_b: Vector3<f64>,
    /// (DPBBI, DQBBI, DRBBI), rad/s².
    pub dw: Vector3<f64>,
    /// Body-measured accelerations at the cg (GAXMBBI…), g.
    pub ga_cg: Vector3<f64>,
    /// At each sensor point, g.
    pub ga_points: Vec<Vector3<f64>>,
    /// Flight-axis attitude (= inertial for a non-manoeuvring aircraft).
    pub att_f: YawPitchRoll<f64>,
    /// Pylon-axis attitude, both sequences.
    pub att_p: YawPitchRoll<f64>,
    /// Pylon-axis pitch-yaw-roll (NUBP, ETABP, OMGBP).
    pub att_p_pyr: freedrop_shared::axes::PitchYawRoll<f64>,
    /// Pylon-axis position (XPBP, YPBP, ZPBP), ft.
    pub r_p: Vector3<f64>,
}

impl Simulation {
    /// Set up a case.
    pub fn new(case: &Case) -> Result<Simulation, SimError> {
        let incomplete = |m: &str| SimError::Incomplete {
            run: case.run.clone(),
            message: m.into(),
        };
        let fs = case.free_stream()?;
        let st = &case.store;
        let body = rigid_body(case)?;
        let (mass, inertia, reference, damping) =
            (body.mass, body.inertia, body.reference, body.damping);
        let fl = &case.flight;
        let trnie = body.trnie;
        // Store at carriage relative to inertial: aircraft alpha plus store incidence.
        let trnbi0 = trn_from_ypr(YawPitchRoll::new(0.0, (fl.alpha + fl.ip).to_radians(), 0.0));
        let trnpi = trnbi0;
        let aero: Box<dyn Aerodynamics> = match case.aero.model {
            AeroModel::None => Box::new(NoAero),
            AeroModel::Crossflow => {
                let g = case
                    .geometry
                    .as_ref()
                    .ok_or_else(|| incomplete("the crossflow model needs [geometry]"))?;
                Box::new(Crossflow::new(
                    g,
                    st.s,
                    st.xlm,
                    st.xcg,
                    st.zcg,
                    case.aero.ca0,
                ))
            }
            AeroModel::Table => {
                let p = case
                    .aero
                    .table
                    .as_ref()
                    .ok_or_else(|| incomplete("MODEL = TABLE needs TABLE"))?;
                Box::new(Table::from_csv(p)?.with_axial_arm(st.zcg / st.xlm))
            }
        };
        let pivot = case.pivot.as_ref().map(|p| {
            let r_bbh = Vector3::new(p.xbbh, p.ybbh, p.zbbh);
            PivotModel {
                r_bbh,
                r_h: -(trnbi0.transpose() * r_bbh),
                axis: trnpi.transpose() * Vector3::y(),
                release: p.thabpr.to_radians(),
            }
        });
        let ejector = case
            .ejector
            .as_ref()
            .zip(body.ejector_foot.as_ref())
            .map(|(e, r_e)| EjectorModel {
                r_e: *r_e,
                p0: trnbi0.transpose() * r_e,
                dir: trnpi.transpose() * Vector3::z(),
                law: e.law.clone(),
            });
        let model = StoreModel::new(
            mass,
            inertia,
            reference,
            damping,
            fs.gg,
            trnie,
            trnpi,
            (fs.vinf, fs.rhoinf, fs.vinf / fs.mach),
            aero,
            pivot,
            ejector,
        )
        .ok_or_else(|| incomplete("the inertia tensor is singular"))?;
        let mut points = vec![Point {
            name: "N".into(),
            r: Vector3::new(st.xcg, 0.0, -st.zcg),
        }];
        points.extend(case.sensors.point.iter().map(|p| Point {
            name: p.name.clone(),
            r: Vector3::new(p.xbnb, p.ybnb, p.zbnb),
        }));
        let state = State {
            r: Vector3::zeros(),
            v: Vector3::zeros(),
            e: euler_parameters_from_trn(&trnbi0),
            w: Vector3::zeros(),
        };
        let phase = if model.pivot.is_some() {
            Phase::Pivot
        } else {
            Phase::Free
        };
        let rescale = case
            .scale
            .as_ref()
            .filter(|s| s.rescale)
            .and_then(|s| s.scaling().ok());
        Ok(Simulation {
            model,
            state,
            phase,
            t: 0.0,
            dt: case.simulation.dt,
            steps: 0,
            release_time: if phase == Phase::Free {
                Some(0.0)
            } else {
                None
            },
            points,
            rescale,
        })
    }

    /// THABP of a state, rad.
    fn thabp(&self, s: &State) -> f64 {
        let trnbp = trn_from_euler_parameters(&s.e) * self.model.trnpi.transpose();
        ypr_from_trn(&trnbp).theta
    }

    fn released(&self, s: &State) -> bool {
        let Some(p) = &self.model.pivot else {
            return true;
        };
        let th = self.thabp(s);
        if p.release < 0.0 {
            th <= p.release
        } else {
            th >= p.release
        }
    }

    /// [`Simulation::step`], refusing to go on from a state that is no longer finite.
    pub fn advance(&mut self) -> Result<(), SimError> {
        self.step();
        if self.state.is_finite() {
            Ok(())
        } else {
            Err(SimError::Diverged(self.t))
        }
    }

    /// One RK4 step of `h` from `s` in `phase`, split wherever the ejector's stroke crosses
    /// a step of its law (a segment's end, its force jumping or stopping; found by bisection
    /// on the step length, to the far side): an RK4 step across a step in the force is only
    /// first-order accurate, and the trajectory would depend on where the step grid falls
    /// (run 204's pitch at 0.2 s moved by 0.4° between steps of 1e-4 and 5e-5 s).
    fn step_across_ejector_breaks(&self, s: &State, phase: Phase, h: f64) -> State {
        let (mut s, mut h) = (*s, h);
        // (a law has a few segments: at most two breaks each)
        for _ in 0..64 {
            let next = self.model.step(&s, phase, h);
            let (Some(a), Some(b)) = (self.model.stroke(&s), self.model.stroke(&next)) else {
                return next;
            };
            let Some(x) = self.model.ejector_break(a, b) else {
                return next;
            };
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                match self.model.stroke(&self.model.step(&s, phase, mid)) {
                    Some(y) if y >= x => hi = mid,
                    _ => lo = mid,
                }
            }
            s = self.model.step(&s, phase, hi);
            h -= hi;
            if h <= 0.0 {
                return s;
            }
        }
        self.model.step(&s, phase, h)
    }

    /// One integration step. If the pivot angle is reached within it, the step is split at the
    /// release instant (found by the secant method on the step length) so release is exact
    /// and the step grid is kept; likewise at the end of the ejector's stroke.
    pub fn step(&mut self) {
        let h = self.dt;
        let next = self.step_across_ejector_breaks(&self.state, self.phase, h);
        if self.phase == Phase::Pivot && self.released(&next) {
            let target = self.model.pivot.as_ref().map_or(0.0, |p| p.release);
            let f = |sim: &Simulation, x: f64| {
                sim.thabp(&sim.model.step(&sim.state, Phase::Pivot, x)) - target
            };
            let (mut x0, mut f0) = (0.0, self.thabp(&self.state) - target);
            let (mut x1, mut f1) = (h, f(self, h));
            for _ in 0..30 {
                if (f1 - f0).abs() < 1e-300 {
                    break;
                }
                let x2 = (x1 - f1 * (x1 - x0) / (f1 - f0)).clamp(0.0, h);
                x0 = x1;
                f0 = f1;
                x1 = x2;
                f1 = f(self, x1);
                if f1.abs() < 1e-13 {
                    break;
                }
            }
            let at_release = self.model.step(&self.state, Phase::Pivot, x1);
            self.release_time = Some(self.t + x1);
            self.phase = Phase::Free;
            self.state = if h - x1 > 0.0 {
                self.step_across_ejector_breaks(&at_release, Phase::Free, h - x1)
            } else {
                at_release
            };
        } else {
            self.state = next;
        }
        self.steps += 1;
        self.t = self.steps as f64 * h;
    }

    /// The full output at the current instant.
    pub fn sample(&self) -> Sample {
        let s = &self.state;
        let (loads, acc) = self.model.evaluate(s, self.phase);
        let trnbi = trn_from_euler_parameters(&s.e);
        let v_b = trnbi * s.v;
        // Eq. 5 rearranged: F/m = DU + ω×U, with F/m the body components of a_I.
        let dv_b = trnbi * acc.a_i - s.w.cross(&v_b);
        let be = trnbe(&trnbi, &self.model.trnie);
        let ga_cg = measured_acceleration(&dv_b, &s.w, &v_b, &be, self.model.gg); // Eq. 19
        let ga_points = self
            .points
            .iter()
            .map(|p| transfer_to_point(&ga_cg, &s.w, &acc.dw, &p.r))
            .collect(); // Eq. 20
        let trnbp = trnbi * self.model.trnpi.transpose();
        Sample {
            t: self.t,
            phase: self.phase,
            state: *s,
            loads,
            v_b,
            dv_b,
            dw: acc.dw,
            ga_cg,
            ga_points,
            att_f: ypr_from_trn(&trnbi),
            att_p: ypr_from_trn(&trnbp),
            att_p_pyr: pyr_from_trn(&trnbp),
            r_p: self.model.trnpi * s.r,
        }
    }

    /// The store held on its hooks before the release, at time `t` (< 0), from the release's
    /// state (call it before the first step): at rest relative to the aircraft, so no
    /// acceleration and no rates — the hooks take the air loads and the weight (RXB… here are
    /// the hooks' reaction), the ejector has not fired — and every accelerometer reads
    /// gravity's reaction (Eq. 19 with DUBBI = 0, ω = 0; Eq. 20 adds nothing).
    pub fn held_sample(&self, t: f64) -> Sample {
        let mut x = self.sample();
        let be = trnbe(&trn_from_euler_parameters(&x.state.e), &self.model.trnie);
        let zero = Vector3::zeros();
        x.t = t;
        x.state.w = zero;
        x.dv_b = zero;
        x.dw = zero;
        x.ga_cg = measured_acceleration(&zero, &zero, &x.v_b, &be, self.model.gg);
        for g in &mut x.ga_points {
            *g = x.ga_cg;
        }
        let l = &mut x.loads;
        l.f_ej = zero;
        l.m_ej = zero;
        l.stroke = 0.0;
        l.f_r = -(l.f_aero + l.weight);
        l.m_r = -l.m_aero;
        x
    }

    /// The output columns: name and the property the inverse law scales it by.
    pub fn columns(&self) -> Vec<(String, Property)> {
        use Property::*;
        let mut c: Vec<(String, Property)> = [
            ("TIME", Time),
            ("XFBF", Position),
            ("YFBF", Position),
            ("ZFBF", Position),
            ("PSIBF", Angle),
            ("THABF", Angle),
            ("PHIBF", Angle),
            ("XPBP", Position),
            ("YPBP", Position),
            ("ZPBP", Position),
            ("PSIBP", Angle),
            ("THABP", Angle),
            ("PHIBP", Angle),
            ("NUBP", Angle),
            ("ETABP", Angle),
            ("OMGBP", Angle),
            ("E0BI", Dimensionless),
            ("E1BI", Dimensionless),
            ("E2BI", Dimensionless),
            ("E3BI", Dimensionless),
            ("UBBI", Velocity),
            ("VBBI", Velocity),
            ("WBBI", Velocity),
            ("PBBI", AngularRate),
            ("QBBI", AngularRate),
            ("RBBI", AngularRate),
            ("DUBBI", Acceleration),
            ("DVBBI", Acceleration),
            ("DWBBI", Acceleration),
            ("DPBBI", AngularAcceleration),
            ("DQBBI", AngularAcceleration),
            ("DRBBI", AngularAcceleration),
            ("GAXMBBI", MeasuredAcceleration),
            ("GAYMBBI", MeasuredAcceleration),
            ("GAZMBBI", MeasuredAcceleration),
        ]
        .iter()
        .map(|&(n, p)| (n.to_string(), p))
        .collect();
        for p in &self.points {
            for a in ["X", "Y", "Z"] {
                c.push((format!("GA{a}MB{}I", p.name), MeasuredAcceleration));
            }
        }
        c.extend(
            [
                ("ALPHAS", Angle),
                ("BETAS", Angle),
                ("VTOTBW", FreeStreamVelocity),
                ("QA", DynamicPressure),
                ("MACHS", Mach),
                ("CA", Dimensionless),
                ("CY", Dimensionless),
                ("CN", Dimensionless),
                ("CLL", Dimensionless),
                ("CLM", Dimensionless),
                ("CLN", Dimensionless),
                ("FEXB", Force),
                ("FEYB", Force),
                ("FEZB", Force),
                ("MEXB", Moment),
                ("MEYB", Moment),
                ("MEZB", Moment),
                ("RXB", Force),
                ("RYB", Force),
                ("RZB", Force),
                ("RLB", Moment),
                ("RMB", Moment),
                ("RNB", Moment),
                ("EJSTROKE", Length),
            ]
            .iter()
            .map(|&(n, p)| (n.to_string(), p)),
        );
        c
    }

    /// The values of a sample in the order of [`Simulation::columns`], angles in degrees,
    /// re-scaled to full scale for runs 301–306.
    pub fn values(&self, x: &Sample) -> Vec<f64> {
        let d = f64::to_degrees;
        let s = &x.state;
        let l = &x.loads;
        let ad = l.air.unwrap_or(freedrop_shared::airdata::AirData {
            v_biw: Vector3::zeros(),
            v_bbw: Vector3::zeros(),
            alphas: 0.0,
            betas: 0.0,
            vtotbw: 0.0,
            qa: 0.0,
        });
        let k = &l.coefficients;
        let mut v = vec![
            x.t,
            s.r.x,
            s.r.y,
            s.r.z,
            d(x.att_f.psi),
            d(x.att_f.theta),
            d(x.att_f.phi),
            x.r_p.x,
            x.r_p.y,
            x.r_p.z,
            d(x.att_p.psi),
            d(x.att_p.theta),
            d(x.att_p.phi),
            d(x.att_p_pyr.nu),
            d(x.att_p_pyr.eta),
            d(x.att_p_pyr.omg),
            s.e.w,
            s.e.i,
            s.e.j,
            s.e.k,
            x.v_b.x,
            x.v_b.y,
            x.v_b.z,
            s.w.x,
            s.w.y,
            s.w.z,
            x.dv_b.x,
            x.dv_b.y,
            x.dv_b.z,
            x.dw.x,
            x.dw.y,
            x.dw.z,
            x.ga_cg.x,
            x.ga_cg.y,
            x.ga_cg.z,
        ];
        for g in &x.ga_points {
            v.extend([g.x, g.y, g.z]);
        }
        v.extend([
            d(ad.alphas),
            d(ad.betas),
            ad.vtotbw,
            ad.qa,
            l.mach,
            k.ca,
            k.cy,
            k.cn,
            k.cll,
            k.clm,
            k.cln,
            l.f_ej.x,
            l.f_ej.y,
            l.f_ej.z,
            l.m_ej.x,
            l.m_ej.y,
            l.m_ej.z,
            l.f_r.x,
            l.f_r.y,
            l.f_r.z,
            l.m_r.x,
            l.m_r.y,
            l.m_r.z,
            l.stroke,
        ]);
        if let Some(sc) = &self.rescale {
            for (val, (_, p)) in v.iter_mut().zip(self.columns()) {
                *val = sc.to_full(p, *val);
            }
        }
        v
    }
}

/// A whole simulated drop at the output step.
pub struct Trajectory {
    /// Column names and their scaling properties.
    pub columns: Vec<(String, Property)>,
    /// Rows of values in column order (angles in degrees).
    pub rows: Vec<Vec<f64>>,
    /// Phase of each row.
    pub phases: Vec<Phase>,
    /// Pivot release time (at the output scale), s.
    pub release_time: Option<f64>,
    /// Integration steps taken.
    pub steps: u64,
}

impl Trajectory {
    /// A column's values by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c.0 == name)?;
        Some(
            self.rows
                .iter()
                .map(|r| r.get(i).copied().unwrap_or(f64::NAN))
                .collect(),
        )
    }
}

/// Run a case for `duration` seconds (default: the case's), writing a row every `every`
/// integration steps (default: the case's DTOUT/DT).
pub fn run(case: &Case, every: Option<u64>, duration: Option<f64>) -> Result<Trajectory, SimError> {
    let mut sim = Simulation::new(case)?;
    let every = every
        .unwrap_or_else(|| {
            (case.simulation.dtout / case.simulation.dt)
                .round()
                .max(1.0) as u64
        })
        .max(1);
    let duration = duration.unwrap_or(case.simulation.duration);
    let steps = (duration / sim.dt + 1e-9).floor();
    if !steps.is_finite() || steps > MAX_STEPS {
        return Err(SimError::TooLarge(format!(
            "{duration} s in steps of {} s: {steps:.3e} integration steps, above the limit of {MAX_STEPS:.0}",
            sim.dt
        )));
    }
    let n = steps as u64;
    let columns = sim.columns();
    check_values("the trajectory", (n / every + 1) as f64, columns.len())
        .map_err(SimError::TooLarge)?;
    let mut rows = vec![];
    let mut phases = vec![];
    for i in 0..=n {
        if i > 0 {
            sim.advance()?;
        }
        if i % every == 0 {
            let x = sim.sample();
            rows.push(sim.values(&x));
            phases.push(x.phase);
        }
    }
    let release_time = sim.release_time.map(|t| {
        sim.rescale
            .as_ref()
            .map_or(t, |s| s.to_full(Property::Time, t))
    });
    Ok(Trajectory {
        columns,
        rows,
        phases,
        release_time,
        steps: sim.steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use freedrop_ground::case::builtin;

    /// A state that is no longer finite stops the integration with an error, never NaN rows.
    #[test]
    fn a_state_that_is_no_longer_finite_is_refused() {
        let mut sim = Simulation::new(&builtin("204").unwrap()).unwrap();
        assert!(sim.advance().is_ok());
        sim.state.w.x = f64::NAN;
        let e = sim.advance().unwrap_err();
        assert!(matches!(e, SimError::Diverged(t) if t > 0.0), "{e}");
        assert!(e.to_string().contains("diverged"), "{e}");
    }
}
