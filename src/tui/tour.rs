//! The whole tour as the library sees the results the app has: each method's
//! [`TourTotal`] (Δv term by term, the flybys) and the variant the tour takes of each leg, by
//! [`tour_total`] and [`choose_for_tour`], as `j2lambert run` reports them. The panes read
//! their flyby numbers from here; nothing is computed in the UI.
//!
//! Results are taken in the Legs pane's order and numbered by their position there, so that a
//! leg moved since it was solved is not linked to its old neighbours (its results are marked
//! stale anyway).

use super::app::App;
use crate::scenario::tour::{TourFlyby, TourTotal, choose_for_tour, tour_total};
use crate::scenario::{LegResult, VariantResult};
use crate::solve::Method;

/// Every method's tour over the app's results.
#[derive(Clone, Debug, Default)]
pub struct TourView {
    /// The results, in leg order, each with the variant the tour takes marked.
    pub results: Vec<LegResult>,
    /// One per method of [`App::methods`], in that order.
    pub totals: Vec<TourTotal>,
}

/// What is known of the flyby that ends a leg, in one method's tour.
#[derive(Clone, Copy, Debug)]
pub enum FlybyState<'a> {
    /// Worked out from the variants the tour takes on both sides.
    Evaluated(&'a TourFlyby),
    /// Not worked out: both legs must be solved by the method first.
    Unsolved,
    /// Not worked out: a leg beside it has no usable (converged, above the surface) variant.
    NoVariant,
}

impl TourView {
    /// The tour of the app's results.
    pub fn of(app: &App) -> TourView {
        let mut results: Vec<LegResult> = app
            .legs
            .iter()
            .enumerate()
            .filter_map(|(k, s)| app.results.get(&s.id).map(|r| (k, r)))
            .flat_map(|(k, r)| {
                r.by_method.iter().map(move |x| LegResult {
                    index: k,
                    ..x.clone()
                })
            })
            .collect();
        choose_for_tour(&mut results);
        let totals = app
            .methods()
            .iter()
            .map(|&m| tour_total(m, &results))
            .collect();
        TourView { results, totals }
    }

    /// `method`'s tour.
    pub fn total(&self, method: Method) -> Option<&TourTotal> {
        self.totals.iter().find(|t| t.method == method)
    }

    /// Leg `k`'s result by `method`.
    pub fn result(&self, method: Method, k: usize) -> Option<&LegResult> {
        self.results
            .iter()
            .find(|r| r.method == method && r.index == k)
    }

    /// The variant `method`'s tour takes of leg `k`.
    pub fn chosen(&self, method: Method, k: usize) -> Option<&VariantResult> {
        let r = self.result(method, k)?;
        r.links.chosen.and_then(|j| r.variants.get(j))
    }

    /// The flyby that ends leg `k` (and starts leg `k + 1`) in `method`'s tour.
    pub fn flyby_after(&self, method: Method, k: usize) -> FlybyState<'_> {
        if let Some(f) = self
            .total(method)
            .and_then(|t| t.flybys.iter().find(|f| f.after_leg == k))
        {
            return FlybyState::Evaluated(f);
        }
        match (self.result(method, k), self.result(method, k + 1)) {
            (Some(_), Some(_)) => FlybyState::NoVariant,
            _ => FlybyState::Unsolved,
        }
    }
}
