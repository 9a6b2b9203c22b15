//! `freedrop report`: plots like the report's Figures 8–15 — positions, pitch, velocities,
//! rates and their derivatives, body accelerations at the cg and nose, force and moment
//! coefficients, angle of attack — truth against reduced against other runs, as SVG and PNG
//! with units on the axes and the sources in the legend; and `report.md` tying them together
//! with the link and accuracy summary.
//!
//! A run directory holds any of: `reduced.csv` (`freedrop reduce`), `truth.csv`,
//! `telemetry.csv` and `summary.json` (`freedrop-hil run`). Every series a figure names is
//! drawn from every source that has the column.
use crate::columns::{Cells, read_columns};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Failures of a report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Reading a table.
    #[error("{path}: {message}")]
    Input {
        /// File.
        path: String,
        /// What.
        message: String,
    },
    /// A run directory that is not there.
    #[error("{0}: no such directory")]
    NoDirectory(String),
    /// Nothing to plot.
    #[error("{0}: no reduced.csv, truth.csv or telemetry.csv to plot")]
    Empty(String),
    /// Writing.
    #[error("cannot write {path}: {message}")]
    Output {
        /// File.
        path: String,
        /// What.
        message: String,
    },
}

/// A CSV table read by column name.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Headers.
    pub names: Vec<String>,
    /// Columns (NaN where a cell is empty or not a number).
    pub cols: Vec<Vec<f64>>,
}

impl Table {
    /// Read a CSV file with a header row.
    pub fn read(path: &Path) -> Result<Table, ReportError> {
        let all_with_time = |head: &csv::StringRecord| {
            if head.iter().any(|h| h == "TIME") {
                Ok((0..head.len()).collect())
            } else {
                Err("no TIME column in the header".to_string())
            }
        };
        let t = read_columns(path, all_with_time, Cells::NanIfEmpty).map_err(|e| {
            ReportError::Input {
                message: e.at_line(),
                path: e.path,
            }
        })?;
        if t.cols.first().is_none_or(Vec::is_empty) {
            return Err(ReportError::Input {
                path: path.display().to_string(),
                message: "no rows under the header".into(),
            });
        }
        Ok(Table {
            names: t.names,
            cols: t.cols,
        })
    }

    /// A column.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|i| self.cols.get(i))
            .map(Vec::as_slice)
    }
}

/// One source of data: a label for the legend and its tables.
pub struct Source {
    /// Legend label (the run or directory name and what it is).
    pub label: String,
    /// The table.
    pub table: Table,
}

/// A plotted line.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (NaN gaps split the line).
    pub points: Vec<(f64, f64)>,
}

/// A figure: title, axis labels with units, and which columns it draws.
pub struct Figure {
    /// File stem.
    pub stem: &'static str,
    /// Title.
    pub title: &'static str,
    /// Y axis label, with units.
    pub y_label: &'static str,
    /// Columns drawn.
    pub columns: &'static [&'static str],
}

/// The figures, in the report's order (Figs. 8–15).
pub const FIGURES: [Figure; 10] = [
    Figure {
        stem: "positions",
        title: "Positions, flight axes",
        y_label: "XFBF, ZFBF (ft)",
        columns: &["XFBF", "ZFBF"],
    },
    Figure {
        stem: "pitch",
        title: "Pitch angle",
        y_label: "THABF (deg)",
        columns: &["THABF"],
    },
    Figure {
        stem: "velocities",
        title: "Body-axis velocities",
        y_label: "UBBI, WBBI (ft/s)",
        columns: &["UBBI", "WBBI"],
    },
    Figure {
        stem: "rates",
        title: "Pitch rate",
        y_label: "QBBI (rad/s)",
        columns: &["QBBI"],
    },
    Figure {
        stem: "velocity-derivatives",
        title: "Body-axis velocity derivatives",
        y_label: "DUBBI, DWBBI (ft/s²)",
        columns: &["DUBBI", "DWBBI"],
    },
    Figure {
        stem: "rate-derivatives",
        title: "Pitch-rate derivative",
        y_label: "DQBBI (rad/s²)",
        columns: &["DQBBI"],
    },
    Figure {
        stem: "accelerations",
        title: "Body-measured accelerations at the cg and the nose",
        y_label: "GAXMBBI, GAZMBBI, GAZMBNI (g)",
        columns: &["GAXMBBI", "GAZMBBI", "GAZMBNI"],
    },
    Figure {
        stem: "force-coefficients",
        title: "Force coefficients",
        y_label: "CA, CN (–)",
        columns: &["CA", "CN"],
    },
    Figure {
        stem: "moment-coefficient",
        title: "Pitching-moment coefficient",
        y_label: "CLM (–)",
        columns: &["CLM"],
    },
    Figure {
        stem: "angle-of-attack",
        title: "Angle of attack",
        y_label: "ALPHAS (deg)",
        columns: &["ALPHAS"],
    },
];

