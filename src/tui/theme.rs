//! Every style the TUI uses, in one place.
//!
//! Three palettes, chosen once at start-up from the environment ([`Theme::from_env`]):
//! - truecolor (`COLORTERM=truecolor` or `24bit`): RGB colours;
//! - the default: the 16 ANSI colours, which every terminal (and tmux/screen over SSH) shows;
//! - `NO_COLOR` set and non-empty (<https://no-color.org>): no colours at all, only bold,
//!   reverse and dim, so focus, selection and errors stay visible.

use crate::solve::Method;
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;

/// How colours are rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Palette {
    /// 24-bit RGB colours.
    TrueColor,
    /// The 16 ANSI colours.
    Ansi,
    /// No colours (NO_COLOR): modifiers only.
    Mono,
}

/// The TUI's styles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Theme {
    pub palette: Palette,
}

impl Default for Theme {
    fn default() -> Self {
        Theme {
            palette: Palette::Ansi,
        }
    }
}

impl Theme {
    /// The palette the environment asks for (see the module documentation).
    pub fn from_env() -> Theme {
        Theme::from_vars(
            std::env::var_os("NO_COLOR").map(|v| v.to_string_lossy().into_owned()),
            std::env::var_os("COLORTERM").map(|v| v.to_string_lossy().into_owned()),
        )
    }

    /// The palette for the given `NO_COLOR` and `COLORTERM` values.
    pub fn from_vars(no_color: Option<String>, colorterm: Option<String>) -> Theme {
        let palette = if no_color.is_some_and(|v| !v.is_empty()) {
            Palette::Mono
        } else if colorterm.is_some_and(|v| {
            let v = v.to_ascii_lowercase();
            v == "truecolor" || v == "24bit"
        }) {
            Palette::TrueColor
        } else {
            Palette::Ansi
        };
        Theme { palette }
    }

    fn pick(&self, rgb: (u8, u8, u8), ansi: Color) -> Option<Color> {
        match self.palette {
            Palette::TrueColor => Some(Color::Rgb(rgb.0, rgb.1, rgb.2)),
            Palette::Ansi => Some(ansi),
            Palette::Mono => None,
        }
    }

    fn fg(&self, rgb: (u8, u8, u8), ansi: Color) -> Style {
        match self.pick(rgb, ansi) {
            Some(c) => Style::new().fg(c),
            None => Style::new(),
        }
    }

    /// A colour for canvas and chart drawing (which take colours, not styles); `Reset` in mono.
    pub fn color(&self, rgb: (u8, u8, u8), ansi: Color) -> Color {
        self.pick(rgb, ansi).unwrap_or(Color::Reset)
    }

    /// Plain text.
    pub fn text(&self) -> Style {
        Style::new()
    }

    /// Secondary text: units, hints, placeholders.
    pub fn dim(&self) -> Style {
        match self.palette {
            Palette::Mono => Style::new().add_modifier(Modifier::DIM),
            _ => self.fg((140, 140, 150), Color::DarkGray),
        }
    }

    /// The title bar and pane titles.
    pub fn title(&self) -> Style {
        self.fg((120, 190, 255), Color::LightBlue)
            .add_modifier(Modifier::BOLD)
    }

    /// A pane's border: bright when it has the focus.
    pub fn border(&self, focused: bool) -> Style {
        match (self.palette, focused) {
            (Palette::Mono, true) => Style::new().add_modifier(Modifier::BOLD),
            (Palette::Mono, false) => Style::new().add_modifier(Modifier::DIM),
            (_, true) => self.fg((120, 190, 255), Color::LightCyan),
            (_, false) => self.fg((90, 90, 100), Color::DarkGray),
        }
    }

