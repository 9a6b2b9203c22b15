//! Cases: a store, its carriage and ejector, the flight condition and the simulation settings —
//! the fields of Table 1 plus what the report states in its text (BRIEF §3).
//!
//! Built-in cases are named by run number: 101–104 are typed in from Table 1; 201–206 are made
//! from 101–104 by the heavy law (never typed in: [`builtin`]); 301–306 are 201–206 with their
//! results re-scaled to full scale. Any case can also be read from a TOML file
//! (`docs/case-file.md` is the schema; `examples/cases/` has examples).
use crate::units;
use freedrop_shared::atmosphere::{self, AltitudeOutOfRange};
use freedrop_shared::scaling::{EjectorSegment, Law, Property, Scaling, ScalingError};
use freedrop_shared::units::G0;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A complete case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// RUN: the run's name (a Table 1 run number for built-in cases).
    pub run: String,
    /// What the run is (Table 1's notes).
    #[serde(default)]
    pub description: String,
    /// Mass properties and reference geometry.
    pub store: Store,
    /// Pivot restraint; absent for a store released free.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pivot: Option<Pivot>,
    /// Ejector; absent for a store that is only dropped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ejector: Option<Ejector>,
    /// Flight condition (always the full-scale flight the case represents).
    pub flight: Flight,
    /// Integration and output.
    pub simulation: Simulation,
    /// Instrumentation.
    #[serde(default)]
    pub sensors: Sensors,
    /// Body geometry (a body of revolution), at the case's own scale.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<Geometry>,
    /// Aerodynamic model.
    #[serde(default)]
    pub aero: Aero,
    /// For a model-scale case: the law and parameters it was scaled with from full scale.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<ModelScale>,
}

/// A body of revolution: radius against station from the nose, both in ft, at the case's
/// scale; linear between points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE", try_from = "GeometryRaw")]
pub struct Geometry {
    /// (station aft of the nose, radius) pairs, ft, stations increasing.
    pub profile: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
struct GeometryRaw {
    #[serde(default)]
    profile: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    shape: Option<String>,
    #[serde(default, deserialize_with = "units::length_pos_opt")]
    length: Option<f64>,
}

/// The shapes a case file can name instead of giving a PROFILE.
pub const SHAPES: &[&str] = &["TANK600"];

impl TryFrom<GeometryRaw> for Geometry {
    type Error = String;
    fn try_from(r: GeometryRaw) -> Result<Self, String> {
        let g =
            match (r.profile, r.shape, r.length) {
                (Some(profile), None, None) => Geometry { profile },
                (None, Some(shape), Some(length)) => match shape.as_str() {
                    "TANK600" => {
                        let base = Geometry::tank_600_gal();
                        let k = length / base.length();
                        Geometry {
                            profile: base.profile.iter().map(|p| [p[0] * k, p[1] * k]).collect(),
                        }
                    }
                    other => {
                        return Err(format!(
                            "geometry: unknown SHAPE `{other}` (known: {})",
                            SHAPES.join(", ")
                        ));
                    }
                },
                (None, Some(_), None) => {
                    return Err(
                        "geometry: SHAPE needs LENGTH (the body length at the case's scale)".into(),
                    );
                }
                _ => return Err(
                    "geometry: give either PROFILE = [[station, radius], ...] or SHAPE and LENGTH"
                        .into(),
                ),
            };
        g.validate()?;
        Ok(g)
    }
}

impl Geometry {
    /// At least two points, finite, stations non-decreasing from 0, radii ≥ 0, some volume.
    pub fn validate(&self) -> Result<(), String> {
        if self.profile.len() < 2 {
            return Err("geometry PROFILE needs at least two [station, radius] points".into());
        }
        for (i, p) in self.profile.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite()) || p[1] < 0.0 {
                return Err(format!(
                    "geometry PROFILE point {}: station and radius must be finite, radius ≥ 0",
                    i + 1
                ));
            }
            if i > 0 && p[0] < self.profile[i - 1][0] {
                return Err(format!(
                    "geometry PROFILE point {}: stations must not decrease",
                    i + 1
                ));
            }
        }
        if self.profile[0][0] != 0.0 {
            return Err("geometry PROFILE must start at the nose, station 0".into());
        }
        if self.profile.iter().all(|p| p[1] == 0.0) || self.length() <= 0.0 {
            return Err("geometry PROFILE encloses no volume".into());
        }
        Ok(())
    }

    /// Body length, ft.
    pub fn length(&self) -> f64 {
        self.profile.last().map_or(0.0, |p| p[0])
    }

    /// The 600-gal tank of Figure 2 at full scale (its 1/15-scale inch table × 15 / 12).
    pub fn tank_600_gal() -> Geometry {
        // Figure 2: stations (in) from the nose and radii (in) at 1/15 scale; the tail is the
        // nose mirrored (17.333 − station); constant 1.087 in between 7.333 and 10.000 in.
        const NOSE: [(f64, f64); 27] = [
            (0.0, 0.0),
            (0.067, 0.066),
            (0.133, 0.102),
            (0.200, 0.134),
            (0.267, 0.163),
            (0.333, 0.190),
            (0.667, 0.309),
            (1.000, 0.411),
            (1.333, 0.502),
            (1.667, 0.584),
            (2.000, 0.659),
            (2.333, 0.727),
            (2.667, 0.791),
            (3.000, 0.846),
            (3.333, 0.893),
            (3.667, 0.932),
            (4.000, 0.964),
            (4.333, 0.992),
            (4.667, 1.015),
            (5.000, 1.034),
            (5.333, 1.049),
            (5.667, 1.061),
            (6.000, 1.071),
            (6.333, 1.078),
            (6.667, 1.083),
            (7.000, 1.086),
            (7.333, 1.087),
        ];
        const LENGTH: f64 = 17.333;
        let k = 15.0 / 12.0;
        let mut profile: Vec<[f64; 2]> = NOSE.iter().map(|&(x, r)| [x * k, r * k]).collect();
        profile.extend(NOSE.iter().rev().map(|&(x, r)| [(LENGTH - x) * k, r * k]));
        Geometry { profile }
    }
}

