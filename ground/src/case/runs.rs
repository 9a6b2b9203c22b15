//! The built-in runs of Table 1: 101–104 typed in from the report; 201–206 made from them by
//! the heavy law ([`builtin`]); 301–306, 201–206 re-scaled to full scale; and which built-in
//! run a case is ([`identify`]). The check of the printed model-scale rows is [`super::table1`].
use super::{
    AccelLocation, Aero, Case, CaseError, Ejector, Flight, Geometry, Pivot, Sensors, Simulation,
    Store,
};
use freedrop_shared::scaling::{EjectorSegment, Law, Scaling};
use freedrop_shared::units::G0;

/// The report's flight condition and carriage (conventions §3): Mach 0.9 at 5,000 ft, standard day;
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
        // centreline, in 101 and 104 (conventions §3).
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
}
