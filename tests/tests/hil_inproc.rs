//! The main job end to end, in-process (issue #7): the trajectory model drives the sensor
//! models, the firmware core samples and streams, the link carries the bytes, the ground
//! decodes — checked against the truth and the firmware's own counts.
mod common;

use freedrop_ground::case::builtin;
use freedrop_hil::channel::LinkSpec;
use freedrop_hil::run::{run_inproc, summarise};

use common::cfg;

#[test]
fn runs_204_and_206_on_a_clean_link() {
    for run in ["204", "206"] {
        let case = builtin(run).unwrap();
        let c = cfg(10_000.0, LinkSpec::default(), false);
        let out = run_inproc(&case, &c, |_, _| {}).unwrap();
        let s = summarise(&case, &c, &out);
        // every sample received, each equal to the firmware's count (so its engineering value is
        // the count times the calibration the stream carried)
        assert_eq!(s.sets_sent, 2581, "{run}");
        assert_eq!(s.sets_received, 2581, "{run}");
        assert_eq!(
            (s.sets_lost, s.count_mismatches, s.frames_bad),
            (0, 0, 0),
            "{run}"
        );
        common::errors_are_the_modelled_noise(run, &s, &out);
    }
}

#[test]
fn replay_restores_every_frame_lost_to_bit_errors_and_the_release_burst() {
    let case = builtin("204").unwrap();
    for seed in [1, 2, 3] {
        let link = LinkSpec {
            baud: 921_600,
            ber: 1e-4,
            burst_s: 0.005,
            dropouts: vec![],
            seed,
        };
        let without = cfg(10_000.0, link.clone(), false);
        let out = run_inproc(&case, &without, |_, _| {}).unwrap();
        let lost = summarise(&case, &without, &out);
        assert!(
            lost.frames_bad > 0 && lost.burst_bytes > 400,
            "seed {seed}: the faults happened"
        );
        let with = cfg(10_000.0, link, true);
        let out = run_inproc(&case, &with, |_, _| {}).unwrap();
        let s = summarise(&case, &with, &out);
        assert_eq!(
            s.sets_received, 2581,
            "seed {seed}: {} lost after {} rounds",
            s.sets_lost, s.replay_rounds
        );
        assert_eq!(s.count_mismatches, 0);
        assert!(s.sets_replayed > 0);
    }
}

#[test]
fn a_dropout_is_a_gap_and_the_replay_fills_it() {
    let case = builtin("204").unwrap();
    let link = LinkSpec {
        baud: 921_600,
        ber: 0.0,
        burst_s: 0.0,
        dropouts: vec![(0.1, 0.05)],
        seed: 4,
    };
    let c = cfg(2_000.0, link.clone(), false);
    let s = summarise(&case, &c, &run_inproc(&case, &c, |_, _| {}).unwrap());
    // 50 ms at 2,000 sets/s spans a 32 ms block or two: whole blocks are lost
    assert!(
        s.sets_lost >= 64 && s.sets_lost <= 3 * 64 && s.sets_lost.is_multiple_of(64),
        "{}",
        s.sets_lost
    );
    assert!(s.dropout_bytes > 0);
    let c = cfg(2_000.0, link, true);
    let s = summarise(&case, &c, &run_inproc(&case, &c, |_, _| {}).unwrap());
    assert_eq!(s.sets_lost, 0);
    assert_eq!(s.sets_received, 516);
}

