//! The aligned text table every command prints (`freedrop scale`, the Table 1 check, the
//! simulator's summaries and comparisons, a chain run's channel errors): rows of cells, each
//! column as wide as its widest cell (or a minimum width), left- or right-aligned, columns
//! joined by a separator, trailing blanks trimmed.

/// How a column's cells sit in its width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// Padded on the right.
    Left,
    /// Padded on the left (numbers).
    Right,
}

#[derive(Clone, Copy, Debug)]
struct Column {
    align: Align,
    min_width: usize,
}

/// An aligned text table, built row by row and rendered once.
#[derive(Clone, Debug)]
pub struct Table {
    separator: &'static str,
    columns: Vec<Column>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table whose columns are joined by `separator`.
    pub fn new(separator: &'static str) -> Table {
        Table {
            separator,
            columns: vec![],
            rows: vec![],
        }
    }

    /// Declare the next column's alignment and minimum width (columns not declared are
    /// left-aligned with no minimum).
    pub fn column(mut self, align: Align, min_width: usize) -> Table {
        self.columns.push(Column { align, min_width });
        self
    }

    /// Append a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }

    /// The table as text, one line per row, each ending in a newline.
    pub fn render(&self) -> String {
        let count = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let column = |i: usize| {
            self.columns.get(i).copied().unwrap_or(Column {
                align: Align::Left,
                min_width: 0,
            })
        };
        let widths: Vec<usize> = (0..count)
            .map(|i| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(i))
                    .map(|c| c.chars().count())
                    .max()
                    .unwrap_or(0)
                    .max(column(i).min_width)
            })
            .collect();
        let mut out = String::new();
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .enumerate()
                .map(|(i, cell)| match column(i).align {
                    Align::Left => format!("{cell:<w$}", w = widths.get(i).copied().unwrap_or(0)),
                    Align::Right => format!("{cell:>w$}", w = widths.get(i).copied().unwrap_or(0)),
                })
                .collect();
            out.push_str(cells.join(self.separator).trim_end());
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_as_wide_as_their_widest_cell() {
        let mut t = Table::new("  ");
        t.row(["NAME", "VALUE", "UNIT"]);
        t.row(["WT", "1611", "lb"]);
        t.row(["IYY", "680", ""]);
        assert_eq!(
            t.render(),
            "NAME  VALUE  UNIT\nWT    1611   lb\nIYY   680\n"
        );
    }

    #[test]
    fn minimum_widths_and_right_alignment() {
        let mut t = Table::new(" ")
            .column(Align::Left, 6)
            .column(Align::Right, 5);
        t.row(["QBBI", "1.5"]);
        t.row(["DQBBI", "-12.25"]);
        assert_eq!(t.render(), "QBBI      1.5\nDQBBI  -12.25\n");
    }

    #[test]
    fn widths_count_characters_not_bytes() {
        let mut t = Table::new(" ");
        t.row(["Λ", "x"]);
        t.row(["ab", "y"]);
        assert_eq!(t.render(), "Λ  x\nab y\n");
    }

    #[test]
    fn empty_table_is_empty() {
        assert_eq!(Table::new(" ").render(), "");
    }
}
