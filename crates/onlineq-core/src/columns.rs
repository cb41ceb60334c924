//! The column logs' one definition: a log ([`crate::train::TrialLog`], [`crate::train::EvalLog`],
//! [`crate::train_continuing::WindowLog`]) lists its columns once, by name, as typed slices; the
//! Python glue builds its arrays from that list and exports the names and dtypes
//! (`_core.TRIAL_LOG_COLUMNS`, ...) that the Python package's empty logs and checks are built
//! from.

/// One column of a log: its values, of their own type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Column<'a> {
    /// Real values (payoffs, temperatures).
    F64(&'a [f64]),
    /// Codes (outcomes).
    U8(&'a [u8]),
    /// Counts (steps, updates of a trial, events of a window).
    U32(&'a [u32]),
    /// Large counts (updates of a window).
    U64(&'a [u64]),
}

impl Column<'_> {
    /// The NumPy name of the column's type (`"float64"`, `"uint8"`, `"uint32"`, `"uint64"`).
    pub fn dtype(&self) -> &'static str {
        match self {
            Column::F64(_) => "float64",
            Column::U8(_) => "uint8",
            Column::U32(_) => "uint32",
            Column::U64(_) => "uint64",
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::U8(v) => v.len(),
            Column::U32(v) => v.len(),
            Column::U64(v) => v.len(),
        }
    }

    /// True when the column has no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// `(name, dtype)` of every column of `columns`, in order.
pub fn schema(columns: &[(&'static str, Column<'_>)]) -> Vec<(&'static str, &'static str)> {
    columns.iter().map(|(n, c)| (*n, c.dtype())).collect()
}
