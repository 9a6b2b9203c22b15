//! Cases: a store, its carriage and ejector, the flight condition and the simulation settings —
//! the fields of Table 1 plus what the report states in its text (conventions §3). This file is the
//! case itself, its loading from a TOML file and its validation; its parts are beside it:
//!
//! - [`store`]: mass properties, pivot, ejector and aerodynamic model of the store;
//! - [`flight`]: the flight condition and the free stream the case runs in;
//! - [`sensors`]: the instrumentation (accelerometer location, sensor points, part models);
//! - [`geometry`]: the body of revolution, and Figure 2's 600-gal tank;
//! - [`model_scale`]: a model-scale case's law and the mapping between full and model scale;
//! - [`runs`]: the built-in runs of Table 1; [`table1`]: the check of the printed Table 1;
//! - [`quantity`]: case-file quantities with units (`"141.05 in"`) and ratios (`"1/15"`);
//! - [`ranges`]: the physical range of every field, checked when a case file is loaded;
//! - [`args`]: the `--run N` / `--case FILE.toml` arguments both binaries take.
//!
//! Built-in cases are named by run number: 101–104 are typed in from Table 1; 201–206 are made
//! from 101–104 by the heavy law (never typed in: [`builtin`]); 301–306 are 201–206 with their
//! results re-scaled to full scale. Any case can also be read from a TOML file
//! (`docs/case-file.md` is the schema; `examples/cases/` has examples).
pub mod args;
pub mod flight;
pub mod geometry;
pub mod model_scale;
pub mod quantity;
pub mod ranges;
pub mod runs;
pub mod sensors;
pub mod store;
pub mod table1;

pub use args::CaseArgs;
pub use flight::{Flight, FreeStream};
pub use geometry::{Geometry, SHAPES};
pub use model_scale::ModelScale;
pub use runs::{REPORT_LAMBDA, builtin, builtin_runs, identify};
pub use sensors::{AccelLocation, SensorModel, SensorPoint, Sensors};
pub use store::{Aero, AeroModel, DEFAULT_CA0, Ejector, Pivot, Store};

use freedrop_shared::atmosphere::{self, AltitudeOutOfRange};
use freedrop_shared::scaling::ScalingError;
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

/// The shortest integration step DT a case takes, s.
pub const MIN_DT: f64 = 1e-7;
/// The longest integration step DT a case takes, s.
pub const MAX_DT: f64 = 1.0;
/// The most integration steps one simulation takes (DURATION / DT, or `freedrop-hil sim
/// --duration` / DT): 10,000,000.
pub const MAX_STEPS: f64 = 1e7;

/// Integration and output steps and duration, at the case's own scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "UPPERCASE")]
pub struct Simulation {
    /// DT, integration time step, s.
    #[serde(deserialize_with = "quantity::time_pos")]
    pub dt: f64,
    /// DTOUT, output time step, s.
    #[serde(deserialize_with = "quantity::time_pos")]
    pub dtout: f64,
    /// Simulated time, s.
    #[serde(deserialize_with = "quantity::time_pos")]
    pub duration: f64,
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
    /// A command was given neither a run nor a case file.
    #[error("give --run N or --case FILE.toml")]
    NotNamed,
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
        ranges::check(&case).map_err(|e| CaseError::at(text, path, &e))?;
        Ok(case)
    }

    /// The case as TOML, in the file format `from_toml` reads.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise case: {e}\n"))
    }

    /// Cross-field checks that the field parsers cannot make.
    pub fn validate(&self) -> Result<(), String> {
        let sim = &self.simulation;
        if !(MIN_DT..=MAX_DT).contains(&sim.dt) {
            return Err(format!(
                "simulation: DT ({:e} s) must be from {MIN_DT:e} s to {MAX_DT} s",
                sim.dt
            ));
        }
        let steps = sim.duration / sim.dt;
        if !steps.is_finite() || steps > MAX_STEPS {
            return Err(format!(
                "simulation: DURATION / DT ({} s / {} s) is {steps:.3e} integration steps, above the limit of {MAX_STEPS:.0}",
                sim.duration, sim.dt
            ));
        }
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
}

impl CaseError {
    /// A field of `text` (the file at `path`) out of its range: at its line when it is found.
    pub fn at(text: &str, path: &Path, e: &ranges::RangeError) -> CaseError {
        match ranges::locate(text, e) {
            Some(offset) => {
                let (line, column) = line_column(text, offset);
                CaseError::Parse {
                    path: path.into(),
                    line,
                    column,
                    message: e.to_string(),
                }
            }
            None => CaseError::Invalid {
                path: path.into(),
                message: e.to_string(),
            },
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

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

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

    /// DT within its range and DURATION / DT within MAX_STEPS (DT = 1e-12 ran without end).
    #[test]
    fn steps_are_bounded() {
        let mut c = builtin("101").unwrap();
        assert!(c.validate().is_ok());
        c.simulation.dt = 1e-12;
        c.simulation.dtout = 1e-12;
        assert_eq!(
            c.validate().unwrap_err(),
            "simulation: DT (1e-12 s) must be from 1e-7 s to 1 s"
        );
        c.simulation.dt = 1e-6;
        c.simulation.dtout = 1e-6;
        c.simulation.duration = 100.0;
        let e = c.validate().unwrap_err();
        assert!(
            e.contains("1.000e8 integration steps, above the limit of 10000000"),
            "{e}"
        );
        c.simulation.duration = 10.0;
        assert!(c.validate().is_ok());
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
