//! Fuzz the case-file loader (`Case::from_toml`: TOML, the field parsers, the cross-field and
//! physical-range checks) and what a valid case leads to: a short simulation (at most 0.02 s or
//! 2,000 integration steps, whichever is shorter) whose trajectory must hold no NaN and that
//! must not diverge — a case the loader accepts must never simulate into NaN.
#![no_main]
use freedrop_ground::case::Case;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

/// The longest simulated time one input runs, s.
const SPAN: f64 = 0.02;
/// The most integration steps one input runs.
const STEPS: f64 = 2000.0;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut case) = Case::from_toml(text, Path::new("fuzz.toml")) else {
        return;
    };
    let sim = &mut case.simulation;
    sim.duration = sim.duration.min(SPAN).min(STEPS * sim.dt);
    let trajectory = match freedrop_hil::sim::run(&case, None, None) {
        Ok(t) => t,
        // the simulation's own refusal of a state that is no longer finite is honest, but a
        // case the loader accepts should not get there: a finding, like NaN rows
        Err(e @ freedrop_hil::sim::SimError::Diverged(_)) => panic!("{e}\n{text}"),
        Err(_) => return,
    };
    for (k, row) in trajectory.rows.iter().enumerate() {
        for ((name, _), v) in trajectory.columns.iter().zip(row) {
            assert!(
                !v.is_nan(),
                "a valid case simulated into NaN: {name} at row {k}\n{text}"
            );
        }
    }
});