/// Which aerodynamic model drives the store.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum AeroModel {
    /// Viscous crossflow with the Munk couple, from the geometry (BRIEF §4).
    #[default]
    Crossflow,
    /// A tabulated database: CSV of ALPHAS (deg), CA, CN, CLM about the cg.
    Table,
    /// No aerodynamic loads (closed-form checks).
    None,
}

/// The aerodynamic model and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Aero {
    /// Model.
    #[serde(default)]
    pub model: AeroModel,
    /// Zero-lift axial-force coefficient, CA = CA0·cos α.
    #[serde(default = "default_ca0", deserialize_with = "units::number")]
    pub ca0: f64,
    /// The database file for MODEL = "TABLE" (relative to the case file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<PathBuf>,
}

/// CA0 for the finless tank near Mach 0.9: BRIEF §4 gives "of order 0.1–0.3"; 0.2 is the
/// middle, typical of a streamlined body of fineness ratio 8 with transonic wave drag
/// (Hoerner, Fluid-Dynamic Drag, 1965, ch. 16).
pub const DEFAULT_CA0: f64 = 0.2;

fn default_ca0() -> f64 {
    DEFAULT_CA0
}

impl Default for Aero {
    fn default() -> Self {
        Aero {
            model: AeroModel::Crossflow,
            ca0: DEFAULT_CA0,
            table: None,
        }
    }
}

