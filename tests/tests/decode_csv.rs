//! The telemetry CSVs `freedrop decode` writes (issue #18: formatted into one buffer, a cell per
//! distinct count) equal, byte for byte, what the csv writer made of `format!("{t:.7}")`, the
//! sample index and the formatting-machinery `sig(v, 8)` — on a capture of run 204 at
//! 10,000 sets/s (two groups, a Release) with frames cut out of it (sample gaps).
use freedrop_ground::decode::{decode_bytes, file_name_group, time_of, write_outputs};
use freedrop_hil::budget::{capture, layout_for, sensor_counts};
use freedrop_shared::wire::Encoding;

/// `format::sig` as it was written before issue #18, through the formatting machinery.
fn sig_reference(x: f64, sig: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i64;
    let decimals = (sig as i64 - 1 - mag).clamp(0, 15) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

#[test]
fn telemetry_csv_equals_the_per_cell_formatting() {
    let mut case = freedrop_ground::case::builtin("204").unwrap();
    case.simulation.duration = 0.5;
    let layout = layout_for(&case);
    let counts = sensor_counts(&case, &layout, 10_000.0, 1).unwrap();
    let mut bytes = capture(counts, layout, 10_000.0, Encoding::Rice, 64, 100);
    // cut two stretches out (between frame delimiters) so that rows are missing
    for at in [bytes.len() / 3, bytes.len() / 2] {
        let end = at + 600;
        bytes.drain(at..end);
    }
    let (d, a) = decode_bytes(&bytes);
    assert!(!a.segments.is_empty());
    let dir = tempfile::tempdir().unwrap();
    write_outputs(dir.path(), "capture", &d, &a).unwrap();
    let mut files = 0;
    for (i, seg) in a.segments.iter().enumerate() {
        for g in &seg.groups {
            let chans: Vec<_> = g
                .channel_indices
                .iter()
                .map(|&c| &seg.description.channels[c])
                .collect();
            let mut w = csv::Writer::from_writer(vec![]);
            let mut head = vec!["TIME".to_string(), "SAMPLE".to_string()];
            head.extend(chans.iter().map(|c| c.name.clone()));
            head.extend(chans.iter().map(|c| format!("{}_SAT", c.name)));
            w.write_record(&head).unwrap();
            for (idx, counts) in g.iter() {
                let mut rec = vec![
                    time_of(&a, i, g.group, idx).map_or(String::new(), |t| format!("{t:.7}")),
                    idx.to_string(),
                ];
                rec.extend(
                    chans
                        .iter()
                        .zip(counts)
                        .map(|(c, &n)| sig_reference(c.to_units(n), 8)),
                );
                rec.extend(
                    chans
                        .iter()
                        .zip(counts)
                        .map(|(c, &n)| if c.saturated(n) { "1" } else { "0" }.to_string()),
                );
                w.write_record(&rec).unwrap();
            }
            let want = w.into_inner().unwrap();
            let got = std::fs::read(dir.path().join(file_name_group(i, g.group))).unwrap();
            assert!(got == want, "{} differs", file_name_group(i, g.group));
            files += 1;
        }
    }
    assert!(files >= 2, "both groups' files compared");
    let gaps: u64 = a.segments[0].groups[0].gaps().iter().map(|x| x.count).sum();
    assert!(gaps > 0, "the cuts left gaps");
}
