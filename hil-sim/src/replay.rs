//! The ground's side of the replay after a drop, as the HIL drives it (in-process or over a
//! remote target's telemetry port): the commands for one round of the ground's
//! [`ReplayPlan`](freedrop_ground::assemble::ReplayPlan) — Describe as many times as the
//! measured link needs for one copy of the Description to get through, then one Replay per
//! request, re-blocked as small as the link needs — and the most rounds a run may take.
use freedrop_ground::assemble::ReplayPlan;
use freedrop_shared::wire::Command;

/// Most replay rounds after a drop (a round: the plan's commands, then the link drained).
pub const MAX_ROUNDS: u32 = 40;

/// Bytes of a nine-channel Description frame on the wire (449): what a copy must survive.
pub const DESCRIPTION_BYTES: f64 = 449.0;

/// Most Describe commands a round sends (the firmware queues up to 64 copies).
pub const MAX_DESCRIBES: u32 = 32;

/// Describe commands for one copy to get through with probability 0.99 at bit error rate
/// `ber`: a frame of L bytes survives with (1 − ber)^(8L). One on a clean link; at most
/// [`MAX_DESCRIBES`] (the next round asks again).
pub fn describes(ber: Option<f64>) -> u32 {
    let b = ber.unwrap_or(0.0).clamp(0.0, 0.5);
    let survive = (8.0 * DESCRIPTION_BYTES * (-b).ln_1p()).exp();
    if survive >= 0.99 {
        return 1;
    }
    let k = (0.01f64.ln() / (-survive).ln_1p()).ceil();
    if k.is_finite() {
        (k as u32).clamp(1, MAX_DESCRIBES)
    } else {
        MAX_DESCRIBES
    }
}

/// The commands of one round of `plan`, in the order to send them.
pub fn commands(plan: &ReplayPlan) -> Vec<Command> {
    let mut out = vec![];
    if plan.describe {
        out.extend((0..describes(plan.ber)).map(|_| Command::Describe));
    }
    out.extend(plan.requests.iter().map(|r| Command::Replay {
        group: r.group,
        from: r.from,
        count: r.count,
        max_sets: r.max_sets,
    }));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describes_follow_the_link() {
        assert_eq!(describes(None), 1);
        assert_eq!(describes(Some(0.0)), 1);
        // BER 1e-4: a copy survives 70 %; four copies miss all with 0.8 %
        assert_eq!(describes(Some(1e-4)), 4);
        // BER 1e-3: 2.7 % a copy; 0.99 needs 168 — capped, the next round asks again
        assert_eq!(describes(Some(1e-3)), MAX_DESCRIBES);
    }
}