/// Mass properties and reference geometry, at the case's own scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Store {
    /// S, reference area, ft².
    #[serde(deserialize_with = "units::area_pos")]
    pub s: f64,
    /// XLL, rolling-moment reference length, ft.
    #[serde(deserialize_with = "units::length_pos")]
    pub xll: f64,
    /// XLM, pitching-moment reference length, ft.
    #[serde(deserialize_with = "units::length_pos")]
    pub xlm: f64,
    /// XLN, yawing-moment reference length, ft.
    #[serde(deserialize_with = "units::length_pos")]
    pub xln: f64,
    /// WT, weight, lb.
    #[serde(deserialize_with = "units::weight_pos")]
    pub wt: f64,
    /// XCG, cg station aft of the nose, ft.
    #[serde(deserialize_with = "units::length")]
    pub xcg: f64,
    /// ZCG, cg offset from the body centreline, positive down, ft.
    #[serde(default, deserialize_with = "units::length")]
    pub zcg: f64,
    /// IXX, roll moment of inertia, slug·ft² (not in Table 1).
    #[serde(
        default,
        deserialize_with = "units::inertia_pos_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub ixx: Option<f64>,
    /// IYY, pitch moment of inertia, slug·ft².
    #[serde(deserialize_with = "units::inertia_pos")]
    pub iyy: f64,
    /// IZZ, yaw moment of inertia, slug·ft² (not in Table 1).
    #[serde(
        default,
        deserialize_with = "units::inertia_pos_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub izz: Option<f64>,
    /// IXY product of inertia, slug·ft².
    #[serde(
        default,
        deserialize_with = "units::inertia",
        skip_serializing_if = "is_zero"
    )]
    pub ixy: f64,
    /// IXZ product of inertia, slug·ft².
    #[serde(
        default,
        deserialize_with = "units::inertia",
        skip_serializing_if = "is_zero"
    )]
    pub ixz: f64,
    /// IYZ product of inertia, slug·ft².
    #[serde(
        default,
        deserialize_with = "units::inertia",
        skip_serializing_if = "is_zero"
    )]
    pub iyz: f64,
    /// CLP, roll-damping derivative, per rad.
    #[serde(
        default,
        deserialize_with = "units::number_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub clp: Option<f64>,
    /// CMQ, pitch-damping derivative, per rad.
    #[serde(deserialize_with = "units::number")]
    pub cmq: f64,
    /// CNR, yaw-damping derivative, per rad.
    #[serde(
        default,
        deserialize_with = "units::number_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub cnr: Option<f64>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The pivot restraint (Section 2.2; Ref. 3 Section 4.3.6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Pivot {
    /// XBBH, cg relative to the pivot, body X (forward), ft.
    #[serde(deserialize_with = "units::length")]
    pub xbbh: f64,
    /// YBBH, cg relative to the pivot, body Y, ft.
    #[serde(
        default,
        deserialize_with = "units::length",
        skip_serializing_if = "is_zero"
    )]
    pub ybbh: f64,
    /// ZBBH, cg relative to the pivot, body Z (down), ft.
    #[serde(deserialize_with = "units::length")]
    pub zbbh: f64,
    /// THABP at which the pivot releases the store, deg (the report's −15°).
    #[serde(rename = "THABPR", deserialize_with = "units::angle")]
    pub thabpr: f64,
}

/// The ejector: station, stroke and force law (BRIEF §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE", try_from = "EjectorRaw")]
pub struct Ejector {
    /// XFE, ejector station aft of the nose, ft.
    pub xfe: f64,
    /// Ejector stroke, ft.
    pub stroke: f64,
    /// Force law over the stroke: contiguous segments from 0 to STROKE.
    pub law: Vec<EjectorSegment>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
struct EjectorRaw {
    #[serde(deserialize_with = "units::length")]
    xfe: f64,
    #[serde(deserialize_with = "units::length_pos")]
    stroke: f64,
    law: Vec<EjectorSegment>,
}

impl TryFrom<EjectorRaw> for Ejector {
    type Error = String;
    fn try_from(r: EjectorRaw) -> Result<Self, String> {
        let e = Ejector {
            xfe: r.xfe,
            stroke: r.stroke,
            law: r.law,
        };
        e.validate()?;
        Ok(e)
    }
}

impl Ejector {
    /// The law must cover 0..STROKE with contiguous segments of finite numbers.
    pub fn validate(&self) -> Result<(), String> {
        let Some(first) = self.law.first() else {
            return Err("ejector LAW has no segments".into());
        };
        for (i, s) in self.law.iter().enumerate() {
            if ![s.from, s.to, s.f0, s.slope].iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "ejector LAW segment {}: values must be finite numbers",
                    i + 1
                ));
            }
            if s.to <= s.from {
                return Err(format!(
                    "ejector LAW segment {}: TO ({}) must exceed FROM ({})",
                    i + 1,
                    s.to,
                    s.from
                ));
            }
            if i > 0 && (s.from - self.law[i - 1].to).abs() > 1e-9 * self.stroke {
                return Err(format!(
                    "ejector LAW segment {}: FROM ({}) must equal the previous segment's TO ({})",
                    i + 1,
                    s.from,
                    self.law[i - 1].to
                ));
            }
        }
        if first.from.abs() > 1e-9 * self.stroke {
            return Err(format!(
                "ejector LAW must start at zero stroke (FROM = {})",
                first.from
            ));
        }
        let end = self.law[self.law.len() - 1].to;
        if (end - self.stroke).abs() > 1e-6 * self.stroke {
            return Err(format!(
                "ejector LAW ends at {end} ft but STROKE is {} ft",
                self.stroke
            ));
        }
        Ok(())
    }
}

