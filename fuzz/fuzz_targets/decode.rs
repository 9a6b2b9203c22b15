//! Fuzz the ground decoder end to end: any bytes → deframer (with delimiter-loss recovery) →
//! assembly (segments, gaps, events). Must never panic, never loop, never allocate without
//! bound.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut d = freedrop_ground::deframe::Deframer::new();
    let mut a = freedrop_ground::assemble::Assembly::new();
    // in two pieces, as a live capture arrives
    let (x, y) = data.split_at(data.len() / 2);
    let mut items = d.push(x);
    items.extend(d.push(y));
    items.extend(d.finish());
    for it in &items {
        if let freedrop_ground::deframe::Item::Good(g) = it {
            a.push(g);
        }
    }
    for s in &a.segments {
        let _ = s.gaps();
    }
});
