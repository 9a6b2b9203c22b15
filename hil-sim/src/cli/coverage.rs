//! The lower bound on a sampling rate: a run or a film must take at least [`MIN_SAMPLES`]
//! samples over the case's simulated drop, else it yields no sets or frames and an error table of
//! zeros that reads like a perfect result (`run --rate 1`, `film --fps 0.5`).
use super::Failure;
use freedrop_ground::case::Case;
use freedrop_ground::format::sig;

/// Fewest samples (sample sets or film frames) over a drop: enough for the reduction's
/// five-point smoothing and its derivatives to have an interior, with margin.
pub const MIN_SAMPLES: f64 = 20.0;

/// Refuse `rate` (the value of `option`, per second) if it gives fewer than [`MIN_SAMPLES`]
/// `what` over `case`'s simulated time.
pub fn enough_samples(case: &Case, rate: f64, option: &str, what: &str) -> Result<(), Failure> {
    let duration = case.simulation.duration;
    let n = rate * duration;
    if n >= MIN_SAMPLES {
        Ok(())
    } else {
        Err(Failure::usage(format!(
            "{option} {rate}: {} {what} over run {}'s {} s; give at least {} per second ({MIN_SAMPLES} {what})",
            n.floor(),
            case.run,
            sig(duration, 4),
            (MIN_SAMPLES / duration).ceil()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use freedrop_ground::case::builtin;

    #[test]
    fn too_few_samples_over_the_drop() {
        let c = builtin("204").unwrap();
        let least = MIN_SAMPLES / c.simulation.duration;
        assert!(enough_samples(&c, least, "--rate", "sets").is_ok());
        let e = enough_samples(&c, 1.0, "--rate", "sets").unwrap_err();
        assert_eq!(e.code, 2);
        assert!(
            e.message.starts_with("--rate 1: 0 sets over run 204's"),
            "{}",
            e.message
        );
    }
}
