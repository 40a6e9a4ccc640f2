//! The Scan view's state: a porkchop grid of one leg (departure epoch × tof) filled in as the
//! worker streams the library's scan cells, with a cell cursor. No physics and no drawing:
//! the grid's axes come from the planned leg, the cells from [`crate::scan`] (their values,
//! J2, Keplerian and the difference, by [`Quantity`]), and [`super::ui::scan`] renders it.

use super::worker::JobId;
use crate::scan::{Cell, CellStatus, Quantity, ScanGrid};
use crate::scenario::PlannedLeg;

/// Default grid size (departures, tofs): the half-block map fits at 80x24 without scrolling
/// (two columns per departure, two tofs per row).
pub const DEFAULT_SIZE: (usize, usize) = (32, 24);

/// Half-width of the default departure range, s (±1 day).
pub const DEPART_SPAN_S: f64 = 86400.0;

/// Half-width of the default tof range, as a fraction of the leg's tof (±50 %).
pub const TOF_SPAN: f64 = 0.5;

/// The number of value bins of the heat map (digits 0-9).
pub const BINS: usize = 10;

/// Which solution the map shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// The J2 solution (the scan's value).
    J2,
    /// The Keplerian Lambert solution of the same variant.
    Kepler,
    /// J2 minus Keplerian.
    Diff,
}

impl Layer {
    /// The next layer in the cycle J2 → Keplerian → J2 − Keplerian → J2.
    pub fn next(self) -> Layer {
        match self {
            Layer::J2 => Layer::Kepler,
            Layer::Kepler => Layer::Diff,
            Layer::Diff => Layer::J2,
        }
    }

    /// Its name on screen.
    pub fn name(self) -> &'static str {
        match self {
            Layer::J2 => "J2",
            Layer::Kepler => "Keplerian",
            Layer::Diff => "J2 − Keplerian",
        }
    }
}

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
    /// The leg departs from / ends with a flyby (its Δv there is the flyby's, and the
    /// flyby's v∞ mismatch is a quantity).
    pub departure_flyby: bool,
    pub arrival_flyby: bool,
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
    /// The quantity shown, one of [`ScanView::quantities`].
    pub quantity: Quantity,
    pub layer: Layer,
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
            departure_flyby: planned.departs_by_flyby,
            arrival_flyby: planned.arrival_flyby.is_some(),
            cells: vec![None; grid.cells()],
            grid,
            cursor: (nd / 2, nt / 2),
            job: None,
            cancelled: false,
            error: None,
            quantity: Quantity::Dv,
            layer: Layer::J2,
        }
    }

    /// The quantities a cell of this leg carries, in the order `v` cycles them: Δv total, at
    /// departure and at arrival, v∞ at each end, and each flyby end's v∞ mismatch.
    pub fn quantities(&self) -> Vec<Quantity> {
        let mut q = vec![
            Quantity::Dv,
            Quantity::DvDeparture,
            Quantity::DvArrival,
            Quantity::VinfDeparture,
            Quantity::VinfArrival,
        ];
        if self.departure_flyby {
            q.push(Quantity::MismatchDeparture);
        }
        if self.arrival_flyby {
            q.push(Quantity::MismatchArrival);
        }
        q
    }

    /// Steps the quantity forward (`by` = 1) or back (-1) through [`ScanView::quantities`].
    pub fn cycle_quantity(&mut self, by: isize) {
        let qs = self.quantities();
        let k = qs.iter().position(|q| *q == self.quantity).unwrap_or(0) as isize;
        self.quantity = qs[(k + by).rem_euclid(qs.len() as isize) as usize];
    }

    /// The quantity's name with its unit, as the legend and the cell line write it: a flyby
    /// end's Δv is the flyby's.
    pub fn quantity_label(&self) -> &'static str {
        match self.quantity {
            Quantity::DvDeparture if self.departure_flyby => "departure flyby Δv, km/s",
            Quantity::DvArrival if self.arrival_flyby => "arrival flyby Δv, km/s",
            q => q.label(),
        }
    }

    /// The shown quantity of a cell in `layer`: J2, Keplerian or their difference (the
    /// library's values of the cell's best variant).
    pub fn value_in(&self, layer: Layer, c: &Cell) -> Option<f64> {
        // A cell without a usable variant has no value in any layer.
        c.best?;
        match layer {
            Layer::J2 => self.quantity.of(c),
            Layer::Kepler => self.quantity.kepler_of(c),
            Layer::Diff => self.quantity.j2_minus_kepler(c),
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

    /// The (min, max) of the shown layer's values over the solved cells.
    pub fn range(&self) -> Option<(f64, f64)> {
        let vals = self
            .cells
            .iter()
            .flatten()
            .filter_map(|c| self.value_in(self.layer, c));
        vals.fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
    }

    /// What a cell shows on the map, on the scale `range` (from [`ScanView::range`], computed
    /// once per frame: it looks at every cell).
    pub fn mark(&self, i: usize, j: usize, range: Option<(f64, f64)>) -> Mark {
        let Some(c) = self.cell(i, j) else {
            return Mark::Pending;
        };
        match (self.value_in(self.layer, c), range) {
            (Some(v), Some((lo, hi))) => {
                let x = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
                Mark::Value(
                    ((x * BINS as f64) as usize).min(BINS - 1),
                    x.clamp(0.0, 1.0),
                )
            }
            // A usable cell whose quantity is undefined here (v∞ at a fixed point, no
            // Keplerian solution): not a failure of the solve.
            _ if c.best.is_some() => Mark::Undefined,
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// Not solved yet.
    Pending,
    /// A value: its bin, 0 (lowest) to [`BINS`] - 1, and where it lies on the scale (0-1).
    Value(usize, f64),
    /// Solved, but the quantity is undefined at this cell in this layer.
    Undefined,
    /// No usable variant: one arrived through the body.
    Impact,
    /// No usable variant: not converged or in another family.
    NotConverged,
    /// No transfer of these N fits, or another error.
    NoTransfer,
}

impl Mark {
    /// Its character, readable without colour (the map draws it twice per cell).
    pub fn glyph(self) -> char {
        match self {
            Mark::Pending => ' ',
            Mark::Value(b, _) => char::from(b'0' + b.min(9) as u8),
            Mark::Undefined => '~',
            Mark::Impact => 'x',
            Mark::NotConverged => '·',
            Mark::NoTransfer => '-',
        }
    }
}