/// The flight condition at release (BRIEF §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Flight {
    /// Free-stream Mach number.
    #[serde(deserialize_with = "units::number_pos")]
    pub mach: f64,
    /// H, pressure altitude, ft.
    #[serde(deserialize_with = "units::length")]
    pub h: f64,
    /// ALPHA, aircraft angle of attack, deg.
    #[serde(deserialize_with = "units::angle")]
    pub alpha: f64,
    /// GAMMA, flight-path angle (climb positive), deg.
    #[serde(deserialize_with = "units::angle")]
    pub gamma: f64,
    /// IP, store pitch incidence relative to the aircraft at carriage, deg.
    #[serde(default, deserialize_with = "units::angle")]
    pub ip: f64,
    /// GG, local gravitational acceleration, ft/s².
    #[serde(default = "default_gg", deserialize_with = "units::accel_pos")]
    pub gg: f64,
}

fn default_gg() -> f64 {
    G0
}

/// Integration and output steps and duration, at the case's own scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Simulation {
    /// DT, integration time step, s.
    #[serde(deserialize_with = "units::time_pos")]
    pub dt: f64,
    /// DTOUT, output time step, s.
    #[serde(deserialize_with = "units::time_pos")]
    pub dtout: f64,
    /// Simulated time, s.
    #[serde(deserialize_with = "units::time_pos")]
    pub duration: f64,
}

/// Where the accelerometers are (Table 1's "Accelerometer Location").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum AccelLocation {
    /// At the cg.
    #[default]
    Cg,
    /// At the nose tip, on the centreline.
    Nose,
}

/// Instrumentation.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Sensors {
    /// Accelerometer location.
    #[serde(default)]
    pub accel: AccelLocation,
    /// Further points whose body-measured accelerations are reported (GAXMB<NAME>I …).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point: Vec<SensorPoint>,
    /// Error models of the parts, overriding the presets (`hil-sim/src/sensors.rs`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub model: Vec<SensorModel>,
}

/// A part's error model as a data sheet states it; absent fields keep the part's preset.
/// Values are in the channel's engineering units (g, rad/s).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct SensorModel {
    /// Part number, as the channel table names it (ADXL375, ADXRS649, ADXL001-500).
    pub part: String,
    /// White-noise density, units/√Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_density: Option<f64>,
    /// Bandwidth, Hz: the noise bandwidth, and with LOWPASS the signal's first-order response.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth: Option<f64>,
    /// Filter the signal (not only the noise) through a first-order low-pass at BANDWIDTH.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lowpass: Option<bool>,
    /// Output data rate of a digital part, Hz (0: analog, no hold).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_rate: Option<f64>,
    /// Constant bias, units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<f64>,
    /// Bias instability as a random walk, units/√s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_instability: Option<f64>,
    /// Scale-factor error, a fraction (0.01 = reads 1 % high).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_factor: Option<f64>,
    /// Cross-axis sensitivity to each of the triad's other two axes, a fraction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_axis: Option<f64>,
    /// Misalignment of the sensing axis, deg (couples the next axis of the triad by its sine).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub misalignment: Option<f64>,
    /// Sample-time jitter, s (standard deviation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<f64>,
}

/// A point fixed in the body where accelerations are wanted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct SensorPoint {
    /// Short upper-case name: the point's letter in GAXMB<NAME>I (N is the nose, built in).
    pub name: String,
    /// XBNB, position relative to the cg, body X, ft.
    #[serde(deserialize_with = "units::length")]
    pub xbnb: f64,
    /// YBNB, ft.
    #[serde(default, deserialize_with = "units::length")]
    pub ybnb: f64,
    /// ZBNB, ft.
    #[serde(default, deserialize_with = "units::length")]
    pub zbnb: f64,
}

