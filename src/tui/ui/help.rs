//! The help popup: every key, from the key table's sections, then what the abbreviations and
//! symbols on screen mean. ↑↓ scroll it when it is taller than the terminal.

use super::centered;
use crate::tui::app::App;
use crate::tui::keys;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Wrap};

/// What the screen's abbreviations, symbols and units mean (the help's last section).
pub const GLOSSARY: &[(&str, &str)] = &[
    (
        "3✓ 1✗ 1⚠",
        "Legs status: variants with a real solution (converged, above the surface) / failed / only through the body (impact)",
    ),
    (
        "0, 2 L, 2 R, 2 LR",
        "revs: revolutions N; for N ≥ 1 the left, right or both (LR) branches",
    ),
    (
        "0-10 LR",
        "every N from 0 to 10 (as far as the tof allows), both branches",
    ),
    (
        "(1/13 ←→)",
        "variant 1 of the leg's 13 (revs x branch); ←→ steps through them",
    ),
    (
        "conv",
        "yes converged; NO not; imp passes below the surface; fam arrives on another N, branch or direction; imp! impact allowed",
    ),
    (
        "Δv dep/arr/tot",
        "departure / arrival / total burn, km/s (dep, arr, tot in narrow tables)",
    ),
    (
        "miss, it, prop, ms",
        "arrival miss in km; iterations; propagations; solve time in ms",
    ),
    (
        "×sn ×hl",
        "sn's (hl's) time over this method's, only where both converged: 2.0 = twice as fast",
    ),
    (
        "R (plots, Bodies)",
        "body radii (R km in Bodies is the body's radius)",
    ),
    (
        "val MSE",
        "the guess network's validation mean squared error on standardised outputs (no unit)",
    ),
    (
        "stale",
        "the leg was edited after it was solved: r solves it again",
    ),
    (
        "fb ⤳ ⤳✓ ⤳✗",
        "Legs: the leg ends with a flyby; ✓ feasible, ✗ INFEASIBLE in the tour of the method selected in Results (⤳ alone: not worked out yet)",
    ),
    (
        "flyby (Δv cell)",
        "a flyby end has no burn of its own: the flyby's Δv belongs to the pair of legs",
    ),
    (
        "v∞, turn, alt",
        "a flyby's v-infinity in / out relative to the moon (km/s), the turn it needs and the largest at the minimum altitude (deg), the periapsis altitude that gives the turn (km)",
    ),
    (
        "tour m: first departure + flybys + stops + final arrival",
        "the tour's Δv term by term (stops: burns where legs meet at a moon without a flyby), as `j2lambert run` prints it",
    ),
    (
        "mouse",
        "a click focuses a pane (or a header tab) and selects the row clicked; the wheel moves the selection of the pane under it; a popup ignores the mouse (the help scrolls)",
    ),
];

/// The help's lines.
pub fn lines(app: &App) -> Vec<Line<'static>> {
    let t = &app.theme;
    let mut lines = Vec::new();
    for group in keys::Group::ALL {
        lines.push(Line::styled(group.title(), t.title()));
        for e in keys::group(group) {
            lines.push(Line::from(vec![
                Span::styled(format!("  {:<20}", keys::plain(e.keys)), t.key()),
                Span::raw(keys::plain(e.help)),
            ]));
        }
    }
    lines.push(Line::styled("on screen", t.title()));
    for (what, means) in GLOSSARY {
        lines.push(Line::from(vec![
            Span::styled(format!("  {what:<20}"), t.key()),
            Span::raw(*means),
        ]));
    }
    lines
}

pub fn draw(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let lines = lines(app);
    let w = area.width.saturating_sub(2).min(110);
    let inner_w = w.saturating_sub(2).max(1) as usize;
    // Lines wrap below the key column; count the rows they take.
    let rows: usize = lines
        .iter()
        .map(|l| l.width().max(1).div_ceil(inner_w))
        .sum();
    let h = (rows as u16 + 2).min(area.height);
    let visible = h.saturating_sub(2) as usize;
    let max_scroll = rows.saturating_sub(visible) as u16;
    let scroll = app.help_scroll.min(max_scroll);
    let r = centered(area, w, h);
    f.render_widget(Clear, r);
    let more = if max_scroll > 0 {
        format!(" ↑↓ scroll ({}/{}) ", scroll, max_scroll)
    } else {
        String::new()
    };
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(" Keys ", t.title()))
        .title_bottom(Line::styled(format!("{more} Esc closes "), t.dim()));
    f.render_widget(
        Paragraph::new(lines)
            .block(block)
            .wrap(Wrap { trim: false })
            .scroll((scroll, 0)),
        r,
    );
}
