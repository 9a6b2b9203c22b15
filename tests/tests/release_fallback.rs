//! The firmware's accelerometer release fallback (issue #17, `docs/release-detection.md`): with
//! the release input disconnected (or bouncing) the firmware marks the release from the cg
//! accelerometers, within 1 ms of the simulator's truth, and never before it on the noise of a
//! store waiting at rest.
//!
//! The drops start after a hold of the store at rest on its hooks (`freedrop-hil run --hold`);
//! the truth's release is the set at TIME 0, the hold's length. The hold's length is varied by
//! fractions of the ADXL375's 3,200 Hz output interval so the release falls at every phase of
//! the part's updates.
//!
//! The QEMU test is `#[ignore]`d like the other QEMU tests (`freedrop_tests::qemu`): by hand,
//!
//!     (cd firmware/qemu && cargo build --release)
//!     FREEDROP_QEMU_ELF=$PWD/firmware/qemu/target/thumbv7em-none-eabihf/release/freedrop-qemu \
//!         cargo test --release -p freedrop-tests --test release_fallback -- --include-ignored
mod common;

use common::cfg;
use freedrop_firmware::record::Record;
use freedrop_firmware::release::ReleaseDetector;
use freedrop_ground::case::{Case, SensorModel, builtin};
use freedrop_hil::budget::{layout_for, read_sensors, trajectory_held};
use freedrop_hil::channel::LinkSpec;
use freedrop_hil::run::{
    ReleaseInput, ReleaseSpec, ReleaseSummary, RunOutput, Target, run_inproc_with, run_remote_with,
    summarise,
};
use freedrop_tests::qemu::{firmware_elf, one_at_a_time};

/// The acceptance: the accelerometer mark within 1 ms of the truth.
const WITHIN_MS: f64 = 1.0;

/// Holds before the release, s: 50 ms and that plus a third and two thirds of the ADXL375's
/// output interval (1/3,200 s).
const HOLDS: [f64; 3] = [0.05, 0.05 + 1.0 / 9600.0, 0.05 + 2.0 / 9600.0];

fn release_of(case: &Case, rate: f64, out: &RunOutput) -> ReleaseSummary {
    summarise(case, &cfg(rate, LinkSpec::default(), false), out).release
}

/// The accelerometer mark's error, ms; checks the run's release events besides.
fn check(what: &str, r: &ReleaseSummary, input: ReleaseInput) -> f64 {
    let truth = u64::from(r.truth_sample);
    assert_eq!(r.accelerometers.len(), 1, "{what}: {r:?}");
    let e = r.accelerometer_error_ms.expect("an accelerometer mark");
    assert!(
        e.abs() <= WITHIN_MS,
        "{what}: {e:+.3} ms from the truth ({r:?})"
    );
    match input {
        ReleaseInput::None => assert!(r.input.is_empty(), "{what}: {r:?}"),
        // wired, bouncing or not: one input event, at the first edge (the release)
        ReleaseInput::Input | ReleaseInput::Bounce => {
            assert_eq!(r.input, [truth], "{what}: {r:?}")
        }
    }
    e
}

#[test]
fn in_process_the_fallback_marks_runs_204_and_206_within_1_ms() {
    for run in ["204", "206"] {
        let case = builtin(run).unwrap();
        for rate in [10_000.0, 2_000.0] {
            for (k, hold_s) in HOLDS.iter().enumerate() {
                for input in [ReleaseInput::None, ReleaseInput::Bounce] {
                    // every phase disconnected; one bouncing
                    if input == ReleaseInput::Bounce && k > 0 {
                        continue;
                    }
                    let rel = ReleaseSpec {
                        input,
                        hold_s: *hold_s,
                    };
                    let c = cfg(rate, LinkSpec::default(), false);
                    let out = run_inproc_with(&case, &c, &rel, |_, _| {}).unwrap();
                    let r = release_of(&case, rate, &out);
                    let what = format!("{run} at {rate} sets/s, hold {hold_s:.6} s, {input:?}");
                    let e = check(&what, &r, input);
                    eprintln!(
                        "{what}: truth set {}, accelerometer mark {:?}: {e:+.3} ms",
                        r.truth_sample, r.accelerometers
                    );
                }
            }
        }
    }
}

