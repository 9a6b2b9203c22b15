//! The store and its carriage: mass properties and reference lengths ([`Store`]), the pivot
//! restraint ([`Pivot`]), the ejector and its force law ([`Ejector`]), and the aerodynamic
//! model that drives the store ([`Aero`]).
use super::quantity;
use freedrop_shared::scaling::EjectorSegment;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which aerodynamic model drives the store.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum AeroModel {
    /// Viscous crossflow with the Munk couple, from the geometry (conventions §4).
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
    #[serde(default = "default_ca0", deserialize_with = "quantity::number")]
    pub ca0: f64,
    /// The database file for MODEL = "TABLE" (relative to the case file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<PathBuf>,
}

/// CA0 for the finless tank near Mach 0.9: conventions §4 gives "of order 0.1–0.3"; 0.2 is the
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
    #[serde(deserialize_with = "quantity::area_pos")]
    pub s: f64,
    /// XLL, rolling-moment reference length, ft.
    #[serde(deserialize_with = "quantity::length_pos")]
    pub xll: f64,
    /// XLM, pitching-moment reference length, ft.
    #[serde(deserialize_with = "quantity::length_pos")]
    pub xlm: f64,
    /// XLN, yawing-moment reference length, ft.
    #[serde(deserialize_with = "quantity::length_pos")]
    pub xln: f64,
    /// WT, weight, lb.
    #[serde(deserialize_with = "quantity::weight_pos")]
    pub wt: f64,
    /// XCG, cg station aft of the nose, ft.
    #[serde(deserialize_with = "quantity::length")]
    pub xcg: f64,
    /// ZCG, cg offset from the body centreline, positive down, ft.
    #[serde(default, deserialize_with = "quantity::length")]
    pub zcg: f64,
    /// IXX, roll moment of inertia, slug·ft² (not in Table 1).
    #[serde(
        default,
        deserialize_with = "quantity::inertia_pos_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub ixx: Option<f64>,
    /// IYY, pitch moment of inertia, slug·ft².
    #[serde(deserialize_with = "quantity::inertia_pos")]
    pub iyy: f64,
    /// IZZ, yaw moment of inertia, slug·ft² (not in Table 1).
    #[serde(
        default,
        deserialize_with = "quantity::inertia_pos_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub izz: Option<f64>,
    /// IXY product of inertia, slug·ft².
    #[serde(
        default,
        deserialize_with = "quantity::inertia",
        skip_serializing_if = "is_zero"
    )]
    pub ixy: f64,
    /// IXZ product of inertia, slug·ft².
    #[serde(
        default,
        deserialize_with = "quantity::inertia",
        skip_serializing_if = "is_zero"
    )]
    pub ixz: f64,
    /// IYZ product of inertia, slug·ft².
    #[serde(
        default,
        deserialize_with = "quantity::inertia",
        skip_serializing_if = "is_zero"
    )]
    pub iyz: f64,
    /// CLP, roll-damping derivative, per rad.
    #[serde(
        default,
        deserialize_with = "quantity::number_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub clp: Option<f64>,
    /// CMQ, pitch-damping derivative, per rad.
    #[serde(deserialize_with = "quantity::number")]
    pub cmq: f64,
    /// CNR, yaw-damping derivative, per rad.
    #[serde(
        default,
        deserialize_with = "quantity::number_opt",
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
    #[serde(deserialize_with = "quantity::length")]
    pub xbbh: f64,
    /// YBBH, cg relative to the pivot, body Y, ft.
    #[serde(
        default,
        deserialize_with = "quantity::length",
        skip_serializing_if = "is_zero"
    )]
    pub ybbh: f64,
    /// ZBBH, cg relative to the pivot, body Z (down), ft.
    #[serde(deserialize_with = "quantity::length")]
    pub zbbh: f64,
    /// THABP at which the pivot releases the store, deg (the report's −15°).
    #[serde(rename = "THABPR", deserialize_with = "quantity::angle")]
    pub thabpr: f64,
}

/// The ejector: station, stroke and force law (conventions §3).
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
    #[serde(deserialize_with = "quantity::length")]
    xfe: f64,
    #[serde(deserialize_with = "quantity::length_pos")]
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
        let mut prev: Option<f64> = None;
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
            if let Some(to) = prev
                && (s.from - to).abs() > 1e-9 * self.stroke
            {
                return Err(format!(
                    "ejector LAW segment {}: FROM ({}) must equal the previous segment's TO ({to})",
                    i + 1,
                    s.from,
                ));
            }
            prev = Some(s.to);
        }
        if first.from.abs() > 1e-9 * self.stroke {
            return Err(format!(
                "ejector LAW must start at zero stroke (FROM = {})",
                first.from
            ));
        }
        let end = prev.unwrap_or(first.to);
        if (end - self.stroke).abs() > 1e-6 * self.stroke {
            return Err(format!(
                "ejector LAW ends at {end} ft but STROKE is {} ft",
                self.stroke
            ));
        }
        Ok(())
    }
}
