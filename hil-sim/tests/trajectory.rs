//! The trajectory model against independent truth: closed forms (free fall, torque-free
//! rotation, the pendulum), the heavy law's Q'/Q invariance, differentiating its own output,
//! and the report's stated magnitudes (Concluding Remarks 1, Sections 3.1 and 3.2).
use freedrop_ground::case::{AeroModel, Case, builtin};
use freedrop_hil::sim::{self, Simulation, Trajectory};
use freedrop_hil::summary::ranges;
use freedrop_shared::axes::trn_from_euler_parameters;
use freedrop_shared::units::G0;
use nalgebra::Vector3;

fn col(t: &Trajectory, n: &str) -> Vec<f64> {
    t.column(n).unwrap_or_else(|| panic!("no column {n}"))
}

/// A case with nothing but gravity and inertia.
fn bare(run: &str) -> Case {
    let mut c = builtin(run).unwrap();
    c.aero.model = AeroModel::None;
    c.ejector = None;
    c.pivot = None;
    c.flight.gamma = 0.0;
    c
}

#[test]
fn runs_201_and_202_fly_the_same_motion() {
    // The heavy law at T'/T = 1: mass, inertia, forces all scale with Q'/Q — the motion must not.
    let a = sim::run(&builtin("201").unwrap(), Some(1), None).unwrap();
    let b = sim::run(&builtin("202").unwrap(), Some(1), None).unwrap();
    assert_eq!(a.rows.len(), b.rows.len());
    for name in [
        "XFBF", "ZFBF", "THABF", "NUBP", "XPBP", "ZPBP", "UBBI", "WBBI", "QBBI", "DQBBI",
        "GAXMBBI", "GAZMBNI", "ALPHAS", "CN", "CLM",
    ] {
        let (x, y) = (col(&a, name), col(&b, name));
        let scale = x.iter().fold(1e-3f64, |m, v| m.max(v.abs()));
        for (i, (p, q)) in x.iter().zip(&y).enumerate() {
            assert!((p - q).abs() <= 1e-9 * scale, "{name} row {i}: {p} vs {q}");
        }
    }
    assert!((a.release_time.unwrap() - b.release_time.unwrap()).abs() < 1e-12);
}

#[test]
fn free_fall_is_half_g_t_squared() {
    let c = bare("101");
    let t = sim::run(&c, Some(1), Some(0.7)).unwrap();
    for (time, z) in col(&t, "TIME").iter().zip(col(&t, "ZFBF")) {
        let want = 0.5 * G0 * time * time;
        assert!(
            (z - want).abs() <= 1e-9 * want.max(1e-9),
            "t = {time}: {z} vs {want}"
        );
    }
    // The accelerometers read zero in free fall (Eq. 19), and nothing moves sideways.
    assert!(col(&t, "GAZMBBI").iter().all(|g| g.abs() < 1e-12));
    assert!(col(&t, "XFBF").iter().all(|x| x.abs() < 1e-9));
}

#[test]
fn torque_free_asymmetric_body_conserves_momentum_and_energy() {
    let mut c = bare("101");
    c.store.ixx = Some(120.0);
    c.store.izz = Some(900.0);
    c.store.ixz = 35.0;
    c.simulation.dt = 0.0005;
    let mut s = Simulation::new(&c).unwrap();
    // Spinning mostly about the intermediate axis: the hardest case (it tumbles).
    s.state.w = Vector3::new(0.3, 6.0, -0.8);
    let (e0, h0) = s.model.energy_and_momentum(&s.state);
    for _ in 0..2000 {
        s.step();
    }
    let (e1, h1) = s.model.energy_and_momentum(&s.state);
    assert!(((e1 - e0) / e0).abs() < 1e-9, "energy {e0} → {e1}");
    assert!((h1 - h0).norm() / h0.norm() < 1e-9, "momentum {h0} → {h1}");
    // and it did tumble: the body rates changed a lot
    assert!((s.state.w - Vector3::new(0.3, 6.0, -0.8)).norm() > 1.0);
}

