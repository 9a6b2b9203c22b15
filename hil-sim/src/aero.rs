//! Aerodynamics of the store: static force and moment coefficients about the cg at the store's
//! own wind-relative state (Eqs. 11–16; no aircraft flow field). Damping (CMQ …) is added by
//! the equations of motion through `shared::coefficients` (Eq. 18).
//!
//! Two models behind one trait:
//! - [`Crossflow`]: the viscous-crossflow method for a finless body of revolution (Allen &
//!   Perkins, extended to high angles by Jorgensen, NASA TR R-474, 1977), built from the
//!   geometry (conventions §4);
//! - [`Table`]: a tabulated database — CSV of ALPHAS (deg), CA, CN, CLM about the cg.
//!
//! Both work in aeroballistic form: the total angle of attack αt ∈ [0°, 180°] between X_B and
//! the wind-relative velocity, the normal force in the crossflow plane, and the moment about
//! the axis normal to it; the body-axis CN, CY, CLM, CLN follow from the crossflow direction
//! (the odd/even symmetries of the pitch-plane α to 360° come out of this automatically).
use crate::geometry::{BodyProperties, properties};
use freedrop_ground::case::Geometry;
use freedrop_shared::coefficients::Coefficients;
use nalgebra::Vector3;
use std::path::Path;

/// A source of static aerodynamic coefficients.
pub trait Aerodynamics: Send + Sync {
    /// Coefficients about the cg (CA, CY, CN, CLL, CLM, CLN; damping excluded) for a body
    /// moving through the air at `v_bbw` (UBBW, VBBW, WBBW; body axes, ft/s) at Mach `mach`.
    fn coefficients(&self, v_bbw: &Vector3<f64>, mach: f64) -> Coefficients<f64> {
        let v = v_bbw.norm();
        if v <= 0.0 {
            return Coefficients::default();
        }
        let alpha_t = (v_bbw.x / v).clamp(-1.0, 1.0).acos();
        let cross = (v_bbw.y * v_bbw.y + v_bbw.z * v_bbw.z).sqrt();
        // The crossflow direction (n_y, n_z); undefined at zero crossflow, where the normal
        // force and moment vanish anyway.
        let (ny, nz) = if cross > 1e-12 * v {
            (v_bbw.y / cross, v_bbw.z / cross)
        } else {
            (0.0, 1.0)
        };
        let a = self.aeroballistic(alpha_t, mach);
        Coefficients {
            ca: a.ca,
            // The normal force opposes the crossflow motion; CN is positive up (−Z_B).
            cy: -a.cn * ny,
            cn: a.cn * nz,
            cll: 0.0,
            // The moment is about n̂ × x̂ = (0, n_z, −n_y); the axial force acting on a line
            // ZCG above the cg adds My = (−ZCG)·Fx, whatever the crossflow plane.
            clm: a.cm * nz + self.axial_arm() * a.ca,
            cln: -a.cm * ny,
        }
    }

    /// ZCG/lref: the axial force's pitching-moment arm per unit CA (its line of action is the
    /// centreline, −ZCG below the cg). Zero for a table, whose CLM is about the cg as measured.
    fn axial_arm(&self) -> f64 {
        0.0
    }

    /// Aeroballistic coefficients at total angle of attack `alpha_t` (rad, 0..π).
    fn aeroballistic(&self, alpha_t: f64, mach: f64) -> Aeroballistic;
}

/// Coefficients in the crossflow plane.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Aeroballistic {
    /// Axial force, positive aft.
    pub ca: f64,
    /// Normal force in the crossflow plane, positive against the crossflow motion.
    pub cn: f64,
    /// Moment about the cg, positive when it increases αt (nose-up for pure pitch).
    pub cm: f64,
}

/// No aerodynamic loads (closed-form checks).
pub struct NoAero;

impl Aerodynamics for NoAero {
    fn aeroballistic(&self, _: f64, _: f64) -> Aeroballistic {
        Aeroballistic::default()
    }
}

