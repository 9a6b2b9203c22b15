//! The dynamic scaling laws of Appendix A — Froude, "heavy" and "light" — as one type, in both
//! directions, for every physical property of a store and every motion property of its
//! trajectory.
//!
//! A [`Scaling`] is a law, the linear scale factor Λ, the tunnel-to-flight dynamic-pressure
//! ratio Q'/Q and the static-temperature ratio T'/T. Every property has a model-to-full ratio
//! (`ratio`), and `to_model`/`to_full` multiply or divide by it, so the inverse law is exact.
//!
//! The ratios are written once, from the general relations of Appendix A with the gravity ratio
//! g'/g kept (Eqs. ), and then the law
//! fixes g'/g and V∞'/V∞:
//!
//! | law    | g'/g             | V∞'/V∞      | M'/M        |
//! |--------|------------------|-------------|-------------|
//! | Froude | 1         | √Λ   | √(Λ·T/T')   |
//! | heavy  | 1         | √(T'/T) (A-49) | 1 (A-48) |
//! | light  | (T'/T)/Λ (A-54, A-57) | √(T'/T) (A-57) | 1 (A-56) |
//!
//! Three misprints in Appendix A are read through: Eq. A-35 prints `(g'/g)` where Eq. A-28
//! gives `(g/g')`, and Eq. A-36 likewise where Eq. A-31 gives `(g/g')` (harmless for Froude and heavy, where g' = g; only `(g/g')` reproduces the
//! printed light-law results ), and Eq. A-41 prints `√(Λ·(T'/T))` where Eq. A-14
//! gives `√(Λ·(T/T'))`. For the light law the motion ratios keep g'/g:
//! the report's "identical to those for Froude and heavy scaling" holds only where g' = g.
//!
//! Weight is the model's weight on a scale at standard gravity (m'·G0): it scales as mass. The
//! light law additionally needs the gravity field g' to act on the model ([`Property::Gravity`]).
use core::fmt;

/// One of the three compromise scaling laws of Appendix A-3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Law {
    /// Froude scaling: motion scaling kept, Mach number not matched.
    Froude,
    /// "Heavy" Mach scaling: Mach matched with g' = g; model too heavy by 1/Λ.
    Heavy,
    /// "Light" Mach scaling: Mach and motion matched with an artificial g'.
    Light,
}

impl Law {
    /// The law's name as written in case files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Law::Froude => "froude",
            Law::Heavy => "heavy",
            Law::Light => "light",
        }
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A physical or motion property that scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Property {
    // Physical properties (Eqs.)
    /// Gravitational acceleration g.
    Gravity,
    /// Time, and time steps (integration and output).
    Time,
    /// Sample or frame rate (1/time).
    Rate,
    /// Free-stream velocity V∞.
    FreeStreamVelocity,
    /// Free-stream Mach number.
    Mach,
    /// Free-stream static temperature T∞.
    Temperature,
    /// Free-stream density ρ∞.
    Density,
    /// Free-stream static pressure.
    StaticPressure,
    /// Free-stream dynamic pressure Q∞.
    DynamicPressure,
    /// Mass.
    Mass,
    /// Weight on a scale at standard gravity (m·G0).
    Weight,
    /// Moments and products of inertia (the whole tensor).
    Inertia,
    /// Forces: ejector (FEZ) and aerodynamic loads.
    Force,
    /// Moments of forces (ejector MEY, aerodynamic moments).
    Moment,
    /// Force per unit stroke: the slope of an ejector force law, or a spring rate.
    ForcePerLength,
    /// Impulse (force × time), e.g. of the ejector.
    Impulse,
    /// Lengths: reference lengths, positions of cg, pivot, ejector, sensors; ejector stroke.
    Length,
    /// Reference area S.
    Area,
    // Motion properties (Eqs.)
    /// Linear translation (XFBF, ZPBP, …).
    Position,
    /// Linear velocities of the motion (UBBI, …; not the free stream).
    Velocity,
    /// Linear accelerations and velocity derivatives (DUBBI, …).
    Acceleration,
    /// Body-measured accelerations in g (GAXMBBI, …): accelerations over the nominal G0.
    MeasuredAcceleration,
    /// Angles (THABF, ALPHAS, …).
    Angle,
    /// Angular rates (PBBI, QBBI, RBBI).
    AngularRate,
    /// Angular accelerations (DPBBI, DQBBI, DRBBI).
    AngularAcceleration,
    /// Non-dimensional quantities: coefficients, damping derivatives, Mach-independent ratios.
    Dimensionless,
}

