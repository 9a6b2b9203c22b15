//! Slower sensor groups (`docs/wire-format.md` §4: each group at its own rate, with its own
//! sample index and TIME). `freedrop decode` writes group G of a segment beside the base
//! group's file: `telemetry.gG.csv` beside `telemetry.csv`, `telemetry-2.gG.csv` beside
//! `telemetry-2.csv`, with the same TIME origin. The instrument path works at the base group's
//! instants, so a slower group's channels are brought to them by Akima interpolation between
//! the group's own samples (Akima 1970, `crate::akima`) — never across one of the group's
//! gaps and never beyond its ends: a base instant there gets no value, and the reduction
//! leaves that row out and says how many ([`Resampled::missing`]).
use super::ReduceError;
use crate::akima::Akima;
use crate::columns::{Cells, read_columns};
use std::path::{Path, PathBuf};

/// Fewest consecutive samples of a group a run is interpolated over (Akima needs five points
/// for its slopes to be its own, not the end conditions').
pub const MIN_RUN: usize = 5;

/// The files of the slower groups beside a base-group telemetry file, in group order.
pub fn group_files(telemetry: &Path) -> Vec<PathBuf> {
    let Some(stem) = telemetry
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
    else {
        return vec![];
    };
    (1..=3)
        .map(|g| telemetry.with_file_name(format!("{stem}.g{g}.csv")))
        .filter(|p| p.is_file())
        .collect()
}

/// A slower group's file: its TIME, its SAMPLE index, and the columns asked for that it has.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupFile {
    /// The file.
    pub path: PathBuf,
    /// Names of the columns read, in `columns` order.
    pub names: Vec<String>,
    /// TIME, s.
    pub time: Vec<f64>,
    /// SAMPLE, the group's own index.
    pub sample: Vec<f64>,
    /// The columns.
    pub columns: Vec<Vec<f64>>,
}

/// Read the columns of `wanted` that the group file at `path` has (with TIME and SAMPLE).
pub fn read_group(path: &Path, wanted: &[&str]) -> Result<GroupFile, ReduceError> {
    let mut names = vec![];
    let hint = |t: f64, prev: f64| format!("TIME {t} does not increase (after {prev})");
    let table = read_columns(
        path,
        |head| {
            let find = |n: &str| head.iter().position(|h| h == n);
            let mut idx = vec![
                find("TIME").ok_or("no column TIME")?,
                find("SAMPLE").ok_or("no column SAMPLE")?,
            ];
            for w in wanted {
                if let Some(i) = find(w) {
                    idx.push(i);
                    names.push(w.to_string());
                }
            }
            Ok(idx)
        },
        Cells::Finite(Some(&hint)),
    )?;
    let mut cols = table.cols.into_iter();
    let time = cols.next().unwrap_or_default();
    let sample = cols.next().unwrap_or_default();
    Ok(GroupFile {
        path: path.to_path_buf(),
        names,
        time,
        sample,
        columns: cols.collect(),
    })
}

/// A group's columns at the base instants.
#[derive(Clone, Debug, PartialEq)]
pub struct Resampled {
    /// Per column, the value at each base instant (NaN where there is none).
    pub columns: Vec<Vec<f64>>,
    /// Base instants with no value: outside every run of at least [`MIN_RUN`] consecutive
    /// samples of the group.
    pub missing: usize,
}

/// The runs of consecutive samples (SAMPLE going up by 1) of at least [`MIN_RUN`], as index
/// ranges.
fn runs(sample: &[f64]) -> Vec<std::ops::Range<usize>> {
    let mut out = vec![];
    let mut start = 0;
    for i in 1..=sample.len() {
        let breaks = match (sample.get(i - 1), sample.get(i)) {
            (Some(a), Some(b)) => b - a != 1.0,
            _ => true,
        };
        if breaks {
            if i - start >= MIN_RUN {
                out.push(start..i);
            }
            start = i;
        }
    }
    out
}