/// Crossflow drag coefficient of a circular cylinder against crossflow Mach number M·sin α:
/// the polynomial values of a public missile aerodynamics code as conventions §4 quotes them
/// (1.20 up to 0.2, then 1.22, 1.27, 1.36, 1.49, 1.67, 1.77, 1.78, 1.77 at 0.3 … 1.0); linear
/// between, constant beyond 1.0.
pub const CDN_TABLE: [(f64, f64); 10] = [
    (0.0, 1.20),
    (0.2, 1.20),
    (0.3, 1.22),
    (0.4, 1.27),
    (0.5, 1.36),
    (0.6, 1.49),
    (0.7, 1.67),
    (0.8, 1.77),
    (0.9, 1.78),
    (1.0, 1.77),
];

/// Crossflow drag proportionality factor η (finite-length cylinder / infinite cylinder)
/// against fineness ratio l/d: Jorgensen, NASA TR R-474 (1977), as conventions §4 quotes it.
pub const ETA_TABLE: [(f64, f64); 3] = [(4.14, 0.613), (5.48, 0.632), (10.5, 0.687)];

/// Linear interpolation in a table of (x, y), held constant outside it.
fn interp(t: &[(f64, f64)], x: f64) -> f64 {
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else {
        return f64::NAN;
    };
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    // first.0 < x < last.0: 1 ≤ i < t.len()
    let i = t.partition_point(|p| p.0 <= x).max(1);
    match t.get(i - 1..=i) {
        Some(&[(x0, y0), (x1, y1)]) => y0 + (y1 - y0) * (x - x0) / (x1 - x0),
        _ => last.1,
    }
}

/// Cdn at crossflow Mach number `mc`.
pub fn cdn(mc: f64) -> f64 {
    interp(&CDN_TABLE, mc)
}

/// η at fineness ratio `fineness`.
pub fn eta(fineness: f64) -> f64 {
    interp(&ETA_TABLE, fineness)
}

/// The viscous-crossflow model of a finless body of revolution (conventions §4; Jorgensen's
/// body-alone form, "Jorgensen Eq. 2.12" as AeroSandbox's `fuselage_aerodynamics.py` writes it):
///
/// - CN = (Sb/S)·sin 2α·cos(α/2) + η·Cdn(M sin α)·(Sp/S)·sin²α, the crossflow part acting at
///   the planform centroid xc;
/// - a potential (Munk) couple [(Vol − Sb·(l − xm))/(S·lref)]·sin 2α·cos(α/2) — for a closed
///   body (Sb = 0) proportional to the volume;
/// - CA = CA0·cos α.
///
/// The formulas hold to 90°; past it the body flies tail first and is evaluated, by its
/// fore-aft mirror image, at 180° − α (the couple changes sign, the crossflow force still acts
/// at the real centroid), which is exact for this symmetric tank and continuous at 90° for any
/// body. Moments are about the cg at (XCG, ZCG): the normal force acts on the centreline at xc,
/// the axial force on the centreline.
pub struct Crossflow {
    body: BodyProperties,
    s: f64,
    lref: f64,
    xcg: f64,
    zcg: f64,
    ca0: f64,
    eta: f64,
}

impl Crossflow {
    /// The model of a body, with reference area `s`, pitch reference length `lref`, cg at
    /// station `xcg` aft of the nose and `zcg` below the centreline (ft), and CA0.
    pub fn new(geometry: &Geometry, s: f64, lref: f64, xcg: f64, zcg: f64, ca0: f64) -> Self {
        let body = properties(geometry);
        Crossflow {
            body,
            s,
            lref,
            xcg,
            zcg,
            ca0,
            eta: eta(body.fineness()),
        }
    }

    /// The body's integral properties.
    pub fn body(&self) -> &BodyProperties {
        &self.body
    }

    /// η used.
    pub fn eta(&self) -> f64 {
        self.eta
    }
}

