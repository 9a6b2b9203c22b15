//! Fuzz the ground decoder end to end: any bytes → deframer (first piece, cut last piece,
//! HEAD and TAIL recovery of lost delimiters) → assembly (epochs, segments by Description id,
//! groups, held undescribed sets, events) → gaps, the replay plan and the loss summary. Must
//! never panic, never loop, never allocate without bound; and the frames found must not
//! depend on how the bytes were cut into chunks.
#![no_main]
use freedrop_ground::assemble::Assembly;
use freedrop_ground::decode::decode_bytes;
use freedrop_ground::deframe::Deframer;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // in chunks of a size the input chooses, as a live capture arrives
    let step = data.first().map_or(1, |&b| usize::from(b) + 1);
    let mut d = Deframer::new();
    let mut a = Assembly::new();
    for chunk in data.chunks(step) {
        for it in d.push(chunk) {
            a.push_item(&it);
        }
    }
    for it in d.finish() {
        a.push_item(&it);
    }
    for s in &a.segments {
        for g in &s.groups {
            let _ = g.gaps();
        }
    }
    let _ = a.replay_plan(&d.stats);
    let _ = a.loss().text();
    // the same bytes at once: the same frames and rejects
    let (whole, b) = decode_bytes(data);
    assert_eq!(whole.stats, d.stats);
    assert_eq!(b.segments.len(), a.segments.len());
});
