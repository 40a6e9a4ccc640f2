//! The Scan view's state: a porkchop grid of one leg (departure epoch × tof) filled in as the
//! worker streams the library's scan cells, with a cell cursor. No physics and no drawing:
//! the grid's axes come from the planned leg, the cells from [`crate::scan`], and
//! [`super::ui::scan`] renders it.

use super::worker::JobId;
use crate::scan::{Cell, CellStatus, Quantity, ScanGrid};
use crate::scenario::PlannedLeg;

/// Default grid size (departures, tofs): fits the map at 80x24 without scrolling.
pub const DEFAULT_SIZE: (usize, usize) = (24, 16);

/// Half-width of the default departure range, s (±1 day).
pub const DEPART_SPAN_S: f64 = 86400.0;

/// Half-width of the default tof range, as a fraction of the leg's tof (±50 %).
pub const TOF_SPAN: f64 = 0.5;

/// The number of value bins of the heat map (digits 0-9).
pub const BINS: usize = 10;

/// The Scan view of one leg.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanView {
    pub leg_id: u64,
    pub revision: u64,
    pub leg_name: String,
    /// The leg's own departure (TDB s past J2000) and tof (s), the grid's centre.
    pub centre_tdb_s: f64,
    pub centre_tof_s: f64,
    /// The scenario epoch, TDB s past J2000 (a cell's epoch is written back relative to it).
    pub scenario_epoch_tdb_s: f64,
    pub grid: ScanGrid,
    /// One per grid cell, in grid order (departure-major); `None` until solved.
    pub cells: Vec<Option<Cell>>,
    /// (departure index, tof index) of the cursor.
    pub cursor: (usize, usize),
    /// The scan job while it runs.
    pub job: Option<JobId>,
    /// Cancelled before every cell was solved.
    pub cancelled: bool,
    /// Why the scan could not run, if it could not.
    pub error: Option<String>,
    pub quantity: Quantity,
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![0.5 * (a + b)],
        _ => (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect(),
    }
}

impl ScanView {
    /// The default grid around `planned`'s own departure and tof, `size` = (departures,
    /// tofs), over the leg's own (N, branch) variants; the cursor on the centre cell.
    pub fn around(leg_id: u64, revision: u64, planned: &PlannedLeg, size: (usize, usize)) -> Self {
        let (nd, nt) = (size.0.max(1), size.1.max(1));
        let d = planned.depart_tdb_s;
        let t = planned.tof_s;
        let mut variants: Vec<_> = planned
            .variants
            .iter()
            .map(|l| (l.revs, l.branch))
            .collect();
        variants.dedup();
        let grid = ScanGrid {
            depart_tdb_s: linspace(d - DEPART_SPAN_S, d + DEPART_SPAN_S, nd),
            tof_s: linspace(t * (1.0 - TOF_SPAN), t * (1.0 + TOF_SPAN), nt),
            variants,
        };
        ScanView {
            leg_id,
            revision,
            leg_name: planned.name.clone(),
            centre_tdb_s: d,
            centre_tof_s: t,
            scenario_epoch_tdb_s: planned.depart_tdb_s - planned.depart_epoch_s,
            cells: vec![None; grid.cells()],
            grid,
            cursor: (nd / 2, nt / 2),
            job: None,
            cancelled: false,
            error: None,
            quantity: Quantity::Dv,
        }
    }

    /// Grid order index of (departure index, tof index).
    pub fn index(&self, i: usize, j: usize) -> usize {
        i * self.grid.tof_s.len() + j
    }

    /// The cell at (departure index, tof index), when solved.
    pub fn cell(&self, i: usize, j: usize) -> Option<&Cell> {
        self.cells.get(self.index(i, j)).and_then(Option::as_ref)
    }

    /// The cell under the cursor, when solved.
    pub fn cursor_cell(&self) -> Option<&Cell> {
        self.cell(self.cursor.0, self.cursor.1)
    }

    /// Keeps a streamed cell (out of range: dropped).
    pub fn insert(&mut self, cell: Cell) {
        if cell.depart_index < self.grid.depart_tdb_s.len()
            && cell.tof_index < self.grid.tof_s.len()
        {
            let k = self.index(cell.depart_index, cell.tof_index);
            self.cells[k] = Some(cell);
        }
    }

    /// Cells solved so far.
    pub fn solved(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }

    /// Moves the cursor by (departures, tofs), within the grid.
    pub fn step(&mut self, di: isize, dj: isize) {
        let clamp = |x: usize, d: isize, n: usize| -> usize {
            (x as isize + d).clamp(0, n.saturating_sub(1) as isize) as usize
        };
        self.cursor = (
            clamp(self.cursor.0, di, self.grid.depart_tdb_s.len()),
            clamp(self.cursor.1, dj, self.grid.tof_s.len()),
        );
    }

    /// The (min, max) of the quantity over the solved cells with a value.
    pub fn range(&self) -> Option<(f64, f64)> {
        let vals = self
            .cells
            .iter()
            .flatten()
            .filter_map(|c| self.quantity.of(c).filter(|_| c.best.is_some()));
        vals.fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
    }

    /// What a cell shows on the map.
    pub fn mark(&self, i: usize, j: usize) -> Mark {
        let Some(c) = self.cell(i, j) else {
            return Mark::Pending;
        };
        match (
            self.quantity.of(c).filter(|_| c.best.is_some()),
            self.range(),
        ) {
            (Some(v), Some((lo, hi))) => {
                let x = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
                Mark::Value(((x * BINS as f64) as usize).min(BINS - 1))
            }
            _ => match c.failure() {
                Some(CellStatus::Impact) => Mark::Impact,
                Some(CellStatus::NotConverged) | Some(CellStatus::WrongFamily) => {
                    Mark::NotConverged
                }
                _ => Mark::NoTransfer,
            },
        }
    }
}

/// What a cell of the map shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// Not solved yet.
    Pending,
    /// A value, in bin 0 (lowest) to [`BINS`] - 1.
    Value(usize),
    /// No usable variant: one arrived through the body.
    Impact,
    /// No usable variant: not converged or in another family.
    NotConverged,
    /// No transfer of these N fits, or another error.
    NoTransfer,
}

impl Mark {
    /// Its characters (two per cell), readable without colour.
    pub fn glyph(self) -> String {
        match self {
            Mark::Pending => "  ".into(),
            Mark::Value(b) => format!("{b}{b}"),
            Mark::Impact => "xx".into(),
            Mark::NotConverged => "··".into(),
            Mark::NoTransfer => "--".into(),
        }
    }
}