#[test]
fn a_drop_that_starts_at_the_release_has_no_accelerometer_mark() {
    // the HIL's runs as they have always been: sampling starts at the release, so the store is
    // never seen at rest — the fallback stays silent (and the telemetry is what it was)
    for run in ["201", "204", "205", "206"] {
        let case = builtin(run).unwrap();
        for rate in [10_000.0, 2_000.0] {
            let c = cfg(rate, LinkSpec::default(), false);
            let out = run_inproc_with(&case, &c, &ReleaseSpec::default(), |_, _| {}).unwrap();
            let r = release_of(&case, rate, &out);
            assert_eq!(r.input, [0], "{run} {rate}: {r:?}");
            assert!(r.accelerometers.is_empty(), "{run} {rate}: {r:?}");
        }
    }
}

/// Marks before the release over `seeds` noise seeds of a `hold_s` wait at rest, with the
/// firmware's detector run over the sensor models' counts; the marks at the release found
/// besides (the largest error, ms).
fn false_alarms(case: &Case, rate: f64, hold_s: f64, seeds: u64) -> (u64, u64, f64) {
    let layout = layout_for(case);
    let hold = (hold_s * rate).round() as u64;
    let traj = trajectory_held(case, rate, hold).unwrap();
    let (mut early, mut found, mut worst) = (0, 0, 0.0f64);
    for seed in 0..seeds {
        let s = read_sensors(&traj, case, &layout, 1000 + seed);
        let mut d = ReleaseDetector::new(&layout);
        d.arm(rate as u32);
        let mut record: Box<Record<9, 5120>> = Box::default();
        let mark = s.counts.iter().enumerate().find_map(|(i, set)| {
            record.push(i as u32, set);
            d.update(i as u32, set).map(|seen| d.mark(seen, &record))
        });
        match mark {
            Some(m) if f64::from(m) < hold as f64 - WITHIN_MS * 1e-3 * rate => early += 1,
            Some(m) => {
                found += 1;
                worst = worst.max((f64::from(m) - hold as f64).abs() / rate * 1e3);
            }
            None => {}
        }
    }
    (early, found, worst)
}

#[test]
fn no_false_alarm_on_the_noise_of_a_store_at_rest() {
    // a second at rest before each release: 100 seeds at 10,000 sets/s, 100 at 2,000, on the
    // ADXL375 triad (204, 206), the analog ±500 g triad at the cg (205), and an ADXL375 three
    // times noisier than its preset (1.4 g rms over the triad, 0.47 g per axis): the threshold
    // follows the noise up (to 3.3 g), so run 204's 6 g step is still found and run 206's
    // 2.2 g is not — never a false alarm either way
    let noisy = |run: &str| {
        let mut c = builtin(run).unwrap();
        c.sensors.model.push(SensorModel {
            part: "ADXL375".into(),
            noise_density: Some(0.015),
            ..Default::default()
        });
        c
    };
    let cases = [
        ("204", builtin("204").unwrap(), true),
        ("205", builtin("205").unwrap(), true),
        ("206", builtin("206").unwrap(), true),
        ("204, ADXL375 ×3 noise", noisy("204"), true),
        ("206, ADXL375 ×3 noise", noisy("206"), false),
    ];
    for (name, case, found_all) in &cases {
        for rate in [10_000.0, 2_000.0] {
            // (the debug build that `scripts/test` runs is slower: a fifth of the seeds)
            let seeds = if cfg!(debug_assertions) { 20 } else { 100 };
            let (early, found, worst) = false_alarms(case, rate, 1.0, seeds);
            eprintln!(
                "{name} at {rate} sets/s: {seeds} seeds of 1 s at rest: {early} false alarms; released found {found}, worst {worst:.3} ms"
            );
            assert_eq!(early, 0, "{name} {rate}");
            assert_eq!(found, if *found_all { seeds } else { 0 }, "{name} {rate}");
            assert!(worst <= WITHIN_MS, "{name} {rate}: {worst} ms");
        }
    }
}

