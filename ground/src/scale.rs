//! `freedrop scale`: a case's properties laid out the way Table 1 lists them, before and after
//! scaling, as an aligned table or CSV with the report's names as headers.
use crate::case::{AccelLocation, Case, CaseError};
use crate::units::{Dim, UnitSystem, sig};

/// One cell of a property table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A number in the property's default unit.
    Num(f64),
    /// Text (run names, laws, locations).
    Text(String),
    /// Not given for this case.
    Empty,
}

/// One property: its report-style name, dimension, description and value.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Upper-case name (report nomenclature, or `docs/nomenclature.md`).
    pub name: String,
    /// Dimension (for unit conversion).
    pub dim: Dim,
    /// What it is.
    pub description: String,
    /// Its value.
    pub cell: Cell,
}

fn num(name: &str, dim: Dim, description: &str, x: f64) -> Row {
    Row {
        name: name.into(),
        dim,
        description: description.into(),
        cell: Cell::Num(x),
    }
}

fn opt(name: &str, dim: Dim, description: &str, x: Option<f64>) -> Row {
    Row {
        name: name.into(),
        dim,
        description: description.into(),
        cell: x.map_or(Cell::Empty, Cell::Num),
    }
}

fn text(name: &str, description: &str, t: String) -> Row {
    Row {
        name: name.into(),
        dim: Dim::Number,
        description: description.into(),
        cell: Cell::Text(t),
    }
}

