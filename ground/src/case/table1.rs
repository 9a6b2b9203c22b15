//! `freedrop scale --check-table1`: recompute Table 1's model-scale rows 201–206 from the
//! full-scale rows 101–104 by the heavy law, and list where the printed table disagrees.
//!
//! The printed rows are typed here exactly as the report prints them — they are the thing
//! being checked, never an input to a case. A printed value agrees when the law's value rounds
//! to it at the printed precision (half a unit in its last printed digit). [`listing`] and
//! [`listing_csv`] are the check as the command prints it.
use super::{AccelLocation, Case, CaseError, builtin};
use crate::format::sig;
use crate::text_table::Table;

/// Table 1 as printed, rows 201–206, in its column order (the two ejector-law columns split
/// into intercept and slope; TRATIO and ACCEL from the second half of the table).
const PRINTED: &str = "\
RUN LAMBDA DT         DTOUT     S       XLM    WT    XCG    ZCG     IYY     CMQ  XBBH   ZBBH   XFE    STROKE EJ1_F0 EJ1_SLOPE EJ2_F0 EJ2_SLOPE QRATIO TRATIO ACCEL
201 0.0667 0.00032275 0.002582  0.02576 0.1811 7.16  0.9639 -0.0067 0.01343 -15  0.3233 0.1455 0.8225 0.0333 38.667 933.30    27.778 2800      1.0    1.0    CG
202 0.0667 0.00032275 0.002582  0.02576 0.1811 2.148 0.9639 -0.0067 0.00403 -15  0.3233 0.1455 0.8225 0.0333 11.6   280       8.33   84        0.3    1.0    CG
203 0.0667 0.00032275 0.002582  0.02576 0.1811 2.148 0.9639 -0.0067 0.00403 -150 0.3233 0.1455 0.8225 0.0333 11.6   280       8.33   84        0.3    1.0    CG
204 0.0667 0.00032275 0.0003275 0.02576 0.1811 2.148 0.9639 -0.0067 0.00403 -15  0.3233 0.1455 0.8225 0.0333 11.6   280       8.33   84        0.3    1.0    CG
205 0.0667 0.00032275 0.0003275 0.02576 0.1811 2.148 0.9639 -0.0067 0.00403 -15  0.3233 0.1455 0.8225 0.0333 11.6   280       8.33   84        0.3    1.0    NOSE
206 0.0677 0.00032275 0.0003275 0.02576 0.1811 5.748 0.7389 -0.0083 0.01837 -15  0.5483 0.1439 0.8225 0.0333 11.6   280       8.33   84        0.3    1.0    CG
";

/// One printed value compared with the law's.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// Table 1 run.
    pub run: String,
    /// Column, by the report's name.
    pub field: String,
    /// As printed.
    pub printed: String,
    /// What the heavy law gives from the full-scale row (as text for ACCEL).
    pub computed: String,
    /// Whether they agree at the printed precision.
    pub agrees: bool,
    /// For a disagreement, what kind of error it looks like.
    pub note: String,
}

/// Half a unit in the last printed digit.
fn half_ulp(printed: &str) -> f64 {
    let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
    0.5 * 10f64.powi(-(decimals as i32))
}

/// The significant digits of a number's text, without sign, point or leading zeros.
fn digits(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_ascii_digit())
        .collect::<String>()
        .trim_start_matches('0')
        .to_string()
}

