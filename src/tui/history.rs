//! Undo and redo: a bounded history of snapshots. Before each edit the app records the state
//! it is about to change; undo swaps the present for the last recorded state (keeping the
//! present for redo), redo swaps it back. A new edit after an undo drops what could be redone.

use std::collections::VecDeque;

/// How many edits can be undone.
pub const DEPTH: usize = 200;

/// Past and future snapshots of a state `T`, each with a label of the edit that left it.
#[derive(Clone, Debug, PartialEq)]
pub struct History<T> {
    past: VecDeque<(T, String)>,
    future: Vec<(T, String)>,
    depth: usize,
}

impl<T> Default for History<T> {
    fn default() -> Self {
        History::new(DEPTH)
    }
}

impl<T> History<T> {
    /// An empty history keeping at most `depth` undoable edits (at least 1).
    pub fn new(depth: usize) -> History<T> {
        History {
            past: VecDeque::new(),
            future: Vec::new(),
            depth: depth.max(1),
        }
    }

    /// Records `before`, the state an edit labelled `what` is about to change.
    pub fn record(&mut self, before: T, what: impl Into<String>) {
        self.future.clear();
        self.past.push_back((before, what.into()));
        while self.past.len() > self.depth {
            self.past.pop_front();
        }
    }

    /// The state before the last edit, and that edit's label; `present` is kept for redo.
    pub fn undo(&mut self, present: T) -> Option<(T, String)> {
        let (before, what) = self.past.pop_back()?;
        self.future.push((present, what.clone()));
        Some((before, what))
    }

    /// The state the last undo left, and the label of the edit it redoes; `present` is kept
    /// for undo.
    pub fn redo(&mut self, present: T) -> Option<(T, String)> {
        let (after, what) = self.future.pop()?;
        self.past.push_back((present, what.clone()));
        Some((after, what))
    }

    /// Forgets everything (another scenario was opened).
    pub fn clear(&mut self) {
        self.past.clear();
        self.future.clear();
    }

    pub fn can_undo(&self) -> usize {
        self.past.len()
    }

    pub fn can_redo(&self) -> usize {
        self.future.len()
    }

    /// Every snapshot held, past and future.
    pub fn snapshots(&self) -> impl Iterator<Item = &T> {
        self.past.iter().chain(self.future.iter()).map(|(t, _)| t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_and_a_new_edit_drops_the_future() {
        let mut h = History::new(3);
        let mut x = 0;
        for k in 1..=5 {
            h.record(x, format!("set {k}"));
            x = k;
        }
        assert_eq!(h.can_undo(), 3, "bounded");
        let (b, w) = h.undo(x).unwrap();
        assert_eq!((b, w.as_str()), (4, "set 5"));
        x = b;
        let (b, _) = h.undo(x).unwrap();
        x = b;
        assert_eq!(x, 3);
        let (a, w) = h.redo(x).unwrap();
        assert_eq!((a, w.as_str()), (4, "set 4"));
        x = a;
        h.record(x, "set 9");
        assert_eq!(h.can_redo(), 0);
        assert!(h.redo(9).is_none());
        let mut n = 0;
        let mut y = 9;
        while let Some((b, _)) = h.undo(y) {
            y = b;
            n += 1;
        }
        assert_eq!((n, y), (3, 2), "the oldest edits fell off");
    }
}