/// The properties of a case in Table 1's order, then the rest of the case and the free-stream
/// (tunnel, for a model) conditions.
pub fn rows(case: &Case) -> Result<Vec<Row>, CaseError> {
    use Dim::*;
    let st = &case.store;
    let sc = case.scale.as_ref();
    let fs = case.free_stream()?;
    let mut r = vec![
        text("RUN", "run", case.run.clone()),
        text(
            "LAW",
            "scaling law (FULL = full scale)",
            sc.map_or("FULL".into(), |s| s.law.name().to_uppercase()),
        ),
        num(
            "LAMBDA",
            Number,
            "scale factor Λ",
            sc.map_or(1.0, |s| s.lambda),
        ),
        opt(
            "QRATIO",
            Number,
            "tunnel/flight dynamic pressure Q'/Q",
            sc.map(|s| s.qratio),
        ),
        opt(
            "TRATIO",
            Number,
            "tunnel/flight static temperature T'/T",
            sc.map(|s| s.tratio),
        ),
        num("DT", Time, "integration time step", case.simulation.dt),
        num("DTOUT", Time, "output time step", case.simulation.dtout),
        num("DURATION", Time, "simulated time", case.simulation.duration),
        num("S", Area, "reference area", st.s),
        num("XLL", Length, "rolling-moment reference length", st.xll),
        num("XLM", Length, "pitching-moment reference length", st.xlm),
        num("XLN", Length, "yawing-moment reference length", st.xln),
        num(
            "WT",
            Weight,
            "weight (on a scale at standard gravity)",
            st.wt,
        ),
        num("XCG", Length, "cg station aft of the nose", st.xcg),
        num("ZCG", Length, "cg below the body centreline", st.zcg),
        opt("IXX", Inertia, "roll moment of inertia", st.ixx),
        num("IYY", Inertia, "pitch moment of inertia", st.iyy),
        opt("IZZ", Inertia, "yaw moment of inertia", st.izz),
        num("IXY", Inertia, "product of inertia", st.ixy),
        num("IXZ", Inertia, "product of inertia", st.ixz),
        num("IYZ", Inertia, "product of inertia", st.iyz),
        opt("CLP", Number, "roll-damping derivative, per rad", st.clp),
        num("CMQ", Number, "pitch-damping derivative, per rad", st.cmq),
        opt("CNR", Number, "yaw-damping derivative, per rad", st.cnr),
    ];
    let pv = case.pivot.as_ref();
    r.extend([
        opt(
            "XBBH",
            Length,
            "cg relative to the pivot, body X",
            pv.map(|p| p.xbbh),
        ),
        opt(
            "YBBH",
            Length,
            "cg relative to the pivot, body Y",
            pv.map(|p| p.ybbh),
        ),
        opt(
            "ZBBH",
            Length,
            "cg relative to the pivot, body Z",
            pv.map(|p| p.zbbh),
        ),
        opt(
            "THABPR",
            Angle,
            "pylon pitch angle at pivot release",
            pv.map(|p| p.thabpr),
        ),
    ]);
    let ej = case.ejector.as_ref();
    r.extend([
        opt(
            "XFE",
            Length,
            "ejector station aft of the nose",
            ej.map(|e| e.xfe),
        ),
        opt("STROKE", Length, "ejector stroke", ej.map(|e| e.stroke)),
    ]);
    for (i, seg) in ej.map_or(&[][..], |e| &e.law[..]).iter().enumerate() {
        let n = i + 1;
        r.extend([
            num(
                &format!("EJ{n}_FROM"),
                Length,
                &format!("ejector law segment {n}: start of stroke"),
                seg.from,
            ),
            num(
                &format!("EJ{n}_TO"),
                Length,
                &format!("ejector law segment {n}: end of stroke"),
                seg.to,
            ),
            num(
                &format!("EJ{n}_F0"),
                Weight,
                &format!("ejector law segment {n}: force F = F0 - SLOPE*stroke"),
                seg.f0,
            ),
            num(
                &format!("EJ{n}_SLOPE"),
                ForcePerLength,
                &format!("ejector law segment {n}: force decrease per unit stroke"),
                seg.slope,
            ),
        ]);
    }
    let accel = match case.sensors.accel {
        AccelLocation::Cg => "CG",
        AccelLocation::Nose => "NOSE",
    };
    r.extend([
        text("ACCEL", "accelerometer location", accel.into()),
        num(
            "H",
            Length,
            "pressure altitude of the flight condition",
            case.flight.h,
        ),
        num(
            "ALPHA",
            Angle,
            "aircraft angle of attack",
            case.flight.alpha,
        ),
        num("GAMMA", Angle, "flight-path angle", case.flight.gamma),
        num(
            "IP",
            Angle,
            "store pitch incidence at carriage",
            case.flight.ip,
        ),
        num(
            "MACH",
            Number,
            if sc.is_some() {
                "tunnel Mach number"
            } else {
                "flight Mach number"
            },
            fs.mach,
        ),
        num("VINF", Velocity, "free-stream velocity V∞ (UIIW)", fs.vinf),
        num(
            "TINF",
            Temperature,
            "free-stream static temperature",
            fs.tinf,
        ),
        num("RHOINF", Density, "free-stream density", fs.rhoinf),
        num("PINF", Pressure, "free-stream static pressure", fs.pinf),
        num("QINF", Pressure, "free-stream dynamic pressure Q∞", fs.qinf),
        num(
            "GG",
            Acceleration,
            "gravity acting on the store (the light law needs g')",
            fs.gg,
        ),
    ]);
    Ok(r)
}

fn header(row: &Row, units: UnitSystem) -> String {
    let (k, u) = units.convert(row.dim);
    if k == 1.0 {
        row.name.clone()
    } else {
        format!(
            "{}_{}",
            row.name,
            u.replace('-', "").replace('/', "PER").to_uppercase()
        )
    }
}

fn unit_of(row: &Row, units: UnitSystem) -> &'static str {
    match row.cell {
        Cell::Text(_) => "",
        _ => units.convert(row.dim).1,
    }
}

fn cell_text(c: &Cell, dim: Dim, units: UnitSystem, digits: Option<usize>) -> String {
    match c {
        Cell::Num(x) => {
            let v = x * units.convert(dim).0;
            match digits {
                Some(d) => sig(v, d),
                None => format!("{v}"),
            }
        }
        Cell::Text(t) => t.clone(),
        Cell::Empty => String::new(),
    }
}

