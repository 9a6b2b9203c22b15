//! Across `shared` (the laws) and `ground` (cases): every built-in case survives any law and
//! its inverse, and model cases run in the tunnel conditions the laws and the 1976 atmosphere
//! give.
use freedrop_ground::case::{Case, builtin, builtin_runs};
use freedrop_shared::atmosphere;
use freedrop_shared::scaling::{Law, Property, Scaling};
use proptest::prelude::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300)
}

fn same_case(a: &Case, b: &Case) -> Result<(), String> {
    let (x, y) = (&a.store, &b.store);
    let pairs = [
        ("S", x.s, y.s),
        ("XLM", x.xlm, y.xlm),
        ("WT", x.wt, y.wt),
        ("XCG", x.xcg, y.xcg),
        ("ZCG", x.zcg, y.zcg),
        ("IYY", x.iyy, y.iyy),
        ("DT", a.simulation.dt, b.simulation.dt),
        ("DTOUT", a.simulation.dtout, b.simulation.dtout),
        (
            "XFE",
            a.ejector.as_ref().unwrap().xfe,
            b.ejector.as_ref().unwrap().xfe,
        ),
        (
            "EJ1_SLOPE",
            a.ejector.as_ref().unwrap().law[0].slope,
            b.ejector.as_ref().unwrap().law[0].slope,
        ),
        (
            "XBBH",
            a.pivot.as_ref().unwrap().xbbh,
            b.pivot.as_ref().unwrap().xbbh,
        ),
    ];
    for (n, p, q) in pairs {
        if !close(p, q) {
            return Err(format!("{n}: {p} vs {q}"));
        }
    }
    Ok(())
}

fn any_law() -> impl Strategy<Value = Law> {
    prop_oneof![Just(Law::Froude), Just(Law::Heavy), Just(Law::Light)]
}

proptest! {
    #[test]
    fn every_builtin_survives_law_and_inverse(law in any_law(), lambda in 0.01..0.5f64, q in 0.05..2.0f64, t in 0.5..1.2f64) {
        let s = Scaling::new(law, lambda, q, t).unwrap();
        for run in ["101", "102", "103", "104"] {
            let full = builtin(run).unwrap();
            let model = full.to_model(&s).unwrap();
            let back = model.to_full(None).unwrap();
            prop_assert!(same_case(&full, &back).is_ok(), "{run}: {:?}", same_case(&full, &back));
            // The model flies at Q'/Q of the flight dynamic pressure, whatever the law.
            let (fs, ms) = (full.free_stream().unwrap(), model.free_stream().unwrap());
            prop_assert!(close(ms.qinf, q * fs.qinf));
            // Q = ½ρV² holds in the tunnel too.
            prop_assert!((ms.qinf - 0.5 * ms.rhoinf * ms.vinf * ms.vinf).abs() < 1e-9 * ms.qinf);
            // And the tunnel Mach number is its velocity over its speed of sound.
            prop_assert!((ms.mach - ms.vinf / atmosphere::speed_of_sound(ms.tinf)).abs() < 1e-9);
        }
    }
}

#[test]
fn every_builtin_model_run_is_its_source_scaled() {
    for run in builtin_runs().into_iter().filter(|r| !r.starts_with('1')) {
        let m = builtin(run).unwrap();
        let full = m.to_full(None).unwrap();
        let s = m.scaling().unwrap();
        assert_eq!(s.law(), Law::Heavy, "{run}");
        assert!(close(s.lambda(), 1.0 / 15.0));
        // The drop lasts 1 s of flight time: 0.2582 s at 1/15 scale (conventions §3).
        assert!((m.simulation.duration - 0.2582).abs() < 5e-5, "{run}");
        assert!(close(full.simulation.duration, 1.0));
    }
}

#[test]
fn camera_frame_rate_at_full_scale() {
    // Section 2.2: the 400 frame/s camera (0.0025 s at model scale) is "almost 0.01 sec" at
    // full scale; Section 3.3: 0.01 s at full scale is 0.002582 s at 1/15 scale.
    let s = builtin("202").unwrap().scaling().unwrap();
    assert!((s.to_full(Property::Time, 1.0 / 400.0) - 0.00968).abs() < 1e-5);
    assert!((s.to_model(Property::Time, 0.01) - 0.002582).abs() < 5e-7);
    assert!((s.to_model(Property::Rate, 400.0) - 400.0 * 15f64.sqrt()).abs() < 1e-9);
}
