//! The instrument path's input: telemetry.csv as `freedrop decode` writes it, in engineering
//! units — the cg or nose accelerometer triads (g) and the rate gyros (rad/s), or the
//! gyro-free layout's six accelerometers — and its check against the case through the
//! stream's self-description (`link.json`).
use super::gyro_free::GYRO_FREE_COLUMNS;
use super::{MIN_SAMPLES, ReduceError, check_length};
use crate::case::Case;
use crate::columns::{Cells, read_columns};
use std::path::Path;

/// An instrument record: telemetry as `freedrop decode` writes it (telemetry.csv), in
/// engineering units: the cg accelerometers (g), the rate gyros (rad/s) and, if present, the
/// nose accelerometers (g).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InstrumentRecord {
    /// TIME, s.
    pub time: Vec<f64>,
    /// GAXMBBI, GAYMBBI, GAZMBBI, g (None: the triad is at the nose, see `nose`).
    pub ga_cg: Option<[Vec<f64>; 3]>,
    /// PBBI, QBBI, RBBI, rad/s.
    pub rates: [Vec<f64>; 3],
    /// GAXMBNI, GAYMBNI, GAZMBNI, g.
    pub ga_nose: Option<[Vec<f64>; 3]>,
    /// The gyro-free layout (`firmware::layout::gyro_free_6`), g: GAYMBNI, GAZMBNI (nose),
    /// GAYMBTI, GAZMBTI (tail), GAZMBLI, GAZMBRI (left and right of the cg). The rates are
    /// then integrated from the angular accelerations the pairs measure.
    pub gyro_free: Option<[Vec<f64>; 6]>,
}

/// Read telemetry.csv: TIME, the gyros and the cg or the nose accelerometer triad, or the
/// gyro-free layout's six accelerometers (then no gyros).
pub fn read_telemetry(path: &Path) -> Result<InstrumentRecord, ReduceError> {
    // which of the chosen columns are what
    let mut layout = (false, false, false); // (gyro-free, cg triad, nose triad)
    let hint = |t: f64, prev: f64| {
        format!(
            "TIME {t} does not increase (after {prev}; a gap or a second segment? reduce one segment at a time)"
        )
    };
    let table = read_columns(
        path,
        |head| {
            let find = |n: &str| head.iter().position(|h| h == n);
            let need = |n: &str| {
                find(n).ok_or_else(|| format!("no column {n} (the reduction needs the gyros PBBI, QBBI, RBBI and an accelerometer triad)"))
            };
            let all =
                |names: &[&str]| -> Option<Vec<usize>> { names.iter().map(|n| find(n)).collect() };
            let mut idx = vec![need("TIME")?];
            if find("PBBI").is_none()
                && let Some(gf) = all(&GYRO_FREE_COLUMNS)
            {
                layout.0 = true;
                idx.extend(gf);
                return Ok(idx);
            }
            idx.extend([need("PBBI")?, need("QBBI")?, need("RBBI")?]);
            let cg = all(&["GAXMBBI", "GAYMBBI", "GAZMBBI"]);
            let nose = all(&["GAXMBNI", "GAYMBNI", "GAZMBNI"]);
            if cg.is_none() && nose.is_none() {
                return Err("no accelerometer triad (GAXMBBI… or GAXMBNI…)".into());
            }
            layout.1 = cg.is_some();
            layout.2 = nose.is_some();
            idx.extend(cg.into_iter().flatten());
            idx.extend(nose.into_iter().flatten());
            Ok(idx)
        },
        Cells::Finite(Some(&hint)),
    )?;
    let mut cols = table.cols.into_iter();
    let time = cols.next().unwrap_or_default();
    check_length("samples", time.len(), MIN_SAMPLES).map_err(|e| ReduceError::Input {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let (gyro_free, has_cg, has_nose) = layout;
    if gyro_free {
        // (no gyros: the rates come from the accelerometers)
        let zeros = vec![0.0; time.len()];
        let gf = [(); 6].map(|_| cols.next().unwrap_or_default());
        return Ok(InstrumentRecord {
            rates: [zeros.clone(), zeros.clone(), zeros],
            gyro_free: Some(gf),
            time,
            ..Default::default()
        });
    }
    let mut next3 = || [(); 3].map(|_| cols.next().unwrap_or_default());
    let rates = next3();
    let ga_cg = has_cg.then(&mut next3);
    let ga_nose = has_nose.then(&mut next3);
    Ok(InstrumentRecord {
        time,
        ga_cg,
        rates,
        ga_nose,
        gyro_free: None,
    })
}
/// Check telemetry against the case through `link.json` beside it (written by `freedrop
/// decode` with the stream's self-description): the columns the reduction uses must sit where
/// the case puts them — the cg triad at the cg, the nose triad at the case's nose point (to
/// 1 % of XLM), the gyros present. Without a link.json there is nothing to check.
pub fn check_channels(case: &Case, telemetry: &Path) -> Result<(), ReduceError> {
    let link = telemetry.with_file_name("link.json");
    let Ok(text) = std::fs::read_to_string(&link) else {
        return Ok(());
    };
    let bad = |message: String| ReduceError::Input {
        path: link.display().to_string(),
        message,
    };
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let file = telemetry
        .file_name()
        .map(|f| f.to_string_lossy().into_owned());
    let Some(seg) = json
        .get("segments")
        .and_then(|v| v.as_array())
        .and_then(|v| v.iter().find(|s| s["file"].as_str() == file.as_deref()))
    else {
        return Ok(());
    };
    let Some(table) = seg["channel_table"].as_array() else {
        return Ok(());
    };
    let st = &case.store;
    let tol = 0.01 * st.xlm;
    let nose = [st.xcg, 0.0, -st.zcg];
    for ch in table {
        let name = ch["name"].as_str().unwrap_or("");
        let at: Vec<f64> = ch["location"]
            .as_array()
            .map(|v| v.iter().filter_map(|x| x.as_f64()).collect())
            .unwrap_or_default();
        let want = match name {
            "GAXMBBI" | "GAYMBBI" | "GAZMBBI" => Some([0.0; 3]),
            "GAXMBNI" | "GAYMBNI" | "GAZMBNI" => Some(nose),
            _ => None,
        };
        if let Some(w) = want
            && let &[a0, a1, a2] = at.as_slice()
            && at.iter().zip(w).any(|(a, b)| (a - b).abs() > tol)
        {
            return Err(bad(format!(
                "case {} does not match the telemetry's channels: {name} is at ({:.4}, {:.4}, {:.4}) ft from the cg in the stream's self-description, the case puts it at ({:.4}, {:.4}, {:.4}) ft",
                case.run, a0, a1, a2, w[0], w[1], w[2]
            )));
        }
    }
    Ok(())
}