fn diagnose(printed: &str, p: f64, c: f64) -> String {
    if c != 0.0 {
        let ratio = p / c;
        let k = ratio.abs().log10().round();
        if k != 0.0 && (ratio / 10f64.powf(k) - 1.0).abs() < 2e-3 {
            let times = 10f64.powf(k);
            return if k > 0.0 {
                format!("{} times the law's value {}", times, sig(c, 5))
            } else {
                format!("1/{} of the law's value {}", 1.0 / times, sig(c, 5))
            };
        }
    }
    let pd = digits(printed);
    // The law's value to one more significant digit than printed: a dropped digit?
    let more = digits(&sig(c, pd.len() + 1));
    let same = digits(&sig(c, pd.len()));
    let dropped = (0..more.len()).any(|i| {
        let mut m = more.clone();
        m.remove(i);
        m == pd
    });
    if dropped {
        return format!("typo: a digit dropped from {}", sig(c, more.len()));
    }
    if same.len() == pd.len() && same.chars().zip(pd.chars()).filter(|(a, b)| a != b).count() == 1 {
        return format!("typo: one digit differs from {}", sig(c, same.len()));
    }
    format!("the law gives {}", sig(c, 6))
}

/// Every printed value of rows 201–206 checked against the heavy law applied to 101–104.
pub fn check() -> Result<Vec<Check>, CaseError> {
    let mut lines = PRINTED.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap_or_default()
        .split_whitespace()
        .collect();
    let mut out = vec![];
    for line in lines {
        let printed: Vec<&str> = line.split_whitespace().collect();
        let Some(&run) = printed.first() else {
            continue;
        };
        let c = builtin(run)?;
        for (field, text) in header.iter().zip(&printed).skip(1) {
            let (computed, agrees, note) = match law_value(&c, field) {
                Some(value) => {
                    let pv: f64 = text.parse().unwrap_or(f64::NAN);
                    let agrees = (pv - value).abs() <= half_ulp(text) * (1.0 + 1e-9);
                    (
                        sig(value, 8),
                        agrees,
                        if agrees {
                            String::new()
                        } else {
                            diagnose(text, pv, value)
                        },
                    )
                }
                None => {
                    let loc = match c.sensors.accel {
                        AccelLocation::Cg => "CG",
                        AccelLocation::Nose => "NOSE",
                    };
                    (loc.to_string(), loc == *text, String::new())
                }
            };
            out.push(Check {
                run: run.into(),
                field: field.to_string(),
                printed: text.to_string(),
                computed,
                agrees,
                note,
            });
        }
    }
    Ok(out)
}

/// The check as `freedrop scale --check-table1` prints it: how many printed values agree, then
/// an aligned table of the disagreements (of every value with `all`).
pub fn listing(checks: &[Check], all: bool) -> String {
    let agree = checks.iter().filter(|c| c.agrees).count();
    let mut out = format!(
        "Table 1 rows 201-206 recomputed from 101-104 by the heavy law (Λ = 1/15, T'/T = 1):\n{agree} of {} printed values agree at their printed precision; {} disagree.\n\n",
        checks.len(),
        checks.len() - agree
    );
    let mut t = Table::new("  ");
    t.row(["RUN", "FIELD", "PRINTED", "LAW GIVES", "VERDICT", "NOTE"]);
    for c in checks.iter().filter(|c| all || !c.agrees) {
        let verdict = if c.agrees { "ok" } else { "DISAGREES" };
        t.row([
            c.run.as_str(),
            &c.field,
            &c.printed,
            &c.computed,
            verdict,
            &c.note,
        ]);
    }
    out.push_str(&t.render());
    out
}

