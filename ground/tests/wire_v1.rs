//! Version-1 captures still decode as they did: tests/data/v1/{a..e}/capture.bin, made and
//! decoded at the last version-1 commit, must give byte-identical telemetry.csv and
//! events.csv, and a link.json with the same value for every field the version-1 decoder
//! wrote (the version-2 decoder adds fields).
use freedrop_ground::decode::decode_to_dir;
use serde_json::Value;
use std::path::Path;

/// Every field of `want` is in `got` with the same value (objects compared key by key,
/// recursively; arrays element by element).
fn same_fields(want: &Value, got: &Value, path: &str, diffs: &mut Vec<String>) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, v) in w {
                match g.get(k) {
                    Some(x) => same_fields(v, x, &format!("{path}.{k}"), diffs),
                    None => diffs.push(format!("{path}.{k}: missing")),
                }
            }
        }
        (Value::Array(w), Value::Array(g)) => {
            if w.len() != g.len() {
                diffs.push(format!("{path}: {} elements, not {}", g.len(), w.len()));
            }
            for (i, (v, x)) in w.iter().zip(g).enumerate() {
                same_fields(v, x, &format!("{path}[{i}]"), diffs);
            }
        }
        (w, g) if w != g => diffs.push(format!("{path}: {g}, not {w}")),
        _ => {}
    }
}

#[test]
fn version_1_captures_decode_as_before() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/v1");
    for case in ["a", "b", "c", "d", "e"] {
        let dir = data.join(case);
        let out = tempfile::tempdir().unwrap();
        let cap = dir.join("capture.bin");
        decode_to_dir(cap.to_str().unwrap(), out.path()).unwrap();
        for f in ["telemetry.csv", "events.csv"] {
            let want = std::fs::read(dir.join(f)).unwrap();
            let got = std::fs::read(out.path().join(f)).unwrap();
            assert!(want == got, "{case}/{f} differs");
        }
        let want: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("link.json")).unwrap()).unwrap();
        let mut got: Value =
            serde_json::from_str(&std::fs::read_to_string(out.path().join("link.json")).unwrap())
                .unwrap();
        // the fixtures were decoded from "capture.bin" in their folder
        got["source"] = Value::from("capture.bin");
        let mut diffs = vec![];
        same_fields(&want, &got, case, &mut diffs);
        assert!(diffs.is_empty(), "{case}/link.json: {diffs:#?}");
        assert_eq!(got["wire_versions"]["1"], got["frames_good"], "{case}");
        // no other files
        let mut names: Vec<String> = std::fs::read_dir(out.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["events.csv", "link.json", "telemetry.csv"],
            "{case}"
        );
    }
}
