//! Numeric columns of a CSV file: the header names them, `#` starts a comment line, cells are
//! trimmed. One reader for every table the ground station and the simulator read by column
//! name — film, telemetry, reduced and truth tables, aerodynamic databases — so that each
//! error names the file, the line and the column the same way.
use std::fmt;
use std::path::Path;

/// A table's chosen columns: their names as the header spells them, and their values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    /// The chosen columns' headers, in the order chosen.
    pub names: Vec<String>,
    /// The chosen columns, one vector each, a value per data row.
    pub cols: Vec<Vec<f64>>,
}

/// How the cells are read.
pub enum Cells<'a> {
    /// Every chosen cell is a finite number, or the read fails naming its line and column; if
    /// given the function, the first chosen column must increase, and the function words
    /// the error from the value and the one before it.
    Finite(Option<&'a dyn Fn(f64, f64) -> String>),
    /// An empty cell (a value that does not exist) is NaN; any other cell must be a number
    /// (`NaN` included), or the read fails naming its line and column.
    NanIfEmpty,
}

/// A file that could not be read as numeric columns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnsError {
    /// The file.
    pub path: String,
    /// The 1-based line, where there is one (the header is line 1).
    pub line: Option<u64>,
    /// What.
    pub message: String,
}

impl ColumnsError {
    /// The message, after its line if there is one (`line 7: …`).
    pub fn at_line(&self) -> String {
        match self.line {
            Some(l) => format!("line {l}: {}", self.message),
            None => self.message.clone(),
        }
    }
}

impl fmt::Display for ColumnsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.at_line())
    }
}

impl std::error::Error for ColumnsError {}

/// Read the columns `choose` picks from the header (or says what is missing: an error at
/// line 1) of the CSV file at `path`, their cells as `cells` says.
pub fn read_columns(
    path: &Path,
    choose: impl FnOnce(&csv::StringRecord) -> Result<Vec<usize>, String>,
    cells: Cells<'_>,
) -> Result<Columns, ColumnsError> {
    let bad = |line: Option<u64>, message: String| ColumnsError {
        path: path.display().to_string(),
        line,
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad(None, e.to_string()))?;
    let head = rdr.headers().map_err(|e| bad(None, e.to_string()))?.clone();
    let idx = choose(&head).map_err(|m| bad(Some(1), m))?;
    let mut cols = vec![Vec::new(); idx.len()];
    for rec in rdr.records() {
        let rec = rec.map_err(|e| bad(None, e.to_string()))?;
        let line = rec.position().map_or(0, |q| q.line());
        for (&i, col) in idx.iter().zip(cols.iter_mut()) {
            let s = rec.get(i).unwrap_or("");
            let v = s.parse::<f64>().ok();
            col.push(match cells {
                Cells::NanIfEmpty if s.is_empty() => f64::NAN,
                Cells::NanIfEmpty => v.ok_or_else(|| {
                    bad(
                        Some(line),
                        format!("{} = `{s}` is not a number", head.get(i).unwrap_or("?")),
                    )
                })?,
                Cells::Finite(_) => v.filter(|x| x.is_finite()).ok_or_else(|| {
                    bad(
                        Some(line),
                        format!(
                            "{} = `{s}` is not a finite number",
                            head.get(i).unwrap_or("?")
                        ),
                    )
                })?,
            });
        }
        if let (Cells::Finite(Some(word)), Some(first)) = (&cells, cols.first())
            && let [.., prev, t] = first[..]
            && t <= prev
        {
            return Err(bad(Some(line), word(t, prev)));
        }
    }
    Ok(Columns {
        names: idx
            .iter()
            .map(|&i| head.get(i).unwrap_or("?").to_string())
            .collect(),
        cols,
    })
}

/// The position of the header named `name`, ignoring ASCII case.
pub fn position(head: &csv::StringRecord, name: &str) -> Option<usize> {
    head.iter().position(|h| h.eq_ignore_ascii_case(name))
}
