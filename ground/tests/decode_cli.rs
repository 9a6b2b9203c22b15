//! `freedrop decode` as a user runs it, on a capture built frame by frame with
//! `shared::wire`: the outputs, stdin and TCP sources, and bad input (not a capture, a
//! truncated capture, an unknown version, an unreadable file).
mod common;
use common::capture;
use freedrop_shared::wire::{self, Body, Event, EventKind, Frame};
use freedrop_tests::{Cli, Run};
use std::io::Write;

fn freedrop(args: &[&str], stdin: Option<&[u8]>) -> Run {
    Cli::new(env!("CARGO_BIN_EXE_freedrop")).run_with_input(args, stdin)
}

#[test]
fn decodes_into_engineering_units() {
    let dir = tempfile::tempdir().unwrap();
    let cap = dir.path().join("cap.bin");
    std::fs::write(&cap, capture()).unwrap();
    let out = dir.path().join("out");
    let o = freedrop(
        &[
            "decode",
            cap.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    o.succeeds();
    let t = std::fs::read_to_string(out.join("telemetry.csv")).unwrap();
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines[0], "TIME,SAMPLE,QBBI,GAZMBNI,QBBI_SAT,GAZMBNI_SAT");
    assert_eq!(lines.len(), 101);
    // set 40: TIME = (40 − 30)/1000 s; QBBI 40 counts × 0.5; GAZMBNI −40 × 0.25
    assert_eq!(lines[41], "0.0100000,40,20,-10,0,0");
    // saturation: |−50| ≥ 50 on GAZMBNI from set 50
    assert!(lines[51].ends_with(",0,1"), "{}", lines[51]);
    assert!(lines[1].starts_with("-0.0300000,0,"));
    let e = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(
        e.contains(",ARMED,") && e.contains("0.0000000,30,1,RELEASE"),
        "{e}"
    );
    let link: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("link.json")).unwrap()).unwrap();
    assert_eq!(link["frames_good"], 14);
    assert_eq!(link["ended"], "disarmed");
    assert_eq!(link["frames_bad"], 0);
    assert_eq!(link["complete"], true);
    assert_eq!(link["segments"][0]["sets"], 100);
    assert_eq!(link["segments"][0]["sets_missing"], 0);
    assert_eq!(link["segments"][0]["time_origin"], "release");
}

#[test]
fn gaps_are_reported_with_their_times() {
    // drop the frame of block 5 (sets 50–59)
    let cap = capture();
    let pieces: Vec<&[u8]> = cap.split_inclusive(|&b| b == 0).collect();
    let kept: Vec<u8> = pieces
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 8)
        .flat_map(|(_, p)| p.to_vec())
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = freedrop(
        &["decode", "-", "--out", out.to_str().unwrap()],
        Some(&kept),
    );
    o.succeeds();
    let link: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("link.json")).unwrap()).unwrap();
    let g = &link["segments"][0]["sample_gaps"][0];
    assert_eq!(
        (g["from"].as_u64(), g["to"].as_u64(), g["count"].as_u64()),
        (Some(50), Some(59), Some(10))
    );
    assert!((g["time_from"].as_f64().unwrap() - 0.020).abs() < 1e-9);
    assert_eq!(link["sequence_gaps"][0]["missing"], 1);
    assert_eq!(link["frames_missing"], 1);
}

#[test]
fn from_tcp() {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap();
    let cap = capture();
    let server = std::thread::spawn(move || {
        let (mut s, _) = l.accept().unwrap();
        s.write_all(&cap).unwrap();
    });
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = freedrop(
        &[
            "decode",
            &format!("tcp://{addr}"),
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    server.join().unwrap();
    o.succeeds();
    assert_eq!(lines_of(&out.join("telemetry.csv")), 101);
}

/// Lines in a text file.
fn lines_of(path: &std::path::Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

fn fails(args: &[&str], stdin: Option<&[u8]>, code: i32, needle: &str) {
    freedrop(args, stdin).fails(code).says(needle).one_message();
}

#[test]
fn bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    // not a capture
    let junk = dir.path().join("report.txt");
    std::fs::write(&junk, b"AEDC-TR-96-7 is a report, not a capture\n").unwrap();
    fails(
        &["decode", junk.to_str().unwrap(), "--out", o],
        None,
        2,
        "not a freedrop capture",
    );
    assert!(!out.exists(), "no output for a non-capture");
    // unreadable
    fails(
        &["decode", "/no/such/capture.bin", "--out", o],
        None,
        2,
        "/no/such/capture.bin",
    );
    // unknown version: every frame re-made with version 3
    let v3: Vec<u8> = {
        let mut raw = vec![0u8; 64];
        let body = postcard::to_slice(
            &Frame {
                version: 3,
                seq: 0,
                time_us: 0,
                body: Body::Event(Event {
                    sample: 0,
                    replay: false,
                    kind: EventKind::Armed,
                }),
            },
            &mut raw,
        )
        .unwrap()
        .to_vec();
        let mut b = body.clone();
        b.extend_from_slice(&wire::CRC.checksum(&body).to_le_bytes());
        let mut enc = vec![0u8; 80];
        let n = cobs::encode(&b, &mut enc);
        enc.truncate(n);
        enc.push(0);
        enc.repeat(5)
    };
    fails(
        &["decode", "-", "--out", o],
        Some(&v3),
        2,
        "unsupported wire-format version",
    );
    // truncated: the capture stops inside the last frame
    let cap = capture();
    fails(
        &["decode", "-", "--out", o],
        Some(&cap[..cap.len() - 7]),
        1,
        "ends inside a frame at byte offset",
    );
    let link: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("link.json")).unwrap()).unwrap();
    assert_eq!(
        link["complete"], false,
        "the outputs say they are incomplete"
    );
}

/// `--descriptions OTHER.bin`: a capture whose Description was lost decodes with the one of
/// another capture of the same layout; a file without one is refused by name.
#[test]
fn descriptions_from_another_capture() {
    let dir = tempfile::tempdir().unwrap();
    let whole = capture();
    let first = whole.iter().position(|&b| b == 0).unwrap() + 1;
    let tail = dir.path().join("tail.bin");
    std::fs::write(&tail, &whole[first..]).unwrap();
    let other = dir.path().join("other.bin");
    std::fs::write(&other, &whole).unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let t = tail.to_str().unwrap();
    // alone: every set undescribed
    fails(
        &["decode", t, "--out", o],
        None,
        2,
        "100 sample sets arrived without a self-description",
    );
    freedrop(
        &[
            "decode",
            t,
            "--out",
            o,
            "--descriptions",
            other.to_str().unwrap(),
        ],
        None,
    )
    .succeeds();
    assert_eq!(lines_of(&out.join("telemetry.csv")), 101);
    // a --descriptions file without a Description
    fails(
        &["decode", t, "--out", o, "--descriptions", t],
        None,
        2,
        "no usable version-2 self-description in it",
    );
}
