//! The board's one-tick-late hand-over (`Pace`, `release_due`, as `main.rs`'s `sample` and
//! `deliver` use them) against a sampler that reads its source in the tick itself (the
//! polled firmware, and the QEMU and in-process targets): the same record, the same set
//! times, and release events at the same sample index.
use freedrop_feather_plan::{Pace, Step, release_due};
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::standard_9;
use freedrop_firmware::record::Record;
use freedrop_firmware::sampler::Sampler;
use freedrop_firmware::source::{Fault, SampleSource};
use freedrop_shared::wire::Encoding;

/// A source that returns whatever set it was loaded with.
#[derive(Default)]
struct Loaded([i16; 9]);

impl SampleSource<9> for Loaded {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        *out = self.0;
        Ok(())
    }
}

/// The set "sampled" at tick k.
fn set(k: u32) -> [i16; 9] {
    core::array::from_fn(|c| (k as i16).wrapping_mul(10).wrapping_add(c as i16))
}

const PERIOD_US: u64 = 100;
const R: usize = 512;

fn cfg() -> Config {
    Config {
        model_id: "T",
        sample_rate_hz: 10_000,
        block_len: 128,
        encoding: Encoding::Rice,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    }
}

/// Run `ticks` ticks with release edges at `releases` (µs, not on a tick, at least three ticks
/// apart: the firmware's hold-off keeps edges a second apart); returns the record
/// (index → set), the index each release saw, and the sampler's time of each index.
fn run(late: bool, ticks: u32, releases: &[u64]) -> (Vec<[i16; 9]>, Vec<u32>, Vec<u64>) {
    let layout = standard_9([0.96, 0.0, 0.0067]);
    let mut record = Box::new(Record::<9, R>::new());
    let mut s = Sampler::new(Loaded::default(), &layout, &cfg(), &mut record);
    s.arm(0);
    let mut pace = Pace::default();
    let mut pending: Option<u64> = None;
    let mut seen = Vec::new();
    let mut next_release = releases.iter().copied().peekable();
    for k in 0..ticks {
        let now = u64::from(k) * PERIOD_US;
        // release edges before this tick
        while let Some(t) = next_release.next_if(|&t| t < now) {
            if late {
                pending = Some(t);
            } else {
                seen.push(s.next_index());
                s.release(t);
            }
        }
        if late {
            // the tick starts the chains for set k and delivers set k − 1
            match pace.tick(now, true) {
                Step::Deliver { at } => {
                    if let Some(t) = release_due(&mut pending, at) {
                        seen.push(s.next_index());
                        s.release(t);
                    }
                    let sampled = (at / PERIOD_US) as u32;
                    s.source_mut().0 = set(sampled);
                    s.tick(at);
                }
                Step::Start | Step::Busy | Step::Stalled => {}
            }
        } else {
            s.source_mut().0 = set(k);
            s.tick(now);
        }
    }
    let n = s.next_index();
    let rec = (0..n).filter_map(|i| s.record().get(i).copied()).collect();
    let times = (0..n).map(|i| s.due(i)).collect();
    (rec, seen, times)
}

#[test]
fn late_hand_over_keeps_sets_times_and_release_indices() {
    let releases = [1_234, 1_555, 20_001, 31_999];
    let (rec_d, rel_d, t_d) = run(false, 400, &releases);
    let (rec_l, rel_l, t_l) = run(true, 401, &releases);
    // one tick more for the late run: its last set is delivered at the tick after
    assert_eq!(rec_d.len(), 400);
    assert_eq!(rec_l, rec_d);
    assert_eq!(t_l, t_d);
    assert_eq!(rel_l, rel_d);
    // and the indices are those of the first set sampled after each edge
    assert_eq!(rel_d, vec![13, 16, 201, 320]);
}