#[test]
fn run_205_flags_saturation_where_the_truth_exceeds_the_range() {
    // Run 205 puts the accelerometers at the nose: the ADXL375 (±200 g) sees about 395 g there.
    let case = builtin("205").unwrap();
    let c = cfg(10_000.0, LinkSpec::default(), false);
    let out = run_inproc(&case, &c, |_, _| {}).unwrap();
    let seg = &out.assembly.segments[0];
    assert_eq!(out.layout[0].name, "GAXMBNI");
    let ch = &out.layout[0];
    let full_scale = f64::from(ch.scale) * f64::from(ch.saturation);
    let truth: Vec<f64> = out.sampled.truth.iter().map(|t| t[0]).collect();
    let (mut compared, mut flagged_total) = (0, 0);
    // The ADXL375 is a group of its own at its 3,200 Hz output rate: sample k is the part's
    // reading at k/3,200 s, between the base ticks either side.
    let g1 = seg.group(1).unwrap();
    assert_eq!((g1.rate_hz, g1.channel_indices[0]), (3200, 0));
    for (idx, counts) in g1.iter() {
        let at = idx as f64 * 10_000.0 / 3200.0;
        let i = at.floor() as usize;
        let Some(&next) = truth.get(i + 1) else {
            continue;
        };
        let here = truth[i] + (at - i as f64) * (next - truth[i]);
        let flagged = counts[0].unsigned_abs() >= ch.saturation.unsigned_abs();
        flagged_total += usize::from(flagged);
        // Its noise is 0.2 g: judge every sample but those next to a crossing of full scale
        // or within 1 g of it.
        let near = truth[i.saturating_sub(4)..(i + 5).min(truth.len())]
            .iter()
            .any(|t| (t.abs() - full_scale).signum() != (here.abs() - full_scale).signum())
            || (here.abs() - full_scale).abs() < 1.0;
        if near {
            continue;
        }
        compared += 1;
        assert_eq!(
            flagged,
            here.abs() > full_scale,
            "sample {idx}: truth {here} g, count {}",
            counts[0]
        );
    }
    assert!(
        flagged_total > 100,
        "the nose accelerometer saturates in the tumble"
    );
    assert!(
        compared as f64 > 0.9 * g1.len() as f64,
        "{compared} of {}",
        g1.len()
    );
    // the decoder's own flag column agrees with the counts
    let s = summarise(&case, &c, &out);
    assert_eq!(s.channels[0].saturated, flagged_total);
}

/// Least squares e = a + b·x; returns (a, b, σ_a, σ_b).
fn fit(x: &[f64], e: &[f64]) -> (f64, f64, f64, f64) {
    let n = x.len() as f64;
    let (mx, me) = (x.iter().sum::<f64>() / n, e.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let b = x
        .iter()
        .zip(e)
        .map(|(v, w)| (v - mx) * (w - me))
        .sum::<f64>()
        / sxx;
    let a = me - b * mx;
    let res: f64 = x
        .iter()
        .zip(e)
        .map(|(v, w)| (w - a - b * v).powi(2))
        .sum::<f64>()
        / (n - 2.0);
    (
        a,
        b,
        (res * (1.0 / n + mx * mx / sxx)).sqrt(),
        (res / sxx).sqrt(),
    )
}

#[test]
fn a_cases_sensor_errors_show_in_the_decoded_data() {
    use freedrop_ground::case::SensorModel;
    let mut case = builtin("204").unwrap();
    case.sensors.model = vec![
        SensorModel {
            part: "ADXRS649".into(),
            bias: Some(0.05),
            scale_factor: Some(0.02),
            ..Default::default()
        },
        SensorModel {
            part: "ADXL001-500".into(),
            cross_axis: Some(0.03),
            ..Default::default()
        },
    ];
    let c = cfg(10_000.0, LinkSpec::default(), false);
    let out = run_inproc(&case, &c, |_, _| {}).unwrap();
    let seg = &out.assembly.segments[0];
    // the gyros and the nose accelerometers are group 0's, at the set rate
    let g0 = seg.group(0).unwrap();
    let value = |idx: u64, c: usize| {
        let at = g0.channel_indices.iter().position(|&i| i == c).unwrap();
        f64::from(out.layout[c].scale) * f64::from(g0.get(idx).unwrap()[at])
    };
    let idx: Vec<u64> = g0.indices().collect();
    // QBBI (channel 4): error = 0.05 + 0.02·truth + noise
    let x: Vec<f64> = idx
        .iter()
        .map(|&i| out.sampled.truth[i as usize][4])
        .collect();
    let e: Vec<f64> = idx
        .iter()
        .map(|&i| value(i, 4) - out.sampled.truth[i as usize][4])
        .collect();
    let (a, b, sa, sb) = fit(&x, &e);
    assert!((a - 0.05).abs() < 4.0 * sa, "bias {a} ± {sa}");
    assert!((b - 0.02).abs() < 4.0 * sb, "scale factor {b} ± {sb}");
    // GAXMBNI (channel 6): error = 0.03·(GAYMBNI + GAZMBNI true) + noise
    let x: Vec<f64> = idx
        .iter()
        .map(|&i| out.sampled.truth[i as usize][7] + out.sampled.truth[i as usize][8])
        .collect();
    let e: Vec<f64> = idx
        .iter()
        .map(|&i| value(i, 6) - out.sampled.truth[i as usize][6])
        .collect();
    let (a, b, sa, sb) = fit(&x, &e);
    assert!(a.abs() < 4.0 * sa, "no bias {a} ± {sa}");
    assert!((b - 0.03).abs() < 4.0 * sb, "cross-axis {b} ± {sb}");
}
