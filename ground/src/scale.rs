//! `freedrop scale`: a case's properties laid out the way Table 1 lists them, before and after
//! scaling, as an aligned table or CSV with the report's names as headers; and the scaling
//! itself ([`scale_case`]: by a law and Λ, or back to full scale, named after the built-in run
//! it is).
use crate::case::quantity::Dim;
use crate::case::{AccelLocation, Case, CaseError};
use crate::format::{UnitSystem, lambda_text, sig};
use crate::text_table::Table;
use freedrop_shared::scaling::{Law, Scaling};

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
    for rows in cases.iter().skip(1) {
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
    let mut t = Table::new("  ");
    for line in table {
        t.row(line);
    }
    t.render()
}

/// What `freedrop scale` is asked to do with a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Request {
    /// The law (`--law`); with [`Request::inverse`] it may be absent (the case's own).
    pub law: Option<Law>,
    /// Λ (`--lambda`), given with the law.
    pub lambda: Option<f64>,
    /// Q'/Q.
    pub q_ratio: f64,
    /// T'/T.
    pub t_ratio: f64,
    /// From model scale to full scale.
    pub inverse: bool,
}

/// `source` scaled as `r` asks, named after the built-in run it is if any (101 heavy 1/15 at
/// Q'/Q = 0.3 is 202), else after its source, law and Λ (`101-heavy-1/20`; `NAME-full` back at full scale).
pub fn scale_case(source: &Case, r: &Request) -> Result<Case, CaseError> {
    let wrong = |m: &str| CaseError::NotApplicable(m.into());
    let scaling = match (r.law, r.lambda) {
        (Some(law), Some(lambda)) => Some(Scaling::new(law, lambda, r.q_ratio, r.t_ratio)?),
        (Some(_), None) => return Err(wrong("--law needs --lambda (e.g. --lambda 1/15)")),
        (None, Some(_)) => return Err(wrong("--lambda needs --law (froude, heavy or light)")),
        (None, None) => None,
    };
    let mut result = if r.inverse {
        source.to_full(scaling.as_ref())?
    } else {
        let s = scaling.ok_or_else(|| {
            wrong("give --law and --lambda (or --inverse for a model-scale case)")
        })?;
        source.to_model(&s)?
    };
    match crate::case::identify(&result) {
        Some(run) => result = crate::case::builtin(run)?,
        None => {
            result.run = match &result.scale {
                Some(s) => format!("{}-{}-{}", source.run, s.law, lambda_text(s.lambda)),
                None => format!("{}-full", source.run),
            };
        }
    }
    Ok(result)
}

/// `freedrop scale`'s table: the source run and how it was scaled, then both cases side by side.
pub fn comparison_table(
    source: &Case,
    result: &Case,
    units: UnitSystem,
) -> Result<String, CaseError> {
    let label = |c: &Case| match &c.scale {
        None => "FULL SCALE".to_string(),
        Some(s) => format!("{} {}", s.law.name().to_uppercase(), lambda_text(s.lambda)),
    };
    let how = match &result.scale {
        Some(s) => format!(
            "Scaled to model by the {} law: Λ = {} = {}, Q'/Q = {}, T'/T = {}",
            s.law,
            lambda_text(s.lambda),
            sig(s.lambda, 6),
            s.qratio,
            s.tratio
        ),
        None => "Scaled to full scale by the inverse law".to_string(),
    };
    let mut out = format!("Run {}: {}\n{how}\n\n", source.run, source.description);
    out.push_str(&to_table(
        &[label(source), label(result)],
        &[rows(source)?, rows(result)?],
        units,
    ));
    Ok(out)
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

    #[test]
    fn scaling_101_heavy_is_202_and_its_table_says_so() {
        let source = builtin("101").unwrap();
        let heavy = |lambda| Request {
            law: Some(Law::Heavy),
            lambda: Some(lambda),
            q_ratio: 0.3,
            t_ratio: 1.0,
            inverse: false,
        };
        let result = scale_case(&source, &heavy(1.0 / 15.0)).unwrap();
        assert_eq!(result, builtin("202").unwrap());
        let text = comparison_table(&source, &result, UnitSystem::Feet).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("Run 101: Baseline, 1/4th-full tank, aft cg, full scale")
        );
        assert_eq!(
            lines.next(),
            Some("Scaled to model by the heavy law: Λ = 1/15 = 0.0666667, Q'/Q = 0.3, T'/T = 1")
        );
        assert_eq!(lines.next(), Some(""));
        assert_eq!(
            lines.next(),
            Some("NAME       FULL SCALE  HEAVY 1/15   UNIT      DESCRIPTION")
        );
        assert_eq!(
            lines.next(),
            Some("RUN        101         202                    run")
        );
        assert_eq!(
            scale_case(&source, &heavy(0.05)).unwrap().run,
            "101-heavy-1/20"
        );
        let back = Request {
            law: None,
            lambda: None,
            q_ratio: 1.0,
            t_ratio: 1.0,
            inverse: true,
        };
        assert_eq!(scale_case(&result, &back).unwrap().run, "101");
        let e = scale_case(
            &source,
            &Request {
                lambda: None,
                ..heavy(1.0)
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "--law needs --lambda (e.g. --lambda 1/15)");
        assert!(scale_case(&source, &back).is_err());
    }
}
