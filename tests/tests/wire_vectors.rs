//! The wire-format test vectors of `docs/wire-vectors/` (docs/wire-format.md §8): the
//! generator still makes the committed captures byte for byte, and the decoder still makes
//! the committed outputs from them — so the vectors, the spec's normative examples, and the
//! code cannot drift apart.
use freedrop_ground::decode::{decode_bytes, write_outputs};
use freedrop_tests::vectors;
use std::path::Path;

fn vectors_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/wire-vectors"))
}

#[test]
fn the_generator_makes_the_committed_captures() {
    let all = vectors::all();
    assert!(all.len() >= 10, "at least ten vectors");
    for v in all {
        let path = vectors_dir().join(v.name).join("capture.bin");
        let committed = std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (regenerate: see docs/wire-vectors/README.md)",
                path.display()
            )
        });
        assert!(
            committed == v.bytes,
            "{}: the generator makes other bytes now (regenerate the vectors and review the diff)",
            v.name
        );
    }
}

#[test]
fn the_decoder_makes_the_committed_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    for v in vectors::all() {
        let dir = vectors_dir().join(v.name);
        let bytes = std::fs::read(dir.join("capture.bin")).unwrap();
        let out = tmp.path().join(v.name);
        let (d, a) = decode_bytes(&bytes);
        write_outputs(&out, "capture.bin", &d, &a).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "capture.bin")
            .collect();
        names.sort();
        let mut made: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        made.sort();
        assert_eq!(names, made, "{}: the files", v.name);
        for n in names {
            let want = std::fs::read_to_string(dir.join(&n)).unwrap();
            let got = std::fs::read_to_string(out.join(&n)).unwrap();
            assert!(
                want == got,
                "{}/{n} differs from what the decoder makes now",
                v.name
            );
        }
    }
}
