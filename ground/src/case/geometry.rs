//! The store's body of revolution ([`Geometry`]: radius against station), and Figure 2's
//! 600-gal tank, the shape a case file can name ([`SHAPES`]).
use super::quantity;
use serde::{Deserialize, Serialize};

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
    #[serde(default, deserialize_with = "quantity::length_pos_opt")]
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
        let mut prev: Option<f64> = None;
        for (i, p) in self.profile.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite()) || p[1] < 0.0 {
                return Err(format!(
                    "geometry PROFILE point {}: station and radius must be finite, radius ≥ 0",
                    i + 1
                ));
            }
            if prev.is_some_and(|station| p[0] < station) {
                return Err(format!(
                    "geometry PROFILE point {}: stations must not decrease",
                    i + 1
                ));
            }
            prev = Some(p[0]);
        }
        if self.profile.first().is_none_or(|p| p[0] != 0.0) {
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
