//! Integral properties of a body of revolution from its radius profile (piecewise linear):
//! volume, planform area and its centroid, base area, maximum diameter — what the viscous
//! crossflow model needs (Jorgensen, NASA TR R-474, 1977).
use freedrop_ground::case::Geometry;

/// Integral properties of a body of revolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyProperties {
    /// Body length l, ft.
    pub length: f64,
    /// Volume, ft³.
    pub volume: f64,
    /// Planform area Sp (projected side area), ft².
    pub planform_area: f64,
    /// Planform centroid xc, ft aft of the nose.
    pub planform_centroid: f64,
    /// Base area Sb (the area at the last station), ft².
    pub base_area: f64,
    /// Maximum diameter d, ft.
    pub max_diameter: f64,
}

impl BodyProperties {
    /// Fineness ratio l/d.
    pub fn fineness(&self) -> f64 {
        self.length / self.max_diameter
    }
}

/// Exact integrals over the linear segments of the profile.
pub fn properties(g: &Geometry) -> BodyProperties {
    let (mut vol, mut area, mut moment, mut dmax) = (0.0, 0.0, 0.0, 0.0f64);
    for w in g.profile.windows(2) {
        let &[[x0, r0], [x1, r1]] = w else {
            continue;
        };
        let h = x1 - x0;
        // ∫π r² dx for r linear: π h (r0² + r0 r1 + r1²)/3 (a frustum)
        vol += std::f64::consts::PI * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0;
        // ∫2r dx = h (r0 + r1) (a trapezoid), its first moment about the nose ∫2r x dx
        let a = h * (r0 + r1);
        area += a;
        moment += h * h * (r0 + 2.0 * r1) / 3.0 + x0 * a;
        dmax = dmax.max(2.0 * r0.max(r1));
    }
    let rb = g.profile.last().map_or(0.0, |p| p[1]);
    BodyProperties {
        length: g.length(),
        volume: vol,
        planform_area: area,
        planform_centroid: if area > 0.0 { moment / area } else { 0.0 },
        base_area: std::f64::consts::PI * rb * rb,
        max_diameter: dmax,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cylinder_and_cone_closed_forms() {
        let cyl = Geometry {
            profile: vec![[0.0, 1.0], [4.0, 1.0]],
        };
        let p = properties(&cyl);
        assert_relative_eq!(p.volume, std::f64::consts::PI * 4.0, max_relative = 1e-14);
        assert_relative_eq!(p.planform_area, 8.0, max_relative = 1e-14);
        assert_relative_eq!(p.planform_centroid, 2.0, max_relative = 1e-14);
        let cone = Geometry {
            profile: vec![[0.0, 0.0], [3.0, 1.0]],
        };
        let p = properties(&cone);
        assert_relative_eq!(p.volume, std::f64::consts::PI, max_relative = 1e-14);
        assert_relative_eq!(p.planform_area, 3.0, max_relative = 1e-14);
        // a triangle's centroid is 2/3 of the way from its apex
        assert_relative_eq!(p.planform_centroid, 2.0, max_relative = 1e-14);
        assert_relative_eq!(p.base_area, std::f64::consts::PI, max_relative = 1e-14);
    }

    #[test]
    fn the_600_gal_tank_matches_table1() {
        // conventions §3: 21.667 ft long, 2.717 ft diameter, S = 5.796 ft², l/d = 7.97; symmetric,
        // closed (no base).
        let p = properties(&Geometry::tank_600_gal());
        assert_relative_eq!(p.length, 21.667, epsilon = 1e-3);
        assert_relative_eq!(p.max_diameter, 2.7175, epsilon = 1e-4);
        let s = std::f64::consts::PI * p.max_diameter * p.max_diameter / 4.0;
        assert_relative_eq!(s, 5.796, epsilon = 5e-3);
        assert_relative_eq!(p.fineness(), 7.97, epsilon = 0.01);
        assert_relative_eq!(p.planform_centroid, p.length / 2.0, max_relative = 1e-12);
        assert_eq!(p.base_area, 0.0);
        // A blunt ogive-cylinder: its volume lies between the cylinder's and two cones'.
        let cyl = s * p.length;
        assert!(p.volume < cyl && p.volume > 0.6 * cyl, "{}", p.volume / cyl);
    }
}
