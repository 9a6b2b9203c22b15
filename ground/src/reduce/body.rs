//! The store as a rigid body ([`RigidBody`], `freedrop_shared::dynamics`) from a case: mass
//! and inertia from the store's weight and moments of inertia, the reference geometry and
//! damping, the pivot and ejector-foot positions relative to the cg, and the free stream —
//! as the simulator sets it up (`docs/simulator.md`; the simulator takes it from here too).
use crate::case::{AeroModel, Case, CaseError};
use freedrop_shared::axes::trnie_for_flight_path;
use freedrop_shared::coefficients::{Damping, Reference};
use freedrop_shared::dynamics::{EjectorAtCarriage, RigidBody};
use freedrop_shared::scaling::EjectorSegment;
use freedrop_shared::units::G0;
use nalgebra::{Matrix3, Vector3};

/// The rigid body of `case`'s store, at the case's scale.
pub fn rigid_body(case: &Case) -> Result<RigidBody<f64>, CaseError> {
    let fs = case.free_stream()?;
    let st = &case.store;
    let mass = st.wt / G0;
    // as the simulator: IXX = m·(d/2)² and IZZ = IYY unless given
    let radius = st.xlm / 2.0;
    let ixx = st.ixx.unwrap_or(mass * radius * radius);
    let izz = st.izz.unwrap_or(st.iyy);
    // A body of revolution damps yaw as it damps pitch (CNR = CMQ unless given); no roll
    // damping unless given. No aerodynamics means no damping either.
    let damping = match case.aero.model {
        AeroModel::None => Damping::default(),
        _ => Damping {
            clp: st.clp.unwrap_or(0.0),
            cmq: st.cmq,
            cnr: st.cnr.unwrap_or(st.cmq),
        },
    };
    let r_bbh = case
        .pivot
        .as_ref()
        .map(|p| Vector3::new(p.xbbh, p.ybbh, p.zbbh));
    // The ejector foot: XFE aft of the nose, at the pivot's height (the rack), or on top of
    // the body centreline if there is no pivot.
    let ejector_foot = case.ejector.as_ref().map(|e| {
        let z = case
            .pivot
            .as_ref()
            .map_or(-st.zcg - st.xlm / 2.0, |p| -p.zbbh);
        Vector3::new(st.xcg - e.xfe, 0.0, z)
    });
    Ok(RigidBody {
        mass,
        inertia: RigidBody::inertia_tensor(ixx, st.iyy, izz, st.ixy, st.ixz, st.iyz),
        reference: Reference {
            s: st.s,
            xll: st.xll,
            xlm: st.xlm,
            xln: st.xln,
        },
        damping,
        trnie: trnie_for_flight_path(case.flight.gamma.to_radians()),
        gg: fs.gg,
        uiiw: fs.vinf,
        rho: fs.rhoinf,
        r_bbh,
        ejector_foot,
        lambda: case.scaling().map(|s| s.lambda()),
    })
}

/// The body a reduction of `case`'s data uses, and its ejector's law (empty without one): the
/// case's own, except for a run reported re-scaled to full scale (301–306), whose data are
/// full scale: then the full-scale store the model represents, with the model's Λ kept for
/// the 1/√Λ option (Section 3.3).
pub fn for_reduction(case: &Case) -> Result<(RigidBody<f64>, Vec<EjectorSegment>), CaseError> {
    let law = |c: &Case| {
        c.ejector
            .as_ref()
            .map(|e| e.law.clone())
            .unwrap_or_default()
    };
    match &case.scale {
        Some(m) if m.rescale => {
            let full = case.to_full(None)?;
            let mut b = rigid_body(&full)?;
            b.lambda = Some(m.lambda);
            Ok((b, law(&full)))
        }
        _ => Ok((rigid_body(case)?, law(case))),
    }
}

/// The ejector at carriage and its law.
pub(super) type Ejector<'a> = (EjectorAtCarriage<f64>, &'a [EjectorSegment]);

/// The ejector of `body` at carriage (cg at `r0`, attitude `trnbi0`), with its `law`.
pub(super) fn ejector<'a>(
    body: &RigidBody<f64>,
    law: &'a [EjectorSegment],
    r0: &Vector3<f64>,
    trnbi0: &Matrix3<f64>,
) -> Option<Ejector<'a>> {
    body.ejector_at_carriage(r0, trnbi0).map(|at| (at, law))
}