/// The check as CSV: RUN, FIELD, PRINTED, COMPUTED, AGREES (yes/no), NOTE; the disagreements
/// only unless `all`.
pub fn listing_csv(checks: &[Check], all: bool) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["RUN", "FIELD", "PRINTED", "COMPUTED", "AGREES", "NOTE"])?;
    for c in checks.iter().filter(|c| all || !c.agrees) {
        let agrees = if c.agrees { "yes" } else { "no" };
        w.write_record([
            c.run.as_str(),
            &c.field,
            &c.printed,
            &c.computed,
            agrees,
            &c.note,
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The value a Table 1 column takes in a built-in model case (None for ACCEL, which is text).
fn law_value(c: &Case, field: &str) -> Option<f64> {
    let s = c.scale.as_ref()?;
    let p = c.pivot.as_ref()?;
    let e = c.ejector.as_ref()?;
    Some(match field {
        "LAMBDA" => s.lambda,
        "DT" => c.simulation.dt,
        "DTOUT" => c.simulation.dtout,
        "S" => c.store.s,
        "XLM" => c.store.xlm,
        "WT" => c.store.wt,
        "XCG" => c.store.xcg,
        "ZCG" => c.store.zcg,
        "IYY" => c.store.iyy,
        "CMQ" => c.store.cmq,
        "XBBH" => p.xbbh,
        "ZBBH" => p.zbbh,
        "XFE" => e.xfe,
        "STROKE" => e.stroke,
        "EJ1_F0" => e.law.first()?.f0,
        "EJ1_SLOPE" => e.law.first()?.slope,
        "EJ2_F0" => e.law.get(1)?.f0,
        "EJ2_SLOPE" => e.law.get(1)?.slope,
        "QRATIO" => s.qratio,
        "TRATIO" => s.tratio,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_known_typos() {
        let checks = check().unwrap();
        let bad: Vec<(&str, &str)> = checks
            .iter()
            .filter(|c| !c.agrees)
            .map(|c| (c.run.as_str(), c.field.as_str()))
            .collect();
        // conventions §3: three of the four printed model-scale slopes are ten times the law's value
        // (only 202's second slope, 84, matches; 201 prints both slopes ×10, 202–206 the
        // first); 206's scale factor 0.0677 and the output step 0.0003275 of 204–206 are typos.
        let mut want = vec![("201", "EJ1_SLOPE"), ("201", "EJ2_SLOPE")];
        for r in ["202", "203", "204", "205", "206"] {
            want.push((r, "EJ1_SLOPE"));
        }
        want.extend([
            ("204", "DTOUT"),
            ("205", "DTOUT"),
            ("206", "DTOUT"),
            ("206", "LAMBDA"),
        ]);
        let mut bad_sorted = bad.clone();
        bad_sorted.sort();
        want.sort();
        assert_eq!(bad_sorted, want);
        let note = |run, field| {
            checks
                .iter()
                .find(|c| c.run == run && c.field == field)
                .unwrap()
                .note
                .clone()
        };
        assert_eq!(note("201", "EJ1_SLOPE"), "10 times the law's value 93.333");
        assert_eq!(note("202", "EJ1_SLOPE"), "10 times the law's value 28");
        assert_eq!(
            note("204", "DTOUT"),
            "typo: a digit dropped from 0.00032275"
        );
        assert_eq!(note("206", "LAMBDA"), "typo: one digit differs from 0.0667");
        assert_eq!(checks.len(), 6 * 21);
    }

    #[test]
    fn the_listing_heads_an_aligned_table_of_the_disagreements() {
        let checks = check().unwrap();
        let text = listing(&checks, false);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[1],
            "115 of 126 printed values agree at their printed precision; 11 disagree."
        );
        assert_eq!(
            lines[3],
            "RUN  FIELD      PRINTED    LAW GIVES      VERDICT    NOTE"
        );
        assert_eq!(
            lines[4],
            "201  EJ1_SLOPE  933.30     93.333333      DISAGREES  10 times the law's value 93.333"
        );
        assert_eq!(lines.len(), 4 + 11);
        assert_eq!(listing(&checks, true).lines().count(), 4 + 126);
        let csv = listing_csv(&checks, false).unwrap();
        assert_eq!(
            csv.lines().next(),
            Some("RUN,FIELD,PRINTED,COMPUTED,AGREES,NOTE")
        );
        assert_eq!(
            csv.lines().nth(1),
            Some("201,EJ1_SLOPE,933.30,93.333333,no,10 times the law's value 93.333")
        );
        assert_eq!(listing_csv(&checks, true).unwrap().lines().count(), 1 + 126);
    }
}