/// How a model-scale case relates to full scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct ModelScale {
    /// The law.
    pub law: Law,
    /// Λ (a number or a fraction such as "1/15").
    #[serde(deserialize_with = "units::ratio")]
    pub lambda: f64,
    /// Q'/Q.
    #[serde(deserialize_with = "units::number_pos")]
    pub qratio: f64,
    /// T'/T.
    #[serde(default = "one", deserialize_with = "units::number_pos")]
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

/// Free-stream conditions the case runs in: flight for a full-scale case, the tunnel for a
/// model-scale one (same Mach under heavy and light laws, static temperature T'/T times flight,
/// density such that the dynamic pressure is Q'/Q times flight; BRIEF §3).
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

/// Errors in cases.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CaseError {
    /// The file could not be read.
    #[error("cannot read case file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a valid case.
    #[error("case file {path}, line {line}, column {column}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The file is not a valid case (no position known).
    #[error("case file {path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// No built-in case has this run number.
    #[error("no built-in run {0}: built-in runs are 101-104, 201-206 and 301-306")]
    UnknownRun(String),
    /// Bad scaling parameters.
    #[error(transparent)]
    Scaling(#[from] ScalingError),
    /// The flight condition is outside the atmosphere model.
    #[error("flight condition: {0}")]
    Altitude(#[from] AltitudeOutOfRange),
    /// A scaling operation that does not apply to this case.
    #[error("{0}")]
    NotApplicable(String),
}

impl Case {
    /// Read a case from a TOML file; errors name the file, line and column.
    pub fn from_file(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Io {
            path: path.into(),
            source,
        })?;
        Case::from_toml(&text, path)
    }

    /// Parse a case from TOML text (`path` is used in messages).
    pub fn from_toml(text: &str, path: &Path) -> Result<Case, CaseError> {
        let case: Case = toml::from_str(text).map_err(|e| match e.span() {
            Some(span) => {
                let (line, column) = line_column(text, span.start);
                CaseError::Parse {
                    path: path.into(),
                    line,
                    column,
                    message: e.message().trim().to_string(),
                }
            }
            None => CaseError::Invalid {
                path: path.into(),
                message: e.message().trim().to_string(),
            },
        })?;
        case.validate().map_err(|message| CaseError::Invalid {
            path: path.into(),
            message,
        })?;
        Ok(case)
    }

    /// The case as TOML, in the file format `from_toml` reads.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise case: {e}\n"))
    }

    /// Cross-field checks that the field parsers cannot make.
    pub fn validate(&self) -> Result<(), String> {
        let sim = &self.simulation;
        let ratio = sim.dtout / sim.dt;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(format!(
                "simulation: DTOUT ({}) must be a whole multiple of DT ({})",
                sim.dtout, sim.dt
            ));
        }
        if sim.duration < sim.dt {
            return Err(format!(
                "simulation: DURATION ({}) is shorter than DT ({})",
                sim.duration, sim.dt
            ));
        }
        if let Some(s) = &self.scale {
            s.scaling().map_err(|e| format!("scale: {e}"))?;
        }
        if let Some(e) = &self.ejector {
            e.validate()?;
        }
        if let Some(g) = &self.geometry {
            g.validate()?;
        }
        match self.aero.model {
            AeroModel::Crossflow if self.geometry.is_none() => {
                return Err("aero: MODEL = \"CROSSFLOW\" needs a [geometry] PROFILE".into());
            }
            AeroModel::Table if self.aero.table.is_none() => {
                return Err("aero: MODEL = \"TABLE\" needs TABLE = \"file.csv\"".into());
            }
            _ => {}
        }
        for p in &self.sensors.point {
            if p.name.is_empty()
                || !p
                    .name
                    .chars()
                    .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
                || p.name == "B"
            {
                return Err(format!(
                    "sensors: POINT NAME `{}` must be upper-case letters or digits (not B, the cg)",
                    p.name
                ));
            }
        }
        atmosphere::standard(self.flight.h).map_err(|e| format!("flight: {e}"))?;
        Ok(())
    }

    /// The scaling this model-scale case was made with, if it is one.
    pub fn scaling(&self) -> Option<Scaling> {
        self.scale.as_ref().and_then(|s| s.scaling().ok())
    }

    /// Whether the case is at full scale.
    pub fn is_full_scale(&self) -> bool {
        self.scale.is_none()
    }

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