/// The font every PNG is drawn with (DejaVu Sans, `assets/DejaVuSans-LICENSE.txt`): no system
/// fonts are needed.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Draw `series` into `area`.
fn draw<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    series: &[Series],
) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let finite = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in finite {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let mut chart = ChartBuilder::on(&area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let style = ShapeStyle::from(color).stroke_width(2);
        // NaN cells split the line (a coefficient does not exist on the pivot)
        let mut first = true;
        for run in s
            .points
            .split(|p| !(p.0.is_finite() && p.1.is_finite()))
            .filter(|r| !r.is_empty())
        {
            let line = chart
                .draw_series(LineSeries::new(run.iter().copied(), style))
                .map_err(|e| e.to_string())?;
            if first {
                line.label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                first = false;
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

/// Write `DIR/<stem>.svg` and `DIR/<stem>.png`; `labels` are the axes' (x, y), with units.
pub fn plot(
    dir: &Path,
    stem: &str,
    title: &str,
    labels: (&str, &str),
    series: &[Series],
) -> Result<[PathBuf; 2], ReportError> {
    register_font();
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    let out = |p: &Path, m: String| ReportError::Output {
        path: p.display().to_string(),
        message: m,
    };
    draw(
        SVGBackend::new(&svg, (960, 600)).into_drawing_area(),
        title,
        labels,
        series,
    )
    .map_err(|m| out(&svg, m))?;
    draw(
        BitMapBackend::new(&png, (960, 600)).into_drawing_area(),
        title,
        labels,
        series,
    )
    .map_err(|m| out(&png, m))?;
    Ok([svg, png])
}

/// Which scale a report draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// As the data are: drop scale for a model run (truth, reduced, measured).
    AsRun,
    /// Re-scaled to full scale: each directory's `reduced_full_scale.csv`, and the truth of
    /// full-scale runs given to compare (a model run's own truth and telemetry are left out).
    Full,
}

/// The sources of a run directory: its truth, its reduction, its telemetry.
pub fn sources(dir: &Path) -> Result<Vec<Source>, ReportError> {
    sources_at(dir, Scale::AsRun, false)
}

fn sources_at(dir: &Path, scale: Scale, main: bool) -> Result<Vec<Source>, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::NoDirectory(dir.display().to_string()));
    }
    let name = dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let files: &[(&str, &str)] = match (scale, main) {
        (Scale::AsRun, _) => &[
            ("truth.csv", "truth"),
            ("reduced.csv", "reduced"),
            ("telemetry.csv", "measured"),
        ],
        (Scale::Full, true) => &[("reduced_full_scale.csv", "reduced, full scale")],
        (Scale::Full, false) => &[
            ("truth.csv", "truth"),
            ("reduced_full_scale.csv", "reduced, full scale"),
        ],
    };
    let mut v = vec![];
    for &(file, what) in files {
        let p = dir.join(file);
        if p.is_file() {
            v.push(Source {
                label: format!("{name} {what}"),
                table: Table::read(&p)?,
            });
        }
    }
    Ok(v)
}

/// The series of `figure` from `sources`: one per source and column it has.
pub fn figure_series(figure: &Figure, sources: &[Source]) -> Vec<Series> {
    let mut v = vec![];
    for s in sources {
        let Some(t) = s.table.col("TIME") else {
            continue;
        };
        for c in figure.columns {
            if let Some(y) = s.table.col(c) {
                if y.iter().all(|v| !v.is_finite()) {
                    continue;
                }
                let label = if figure.columns.len() > 1 {
                    format!("{} {c}", s.label)
                } else {
                    s.label.clone()
                };
                v.push(Series {
                    label,
                    points: t.iter().copied().zip(y.iter().copied()).collect(),
                });
            }
        }
    }
    v
}