/// Complete elliptic integral of the first kind by the arithmetic-geometric mean.
fn ellip_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        let (an, bn) = ((a + b) / 2.0, (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

#[test]
fn pivot_alone_is_a_pendulum() {
    // The cg hangs 2.183 ft below the pivot (XBBH = 0); released from 12° it swings with the
    // exact period 4·√(I_H/(m·g·d))·K(sin(θ0/2)) and never leaves the pivot.
    let mut c = builtin("101").unwrap();
    c.aero.model = AeroModel::None;
    c.ejector = None;
    c.flight.gamma = 0.0;
    c.flight.alpha = 0.0;
    c.flight.ip = 12.0;
    let d = 2.183;
    let p = c.pivot.as_mut().unwrap();
    p.xbbh = 0.0;
    p.zbbh = d;
    p.thabpr = -170.0;
    c.simulation.dt = 1e-4;
    let t = sim::run(&c, Some(1), Some(6.0)).unwrap();
    assert!(t.release_time.is_none());
    let m = c.store.wt / G0;
    let i_h = c.store.iyy + m * d * d;
    let th0 = 12f64.to_radians();
    let period = 4.0 * (i_h / (m * G0 * d)).sqrt() * ellip_k((th0 / 2.0).sin());
    let (time, th) = (col(&t, "TIME"), col(&t, "THABF"));
    let crossings: Vec<f64> = (1..th.len())
        .filter(|&i| th[i - 1] > 0.0 && th[i] <= 0.0)
        .map(|i| time[i - 1] + (time[i] - time[i - 1]) * th[i - 1] / (th[i - 1] - th[i]))
        .collect();
    assert!(crossings.len() >= 2, "{crossings:?}");
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    assert!(
        ((measured - period) / period).abs() < 1e-6,
        "period {measured} vs {period}"
    );
    // The amplitude is kept (no energy drift) and the hinge carries no moment about its axis.
    let max = th.iter().copied().fold(f64::MIN, f64::max);
    assert!((max - 12.0).abs() < 1e-6, "{max}");
    assert!(col(&t, "RMB").iter().all(|m| m.abs() < 1e-6));
    // Its reaction holds the weight plus the centripetal load: at the bottom of the swing
    // R = m·g + m·d·θ̇², straight up.
    let q = col(&t, "QBBI");
    let rz = col(&t, "RZB");
    let i = th
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap()
        .0;
    let want = -(m * G0 + m * d * q[i] * q[i]);
    assert!(
        (rz[i] - want).abs() < 1e-3 * want.abs(),
        "{} vs {want}",
        rz[i]
    );
}

#[test]
fn nose_accelerations_match_the_differentiated_nose_path() {
    // Eq. 20 through the whole output chain against a second route: the nose's inertial
    // path differentiated twice, minus gravity, projected into body axes.
    let c = builtin("205").unwrap();
    let mut s = Simulation::new(&c).unwrap();
    let r_n = s.points[0].r;
    let mut path = vec![];
    let mut ga = vec![];
    let mut ejector = vec![];
    for _ in 0..700 {
        let x = s.sample();
        let trnbi = trn_from_euler_parameters(&x.state.e);
        path.push((x.state.r + trnbi.transpose() * r_n, trnbi));
        ga.push(x.ga_points[0]);
        ejector.push(x.loads.f_ej.norm());
        s.step();
    }
    let h = c.simulation.dt;
    let g_i = s.model.trnie * Vector3::new(0.0, 0.0, s.model.gg);
    let mut worst: f64 = 0.0;
    // The ejector law jumps at mid-stroke and at the end of the stroke (conventions §3): second
    // differences across a jump are meaningless, so compare only once the ejector is done.
    let done = ejector.iter().rposition(|f| *f > 0.0).unwrap() + 2;
    assert!(
        done < 400,
        "the ejector finishes early in the drop ({done})"
    );
    for i in (done..690).step_by(3) {
        let a = (path[i + 1].0 - path[i].0 * 2.0 + path[i - 1].0) / (h * h);
        let f = path[i].1 * (a - g_i) / G0;
        let err = (f - ga[i]).norm() / ga[i].norm().max(10.0);
        worst = worst.max(err);
    }
    assert!(worst < 2e-3, "worst relative error {worst}");
}

#[test]
fn the_quarter_full_tank_tumbles_and_the_full_tank_is_benign() {
    let q101 = ranges(&sim::run(&builtin("101").unwrap(), Some(1), None).unwrap());
    let q104 = ranges(&sim::run(&builtin("104").unwrap(), Some(1), None).unwrap());
    let q204 = ranges(&sim::run(&builtin("204").unwrap(), Some(1), None).unwrap());
    let q206 = ranges(&sim::run(&builtin("206").unwrap(), Some(1), None).unwrap());
    // 101 goes over the top more than once in its 1 s.
    assert!(q101.vertical_times.len() >= 3, "{:?}", q101.vertical_times);
    // The full tank: a quarter of the rate, a tenth of the angular acceleration, a third of
    // the cg acceleration (Concluding Remarks 1: 30 vs 150 rad/s, 600 vs 6,000 rad/s², 20 vs 50 g).
    assert!(q104.rate[1] < 0.35 * q101.rate[1]);
    assert!(q206.rate[1] < 0.35 * q204.rate[1]);
    assert!(q206.angular_accel[1] < 0.15 * q204.angular_accel[1]);
    assert!(q206.accel[0].1 < 0.5 * q204.accel[0].1);
}

fn within_factor_2(what: &str, got: f64, report: f64) {
    assert!(
        got > report / 2.0 && got < report * 2.0,
        "{what}: {got} against the report's {report}"
    );
}

#[test]
fn the_reports_magnitudes_within_a_factor_of_2() {
    let r101 = ranges(&sim::run(&builtin("101").unwrap(), Some(1), None).unwrap());
    within_factor_2("101 QBBI", r101.rate[1], 40.0);
    within_factor_2("101 DQBBI", r101.angular_accel[1], 400.0);
    within_factor_2("101 pivot release", r101.release_time.unwrap(), 0.15);
    let r204 = ranges(&sim::run(&builtin("204").unwrap(), Some(1), None).unwrap());
    within_factor_2("204 QBBI", r204.rate[1], 150.0);
    within_factor_2("204 DQBBI", r204.angular_accel[1], 6000.0);
    within_factor_2("204 g at the cg", r204.accel[0].1, 50.0);
    let r205 = ranges(&sim::run(&builtin("205").unwrap(), Some(1), None).unwrap());
    within_factor_2("205 g at the nose", r205.accel[1].1, 500.0);
    let r206 = ranges(&sim::run(&builtin("206").unwrap(), Some(1), None).unwrap());
    within_factor_2("206 QBBI", r206.rate[1], 30.0);
    within_factor_2("206 DQBBI", r206.angular_accel[1], 600.0);
    within_factor_2("206 g at the cg", r206.accel[0].1, 20.0);
    // Full-scale cg accelerations equal model scale (heavy law: accelerations unscaled).
    within_factor_2("101 g at the cg vs 204", r101.accel[0].1, r204.accel[0].1);
}

#[test]
fn rescaled_302_against_101() {
    // Section 3.2: "the scaled vertical drop position is in almost perfect agreement … whereas
    // the rearward tank movement is somewhat over-simulated. Pitch angle is also generally
    // over-simulated" — over the first tumble, the first 0.5 s (conventions §3).
    let a = sim::run(&builtin("101").unwrap(), Some(8), Some(0.5)).unwrap();
    let b = sim::run(
        &builtin("302").unwrap(),
        None,
        Some(0.5 * (1.0f64 / 15.0).sqrt()),
    )
    .unwrap();
    assert_eq!(col(&a, "TIME").len(), col(&b, "TIME").len());
    for (p, q) in col(&a, "TIME").iter().zip(col(&b, "TIME")) {
        assert!(
            (p - q).abs() < 1e-9,
            "302's time is re-scaled to full scale: {p} vs {q}"
        );
    }
    let err = |n: &str| {
        col(&a, n)
            .iter()
            .zip(col(&b, n))
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
    };
    let (ex, ez) = (err("XFBF"), err("ZFBF"));
    assert!(ez < ex / 3.0, "vertical {ez} ft vs axial {ex} ft");
    assert!(
        col(&b, "XFBF").last().unwrap() < col(&a, "XFBF").last().unwrap(),
        "302 moves further aft"
    );
    let c = freedrop_hil::compare::compare(&a, &b, 0.5, &["XFBF", "ZFBF", "PITCH"]);
    assert!((c.differences[0].max - ex).abs() < 1e-9 && (c.differences[1].max - ez).abs() < 1e-9);
    assert!(
        c.mean_over_rotation > 2.0,
        "mean over-rotation {}°",
        c.mean_over_rotation
    );
    assert!(
        c.differences[2].max > 10.0,
        "max over-rotation {}°",
        c.differences[2].max
    );
}

#[test]
fn a_table_database_can_replace_the_model() {
    // Tabulate the crossflow model of run 204 every 0.1° and fly the table: same trajectory.
    let c = builtin("204").unwrap();
    let model = Simulation::new(&c).unwrap();
    let table = freedrop_hil::aero::Table::sample(model.model.aero.as_ref(), 0.9, 0.1);
    drop(model);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tank.csv");
    let mut text = String::from("ALPHAS,CA,CN,CLM\n");
    for i in 0..=1800 {
        let a = i as f64 * 0.1;
        let k = freedrop_hil::aero::Aerodynamics::aeroballistic(&table, a.to_radians(), 0.9);
        text.push_str(&format!("{a},{},{},{}\n", k.ca, k.cn, k.cm));
    }
    std::fs::write(&path, text).unwrap();
    let mut t = c.clone();
    t.aero.model = AeroModel::Table;
    t.aero.table = Some(path);
    let x = sim::run(&c, Some(1), Some(0.12)).unwrap();
    let y = sim::run(&t, Some(1), Some(0.12)).unwrap();
    let (p, q) = (col(&x, "NUBP"), col(&y, "NUBP"));
    // The table is at Mach 0.9 only and linear between rows; the model varies Cdn with the
    // store's Mach — so close, not equal.
    let worst = p
        .iter()
        .zip(&q)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1.0, "pitch differs by {worst}°");
}