/// Why a scaling cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ScalingError {
    /// Λ must be a finite number greater than zero.
    Lambda(f64),
    /// Q'/Q must be a finite number greater than zero.
    QRatio(f64),
    /// T'/T must be a finite number greater than zero.
    TRatio(f64),
}

impl fmt::Display for ScalingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScalingError::Lambda(x) => write!(
                f,
                "scale factor Λ must be a finite number greater than 0 (got {x})"
            ),
            ScalingError::QRatio(x) => write!(
                f,
                "dynamic-pressure ratio Q'/Q must be a finite number greater than 0 (got {x})"
            ),
            ScalingError::TRatio(x) => write!(
                f,
                "temperature ratio T'/T must be a finite number greater than 0 (got {x})"
            ),
        }
    }
}

impl core::error::Error for ScalingError {}

/// A scaling law with its parameters: full scale ↔ model scale.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Scaling {
    law: Law,
    lambda: f64,
    q_ratio: f64,
    t_ratio: f64,
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl Scaling {
    /// A scaling; Λ, Q'/Q and T'/T must be finite and positive.
    pub fn new(law: Law, lambda: f64, q_ratio: f64, t_ratio: f64) -> Result<Self, ScalingError> {
        if !positive(lambda) {
            return Err(ScalingError::Lambda(lambda));
        }
        if !positive(q_ratio) {
            return Err(ScalingError::QRatio(q_ratio));
        }
        if !positive(t_ratio) {
            return Err(ScalingError::TRatio(t_ratio));
        }
        Ok(Self {
            law,
            lambda,
            q_ratio,
            t_ratio,
        })
    }

    /// The law.
    pub fn law(&self) -> Law {
        self.law
    }
    /// Λ, the model's linear scale factor.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }
    /// Q'/Q, tunnel-to-flight dynamic pressure.
    pub fn q_ratio(&self) -> f64 {
        self.q_ratio
    }
    /// T'/T, tunnel-to-flight static temperature.
    pub fn t_ratio(&self) -> f64 {
        self.t_ratio
    }

    /// g'/g.
    fn g(&self) -> f64 {
        match self.law {
            Law::Froude | Law::Heavy => 1.0,
            // A-54 with A-57: g' = g·(V∞'/V∞)²/Λ = g·(T'/T)/Λ
            Law::Light => self.t_ratio / self.lambda,
        }
    }

    /// V∞'/V∞.
    fn v_inf(&self) -> f64 {
        match self.law {
            // A-11 with g' = g
            Law::Froude => libm::sqrt(self.lambda * self.g()),
            // Mach matched
            Law::Heavy | Law::Light => libm::sqrt(self.t_ratio),
        }
    }

    /// The model-to-full ratio of a property: model value = ratio × full-scale value.
    pub fn ratio(&self, p: Property) -> f64 {
        let (l, q, t, g) = (self.lambda, self.q_ratio, self.t_ratio, self.g());
        let v = self.v_inf();
        let time = libm::sqrt(l / g); // t' = t·√((g/g')·Λ)
        match p {
            Property::Gravity => g,
            Property::Time => time,
            Property::Rate => 1.0 / time,
            Property::FreeStreamVelocity => v,
            Property::Mach => v / libm::sqrt(t), // M = V/√(γRT)
            Property::Temperature => t,
            Property::Density => q / (v * v),            // Q = ½ρV²
            Property::StaticPressure => q / (v * v) * t, // p = ρRT
            Property::DynamicPressure => q,
            Property::Mass | Property::Weight => q * l * l / g,
            Property::Inertia => q * l * l * l * l / g,
            Property::Force => q * l * l,
            Property::Moment => q * l * l * l,                  // MEY = FEZ·x
            Property::ForcePerLength => q * l,
            Property::Impulse => q * l * l * time,
            Property::Length | Property::Position => l,
            Property::Area => l * l,
            Property::Velocity => libm::sqrt(l * g),
            Property::Acceleration | Property::MeasuredAcceleration => g,
            Property::Angle | Property::Dimensionless => 1.0,
            Property::AngularRate => libm::sqrt(g / l),
            Property::AngularAcceleration => g / l,
        }
    }

    /// Full-scale value → model-scale value.
    pub fn to_model(&self, p: Property, full: f64) -> f64 {
        full * self.ratio(p)
    }

    /// Model-scale value → full-scale value (the inverse law).
    pub fn to_full(&self, p: Property, model: f64) -> f64 {
        model / self.ratio(p)
    }

    /// An inertia tensor (slug·ft²) to model scale.
    pub fn inertia_to_model(&self, i: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
        i * self.ratio(Property::Inertia)
    }

    /// An inertia tensor (slug·ft²) to full scale.
    pub fn inertia_to_full(&self, i: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
        i / self.ratio(Property::Inertia)
    }

    /// One segment of an ejector force law to model scale: F' = F·(Q'/Q)·Λ², s' = Λ·s, so the
    /// slope scales by (Q'/Q)·Λ (conventions §3).
    pub fn ejector_to_model(&self, seg: &EjectorSegment) -> EjectorSegment {
        self.map_ejector(seg, |p, x| self.to_model(p, x))
    }

    /// One segment of an ejector force law to full scale.
    pub fn ejector_to_full(&self, seg: &EjectorSegment) -> EjectorSegment {
        self.map_ejector(seg, |p, x| self.to_full(p, x))
    }

    fn map_ejector(&self, s: &EjectorSegment, f: impl Fn(Property, f64) -> f64) -> EjectorSegment {
        EjectorSegment {
            from: f(Property::Length, s.from),
            to: f(Property::Length, s.to),
            f0: f(Property::Force, s.f0),
            slope: f(Property::ForcePerLength, s.slope),
        }
    }
}

