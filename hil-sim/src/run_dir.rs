//! A chain run's directory and what the run reports: `truth.csv` (the truth at the sample
//! instants, as `sim` writes it), `capture.bin` (the bytes the ground received), the decoder's
//! outputs (telemetry.csv, events.csv, link.json) and `summary.json`; and the summary as
//! `freedrop-hil run` prints it ([`Summary::text`]).
use crate::run::{RunConfig, RunOutput, Summary, summarise};
use crate::truth::truth_csv;
use freedrop_ground::case::Case;
use freedrop_ground::text_table::{Align, Table};
use std::path::Path;

/// Write the run's outputs into `dir` (created if need be); the run's summary.
pub fn write_run_dir(
    dir: &Path,
    case: &Case,
    cfg: &RunConfig,
    out: &RunOutput,
) -> std::io::Result<Summary> {
    std::fs::create_dir_all(dir)?;
    let truth = truth_csv(&out.sampled.columns, &out.sampled.rows, None)?;
    std::fs::write(dir.join("truth.csv"), truth)?;
    std::fs::write(dir.join("capture.bin"), &out.capture)?;
    freedrop_ground::decode::write_outputs(dir, "capture.bin", &out.deframer, &out.assembly)
        .map_err(std::io::Error::other)?;
    let s = summarise(case, cfg, out);
    std::fs::write(
        dir.join("summary.json"),
        serde_json::to_vec_pretty(&s).unwrap_or_default(),
    )?;
    Ok(s)
}

impl Summary {
    /// The run as `freedrop-hil run` prints it: sets and link, each channel's error against
    /// the truth, the target's work, and `drop_s` of drop in `wall_s` of wall time into `dir`.
    pub fn text(&self, drop_s: f64, wall_s: f64, dir: &Path) -> String {
        let mut out = format!(
            "run {} on {}, {} sets/s {}: {} sets sent, {} received, {} lost, {} replayed, {} count mismatches\n",
            self.run,
            self.target,
            self.rate_hz,
            self.encoding,
            self.sets_sent,
            self.sets_received,
            self.sets_lost,
            self.sets_replayed,
            self.count_mismatches
        );
        for g in self.groups.iter().filter(|g| g.group > 0) {
            out += &format!(
                "group {} ({} at {} samples/s): {} samples sent, {} received, {} lost, {} replayed\n",
                g.group,
                g.channels.join(", "),
                g.rate_hz,
                g.sent,
                g.received,
                g.lost,
                g.replayed
            );
        }
        if self.sets_lost > 0 || self.ground_loss != "0 missing" {
            out += &format!("the ground's account of the sets: {}\n", self.ground_loss);
        }
        out += &format!(
            "link {} baud: {:.0} B/s ({:.1} %), {} bits flipped, {} burst bytes, {} dropout bytes; frames {} good, {} rejected\n",
            self.baud,
            self.link_bytes_per_s,
            self.link_usage_percent,
            self.bits_flipped,
            self.burst_bytes,
            self.dropout_bytes,
            self.frames_good,
            self.frames_bad
        );
        // The heading as it has always been printed (its labels are not over the columns).
        out += "CHANNEL    N      MEAN ERR     RMS ERR      MAX ERR   SATURATED\n";
        let mut t = Table::new(" ")
            .column(Align::Left, 9)
            .column(Align::Right, 6)
            .column(Align::Right, 12)
            .column(Align::Right, 11)
            .column(Align::Right, 12)
            .column(Align::Right, 9);
        for ch in &self.channels {
            t.row([
                ch.name.clone(),
                ch.n.to_string(),
                format!("{:.5}", ch.mean),
                format!("{:.5}", ch.rms),
                format!("{:.5}", ch.max_abs),
                ch.saturated.to_string(),
            ]);
        }
        out += &t.render();
        let r = &self.release;
        if r.truth_sample > 0 || r.input_edges != [0] || !r.accelerometers.is_empty() {
            let list = |v: &[u64]| {
                if v.is_empty() {
                    "none".to_string()
                } else {
                    v.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
                }
            };
            out += &format!(
                "release: truth at set {}; input events at {}; accelerometer events at {}{}\n",
                r.truth_sample,
                list(&r.input),
                list(&r.accelerometers),
                r.accelerometer_error_ms
                    .map(|e| format!(" ({e:+.3} ms from the truth)"))
                    .unwrap_or_default()
            );
        }
        if let Some(w) = &self.target_work {
            out += &format!(
                "target work per set: sample interrupt {:.0} ns, main loop {:.0} ns, HIL port {:.0} ns (QEMU: instructions); {} stalls waiting for the host\n",
                w.tick_ns_per_set, w.main_ns_per_set, w.hil_ns_per_set, w.report.stalls
            );
        }
        out += &format!(
            "{:.3} s of drop in {:.2} s of wall time (real-time factor {:.3}); outputs in {}\n",
            drop_s,
            wall_s,
            wall_s / drop_s,
            dir.display()
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::ChannelError;

    #[test]
    fn the_printed_summary() {
        let s = Summary {
            run: "204".into(),
            target: "inproc".into(),
            rate_hz: 2000.0,
            encoding: "compressed".into(),
            sets_sent: 516,
            sets_received: 516,
            sets_lost: 0,
            sets_replayed: 0,
            ground_loss: "0 missing".into(),
            groups: vec![],
            sets_unsent_live: 0,
            count_mismatches: 0,
            replay_rounds: 0,
            baud: 921600,
            bytes_sent: 4486,
            bytes_received: 4486,
            link_bytes_per_s: 17016.2,
            link_usage_percent: 18.46,
            bits_flipped: 0,
            burst_bytes: 0,
            dropout_bytes: 0,
            frames_good: 14,
            frames_bad: 0,
            channels: vec![ChannelError {
                name: "GAXMBBI".into(),
                n: 516,
                mean: -0.00218,
                rms: 0.16196,
                max_abs: 0.45653,
                saturated: 0,
            }],
            target_work: None,
            release: crate::run::ReleaseSummary {
                input_edges: vec![0],
                input: vec![0],
                ..Default::default()
            },
        };
        assert_eq!(
            s.text(0.258, 1.5, Path::new("out/run-204")),
            "run 204 on inproc, 2000 sets/s compressed: 516 sets sent, 516 received, 0 lost, 0 replayed, 0 count mismatches\n\
             link 921600 baud: 17016 B/s (18.5 %), 0 bits flipped, 0 burst bytes, 0 dropout bytes; frames 14 good, 0 rejected\n\
             CHANNEL    N      MEAN ERR     RMS ERR      MAX ERR   SATURATED\n\
             GAXMBBI      516     -0.00218     0.16196      0.45653         0\n\
             0.258 s of drop in 1.50 s of wall time (real-time factor 5.814); outputs in out/run-204\n"
        );
    }
}