#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn under_qemu_the_fallback_marks_runs_204_and_206_within_1_ms() {
    let _turn = one_at_a_time();
    let elf = firmware_elf();
    let dir = tempfile::tempdir().unwrap();
    let target = Target::Qemu { elf };
    for run in ["204", "206"] {
        let case = builtin(run).unwrap();
        for (rate, holds) in [(10_000.0, &HOLDS[..]), (2_000.0, &HOLDS[..1])] {
            for hold_s in holds {
                for input in [ReleaseInput::None, ReleaseInput::Bounce] {
                    if input == ReleaseInput::Bounce && (rate < 10_000.0 || *hold_s != HOLDS[0]) {
                        continue;
                    }
                    let rel = ReleaseSpec {
                        input,
                        hold_s: *hold_s,
                    };
                    let c = cfg(rate, LinkSpec::default(), false);
                    let out = run_remote_with(
                        &case,
                        &c,
                        &rel,
                        &target,
                        &dir.path().join("defmt.bin"),
                        |_, _| {},
                    )
                    .unwrap_or_else(|e| panic!("{run}: {e}"));
                    let s = summarise(&case, &c, &out);
                    assert_eq!(s.target, "qemu");
                    assert_eq!(
                        (s.sets_lost, s.count_mismatches, s.frames_bad),
                        (0, 0, 0),
                        "{run}"
                    );
                    let what =
                        format!("QEMU {run} at {rate} sets/s, hold {hold_s:.6} s, {input:?}");
                    let e = check(&what, &s.release, input);
                    eprintln!(
                        "{what}: truth set {}, accelerometer mark {:?}: {e:+.3} ms",
                        s.release.truth_sample, s.release.accelerometers
                    );
                    // the same marks as the firmware linked in-process
                    let here = run_inproc_with(&case, &c, &rel, |_, _| {}).unwrap();
                    assert_eq!(release_of(&case, rate, &here), s.release, "{what}");
                }
            }
        }
    }
}

#[test]
fn the_ground_reduces_with_the_accelerometer_release_as_time_origin() {
    // run 204 at 10,000 sets/s after 50 ms at rest, the input disconnected: the decoder takes
    // the accelerometer Release as TIME 0 (S11, link.json says so) and the reduction of its
    // telemetry.csv is the one of the same drop with the input wired
    use freedrop_ground::decode::write_outputs;
    use freedrop_ground::reduce::{read_telemetry, reduce_telemetry};
    use freedrop_hil::size::{instrument_options, rms_share};
    let case = builtin("204").unwrap();
    let rate = 10_000.0;
    let c = cfg(rate, LinkSpec::default(), false);
    let mut shares = vec![];
    for input in [ReleaseInput::Input, ReleaseInput::None] {
        let rel = ReleaseSpec {
            input,
            hold_s: 0.05,
        };
        let out = run_inproc_with(&case, &c, &rel, |_, _| {}).unwrap();
        let dir = tempfile::tempdir().unwrap();
        write_outputs(dir.path(), "mem", &out.deframer, &out.assembly).unwrap();
        let link = std::fs::read_to_string(dir.path().join("link.json")).unwrap();
        let source = match input {
            ReleaseInput::None => "accelerometers",
            _ => "input",
        };
        assert!(
            link.contains(&format!("\"release_source\": \"{source}\"")),
            "{input:?}: {link}"
        );
        let rec = read_telemetry(&dir.path().join("telemetry.csv")).unwrap();
        // TIME 0 at the truth's release set (500 sets of hold before it)
        let zero = rec.time.iter().position(|&t| t == 0.0);
        assert_eq!(zero, Some(500), "{input:?}");
        let red = reduce_telemetry(&case, &rec, &instrument_options(&out, &case, rate)).unwrap();
        let [cn, clm] = ["CN", "CLM"].map(|n| rms_share(&out, &red, n));
        eprintln!(
            "{input:?}: pivot release at {:?} s; RMS error CN {:.3} %, CLM {:.3} % of range",
            red.release_time,
            100.0 * cn,
            100.0 * clm
        );
        assert!(cn <= 0.01 && clm <= 0.01, "{input:?}: CN {cn}, CLM {clm}");
        shares.push((red.release_time, cn, clm));
    }
    assert_eq!(shares[0], shares[1]);
}