/// One linear piece of an ejector force law: `F(s) = f0 − slope·s` (lb) for
/// `from ≤ s < to` (ft of stroke), as Table 1 writes "8700 − 1400 (stroke)".
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "UPPERCASE", deny_unknown_fields)]
pub struct EjectorSegment {
    /// Stroke at which the segment starts, ft.
    pub from: f64,
    /// Stroke at which the segment ends, ft.
    pub to: f64,
    /// Force at zero stroke of the segment's line, lb.
    pub f0: f64,
    /// Decrease of force per unit stroke, lb/ft.
    pub slope: f64,
}

impl EjectorSegment {
    /// The segment's force at stroke `s` (no range check).
    pub fn force_at(&self, s: f64) -> f64 {
        self.f0 - self.slope * s
    }
}

/// Ejector force (lb) at stroke `s` (ft) of a piecewise-linear law: the segment holding `s`
/// (the last segment includes its end); zero beyond the end of the stroke; for `s` below the
/// first segment (the store pressed back into the rack) the force at the start of the stroke.
pub fn ejector_force(law: &[EjectorSegment], s: f64) -> f64 {
    let (Some(first), Some(last)) = (law.first(), law.last()) else {
        return 0.0;
    };
    if s < first.from {
        return first.force_at(first.from);
    }
    if s > last.to {
        return 0.0;
    }
    law.iter()
        .find(|seg| s >= seg.from && s < seg.to)
        .unwrap_or(last)
        .force_at(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    const L: f64 = 1.0 / 15.0;

    fn heavy(q: f64) -> Scaling {
        Scaling::new(Law::Heavy, L, q, 1.0).unwrap()
    }

    #[test]
    fn heavy_law_reproduces_table1_row_202() {
        // Run 101 → 202 (Λ = 1/15, Q'/Q = 0.3, T'/T = 1), Table 1.
        let s = heavy(0.3);
        let cases = [
            (Property::Area, 5.796, 0.02576, 5e-6),
            (Property::Length, 2.717, 0.1811, 5e-5),
            (Property::Weight, 1611.0, 2.148, 5e-4),
            (Property::Length, 14.458, 0.9639, 5e-5),
            (Property::Length, -0.1, -0.0067, 5e-5),
            (Property::Inertia, 680.0, 0.00403, 5e-6),
            (Property::Length, 4.85, 0.3233, 5e-5),
            (Property::Length, 2.183, 0.1455, 5e-5),
            (Property::Length, 12.338, 0.8225, 5e-5),
            (Property::Length, 0.5, 0.0333, 5e-5),
            (Property::Time, 0.00125, 0.00032275, 5e-9),
            (Property::Time, 0.01, 0.002582, 5e-7),
            (Property::Force, 8700.0, 11.6, 5e-2),
            (Property::ForcePerLength, 4200.0, 84.0, 0.5),
            (Property::Dimensionless, -15.0, -15.0, 0.0),
        ];
        for (p, full, printed, tol) in cases {
            let got = s.to_model(p, full);
            assert!(
                (got - printed).abs() <= tol,
                "{p:?}: {full} → {got}, Table 1 prints {printed}"
            );
        }
    }

    #[test]
    fn motion_ratios_match_equation_1() {
        // Eq. 1: t' = t√Λ, UBBI' = UBBI√Λ, DUBBI' = DUBBI, angles equal, QBBI' = QBBI/√Λ,
        // DQBBI' = DQBBI/Λ.
        let s = heavy(0.3);
        assert_relative_eq!(s.ratio(Property::Time), L.sqrt(), max_relative = 1e-15);
        assert_relative_eq!(s.ratio(Property::Velocity), L.sqrt(), max_relative = 1e-15);
        assert_eq!(s.ratio(Property::Acceleration), 1.0);
        assert_eq!(s.ratio(Property::Angle), 1.0);
        assert_relative_eq!(
            s.ratio(Property::AngularRate),
            1.0 / L.sqrt(),
            max_relative = 1e-15
        );
        assert_relative_eq!(
            s.ratio(Property::AngularAcceleration),
            15.0,
            max_relative = 1e-15
        );
        assert_eq!(s.ratio(Property::Mach), 1.0);
        assert_eq!(s.ratio(Property::FreeStreamVelocity), 1.0);
        // Full-scale ±40 rad/s and ±400 rad/s² map to ≈155 rad/s and 6,000 rad/s² (Remarks 1).
        assert_relative_eq!(
            s.to_model(Property::AngularRate, 40.0),
            154.9,
            epsilon = 0.1
        );
        assert_relative_eq!(
            s.to_model(Property::AngularAcceleration, 400.0),
            6000.0,
            epsilon = 1e-9
        );
        // The 0.01 s full-scale output step is the 0.002582 s model step (Section 3.3), and the
        // camera's 0.0025 s frame is "almost 0.01 sec" at full scale (Section 2.2).
        assert_relative_eq!(s.to_full(Property::Time, 0.0025), 0.009682, epsilon = 1e-6);
    }

    #[test]
    fn heavy_tunnel_conditions() {
        // T'/T = 1: same velocity, so ρ'/ρ = Q'/Q. With T'/T = 0.8: V' = V√0.8, ρ' = ρ·Q/0.8.
        let s = Scaling::new(Law::Heavy, L, 0.3, 0.8).unwrap();
        assert_relative_eq!(
            s.ratio(Property::FreeStreamVelocity),
            0.8f64.sqrt(),
            max_relative = 1e-15
        );
        assert_relative_eq!(s.ratio(Property::Density), 0.3 / 0.8, max_relative = 1e-15);
        assert_relative_eq!(s.ratio(Property::Mach), 1.0, max_relative = 1e-15);
        assert_relative_eq!(s.ratio(Property::StaticPressure), 0.3, max_relative = 1e-15);
    }

    #[test]
    fn figure7_design() {
        // Figure 7: 344 lb, IYY 275 slug·ft², Xcg 141.05 in at q'/q = 0.500636 →
        // 0.765 lb, 12.6 lb·in², 9.403 in.
        let s = heavy(0.500636);
        assert_relative_eq!(s.to_model(Property::Weight, 344.0), 0.765, epsilon = 5e-4);
        let iyy = s.to_model(Property::Inertia, 275.0) * crate::units::LB_IN2_PER_SLUG_FT2;
        assert_relative_eq!(iyy, 12.6, epsilon = 0.05);
        assert_relative_eq!(s.to_model(Property::Length, 141.05), 9.403, epsilon = 5e-4);
        assert_relative_eq!(s.to_model(Property::Length, 0.931), 0.062, epsilon = 5e-4);
    }

    #[test]
    fn froude_law_closed_forms() {
        // with ρ'/ρ = (Q'/Q)/Λ (since V'/V = √Λ).
        let (q, t) = (0.05, 0.9);
        let s = Scaling::new(Law::Froude, L, q, t).unwrap();
        let rho = s.ratio(Property::Density);
        assert_relative_eq!(rho, q / L, max_relative = 1e-14);
        assert_relative_eq!(
            s.ratio(Property::FreeStreamVelocity),
            L.sqrt(),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.ratio(Property::Mach),
            (L / t).sqrt(),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.ratio(Property::Mass),
            rho * L.powi(3),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.ratio(Property::Inertia),
            rho * L.powi(5),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.ratio(Property::Force),
            rho * L.powi(3),
            max_relative = 1e-14
        );
        assert_relative_eq!(s.ratio(Property::Time), L.sqrt(), max_relative = 1e-14);
    }

    #[test]
    fn light_law_closed_forms() {
        // g' = g(V'/V)²/Λ, t' = tΛ/(V'/V), m' = m(ρ'/ρ)Λ³, I' = I(ρ'/ρ)Λ⁵,
        // FEZ' = FEZ(Q'/Q)Λ².
        let (q, t) = (0.4, 0.85);
        let s = Scaling::new(Law::Light, L, q, t).unwrap();
        let vr = t.sqrt();
        let rho = q / (vr * vr);
        assert_relative_eq!(
            s.ratio(Property::Gravity),
            vr * vr / L,
            max_relative = 1e-14
        );
        assert_relative_eq!(s.ratio(Property::Time), L / vr, max_relative = 1e-14);
        assert_relative_eq!(
            s.ratio(Property::Mass),
            rho * L.powi(3),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.ratio(Property::Inertia),
            rho * L.powi(5),
            max_relative = 1e-14
        );
        assert_relative_eq!(s.ratio(Property::Force), q * L * L, max_relative = 1e-14);
        assert_eq!(s.ratio(Property::Mach), 1.0);
        // Motion velocities then scale with the free stream: the non-dimensional rate
        // q·l/V and the induced angle Ż/V are both preserved — light scaling's point.
        let nd_rate = s.ratio(Property::AngularRate) * s.ratio(Property::Length)
            / s.ratio(Property::FreeStreamVelocity);
        assert_relative_eq!(nd_rate, 1.0, max_relative = 1e-14);
        let induced = s.ratio(Property::Velocity) / s.ratio(Property::FreeStreamVelocity);
        assert_relative_eq!(induced, 1.0, max_relative = 1e-14);
    }

    #[test]
    fn heavy_breaks_the_nondimensional_rate() {
        // The heavy compromise: q·XLM/(2V∞) is too small by √Λ at model scale.
        let s = heavy(0.3);
        let nd = s.ratio(Property::AngularRate) * s.ratio(Property::Length)
            / s.ratio(Property::FreeStreamVelocity);
        assert_relative_eq!(nd, L.sqrt(), max_relative = 1e-14);
    }

    #[test]
    fn rejects_impossible_parameters() {
        assert_eq!(
            Scaling::new(Law::Heavy, 0.0, 1.0, 1.0),
            Err(ScalingError::Lambda(0.0))
        );
        assert_eq!(
            Scaling::new(Law::Heavy, -L, 1.0, 1.0),
            Err(ScalingError::Lambda(-L))
        );
        assert_eq!(
            Scaling::new(Law::Heavy, L, 0.0, 1.0),
            Err(ScalingError::QRatio(0.0))
        );
        assert!(Scaling::new(Law::Light, L, 1.0, f64::NAN).is_err());
        assert!(Scaling::new(Law::Froude, f64::INFINITY, 1.0, 1.0).is_err());
    }

    #[test]
    fn ejector_law() {
        let law = [
            EjectorSegment {
                from: 0.0,
                to: 0.25,
                f0: 8700.0,
                slope: 1400.0,
            },
            EjectorSegment {
                from: 0.25,
                to: 0.5,
                f0: 6250.0,
                slope: 4200.0,
            },
        ];
        assert_eq!(ejector_force(&law, 0.0), 8700.0);
        assert_eq!(ejector_force(&law, 0.1), 8700.0 - 140.0);
        assert_eq!(ejector_force(&law, 0.25), 6250.0 - 1050.0);
        assert_eq!(ejector_force(&law, 0.5), 6250.0 - 2100.0);
        assert_eq!(ejector_force(&law, 0.5001), 0.0);
        assert_eq!(ejector_force(&law, -0.01), 8700.0);
        assert_eq!(ejector_force(&[], 0.1), 0.0);
        // Model scale (run 202): 11.6 − 28·s' and 8.333 − 84·s' — Table 1 prints 280 for the
        // first slope, ten times the law's value (conventions §3).
        let s = heavy(0.3);
        let m: [EjectorSegment; 2] = [s.ejector_to_model(&law[0]), s.ejector_to_model(&law[1])];
        assert_relative_eq!(m[0].f0, 11.6, epsilon = 1e-12);
        assert_relative_eq!(m[0].slope, 28.0, epsilon = 1e-12);
        assert_relative_eq!(m[1].f0, 8.3333333, epsilon = 1e-6);
        assert_relative_eq!(m[1].slope, 84.0, epsilon = 1e-12);
        assert_relative_eq!(m[1].to, 0.5 / 15.0, epsilon = 1e-15);
        // At a scaled stroke the scaled law gives the scaled force.
        for sf in [0.0, 0.1, 0.3, 0.45] {
            let fm = ejector_force(&m, sf * L);
            assert_relative_eq!(
                fm,
                s.to_model(Property::Force, ejector_force(&law, sf)),
                max_relative = 1e-12
            );
        }
    }

    fn any_law() -> impl Strategy<Value = Law> {
        prop_oneof![Just(Law::Froude), Just(Law::Heavy), Just(Law::Light)]
    }

    fn any_property() -> impl Strategy<Value = Property> {
        use Property::*;
        proptest::sample::select(std::vec![
            Gravity,
            Time,
            Rate,
            FreeStreamVelocity,
            Mach,
            Temperature,
            Density,
            StaticPressure,
            DynamicPressure,
            Mass,
            Weight,
            Inertia,
            Force,
            Moment,
            ForcePerLength,
            Impulse,
            Length,
            Area,
            Position,
            Velocity,
            Acceleration,
            MeasuredAcceleration,
            Angle,
            AngularRate,
            AngularAcceleration,
            Dimensionless,
        ])
    }

    proptest! {
        /// Each law followed by its inverse is the identity, for every property.
        #[test]
        fn law_then_inverse_is_identity(law in any_law(), lambda in 0.005..1.0f64, q in 0.01..5.0f64,
                                         t in 0.3..1.5f64, p in any_property(), x in -1e6..1e6f64) {
            let s = Scaling::new(law, lambda, q, t).unwrap();
            let back = s.to_full(p, s.to_model(p, x));
            prop_assert!((back - x).abs() <= 1e-12 * x.abs().max(1e-300), "{p:?}: {x} -> {back}");
            let fwd = s.to_model(p, s.to_full(p, x));
            prop_assert!((fwd - x).abs() <= 1e-12 * x.abs().max(1e-300));
        }

        /// Dynamic similarity: Q·S/(m·g), FEZ/(m·g) and Q·S·l/(I·θ̈/…) are
        /// preserved by every law — the relations the laws were derived from.
        #[test]
        fn similarity_parameters_preserved(law in any_law(), lambda in 0.005..1.0f64, q in 0.01..5.0f64, t in 0.3..1.5f64) {
            let s = Scaling::new(law, lambda, q, t).unwrap();
            let r = |p| s.ratio(p);
            use Property::*;
            // Q'S'/(m'g') = QS/(mg)
            prop_assert!((r(DynamicPressure) * r(Area) / (r(Mass) * r(Gravity)) - 1.0).abs() < 1e-12);
            // FEZ'/(m'g') = FEZ/(mg)
            prop_assert!((r(Force) / (r(Mass) * r(Gravity)) - 1.0).abs() < 1e-12);
            // A-31 via A-25: Q'S'l'/I' = QSl/I · θ̈'/θ̈
            prop_assert!((r(DynamicPressure) * r(Area) * r(Length) / r(Inertia) / r(AngularAcceleration) - 1.0).abs() < 1e-12);
            // Kinematic consistency: x = v·t, v = a·t, θ̇ = θ̈·t.
            prop_assert!((r(Velocity) * r(Time) / r(Position) - 1.0).abs() < 1e-12);
            prop_assert!((r(Acceleration) * r(Time) / r(Velocity) - 1.0).abs() < 1e-12);
            prop_assert!((r(AngularAcceleration) * r(Time) / r(AngularRate) - 1.0).abs() < 1e-12);
            // Dynamic pressure, density and free-stream speed agree: Q = ½ρV².
            prop_assert!((r(Density) * r(FreeStreamVelocity).powi(2) / r(DynamicPressure) - 1.0).abs() < 1e-12);
        }
    }
}