impl Aerodynamics for Crossflow {
    fn aeroballistic(&self, alpha_t: f64, mach: f64) -> Aeroballistic {
        let b = &self.body;
        let (sa, ca) = alpha_t.sin_cos();
        // Past 90° the mirror image flies at 180° − αt; a ∈ [0, π/2] is its angle.
        let forward = alpha_t <= std::f64::consts::FRAC_PI_2;
        let a = if forward {
            alpha_t
        } else {
            std::f64::consts::PI - alpha_t
        };
        let shape = (2.0 * a).sin() * (a / 2.0).cos();
        // The base of the body as the flow sees it: the real base flying forward, the nose
        // (area zero for a pointed nose) flying backward.
        let (sb, l_minus_xm) = if forward {
            (b.base_area, b.length - self.xcg)
        } else {
            (0.0, self.xcg)
        };
        let cn_potential = sb / self.s * shape;
        let cn_viscous = self.eta * cdn(mach * sa) * b.planform_area / self.s * sa * sa;
        // Munk couple about the reference (Jorgensen Eq. 2.12's first term), mirrored past 90°.
        let couple = (b.volume - sb * l_minus_xm) / (self.s * self.lref) * shape;
        let couple = if forward { couple } else { -couple };
        // The crossflow force acts at the planform centroid; for pure pitch (crossflow along
        // +Z_B) a normal force CN up at x = XCG − xc forward of the cg pitches the nose up.
        let cm_viscous = cn_viscous * (self.xcg - b.planform_centroid) / self.lref;
        Aeroballistic {
            ca: self.ca0 * ca,
            cn: cn_potential + cn_viscous,
            cm: couple + cm_viscous,
        }
    }

    fn axial_arm(&self) -> f64 {
        self.zcg / self.lref
    }
}

/// Errors reading a database.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// The file could not be read.
    #[error("cannot read aero table {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A malformed row or column.
    #[error("aero table {path}, line {line}: {message}")]
    Bad {
        /// File.
        path: String,
        /// 1-based line.
        line: u64,
        /// What.
        message: String,
    },
}

/// A tabulated database: rows of ALPHAS (deg), CA, CN, CLM — pitch-plane coefficients,
/// linear in α between rows. It must cover 0°–180°; values outside are ignored (the
/// aeroballistic form supplies the rest of 0–360° by symmetry: CN and CLM odd, CA even).
/// CLM is about the centreline point at the cg's station; a cg off the centreline (ZCG) adds
/// the axial force's moment, as for the crossflow model ([`Table::with_axial_arm`]).
pub struct Table {
    alpha: Vec<f64>,
    ca: Vec<f64>,
    cn: Vec<f64>,
    cm: Vec<f64>,
    axial_arm: f64,
}

impl Table {
    /// Read a CSV with headers ALPHAS, CA, CN, CLM (any order, other columns ignored).
    pub fn from_csv(path: &Path) -> Result<Table, TableError> {
        use freedrop_ground::columns::{Cells, position, read_columns};
        let p = path.display().to_string();
        let bad = |line: u64, message: String| TableError::Bad {
            path: p.clone(),
            line,
            message,
        };
        std::fs::File::open(path).map_err(|source| TableError::Io {
            path: p.clone(),
            source,
        })?;
        const NAMES: [&str; 4] = ["ALPHAS", "CA", "CN", "CLM"];
        let word = |a: f64, last: f64| format!("ALPHAS must increase ({a} after {last})");
        let cols = read_columns(
            path,
            |head| {
                NAMES
                    .iter()
                    .map(|&name| position(head, name).ok_or(format!("missing column {name}")))
                    .collect()
            },
            Cells::Finite(Some(&word)),
        )
        .map_err(|e| bad(e.line.unwrap_or(0), e.message))?
        .cols;
        let rows: Vec<[f64; 4]> = match cols.as_slice() {
            [a, b, c, d] => a
                .iter()
                .zip(b)
                .zip(c)
                .zip(d)
                .map(|(((&a, &b), &c), &d)| [a, b, c, d])
                .collect(),
            _ => Vec::new(),
        };
        let t = Table::from_rows(&rows);
        let (lo, hi) = (
            t.alpha.first().copied().unwrap_or(f64::NAN),
            t.alpha.last().copied().unwrap_or(f64::NAN),
        );
        if !(lo <= 0.0 && hi >= 180.0) {
            return Err(bad(
                0,
                format!("ALPHAS must cover 0 to 180 deg (covers {lo} to {hi})"),
            ));
        }
        Ok(t)
    }

