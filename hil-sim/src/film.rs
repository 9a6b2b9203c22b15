//! Film data from the simulator (`freedrop-hil film`): the flight-axis positions and angles of
//! the store at a camera's frame instants, as film reading gives them, with reading errors.
//!
//! Error model. Film is read by placing crosshairs on store reference points, frame by frame
//! (AEDC-TR-96-7, Section 2.2); the report quotes the uncertainty as the standard deviation of
//! the differences between two operators reading the same film. freedrop draws each frame's
//! reading error independently for each coordinate, normally distributed with the standard
//! deviation given (`--position-noise` ft for XFBF, YFBF, ZFBF; `--angle-noise` deg for PSIBF,
//! THABF, PHIBF). A two-operator figure s is the spread of a difference of two readings, so
//! one operator's σ = s/√2. The frame instants are exact (the film's timing marks), and the
//! trajectory is integrated so that every frame instant is an integration instant.
use crate::budget::{layout_for, sample_drop};
use crate::sim::SimError;
use freedrop_ground::case::Case;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

/// Reading errors (standard deviations per frame and coordinate).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReadingErrors {
    /// Positions, ft.
    pub position_ft: f64,
    /// Angles, degrees.
    pub angle_deg: f64,
}

/// The film columns written.
pub const COLUMNS: [&str; 7] = ["TIME", "XFBF", "YFBF", "ZFBF", "PSIBF", "THABF", "PHIBF"];

/// Frames of a case's drop at `fps`, with reading errors drawn from `seed`: rows of
/// [`COLUMNS`] (angles in degrees; re-scaled to full scale for runs 301–306, as `sim` writes
/// them).
pub fn film(
    case: &Case,
    fps: f64,
    errors: ReadingErrors,
    seed: u64,
) -> Result<Vec<[f64; 7]>, SimError> {
    let s = sample_drop(case, &layout_for(case), fps, seed)?;
    let col = |n: &str| s.columns.iter().position(|c| c.0 == n);
    let idx: Vec<usize> = COLUMNS.iter().filter_map(|n| col(n)).collect();
    let mut rng = StdRng::seed_from_u64(seed ^ 0x4649_4c4d);
    let pos = Normal::new(0.0, errors.position_ft.max(0.0)).ok();
    let ang = Normal::new(0.0, errors.angle_deg.max(0.0)).ok();
    Ok(s.rows
        .iter()
        .map(|row| {
            let mut f = [0.0; 7];
            for (v, &i) in f.iter_mut().zip(&idx) {
                *v = row.get(i).copied().unwrap_or(f64::NAN);
            }
            for (k, v) in f.iter_mut().enumerate().skip(1) {
                if let Some(d) = if k < 4 { pos } else { ang } {
                    *v += d.sample(&mut rng);
                }
            }
            f
        })
        .collect())
}

/// Film frames as CSV under [`COLUMNS`].
pub fn film_csv(frames: &[[f64; 7]]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(COLUMNS)?;
    for f in frames {
        w.write_record(f.iter().map(|v| format!("{v}")))?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_csv_has_the_report_names() {
        let text =
            String::from_utf8(film_csv(&[[0.0, 1.0, 2.0, 3.0, 4.0, 5.5, -6.0]]).unwrap()).unwrap();
        assert_eq!(
            text,
            "TIME,XFBF,YFBF,ZFBF,PSIBF,THABF,PHIBF\n0,1,2,3,4,5.5,-6\n"
        );
    }
}