/// RMS difference of `name` between two tables on their common rows (by index), over rows
/// where both are finite; and the range of `b` there.
fn rms_against(a: &Table, b: &Table, name: &str) -> Option<(f64, f64, usize)> {
    let (x, y) = (a.col(name)?, b.col(name)?);
    let (mut s, mut n, mut lo, mut hi) = (0.0, 0usize, f64::MAX, f64::MIN);
    for (&p, &q) in x.iter().zip(y) {
        if p.is_finite() && q.is_finite() {
            s += (p - q) * (p - q);
            n += 1;
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    (n > 0).then(|| ((s / n as f64).sqrt(), hi - lo, n))
}

/// Write every figure and `DIR/report.md` for `dir`, with `compare` runs' sources on the same
/// axes. Returns the files written.
pub fn report(dir: &Path, compare: &[PathBuf], scale: Scale) -> Result<Vec<PathBuf>, ReportError> {
    let mut all = sources_at(dir, scale, true)?;
    if all.is_empty() {
        return Err(ReportError::Empty(dir.display().to_string()));
    }
    for c in compare {
        let s = sources_at(c, scale, false)?;
        if s.is_empty() {
            return Err(ReportError::Empty(c.display().to_string()));
        }
        all.extend(s);
    }
    let mut written = vec![];
    let mut md = format!(
        "# freedrop report: {}{}\n\n",
        dir.display(),
        if scale == Scale::Full {
            ", re-scaled to full scale"
        } else {
            ""
        }
    );
    md += "Sources: ";
    md += &all
        .iter()
        .map(|s| s.label.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    md += ".\n\n";
    // the link, from summary.json
    let summary = dir.join("summary.json");
    let stem = |s: &str| {
        if scale == Scale::Full {
            format!("{s}-full-scale")
        } else {
            s.to_string()
        }
    };
    if let Ok(text) = std::fs::read_to_string(&summary)
        && let Ok(j) = serde_json::from_str::<serde_json::Value>(&text)
    {
        md += "## Link\n\n| sets sent | received | lost | replayed | link use | bits flipped |\n|---|---|---|---|---|---|\n";
        let field = |key: &str| j.get(key).cloned().unwrap_or_default();
        md += &format!(
            "| {} | {} | {} | {} | {:.1} % | {} |\n\n",
            field("sets_sent"),
            field("sets_received"),
            field("sets_lost"),
            field("sets_replayed"),
            field("link_usage_percent").as_f64().unwrap_or(f64::NAN),
            field("bits_flipped")
        );
    }
    // accuracy of the reduction against the truth
    // (the main directory's sources come first)
    let by = |what: &str| all.iter().find(|s| s.label.ends_with(what));
    if let (Some(truth), Some(red)) = (by(" truth"), by(" reduced")) {
        md += "## Reduction against the truth\n\n| coefficient | RMS error | range | RMS / range | rows |\n|---|---|---|---|---|\n";
        for c in ["CA", "CY", "CN", "CLL", "CLM", "CLN"] {
            if let Some((rms, range, n)) = rms_against(&red.table, &truth.table, c) {
                // (a coefficient the truth keeps at zero, in a pitch-plane drop: no share)
                let share = if range > 1e-9 {
                    format!("{:.3} %", 100.0 * rms / range)
                } else {
                    "—".into()
                };
                md += &format!("| {c} | {rms:.4} | {range:.4} | {share} | {n} |\n");
            }
        }
        md += "\n";
    }
    md += "## Figures\n\n";
    for f in &FIGURES {
        let series = figure_series(f, &all);
        if series.is_empty() {
            continue;
        }
        let name = stem(f.stem);
        let files = plot(dir, &name, f.title, ("TIME (s)", f.y_label), &series)?;
        md += &format!("### {}\n\n![{}]({name}.svg)\n\n", f.title, f.title);
        written.extend(files);
    }
    let path = dir.join(if scale == Scale::Full {
        "report_full_scale.md"
    } else {
        "report.md"
    });
    std::fs::write(&path, md).map_err(|e| ReportError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    written.push(path);
    Ok(written)
}