    /// A table from rows of (ALPHAS deg, CA, CN, CLM), ALPHAS increasing.
    pub fn from_rows(rows: &[[f64; 4]]) -> Table {
        Table {
            alpha: rows.iter().map(|r| r[0]).collect(),
            ca: rows.iter().map(|r| r[1]).collect(),
            cn: rows.iter().map(|r| r[2]).collect(),
            cm: rows.iter().map(|r| r[3]).collect(),
            axial_arm: 0.0,
        }
    }

    /// Set ZCG/lref, the axial force's moment arm (see [`Aerodynamics::coefficients`]).
    pub fn with_axial_arm(mut self, zcg_over_lref: f64) -> Table {
        self.axial_arm = zcg_over_lref;
        self
    }

    /// Tabulate any model in the pitch plane at `mach`, every `step_deg` from 0 to 180.
    pub fn sample(model: &dyn Aerodynamics, mach: f64, step_deg: f64) -> Table {
        let n = (180.0 / step_deg).round() as usize;
        let rows: Vec<[f64; 4]> = (0..=n)
            .map(|i| {
                let a = (i as f64 * step_deg).min(180.0);
                let k = model.aeroballistic(a.to_radians(), mach);
                [a, k.ca, k.cn, k.cm]
            })
            .collect();
        Table::from_rows(&rows)
    }

    fn at(&self, col: &[f64], a_deg: f64) -> f64 {
        let i = self
            .alpha
            .partition_point(|&x| x <= a_deg)
            .clamp(1, self.alpha.len().saturating_sub(1).max(1));
        match (self.alpha.get(i - 1..=i), col.get(i - 1..=i)) {
            (Some(&[x0, x1]), Some(&[c0, c1])) => c0 + (c1 - c0) * (a_deg - x0) / (x1 - x0),
            // a table of fewer than two angles (`from_rows` is given at least two)
            _ => col.first().copied().unwrap_or(f64::NAN),
        }
    }
}

impl Aerodynamics for Table {
    fn aeroballistic(&self, alpha_t: f64, _mach: f64) -> Aeroballistic {
        let a = alpha_t.to_degrees();
        Aeroballistic {
            ca: self.at(&self.ca, a),
            cn: self.at(&self.cn, a),
            cm: self.at(&self.cm, a),
        }
    }

