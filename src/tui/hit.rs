//! Where things were on the last frame, for the mouse: the rendering returns a [`HitMap`] of
//! the header's tabs, the panes drawn and the rows of their tables (with the first row shown,
//! as the table scrolled it), and the app keeps it, so that a click or the wheel is resolved in
//! [`super::app::App::update`] against what the user saw, without any I/O. The next frame
//! scrolls each table from where the last one left it ([`HitMap::offset`]), so a row clicked
//! stays where it was.

use super::pane::Pane;
use ratatui::layout::{Position, Rect};

/// The rows of a table as drawn: the area below its header, the index of the first row shown
/// and how many rows the table has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rows {
    pub area: Rect,
    pub offset: usize,
    pub len: usize,
}

impl Rows {
    /// The index of the row at (`column`, `row`), if one is drawn there (one line per row).
    pub fn at(&self, column: u16, row: u16) -> Option<usize> {
        if !self.area.contains(Position::new(column, row)) {
            return None;
        }
        let k = self.offset + usize::from(row - self.area.y);
        (k < self.len).then_some(k)
    }
}

/// A pane as drawn: its whole area (the border included) and its table's rows, if it has one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaneHit {
    pub pane: Pane,
    pub area: Rect,
    pub rows: Option<Rows>,
}

/// What the last frame drew where.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct HitMap {
    /// The header's pane tabs.
    pub tabs: Vec<(Pane, Rect)>,
    pub panes: Vec<PaneHit>,
}

impl HitMap {
    /// The pane at (`column`, `row`).
    pub fn pane_at(&self, column: u16, row: u16) -> Option<&PaneHit> {
        self.panes
            .iter()
            .find(|p| p.area.contains(Position::new(column, row)))
    }

    /// The first row `pane`'s table showed (0 when it was not drawn): where the next frame
    /// starts scrolling from, so that a list does not jump under the pointer.
    pub fn offset(&self, pane: Pane) -> usize {
        self.panes
            .iter()
            .find(|p| p.pane == pane)
            .and_then(|p| p.rows)
            .map_or(0, |r| r.offset)
    }

    /// The header tab at (`column`, `row`).
    pub fn tab_at(&self, column: u16, row: u16) -> Option<Pane> {
        self.tabs
            .iter()
            .find(|(_, r)| r.contains(Position::new(column, row)))
            .map(|(p, _)| *p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_map_screen_lines_to_indices_past_the_scroll_offset() {
        let rows = Rows {
            area: Rect::new(1, 3, 20, 4),
            offset: 5,
            len: 7,
        };
        assert_eq!(rows.at(1, 3), Some(5));
        assert_eq!(rows.at(20, 4), Some(6));
        assert_eq!(rows.at(5, 5), None, "past the last row");
        assert_eq!(rows.at(0, 3), None, "left of the table");
        assert_eq!(rows.at(1, 2), None, "the header");
    }
}