    /// Table headers.
    pub fn header(&self) -> Style {
        Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED)
    }

    /// The selected row of the focused pane.
    pub fn selected(&self) -> Style {
        match self.palette {
            Palette::Mono => Style::new().add_modifier(Modifier::REVERSED),
            Palette::TrueColor => Style::new()
                .bg(Color::Rgb(45, 60, 90))
                .add_modifier(Modifier::BOLD),
            Palette::Ansi => Style::new()
                .bg(Color::Blue)
                .fg(Color::White)
                .add_modifier(Modifier::BOLD),
        }
    }

    /// The selected row of a pane without the focus.
    pub fn selected_unfocused(&self) -> Style {
        Style::new().add_modifier(Modifier::BOLD)
    }

    /// Converged, saved, done.
    pub fn ok(&self) -> Style {
        self.fg((120, 220, 120), Color::Green)
    }

    /// Failed, rejected, an error message.
    pub fn bad(&self) -> Style {
        match self.palette {
            Palette::Mono => Style::new().add_modifier(Modifier::BOLD),
            _ => self
                .fg((255, 110, 110), Color::LightRed)
                .add_modifier(Modifier::BOLD),
        }
    }

    /// Warnings and stale results.
    pub fn warn(&self) -> Style {
        self.fg((240, 200, 90), Color::Yellow)
    }

    /// Keys in hints and help.
    pub fn key(&self) -> Style {
        self.fg((240, 200, 90), Color::Yellow)
            .add_modifier(Modifier::BOLD)
    }

    /// The text-input field being edited.
    pub fn input(&self) -> Style {
        match self.palette {
            Palette::Mono => Style::new().add_modifier(Modifier::UNDERLINED),
            Palette::TrueColor => Style::new().bg(Color::Rgb(40, 40, 50)),
            Palette::Ansi => Style::new().bg(Color::Black).fg(Color::White),
        }
    }

    /// The colour of a method in tables, charts and legends.
    pub fn method_color(&self, m: Method) -> Color {
        match m {
            Method::Fast => self.color((120, 220, 120), Color::Green),
            Method::Dnn => self.color((240, 200, 90), Color::Yellow),
            Method::Sn => self.color((120, 190, 255), Color::LightBlue),
            Method::Hl => self.color((230, 130, 230), Color::Magenta),
        }
    }

    /// The marker a method's line is drawn with in charts: Braille in colour; without colour
    /// (NO_COLOR) a glyph of its own per method, so the lines tell apart in plain text.
    pub fn method_marker(&self, m: Method) -> Marker {
        match (self.palette, m) {
            (Palette::Mono, Method::Dnn) => Marker::Dot,
            (Palette::Mono, Method::Sn) => Marker::Block,
            (Palette::Mono, Method::Hl) => Marker::Bar,
            _ => Marker::Braille,
        }
    }

    /// A method's sample in legends: `━` in colour, its marker's glyph without.
    pub fn method_symbol(&self, m: Method) -> &'static str {
        match (self.palette, m) {
            (Palette::Mono, Method::Fast) => "⠶",
            (Palette::Mono, Method::Dnn) => "•",
            (Palette::Mono, Method::Sn) => "█",
            (Palette::Mono, Method::Hl) => "▄",
            _ => "━",
        }
    }

    /// The residual plot's tolerance line: dots in colour; without colour, spaced quadrant
    /// points (`▘`), a glyph no method uses.
    pub fn tolerance_marker(&self) -> (Marker, &'static str) {
        match self.palette {
            Palette::Mono => (Marker::Quadrant, "▘▘"),
            _ => (Marker::Dot, "••"),
        }
    }

    /// Whether the theme draws without colours (curves must differ by glyph).
    pub fn is_mono(&self) -> bool {
        self.palette == Palette::Mono
    }

    /// A method's style (its colour as foreground).
    pub fn method(&self, m: Method) -> Style {
        match self.palette {
            Palette::Mono => Style::new(),
            _ => Style::new().fg(self.method_color(m)),
        }
    }

    /// The body's disk in trajectory plots.
    pub fn body_color(&self) -> Color {
        self.color((200, 140, 90), Color::Red)
    }

    /// The Keplerian-guess arc.
    pub fn kepler_color(&self) -> Color {
        self.color((150, 150, 160), Color::Gray)
    }

    /// The network-guess arc.
    pub fn guess_color(&self) -> Color {
        self.color((240, 200, 90), Color::Yellow)
    }

    /// The converged J2 arc.
    pub fn solution_color(&self) -> Color {
        self.color((120, 220, 120), Color::Green)
    }

    /// Endpoint markers.
    pub fn endpoint_color(&self) -> Color {
        self.color((255, 255, 255), Color::White)
    }

    /// The colour of series `k` in a chart of many series (the Fig. 3 view): the SVG chart's
    /// Tableau 10 hues in truecolor, their nearest ANSI colours otherwise; repeats after 8.
    pub fn series_color(&self, k: usize) -> Color {
        const SERIES: [((u8, u8, u8), Color); 8] = [
            ((78, 121, 167), Color::LightBlue),
            ((242, 142, 43), Color::Yellow),
            ((225, 87, 89), Color::LightRed),
            ((118, 183, 178), Color::Cyan),
            ((89, 161, 79), Color::Green),
            ((237, 201, 72), Color::LightYellow),
            ((176, 122, 161), Color::Magenta),
            ((255, 157, 167), Color::LightMagenta),
        ];
        let (rgb, ansi) = SERIES[k % SERIES.len()];
        self.color(rgb, ansi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_color_wins_and_truecolor_needs_colorterm() {
        let t = |n: Option<&str>, c: Option<&str>| {
            Theme::from_vars(n.map(String::from), c.map(String::from)).palette
        };
        assert_eq!(t(Some("1"), Some("truecolor")), Palette::Mono);
        assert_eq!(t(Some(""), Some("truecolor")), Palette::TrueColor);
        assert_eq!(t(None, Some("24bit")), Palette::TrueColor);
        assert_eq!(t(None, Some("xterm")), Palette::Ansi);
        assert_eq!(t(None, None), Palette::Ansi);
    }

    #[test]
    fn mono_uses_no_colours() {
        let th = Theme {
            palette: Palette::Mono,
        };
        for s in [
            th.ok(),
            th.bad(),
            th.title(),
            th.selected(),
            th.border(true),
        ] {
            assert_eq!(s.fg, None);
            assert_eq!(s.bg, None);
        }
        assert_eq!(th.method_color(Method::Sn), Color::Reset);
        let markers: Vec<Marker> = Method::ALL.iter().map(|&m| th.method_marker(m)).collect();
        let symbols: Vec<&str> = Method::ALL.iter().map(|&m| th.method_symbol(m)).collect();
        for k in 0..markers.len() {
            for j in 0..k {
                assert_ne!(
                    markers[k], markers[j],
                    "no colour: each method its own marker"
                );
                assert_ne!(symbols[k], symbols[j]);
            }
            assert_ne!(markers[k], th.tolerance_marker().0);
        }
        let ansi = Theme::default();
        assert!(matches!(ansi.ok().fg, Some(Color::Green)));
    }
}