    fn axial_arm(&self) -> f64 {
        self.axial_arm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    fn tank_101() -> Crossflow {
        Crossflow::new(&Geometry::tank_600_gal(), 5.796, 2.717, 14.458, -0.1, 0.2)
    }

    fn pitch(model: &dyn Aerodynamics, alpha_deg: f64) -> Coefficients<f64> {
        let a = alpha_deg.to_radians();
        model.coefficients(&(Vector3::new(a.cos(), 0.0, a.sin()) * 900.0), 0.9)
    }

    #[test]
    fn tables_interpolate() {
        assert_eq!(cdn(0.1), 1.20);
        assert_relative_eq!(cdn(0.45), 1.315, epsilon = 1e-12);
        assert_eq!(cdn(1.5), 1.77);
        // the tank's l/d = 7.97: between 5.48 and 10.5
        assert_relative_eq!(
            eta(7.97),
            0.632 + (7.97 - 5.48) / (10.5 - 5.48) * 0.055,
            epsilon = 1e-12
        );
    }

    #[test]
    fn closed_forms_at_zero_and_ninety() {
        let m = tank_101();
        let k0 = pitch(&m, 0.0);
        assert_relative_eq!(k0.ca, 0.2, epsilon = 1e-12);
        assert_eq!((k0.cn, k0.cy), (0.0, 0.0));
        // At 90°: all crossflow, Cdn at M·1, η·Cdn·Sp/S; no couple; moment arm XCG − xc.
        let b = *m.body();
        let k90 = pitch(&m, 90.0);
        let cn = m.eta() * cdn(0.9) * b.planform_area / 5.796;
        assert_relative_eq!(k90.cn, cn, max_relative = 1e-12);
        assert_relative_eq!(
            k90.clm,
            cn * (14.458 - b.planform_centroid) / 2.717,
            max_relative = 1e-9
        );
        assert!(k90.ca.abs() < 1e-12);
        // 45°: the Munk couple Vol/(S·l)·sin 90°·cos 22.5° adds to the crossflow moment.
        let k45 = pitch(&m, 45.0);
        let munk = b.volume / (5.796 * 2.717) * (22.5f64).to_radians().cos();
        let cnv = m.eta() * cdn(0.9 * 45f64.to_radians().sin()) * b.planform_area / 5.796 * 0.5;
        let ca = 0.2 * 45f64.to_radians().cos();
        assert_relative_eq!(
            k45.clm,
            munk + cnv * (14.458 - b.planform_centroid) / 2.717 - 0.1 * ca / 2.717,
            max_relative = 1e-12
        );
        let _ = (k0.clm, -0.1 * 0.2 / 2.717);
    }

    #[test]
    fn continuous_over_360_and_symmetric() {
        // On the centreline (ZCG = 0) the pitching moment is odd in α; the 1/4-full tank's cg
        // 0.1 ft above the centreline adds the axial force's moment, even in α (checked below).
        let m = Crossflow::new(&Geometry::tank_600_gal(), 5.796, 2.717, 14.458, 0.0, 0.2);
        let off = tank_101();
        let mut prev = pitch(&m, 0.0);
        let n = 36000;
        for i in 1..=n {
            let a = i as f64 * 360.0 / n as f64;
            let k = pitch(&m, a);
            // continuity: no jump larger than the slope allows over 0.01°
            for (x, y) in [(k.ca, prev.ca), (k.cn, prev.cn), (k.clm, prev.clm)] {
                assert!((x - y).abs() < 0.01, "jump at {a}°: {y} → {x}");
            }
            // odd/even symmetry in α: CN, CLM odd; CA even
            let neg = pitch(&m, -a);
            assert_relative_eq!(neg.cn, -k.cn, epsilon = 1e-12);
            assert_relative_eq!(neg.clm, -k.clm, epsilon = 1e-12);
            assert_relative_eq!(neg.ca, k.ca, epsilon = 1e-12);
            // ZCG = −0.1: the axial force on the centreline 0.1 ft below the cg, My = z·Fx.
            let ko = pitch(&off, a);
            assert_relative_eq!(ko.clm - k.clm, -0.1 * k.ca / 2.717, epsilon = 1e-12);
            prev = k;
        }
    }

    #[test]
    fn fore_aft_symmetry_of_the_symmetric_tank() {
        // With the cg at mid-length and on the centreline, the tank flying tail first at
        // 180° − α sees the same normal force, the opposite axial force and the opposite moment.
        let g = Geometry::tank_600_gal();
        let mid = freedrop_ground::case::Geometry::length(&g) / 2.0;
        let m = Crossflow::new(&g, 5.796, 2.717, mid, 0.0, 0.2);
        for a in [5.0, 20.0, 45.0, 70.0, 89.0] {
            let k = m.aeroballistic(f64::to_radians(a), 0.9);
            let r = m.aeroballistic(f64::to_radians(180.0 - a), 0.9);
            assert_relative_eq!(r.cn, k.cn, max_relative = 1e-12);
            assert_relative_eq!(r.ca, -k.ca, epsilon = 1e-12);
            assert_relative_eq!(r.cm, -k.cm, epsilon = 1e-12);
        }
    }

    #[test]
    fn aeroballistic_resolution_in_sideslip() {
        // A yawed body of revolution is the pitched one rotated: sideslip only (cg on the
        // centreline, so the body is truly axisymmetric).
        let m = Crossflow::new(&Geometry::tank_600_gal(), 5.796, 2.717, 14.458, 0.0, 0.2);
        let b = 20f64.to_radians();
        let k = m.coefficients(&(Vector3::new(b.cos(), b.sin(), 0.0) * 900.0), 0.9);
        let p = pitch(&m, 20.0);
        assert_relative_eq!(k.cy, -p.cn, max_relative = 1e-12);
        assert_relative_eq!(k.cln, -p.clm, max_relative = 1e-12);
        assert!(k.cn.abs() < 1e-12 && k.clm.abs() < 1e-12);
        // Combined α and β: the normal-force magnitude depends only on the total angle.
        let v = Vector3::new(1.0, 0.3, 0.4);
        let k = m.coefficients(&v, 0.9);
        let at = (1.0 / v.norm()).acos().to_degrees();
        let p = pitch(&m, at);
        assert_relative_eq!(
            (k.cy * k.cy + k.cn * k.cn).sqrt(),
            p.cn,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            (k.clm * k.clm + k.cln * k.cln).sqrt(),
            p.clm.abs(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn unstable_tank_with_aft_cg() {
        // The 1/4-full tank with its aft cg is statically unstable (it tumbles), the full tank
        // with its cg near mid-length much less so.
        let aft = tank_101();
        let mid = Crossflow::new(&Geometry::tank_600_gal(), 5.796, 2.717, 11.083, -0.125, 0.2);
        assert!(pitch(&aft, 5.0).clm > 0.0 && pitch(&mid, 5.0).clm > 0.0);
        // At high angles the crossflow force, 3.6 ft ahead of the aft cg and 0.25 ft ahead of
        // the full tank's, makes the difference.
        assert!(pitch(&aft, 60.0).clm > 2.0 * pitch(&mid, 60.0).clm);
        assert!(pitch(&aft, 90.0).clm > 10.0 * pitch(&mid, 90.0).clm);
    }

    #[test]
    fn sampled_table_reproduces_the_model() {
        let m = tank_101();
        let t = Table::sample(&m, 0.9, 0.25).with_axial_arm(-0.1 / 2.717);
        for a in [0.0, 13.3, 47.9, 90.0, 133.0, 179.9, 200.0, 300.0] {
            let x = pitch(&m, a);
            let y = pitch(&t, a);
            assert_relative_eq!(x.cn, y.cn, epsilon = 2e-3);
            assert_relative_eq!(x.clm, y.clm, epsilon = 2e-3);
            assert_relative_eq!(x.ca, y.ca, epsilon = 1e-4);
        }
        let _ = PI;
    }

    #[test]
    fn table_csv_errors_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, "ALPHAS,CA,CN,CLM\n0,0.2,0,0\n90,0,x,1\n180,-0.2,0,0\n").unwrap();
        let e = Table::from_csv(&p).err().unwrap().to_string();
        assert!(
            e.contains("t.csv") && e.contains("line 3") && e.contains("CN"),
            "{e}"
        );
        std::fs::write(&p, "ALPHAS,CA,CLM\n0,0.2,0\n").unwrap();
        assert!(
            Table::from_csv(&p)
                .err()
                .unwrap()
                .to_string()
                .contains("missing column CN")
        );
        std::fs::write(&p, "ALPHAS,CA,CN,CLM\n0,0.2,0,0\n90,0,1,1\n").unwrap();
        assert!(
            Table::from_csv(&p)
                .err()
                .unwrap()
                .to_string()
                .contains("cover 0 to 180")
        );
        std::fs::write(&p, "ALPHAS,CA,CN,CLM\n0,0.2,0,0\n90,0,1,1\n180,-0.2,0,0\n").unwrap();
        assert!(Table::from_csv(&p).is_ok());
    }
}