/// 1-based line and column of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The report's flight condition and carriage (BRIEF §3): Mach 0.9 at 5,000 ft, standard day;
/// aircraft at 2.0° angle of attack on a 9.4° flight path (11.4° nose-up attitude), store
/// pitch incidence −3.4° (8.0° to the horizon, −1.4° angle of attack at release).
fn report_flight() -> Flight {
    Flight {
        mach: 0.9,
        h: 5000.0,
        alpha: 2.0,
        gamma: 9.4,
        ip: -3.4,
        gg: G0,
    }
}

/// Table 1's ejector: 8700 − 1400·s lb over the first half-stroke, 6250 − 4200·s over the
/// second, 0.5 ft stroke at station 12.338 ft.
fn report_ejector() -> Ejector {
    Ejector {
        xfe: 12.338,
        stroke: 0.5,
        law: vec![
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
        ],
    }
}

/// Full-scale runs of Table 1 (101–104), as typed from the report.
fn table1_full_scale(run: &str) -> Option<Case> {
    // Table 1: 2.717 ft diameter reference length for all three moments, S = 5.796 ft².
    let tank = |wt, xcg, zcg, iyy, cmq| Store {
        s: 5.796,
        xll: 2.717,
        xlm: 2.717,
        xln: 2.717,
        wt,
        xcg,
        zcg,
        ixx: None,
        iyy,
        izz: None,
        ixy: 0.0,
        ixz: 0.0,
        iyz: 0.0,
        clp: None,
        cmq,
        cnr: None,
    };
    let pivot = |xbbh, zbbh| {
        Some(Pivot {
            xbbh,
            ybbh: 0.0,
            zbbh,
            thabpr: -15.0,
        })
    };
    let sim = |dtout| Simulation {
        dt: 0.00125,
        dtout,
        duration: 1.0,
    };
    let (description, store, pivot, simulation) = match run {
        "101" => (
            "Baseline, 1/4th-full tank, aft cg, full scale",
            tank(1611.0, 14.458, -0.1, 680.0, -15.0),
            pivot(4.85, 2.183),
            sim(0.01),
        ),
        "102" => (
            "Same as 101 but Cmq x 10",
            tank(1611.0, 14.458, -0.1, 680.0, -150.0),
            pivot(4.85, 2.183),
            sim(0.01),
        ),
        "103" => (
            "Same as 101 but output every time step",
            tank(1611.0, 14.458, -0.1, 680.0, -15.0),
            pivot(4.85, 2.183),
            sim(0.00125),
        ),
        "104" => (
            "Full tank, center cg, full scale",
            tank(4311.0, 11.083, -0.125, 3100.0, -15.0),
            pivot(8.225, 2.158),
            sim(0.00125),
        ),
        _ => return None,
    };
    Some(Case {
        run: run.into(),
        description: description.into(),
        store,
        pivot,
        ejector: Some(report_ejector()),
        flight: report_flight(),
        simulation,
        sensors: Sensors::default(),
        geometry: Some(Geometry::tank_600_gal()),
        aero: Aero::default(),
        scale: None,
    })
}

/// The model-scale runs: (run, full-scale source, Q'/Q, output every step, accelerometers).
const MODEL_RUNS: &[(&str, &str, f64, bool, AccelLocation, &str)] = &[
    (
        "201",
        "101",
        1.0,
        false,
        AccelLocation::Cg,
        "Same as 101 but for heavy-scaled model: T'/T = 1, Q'/Q = 1.0",
    ),
    (
        "202",
        "101",
        0.3,
        false,
        AccelLocation::Cg,
        "Same as 101 but for heavy-scaled model: T'/T = 1, Q'/Q = 0.3",
    ),
    (
        "203",
        "102",
        0.3,
        false,
        AccelLocation::Cg,
        "Same as 202 but Cmq x 10",
    ),
    (
        "204",
        "101",
        0.3,
        true,
        AccelLocation::Cg,
        "Same as 202 but output every time step",
    ),
    (
        "205",
        "101",
        0.3,
        true,
        AccelLocation::Nose,
        "Same as 204 but accelerometers at nose instead of CG",
    ),
    (
        "206",
        "104",
        0.3,
        true,
        AccelLocation::Cg,
        "Same as 104 but for heavy-scaled model: T'/T = 1, Q'/Q = 0.3",
    ),
];