/// Bring `g`'s columns to the base instants `time` (increasing).
pub fn resample(g: &GroupFile, time: &[f64]) -> Result<Resampled, ReduceError> {
    let mut columns = vec![vec![f64::NAN; time.len()]; g.columns.len()];
    let bad = |e: crate::akima::AkimaError| ReduceError::Input {
        path: g.path.display().to_string(),
        message: e.to_string(),
    };
    for run in runs(&g.sample) {
        let (Some(x), Some(&lo), Some(&hi)) = (
            g.time.get(run.clone()),
            g.time.get(run.start),
            g.time.get(run.end - 1),
        ) else {
            continue;
        };
        // the base instants inside this run
        let first = time.partition_point(|&t| t < lo);
        let last = time.partition_point(|&t| t <= hi);
        let Some(at) = time.get(first..last) else {
            continue;
        };
        for (out, col) in columns.iter_mut().zip(&g.columns) {
            let Some(y) = col.get(run.clone()) else {
                continue;
            };
            let spline = Akima::new(x, y).map_err(bad)?;
            for (o, &t) in out.iter_mut().skip(first).zip(at) {
                *o = spline.value(t);
            }
        }
    }
    let missing = (0..time.len())
        .filter(|&i| columns.iter().any(|c| c.get(i).is_none_or(|v| v.is_nan())))
        .count();
    Ok(Resampled { columns, missing })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn group(time: Vec<f64>, sample: Vec<f64>, y: Vec<f64>) -> GroupFile {
        GroupFile {
            path: "t.g1.csv".into(),
            names: vec!["GAXMBBI".into()],
            time,
            sample,
            columns: vec![y],
        }
    }

    #[test]
    fn a_slow_group_is_interpolated_to_the_base_instants_and_not_across_its_gaps() {
        // a 3,200 Hz group of a 100 Hz sine, with samples 40..49 lost; base instants at
        // 10,000 Hz
        let f = |t: f64| (2.0 * std::f64::consts::PI * 100.0 * t).sin();
        let keep = |k: &u32| !(40..50).contains(k);
        let ks: Vec<u32> = (0..100).filter(keep).collect();
        let time: Vec<f64> = ks.iter().map(|&k| f64::from(k) / 3200.0).collect();
        let g = group(
            time.clone(),
            ks.iter().map(|&k| f64::from(k)).collect(),
            time.iter().map(|&t| f(t)).collect(),
        );
        let base: Vec<f64> = (0..320).map(|n| f64::from(n) / 10_000.0).collect();
        let r = resample(&g, &base).unwrap();
        let mut worst = 0.0f64;
        let mut at_samples = 0;
        for (i, &t) in base.iter().enumerate() {
            let k = t * 3200.0;
            let v = r.columns[0][i];
            if (k > 39.0 && k < 50.0) || k > 99.0 {
                assert!(v.is_nan(), "no value in the gap or past the end: t {t}");
                continue;
            }
            // at a group sample the value is the sample's
            if (k - k.round()).abs() < 1e-9 {
                assert!((v - f(t)).abs() < 1e-12);
                at_samples += 1;
            }
            // 32 samples a period: Akima's error is below 0.1 % of the amplitude (a
            // sample-and-hold would be up to 19 %)
            worst = worst.max((v - f(t)).abs());
        }
        assert!(at_samples > 10);
        assert!(worst < 1e-3, "{worst}");
        let in_gap = base
            .iter()
            .filter(|&&t| {
                let k = t * 3200.0;
                (k > 39.0 && k < 50.0) || k > 99.0
            })
            .count();
        assert_eq!(r.missing, in_gap);
    }

    #[test]
    fn runs_shorter_than_five_samples_are_not_interpolated() {
        assert_eq!(
            runs(&[0.0, 1.0, 2.0, 3.0, 10.0, 11.0, 12.0, 13.0, 14.0]),
            vec![4..9]
        );
        assert!(runs(&[]).is_empty());
    }
}
