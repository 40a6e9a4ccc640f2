//! The panes of the main screen and the plots of the Plots pane, each cycled with next / prev
//! (Tab and the Plots pane's ←→): the order lives in one match, not in modular arithmetic.

/// The four panes, in Tab order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Bodies,
    Legs,
    Results,
    Plots,
}

impl Pane {
    /// Tab order, which is also the order (and the number keys) of the header's tabs.
    pub const ALL: [Pane; 4] = [Pane::Bodies, Pane::Legs, Pane::Results, Pane::Plots];

    pub fn title(self) -> &'static str {
        match self {
            Pane::Bodies => "Bodies",
            Pane::Legs => "Legs",
            Pane::Results => "Results",
            Pane::Plots => "Plots",
        }
    }

    /// The pane Tab moves to (after the last, the first).
    pub fn next(self) -> Pane {
        match self {
            Pane::Bodies => Pane::Legs,
            Pane::Legs => Pane::Results,
            Pane::Results => Pane::Plots,
            Pane::Plots => Pane::Bodies,
        }
    }

    /// The pane Shift-Tab moves to.
    pub fn prev(self) -> Pane {
        match self {
            Pane::Bodies => Pane::Plots,
            Pane::Legs => Pane::Bodies,
            Pane::Results => Pane::Legs,
            Pane::Plots => Pane::Results,
        }
    }
}

/// The plot the Plots pane shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotKind {
    /// Terminal miss against iteration, per method (log scale).
    Residual,
    /// The arcs in the xy and xz planes.
    Trajectory,
    /// Iterations and time against revolution count, from a benchmark run.
    Bench,
}

impl PlotKind {
    /// The order of the Plots pane's tabs and of →.
    pub const ALL: [PlotKind; 3] = [PlotKind::Residual, PlotKind::Trajectory, PlotKind::Bench];

    pub fn title(self) -> &'static str {
        match self {
            PlotKind::Residual => "residual",
            PlotKind::Trajectory => "trajectory",
            PlotKind::Bench => "benchmark",
        }
    }

    /// The plot → (and p) shows next (after the last, the first).
    pub fn next(self) -> PlotKind {
        match self {
            PlotKind::Residual => PlotKind::Trajectory,
            PlotKind::Trajectory => PlotKind::Bench,
            PlotKind::Bench => PlotKind::Residual,
        }
    }

    /// The plot ← shows.
    pub fn prev(self) -> PlotKind {
        match self {
            PlotKind::Residual => PlotKind::Bench,
            PlotKind::Trajectory => PlotKind::Residual,
            PlotKind::Bench => PlotKind::Trajectory,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_and_prev_walk_all_in_order_and_undo_each_other() {
        for (k, p) in Pane::ALL.iter().enumerate() {
            assert_eq!(p.next(), Pane::ALL[(k + 1) % Pane::ALL.len()]);
            assert_eq!(p.next().prev(), *p);
        }
        for (k, p) in PlotKind::ALL.iter().enumerate() {
            assert_eq!(p.next(), PlotKind::ALL[(k + 1) % PlotKind::ALL.len()]);
            assert_eq!(p.next().prev(), *p);
        }
    }
}