/// The model scale of every 200-series run: heavy law, Λ = 1/15, T'/T = 1.
pub const REPORT_LAMBDA: f64 = 1.0 / 15.0;

/// A built-in case by run number: 101–104 (Table 1), 201–206 (heavy-scaled from 101–104 by
/// [`Case::to_model`]), 301–306 (201–206 with results re-scaled to full scale).
pub fn builtin(run: &str) -> Result<Case, CaseError> {
    if let Some(c) = table1_full_scale(run) {
        return Ok(c);
    }
    let (model_run, rescale) = match run.strip_prefix('3') {
        Some(rest) => (format!("2{rest}"), true),
        None => (run.to_string(), false),
    };
    let &(_, source, q, every_step, accel, note) = MODEL_RUNS
        .iter()
        .find(|r| r.0 == model_run)
        .ok_or_else(|| CaseError::UnknownRun(run.into()))?;
    let full = table1_full_scale(source).ok_or_else(|| CaseError::UnknownRun(run.into()))?;
    let s = Scaling::new(Law::Heavy, REPORT_LAMBDA, q, 1.0)?;
    let mut c = full.to_model(&s)?;
    c.run = run.into();
    c.description = if rescale {
        format!("Run {model_run} re-scaled to full scale using inverse scaling laws ({note})")
    } else {
        note.into()
    };
    if every_step {
        c.simulation.dtout = c.simulation.dt;
    }
    c.sensors.accel = accel;
    if let Some(m) = c.scale.as_mut() {
        m.rescale = rescale;
    }
    Ok(c)
}

/// The built-in run a case is, apart from its name and description (e.g. run 101 scaled by the
/// heavy law at Λ = 1/15 and Q'/Q = 0.3 is run 202).
pub fn identify(case: &Case) -> Option<&'static str> {
    let key = |c: &Case| {
        let mut c = c.clone();
        c.run.clear();
        c.description.clear();
        toml::Value::try_from(&c).ok()
    };
    let k = key(case)?;
    builtin_runs().into_iter().find(|r| {
        builtin(r)
            .ok()
            .and_then(|b| key(&b))
            .is_some_and(|b| nearly_equal(&k, &b))
    })
}

/// Structural equality of two TOML values, numbers equal to 1e-12 relative.
fn nearly_equal(a: &toml::Value, b: &toml::Value) -> bool {
    use toml::Value::*;
    match (a, b) {
        (Float(x), Float(y)) => (x - y).abs() <= 1e-12 * x.abs().max(y.abs()),
        (Array(x), Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| nearly_equal(p, q))
        }
        (Table(x), Table(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| nearly_equal(v, w)))
        }
        _ => a == b,
    }
}