/// CSV: a header row of the report's names and one row per case, full precision.
pub fn to_csv(cases: &[Vec<Row>], units: UnitSystem) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    if let Some(first) = cases.first() {
        w.write_record(first.iter().map(|r| header(r, units)))?;
    }
    for rows in cases {
        w.write_record(rows.iter().map(|r| cell_text(&r.cell, r.dim, units, None)))?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// An aligned table: NAME, one value column per case (labelled), UNIT, DESCRIPTION; six
/// significant digits. Rows are matched by name; a row missing from one case is blank there.
pub fn to_table(labels: &[String], cases: &[Vec<Row>], units: UnitSystem) -> String {
    let Some(first) = cases.first() else {
        return String::new();
    };
    let mut names: Vec<&Row> = first.iter().collect();
    for rows in &cases[1..] {
        for r in rows {
            if !names.iter().any(|n| n.name == r.name) {
                names.push(r);
            }
        }
    }
    let mut table: Vec<Vec<String>> = vec![];
    let mut head = vec!["NAME".to_string()];
    head.extend(labels.iter().cloned());
    head.extend(["UNIT".to_string(), "DESCRIPTION".to_string()]);
    table.push(head);
    for n in &names {
        let mut line = vec![n.name.clone()];
        for rows in cases {
            let cell = rows
                .iter()
                .find(|r| r.name == n.name)
                .map(|r| &r.cell)
                .unwrap_or(&Cell::Empty);
            let t = cell_text(cell, n.dim, units, Some(6));
            line.push(if t.is_empty() { "-".into() } else { t });
        }
        line.push(unit_of(n, units).into());
        line.push(n.description.clone());
        table.push(line);
    }
    let cols = table[0].len();
    let widths: Vec<usize> = (0..cols)
        .map(|c| {
            table
                .iter()
                .map(|l| l[c].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for line in &table {
        let mut s = String::new();
        for (c, cell) in line.iter().enumerate() {
            if c + 1 == cols {
                s.push_str(cell);
            } else {
                let pad = widths[c] - cell.chars().count();
                s.push_str(cell);
                s.push_str(&" ".repeat(pad + 2));
            }
        }
        out.push_str(s.trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::builtin;

    #[test]
    fn csv_has_report_names_and_full_precision() {
        let rows = rows(&builtin("202").unwrap()).unwrap();
        let text = to_csv(&[rows], UnitSystem::Feet).unwrap();
        let mut rdr = csv::Reader::from_reader(text.as_bytes());
        let h = rdr.headers().unwrap().clone();
        let rec = rdr.records().next().unwrap().unwrap();
        let get = |n: &str| {
            rec.get(h.iter().position(|x| x == n).unwrap())
                .unwrap()
                .to_string()
        };
        assert_eq!(get("RUN"), "202");
        assert_eq!(get("LAW"), "HEAVY");
        let wt: f64 = get("WT").parse().unwrap();
        assert!((wt - 1611.0 * 0.3 / 225.0).abs() < 1e-12);
        assert_eq!(get("IXX"), "");
        assert_eq!(
            get("EJ1_SLOPE").parse::<f64>().unwrap(),
            1400.0 * 0.3 / 15.0
        );
    }

    #[test]
    fn inch_units_rename_headers() {
        let rows = rows(&builtin("202").unwrap()).unwrap();
        let text = to_csv(&[rows], UnitSystem::Inches).unwrap();
        let header = text.lines().next().unwrap();
        assert!(
            header.contains("XCG_IN")
                && header.contains("IYY_LBIN2")
                && header.contains("S_IN2")
                && header.contains("EJ1_SLOPE_LBPERIN"),
            "{header}"
        );
        assert!(header.contains(",WT,"));
    }

    #[test]
    fn table_is_aligned() {
        let a = rows(&builtin("101").unwrap()).unwrap();
        let b = rows(&builtin("202").unwrap()).unwrap();
        let t = to_table(&["FULL".into(), "MODEL".into()], &[a, b], UnitSystem::Feet);
        let wt = t.lines().find(|l| l.starts_with("WT ")).unwrap();
        assert!(
            wt.contains("1611") && wt.contains("2.148") && wt.contains("lb"),
            "{wt}"
        );
        let col = t.lines().next().unwrap().find("MODEL").unwrap();
        assert_eq!(&wt[col..col + 5], "2.148");
    }
}
