//! Fuzz the sample-payload decoder of `shared::wire` (raw and Rice) directly, with the block
//! shape taken from the input's first bytes.
#![no_main]
use freedrop_shared::wire::{Encoding, samples};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let sets = usize::from(data[0]) + 1;
    let channels = usize::from(data[1] % 16) + 1;
    let mut out = vec![0i16; sets * channels];
    let _ = samples::decode(&data[2..], sets, channels, Encoding::Rice, &mut out);
    let _ = samples::decode(&data[2..], sets, channels, Encoding::Raw, &mut out);
});
