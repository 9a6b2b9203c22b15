//! The truth as CSV (`freedrop-hil sim`'s output, a chain run's truth.csv): a header of the
//! report's column names, one row per output instant, and optionally each row's PHASE.
use crate::eom::Phase;
use freedrop_shared::scaling::Property;

/// `rows` under `columns`' names; with `phases`, a last PHASE column.
pub fn truth_csv(
    columns: &[(String, Property)],
    rows: &[Vec<f64>],
    phases: Option<&[Phase]>,
) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<&str> = columns.iter().map(|c| c.0.as_str()).collect();
    if phases.is_some() {
        head.push("PHASE");
    }
    w.write_record(&head)?;
    for (i, row) in rows.iter().enumerate() {
        let mut rec: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        if let Some(p) = phases.and_then(|p| p.get(i)) {
            rec.push(p.name().into());
        }
        w.write_record(&rec)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_rows_and_phase() {
        let columns = vec![
            ("TIME".to_string(), Property::Time),
            ("XFBF".to_string(), Property::Length),
        ];
        let rows = vec![vec![0.0, 1.5], vec![0.01, -2.0]];
        let plain = truth_csv(&columns, &rows, None).unwrap();
        assert_eq!(
            String::from_utf8(plain).unwrap(),
            "TIME,XFBF\n0,1.5\n0.01,-2\n"
        );
        let phases = [Phase::Pivot, Phase::Free];
        let with = truth_csv(&columns, &rows, Some(&phases)).unwrap();
        let text = String::from_utf8(with).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("TIME,XFBF,PHASE"));
        assert_eq!(
            lines.next(),
            Some(format!("0,1.5,{}", Phase::Pivot.name()).as_str())
        );
    }
}
