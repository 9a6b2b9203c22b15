//! The store as a rigid body: mass, inertia about the cg, reference geometry and damping, the
//! pivot and ejector-foot positions relative to the cg, and the free stream and gravity it
//! flies in — what Eqs. 5–18 need, for the simulator and for the reduction alike. Body axes;
//! slug, ft, s, lb.
use crate::Real;
use crate::coefficients::{Damping, Reference};
use crate::dynamics::{total_force, total_moment, weight};
use nalgebra::{Matrix3, Vector3};

/// The store as a rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody<T> {
    /// Mass, slug.
    pub mass: T,
    /// Inertia tensor about the cg, body axes, slug·ft² ([`RigidBody::inertia_tensor`]).
    pub inertia: Matrix3<T>,
    /// Reference area and lengths.
    pub reference: Reference<T>,
    /// Damping derivatives removed from the moments.
    pub damping: Damping<T>,
    /// TRNIE (Eq. 10).
    pub trnie: Matrix3<T>,
    /// Gravity acting on the store, ft/s².
    pub gg: T,
    /// Free-stream velocity UIIW, ft/s.
    pub uiiw: T,
    /// Free-stream density, slug/ft³.
    pub rho: T,
    /// The cg relative to the pivot point, body axes (XBBH, YBBH, ZBBH), ft.
    pub r_bbh: Option<Vector3<T>>,
    /// The ejector's foot relative to the cg, body axes, ft.
    pub ejector_foot: Option<Vector3<T>>,
    /// Λ (model/full length scale), if the store is a model.
    pub lambda: Option<T>,
}

/// The ejector at carriage: its foot (body axes, relative to the cg), the foot's position and
/// the stroke direction (+Z of the store at carriage), inertial axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EjectorAtCarriage<T> {
    /// The foot relative to the cg, body axes, ft.
    pub foot: Vector3<T>,
    /// The foot at carriage, inertial axes, ft.
    pub p0: Vector3<T>,
    /// The stroke direction, inertial axes.
    pub dir: Vector3<T>,
}

impl<T: Real> EjectorAtCarriage<T> {
    /// The stroke with the cg at `r_i` and attitude `trnbi`: the foot's displacement along
    /// the stroke direction, ft (never negative).
    pub fn stroke(&self, r_i: &Vector3<T>, trnbi: &Matrix3<T>) -> T {
        let foot = r_i + trnbi.transpose() * self.foot;
        self.dir.dot(&(foot - self.p0)).max(T::zero())
    }
}

impl<T: Real> RigidBody<T> {
    /// The inertia tensor from the moments and products of inertia (IXY… as positive
    /// integrals ∫xy dm: the tensor holds them negated).
    pub fn inertia_tensor(ixx: T, iyy: T, izz: T, ixy: T, ixz: T, iyz: T) -> Matrix3<T> {
        Matrix3::new(ixx, -ixy, -ixz, -ixy, iyy, -iyz, -ixz, -iyz, izz)
    }

    /// The non-gravitational force the motion implies, body axes: Eq. 5 less the weight,
    /// Eq. 10, at attitude `trnbi`.
    pub fn force_from_motion(
        &self,
        du: &Vector3<T>,
        w: &Vector3<T>,
        u: &Vector3<T>,
        trnbi: &Matrix3<T>,
    ) -> Vector3<T> {
        total_force(self.mass, du, w, u) - weight(self.mass, self.gg, &(trnbi * self.trnie))
    }

    /// The moment about the cg the rates imply, Eq. 6.
    pub fn moment_from_motion(&self, w: &Vector3<T>, dw: &Vector3<T>) -> Vector3<T> {
        total_moment(&self.inertia, w, dw)
    }

    /// The ejector at carriage, cg at `r0` and attitude `trnbi0`.
    pub fn ejector_at_carriage(
        &self,
        r0: &Vector3<T>,
        trnbi0: &Matrix3<T>,
    ) -> Option<EjectorAtCarriage<T>> {
        self.ejector_foot.map(|foot| EjectorAtCarriage {
            foot,
            p0: r0 + trnbi0.transpose() * foot,
            dir: trnbi0.transpose() * Vector3::z(),
        })
    }

    /// √Λ when `wanted` and the store is a model.
    pub fn sqrt_lambda(&self, wanted: bool) -> Option<T> {
        self.lambda.filter(|_| wanted).map(|l| l.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn body() -> RigidBody<f64> {
        RigidBody {
            mass: 2.0,
            inertia: RigidBody::inertia_tensor(0.1, 0.3, 0.3, 0.0, 0.01, 0.0),
            reference: Reference {
                s: 1.0,
                xll: 1.0,
                xlm: 1.0,
                xln: 1.0,
            },
            damping: Damping::default(),
            trnie: Matrix3::identity(),
            gg: 32.0,
            uiiw: 800.0,
            rho: 0.002,
            r_bbh: None,
            ejector_foot: Some(Vector3::new(0.5, 0.0, -0.25)),
            lambda: Some(0.25),
        }
    }

    #[test]
    fn inertia_holds_products_negated_and_symmetric() {
        let i = RigidBody::inertia_tensor(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
        assert_eq!(i, i.transpose());
        assert_eq!((i[(0, 1)], i[(0, 2)], i[(1, 2)]), (-0.1, -0.2, -0.3));
    }

    #[test]
    fn at_rest_level_the_motion_implies_minus_the_weight() {
        let b = body();
        let z = Vector3::zeros();
        assert_relative_eq!(
            b.force_from_motion(&z, &z, &z, &Matrix3::identity()),
            Vector3::new(0.0, 0.0, -64.0)
        );
        assert_eq!(b.sqrt_lambda(true), Some(0.5));
        assert_eq!(b.sqrt_lambda(false), None);
    }

    #[test]
    fn the_ejector_strokes_along_carriage_z_only() {
        let b = body();
        let at = b
            .ejector_at_carriage(&Vector3::zeros(), &Matrix3::identity())
            .unwrap();
        let i = Matrix3::identity();
        assert_relative_eq!(at.stroke(&Vector3::new(0.0, 0.0, 0.1), &i), 0.1);
        assert_relative_eq!(at.stroke(&Vector3::new(1.0, 0.0, 0.0), &i), 0.0);
        // moved up (−Z): no negative stroke
        assert_eq!(at.stroke(&Vector3::new(0.0, 0.0, -0.1), &i), 0.0);
    }
}
