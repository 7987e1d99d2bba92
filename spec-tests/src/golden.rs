//! Reading the golden tables that `reference/generate_goldens.py` writes.
//!
//! Each table is a CSV file: `#` comment lines, one header line, then rows. Inputs are
//! IEEE-754 bit patterns in hex (`*_bits` columns: 8 digits for f32, 16 for f64), so the
//! kernel sees exactly the binary value the reference was computed at; reference values
//! are decimals with 30 significant digits (`inf` allowed), which `str::parse::<f64>`
//! rounds correctly. The last two columns are `case` (empty on the grid, else the name of
//! a regression case) and `reason` (its one-line reason).

use sss_kernel::{DiffuseFresnel, Medium};

/// A parsed table.
#[derive(Debug)]
pub struct Table {
    name: &'static str,
    columns: Vec<&'static str>,
    rows: Vec<(usize, Vec<&'static str>)>,
}

/// One row of a [`Table`].
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    table: &'a Table,
    line: usize,
    cells: &'a [&'static str],
}

impl Table {
    /// Parses `text` (the file's contents) as the table `name`.
    ///
    /// # Panics
    /// If there is no header, or a row has a different number of cells than the header.
    #[must_use]
    pub fn parse(name: &'static str, text: &'static str) -> Self {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
        let (_, header) = lines.next().unwrap_or_else(|| panic!("{name}: no header"));
        let columns: Vec<&'static str> = header.split(',').collect();
        let rows = lines
            .map(|(i, l)| {
                let cells: Vec<&'static str> = l.split(',').collect();
                assert_eq!(
                    cells.len(),
                    columns.len(),
                    "{name}:{}: {} cells, header has {}",
                    i + 1,
                    cells.len(),
                    columns.len()
                );
                (i + 1, cells)
            })
            .collect();
        Self {
            name,
            columns,
            rows,
        }
    }

    /// The table's name (its file name).
    #[must_use]
    pub const fn name(&self) -> &'static str {
        self.name
    }

    /// The rows, in file order.
    pub fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.rows.iter().map(move |(line, cells)| Row {
            table: self,
            line: *line,
            cells,
        })
    }

    /// The number of rows.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    fn column(&self, column: &str) -> usize {
        self.columns
            .iter()
            .position(|c| *c == column)
            .unwrap_or_else(|| panic!("{}: no column {column}", self.name))
    }
}

impl Row<'_> {
    /// The raw cell of `column`.
    ///
    /// # Panics
    /// If the table has no such column.
    #[must_use]
    pub fn str(&self, column: &str) -> &'static str {
        self.cells[self.table.column(column)]
    }

    /// `file:line`, for messages.
    #[must_use]
    pub fn location(&self) -> String {
        format!("{}:{}", self.table.name, self.line)
    }

    /// The f32 whose bit pattern (8 hex digits) is in `column`.
    ///
    /// # Panics
    /// If the cell is not 8 hex digits.
    #[must_use]
    pub fn f32_bits(&self, column: &str) -> f32 {
        let cell = self.str(column);
        assert_eq!(cell.len(), 8, "{}: {column} = {cell}", self.location());
        f32::from_bits(u32::from_str_radix(cell, 16).expect("hex"))
    }

    /// The f64 whose bit pattern (16 hex digits) is in `column`.
    ///
    /// # Panics
    /// If the cell is not 16 hex digits.
    #[must_use]
    pub fn f64_bits(&self, column: &str) -> f64 {
        let cell = self.str(column);
        assert_eq!(cell.len(), 16, "{}: {column} = {cell}", self.location());
        f64::from_bits(u64::from_str_radix(cell, 16).expect("hex"))
    }

    /// The decimal reference value in `column` (`inf` and `-inf` allowed).
    ///
    /// # Panics
    /// If the cell is not a number.
    #[must_use]
    pub fn value(&self, column: &str) -> f64 {
        let cell = self.str(column);
        cell.parse()
            .unwrap_or_else(|_| panic!("{}: {column} = {cell}", self.location()))
    }

    /// The regression case this row is, if any (the `case` column).
    #[must_use]
    pub fn case(&self) -> Option<&'static str> {
        let case = self.str("case");
        (!case.is_empty()).then_some(case)
    }

    /// The one-line reason of a regression case (the `reason` column).
    #[must_use]
    pub fn reason(&self) -> &'static str {
        self.str("reason")
    }

    /// The medium of a row with the columns `medium`, `sigma_a_bits`, `sigma_s_bits`,
    /// `g_bits`, `eta_bits` and `f_dr_kind` (`fit` or `exact`).
    ///
    /// # Panics
    /// If the medium is invalid (the generator writes only valid ones).
    #[must_use]
    pub fn medium(&self) -> Medium {
        let medium = Medium::new(
            self.f32_bits("sigma_a_bits"),
            self.f32_bits("sigma_s_bits"),
            self.f32_bits("g_bits"),
            self.f32_bits("eta_bits"),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", self.location()));
        match self.str("f_dr_kind") {
            "fit" => medium,
            "exact" => medium
                .with_diffuse_fresnel(DiffuseFresnel::Exact)
                .expect("valid"),
            other => panic!("{}: f_dr_kind = {other}", self.location()),
        }
    }

    /// A short label: the medium name if there is one, else the row location.
    #[must_use]
    pub fn label(&self) -> String {
        let medium = self
            .table
            .columns
            .iter()
            .position(|c| *c == "medium")
            .map(|i| self.cells[i]);
        match (medium, self.case()) {
            (Some(m), Some(c)) => format!("{} ({m}, case {c})", self.location()),
            (Some(m), None) => format!("{} ({m})", self.location()),
            (None, Some(c)) => format!("{} (case {c})", self.location()),
            (None, None) => self.location(),
        }
    }
}