/// Every built-in run number.
pub fn builtin_runs() -> Vec<&'static str> {
    let mut v = vec!["101", "102", "103", "104"];
    v.extend(MODEL_RUNS.iter().map(|r| r.0));
    v.extend(["301", "302", "303", "304", "305", "306"]);
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn builtins_exist_and_validate() {
        for r in builtin_runs() {
            let c = builtin(r).unwrap();
            c.validate().unwrap();
            assert_eq!(c.run, r);
            assert_eq!(c.is_full_scale(), r.starts_with('1'), "{r}");
        }
        assert!(matches!(builtin("105"), Err(CaseError::UnknownRun(_))));
        assert!(matches!(builtin("207"), Err(CaseError::UnknownRun(_))));
    }

    #[test]
    fn run_202_is_table1_row() {
        let c = builtin("202").unwrap();
        assert_relative_eq!(c.store.wt, 2.148, epsilon = 5e-4);
        assert_relative_eq!(c.store.iyy, 0.00403, epsilon = 5e-6);
        assert_relative_eq!(c.simulation.dt, 0.00032275, epsilon = 5e-9);
        assert_relative_eq!(c.simulation.dtout, 0.002582, epsilon = 5e-7);
        assert_relative_eq!(c.simulation.duration, 0.2582, epsilon = 5e-5);
        let p = c.pivot.as_ref().unwrap();
        assert_relative_eq!(p.xbbh, 0.3233, epsilon = 5e-5);
        assert_eq!(p.thabpr, -15.0);
        // The pivot is the same hook point, 19.308 ft aft of the nose and 2.283 ft above the
        // centreline, in 101 and 104 (BRIEF §3).
        for r in ["101", "104"] {
            let c = builtin(r).unwrap();
            let p = c.pivot.unwrap();
            assert_relative_eq!(c.store.xcg + p.xbbh, 19.308, epsilon = 1e-9);
            assert_relative_eq!(p.zbbh - c.store.zcg, 2.283, epsilon = 1e-9);
        }
    }

    #[test]
    fn scaled_cases_are_identified() {
        let s = Scaling::new(Law::Heavy, REPORT_LAMBDA, 0.3, 1.0).unwrap();
        assert_eq!(
            identify(&builtin("101").unwrap().to_model(&s).unwrap()),
            Some("202")
        );
        assert_eq!(
            identify(&builtin("104").unwrap().to_model(&s).unwrap()),
            Some("206")
        );
        assert_eq!(
            identify(&builtin("102").unwrap().to_model(&s).unwrap()),
            Some("203")
        );
        let s1 = Scaling::new(Law::Heavy, REPORT_LAMBDA, 1.0, 1.0).unwrap();
        assert_eq!(
            identify(&builtin("101").unwrap().to_model(&s1).unwrap()),
            Some("201")
        );
        let s2 = Scaling::new(Law::Heavy, 0.05, 0.3, 1.0).unwrap();
        assert_eq!(
            identify(&builtin("101").unwrap().to_model(&s2).unwrap()),
            None
        );
        assert_eq!(identify(&builtin("103").unwrap()), Some("103"));
    }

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

    #[test]
    fn toml_round_trip_of_every_builtin() {
        for r in builtin_runs() {
            let c = builtin(r).unwrap();
            let text = c.to_toml();
            let back = Case::from_toml(&text, Path::new("mem.toml")).unwrap();
            assert_eq!(back, c, "{text}");
        }
    }

    #[test]
    fn units_in_case_files() {
        let text = builtin("101")
            .unwrap()
            .to_toml()
            .replace("XCG = 14.458", "XCG = \"173.496 in\"");
        let c = Case::from_toml(&text, Path::new("x.toml")).unwrap();
        assert_relative_eq!(c.store.xcg, 14.458, epsilon = 1e-12);
    }

    fn err_of(text: &str) -> String {
        Case::from_toml(text, Path::new("bad.toml"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn malformed_case_files_name_file_and_line() {
        let good = builtin("101").unwrap().to_toml();
        let line_of = |needle: &str| good.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
        let e = err_of(&good.replace("WT = 1611.0", "WT = -3"));
        assert!(
            e.contains("bad.toml")
                && e.contains(&format!("line {}", line_of("WT")))
                && e.contains("greater than 0"),
            "{e}"
        );
        let e = err_of(&good.replace("XCG = 14.458", "XCG = \"14.458 furlongs\""));
        assert!(
            e.contains(&format!("line {}", line_of("XCG"))) && e.contains("furlongs"),
            "{e}"
        );
        let e = err_of(&good.replace("WT = 1611.0", "WT = 1611.0\nWEIGHT = 3"));
        assert!(e.contains("WEIGHT"), "{e}");
        let e = err_of(&good.replace("[store]\n", "[store\n"));
        assert!(e.contains("line"), "{e}");
        let e = err_of(&good.replace("TO = 0.25", "TO = 0.2"));
        assert!(
            e.contains("FROM (0.25) must equal the previous segment's TO (0.2)"),
            "{e}"
        );
        let e = err_of(&good.replace("DTOUT = 0.01", "DTOUT = 0.0107"));
        assert!(e.contains("whole multiple of DT"), "{e}");
        let e = err_of(&good.replace("H = 5000.0", "H = 90000.0"));
        assert!(e.contains("outside the 1976 standard atmosphere"), "{e}");
        let e = err_of(&good.replace(
            "[store]",
            "[scale]\nLAW = \"heavy\"\nLAMBDA = \"0/15\"\nQRATIO = 0.3\n\n[store]",
        ));
        assert!(e.contains("greater than 0"), "{e}");
        let e = err_of(&good.replace(
            "[store]",
            "[scale]\nLAW = \"weightless\"\nLAMBDA = \"1/15\"\nQRATIO = 0.3\n\n[store]",
        ));
        assert!(e.contains("weightless"), "{e}");
        let e = err_of("run = \"x\"\n");
        assert!(e.contains("missing field"), "{e}");
    }
}
