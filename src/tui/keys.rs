//! The key table: every key binding of the TUI, with the context it applies in, the
//! [`Action`] it triggers and its help text. The app's key handler, the popups' handlers (the
//! edit form's included), the Fig. 3 view, the `?` help, the status-line and pane hints and the
//! README's key table are all read from [`TABLE`], so a key cannot do one thing and be
//! documented as another.
//!
//! A key event is looked up along a chain of contexts, most specific first where two could
//! answer (Shift-↑ in Legs before ↑ in any pane); the first binding that matches wins.

use super::pane::Pane;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// A key a binding answers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// This code, with at least these modifiers: others are not checked, because terminals
    /// differ in what they report with shifted characters (`K` with or without SHIFT) and
    /// BackTab.
    Press(KeyCode, KeyModifiers),
}

const fn ch(c: char) -> Key {
    Key::Press(KeyCode::Char(c), KeyModifiers::NONE)
}

const fn code(c: KeyCode) -> Key {
    Key::Press(c, KeyModifiers::NONE)
}

const fn ctrl(c: char) -> Key {
    Key::Press(KeyCode::Char(c), KeyModifiers::CONTROL)
}

const fn shift(c: KeyCode) -> Key {
    Key::Press(c, KeyModifiers::SHIFT)
}

impl Key {
    /// Whether `ev` is this key.
    pub fn matches(self, ev: &KeyEvent) -> bool {
        let Key::Press(c, mods) = self;
        // Ctrl counts both ways (Ctrl-R is not r); Shift only one way, as said above.
        let ctrl = KeyModifiers::CONTROL;
        ev.code == c
            && ev.modifiers.contains(mods)
            && (mods.contains(ctrl) || !ev.modifiers.contains(ctrl))
    }

    /// How hints and prompts write it: `r`, `Enter`, `Ctrl-S`, `S-↑`.
    pub fn name(self) -> String {
        let Key::Press(c, mods) = self;
        let mut s = String::new();
        if mods.contains(KeyModifiers::CONTROL) {
            s.push_str("Ctrl-");
        }
        if mods.contains(KeyModifiers::SHIFT) {
            s.push_str("S-");
        }
        match c {
            KeyCode::Char(c) if mods.contains(KeyModifiers::CONTROL) => s.extend(c.to_uppercase()),
            KeyCode::Char(c) => s.push(c),
            KeyCode::Up => s.push('↑'),
            KeyCode::Down => s.push('↓'),
            KeyCode::Left => s.push('←'),
            KeyCode::Right => s.push('→'),
            KeyCode::Enter => s.push_str("Enter"),
            KeyCode::Esc => s.push_str("Esc"),
            KeyCode::Tab => s.push_str("Tab"),
            KeyCode::BackTab => s.push_str("S-Tab"),
            KeyCode::Delete => s.push_str("Del"),
            // Spelled out here rather than by crossterm's Display, which names keys the macOS
            // way on macOS (Return).
            other => s.push_str(&format!("{other:?}")),
        }
        s
    }
}

/// Where a binding applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Context {
    /// Everywhere, popups and the Fig. 3 view included; looked up before anything else.
    Anywhere,
    /// The main screen with no popup open, whichever pane has the focus.
    Main,
    /// Every pane of the main screen, after the focused pane's own bindings.
    AnyPane,
    /// One pane, when it has the focus.
    Pane(Pane),
    /// The `?` popup.
    HelpPopup,
    /// The open / save-as path prompt (other keys edit the path).
    Prompt,
    /// The leg edit form (other keys edit the selected field).
    Form,
    /// A popup showing an error (only its own keys close it; others do nothing).
    ErrorPopup,
    /// A yes / no question (quit without saving, switch the body, save over a file).
    ConfirmPopup,
    /// The Fig. 3 view (`j2lambert tui --forms FILE`).
    Fig3,
    /// The Scan view of a leg (its porkchop grid).
    Scan,
}

/// What a key does. Each handler acts on the actions of its own contexts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Quit from anywhere, popups included (asking first with unsaved changes).
    ForceQuit,
    /// Quit (asking first with unsaved changes).
    Quit,
    /// Undo / redo the last edit of the scenario.
    Undo,
    Redo,
    /// Rename the scenario.
    Rename,
    Help,
    /// Cancel the running job, or clear the status message.
    Cancel,
    NextPane,
    PrevPane,
    Focus(Pane),
    SolveLeg,
    SolveTour,
    Bench,
    Open,
    Save,
    SaveAs,
    /// Directions, which each pane reads its own way (selection, variant, plot).
    Up,
    Down,
    Left,
    Right,
    EditLeg,
    AddLeg,
    DuplicateLeg,
    /// Delete the selected leg (on the second press).
    DeleteLeg,
    MoveLegUp,
    MoveLegDown,
    PickBody,
    NextPlot,
    /// Close the popup (help, error) or cancel the prompt.
    ClosePopup,
    /// Open or save to the prompt's path.
    Submit,
    /// Complete the prompt's file name.
    Complete,
    /// Answer a question.
    Yes,
    No,
    PrevField,
    NextField,
    /// Check the selected field and go to the next one; on [apply], apply.
    Check,
    Apply,
    Discard,
    /// The Fig. 3 view's training / validation curves.
    ToggleCurve,
    /// Open the Scan view of the selected leg.
    Scan,
    /// Take the Scan view's cell (its departure epoch and tof) into the leg.
    TakeCell,
    /// The Scan view's quantity: the next / previous one its cells carry.
    NextQuantity,
    PrevQuantity,
    /// The Scan view's layer: J2, Keplerian, J2 − Keplerian.
    NextLayer,
}

/// When the main screen's status line shows a hint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    Always,
    /// While no job runs.
    Idle,
    /// While a job runs.
    Running,
}

/// A binding's entry in a hint line: its keys (the first key's name unless given) and a word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hint {
    pub keys: Option<&'static str>,
    pub text: &'static str,
    pub when: When,
}

/// Keys that trigger one action in one context.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    pub context: Context,
    pub keys: &'static [Key],
    pub action: Action,
    pub hint: Option<Hint>,
}

const fn bind(context: Context, keys: &'static [Key], action: Action) -> Binding {
    Binding {
        context,
        keys,
        action,
        hint: None,
    }
}

impl Binding {
    const fn hint(self, text: &'static str) -> Binding {
        Binding {
            hint: Some(Hint {
                keys: None,
                text,
                when: When::Always,
            }),
            ..self
        }
    }

    /// A hint that names its keys itself (one hint for a pair of bindings: `J/K move`).
    const fn hint_as(self, keys: &'static str, text: &'static str) -> Binding {
        Binding {
            hint: Some(Hint {
                keys: Some(keys),
                text,
                when: When::Always,
            }),
            ..self
        }
    }

    const fn when(self, when: When) -> Binding {
        match self.hint {
            Some(h) => Binding {
                hint: Some(Hint { when, ..h }),
                ..self
            },
            None => self,
        }
    }
}

/// A section of the `?` help and of the README's key table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    Anywhere,
    LegsAndBodies,
    Popups,
}

impl Group {
    pub const ALL: [Group; 3] = [Group::Anywhere, Group::LegsAndBodies, Group::Popups];

    pub fn title(self) -> &'static str {
        match self {
            Group::Anywhere => "anywhere",
            Group::LegsAndBodies => "Legs and Bodies",
            Group::Popups => "popups (each takes only its own keys)",
        }
    }
}

/// One row of the help: bindings that read together. In `keys` and `help`, `{...}` marks a
/// key name (the help shows it plain, the README as code).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Entry {
    /// None for keys that only their popup or view shows (the prompt's, the Fig. 3 view's).
    pub group: Option<Group>,
    pub keys: &'static str,
    pub help: &'static str,
    pub bindings: &'static [Binding],
}

use Action as A;
use Context as C;

/// Every binding, in help order (hint lines keep this order too).
pub static TABLE: &[Entry] = &[
    Entry {
        group: Some(Group::Anywhere),
        keys: "{?}",
        help: "this help and what the abbreviations mean ({↑↓} scroll)",
        bindings: &[
            bind(C::Main, &[ch('?')], A::Help).hint("help"),
            bind(C::HelpPopup, &[code(KeyCode::Up), ch('k')], A::Up),
            bind(C::HelpPopup, &[code(KeyCode::Down), ch('j')], A::Down),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{Tab} / {S-Tab}, {1}-{4}",
        help: "next / previous pane, or pane 1-4",
        bindings: &[
            bind(C::Main, &[code(KeyCode::Tab)], A::NextPane)
                .hint("pane")
                .when(When::Idle),
            bind(C::Main, &[code(KeyCode::BackTab)], A::PrevPane),
            bind(C::Main, &[ch('1')], A::Focus(Pane::Bodies)),
            bind(C::Main, &[ch('2')], A::Focus(Pane::Legs)),
            bind(C::Main, &[ch('3')], A::Focus(Pane::Results)),
            bind(C::Main, &[ch('4')], A::Focus(Pane::Plots)),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{↑↓} / {jk}",
        help: "move the selection (the variant, in Plots)",
        bindings: &[
            bind(C::AnyPane, &[code(KeyCode::Up), ch('k')], A::Up),
            bind(C::AnyPane, &[code(KeyCode::Down), ch('j')], A::Down),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{←→} / {hl}",
        help: "variant (revs x branch); plot in Plots",
        bindings: &[
            bind(C::AnyPane, &[code(KeyCode::Left), ch('h')], A::Left),
            bind(C::AnyPane, &[code(KeyCode::Right), ch('l')], A::Right),
            bind(C::Pane(Pane::Plots), &[ch('p')], A::NextPlot),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{r} / {R}",
        help: "solve the selected leg / the whole tour",
        bindings: &[
            bind(C::Main, &[ch('r')], A::SolveLeg)
                .hint("solve leg")
                .when(When::Idle),
            bind(C::Main, &[ch('R')], A::SolveTour)
                .hint("tour")
                .when(When::Idle),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{Esc}",
        help: "cancel the running solve; close a popup",
        bindings: &[
            bind(C::Main, &[code(KeyCode::Esc)], A::Cancel)
                .hint("cancel")
                .when(When::Running),
            bind(C::Prompt, &[code(KeyCode::Esc)], A::ClosePopup),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{s} / {S} / {o}",
        help: "save / save as / open a scenario",
        bindings: &[
            bind(C::Main, &[ch('s')], A::Save)
                .hint("save")
                .when(When::Idle),
            bind(C::Main, &[ch('S')], A::SaveAs),
            bind(C::Main, &[ch('o')], A::Open)
                .hint("open")
                .when(When::Idle),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{u} / {Ctrl-R}, {n}",
        help: "undo / redo an edit (leg, body, name); rename",
        bindings: &[
            bind(C::Main, &[ch('u')], A::Undo),
            bind(C::Main, &[ctrl('r')], A::Redo),
            bind(C::Main, &[ch('n')], A::Rename),
        ],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{b}",
        help: "benchmark: iterations and time vs N",
        bindings: &[bind(C::Main, &[ch('b')], A::Bench)],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{g}",
        help: "scan the leg: departure x tof grid (Δv map)",
        bindings: &[bind(C::Main, &[ch('g')], A::Scan)],
    },
    Entry {
        group: Some(Group::Anywhere),
        keys: "{q}, {Ctrl-C}",
        help: "quit (asks first with unsaved changes)",
        bindings: &[
            bind(C::Main, &[ch('q')], A::Quit)
                .hint("quit")
                .when(When::Idle),
            bind(C::Anywhere, &[ctrl('c')], A::ForceQuit),
        ],
    },
    Entry {
        group: Some(Group::LegsAndBodies),
        keys: "{Enter}",
        help: "edit the leg / make it the scenario's body (asks)",
        bindings: &[
            bind(C::Pane(Pane::Legs), &[code(KeyCode::Enter)], A::EditLeg).hint("edit"),
            bind(C::Pane(Pane::Bodies), &[code(KeyCode::Enter)], A::PickBody),
        ],
    },
    Entry {
        group: Some(Group::LegsAndBodies),
        keys: "{a} / {d}",
        help: "add a leg / duplicate the selected one",
        bindings: &[
            bind(C::Pane(Pane::Legs), &[ch('a')], A::AddLeg).hint("add"),
            bind(C::Pane(Pane::Legs), &[ch('d')], A::DuplicateLeg).hint("dup"),
        ],
    },
    Entry {
        group: Some(Group::LegsAndBodies),
        keys: "{x}",
        help: "delete the selected leg (press twice)",
        bindings: &[bind(
            C::Pane(Pane::Legs),
            &[ch('x'), code(KeyCode::Delete)],
            A::DeleteLeg,
        )
        .hint("del")],
    },
    Entry {
        group: Some(Group::LegsAndBodies),
        keys: "{K} / {J}",
        help: "move the leg up / down",
        bindings: &[
            bind(
                C::Pane(Pane::Legs),
                &[ch('K'), shift(KeyCode::Up)],
                A::MoveLegUp,
            )
            .hint_as("J/K", "move"),
            bind(
                C::Pane(Pane::Legs),
                &[ch('J'), shift(KeyCode::Down)],
                A::MoveLegDown,
            ),
        ],
    },
    Entry {
        group: Some(Group::LegsAndBodies),
        keys: "in the form",
        help: "{↑↓} field, {Enter} check, {Ctrl-S} apply",
        bindings: &[
            bind(
                C::Form,
                &[code(KeyCode::Up), code(KeyCode::BackTab)],
                A::PrevField,
            )
            .hint_as("↑↓", "field"),
            bind(
                C::Form,
                &[code(KeyCode::Down), code(KeyCode::Tab)],
                A::NextField,
            ),
            bind(C::Form, &[code(KeyCode::Enter)], A::Check).hint("check, next"),
            bind(C::Form, &[ctrl('s')], A::Apply).hint("apply"),
            bind(C::Form, &[code(KeyCode::Esc)], A::Discard).hint("discard"),
        ],
    },
    Entry {
        group: Some(Group::Popups),
        keys: "{Esc} / {Enter}",
        help: "close this help or an error; cancel / submit a prompt",
        bindings: &[
            bind(
                C::ErrorPopup,
                &[code(KeyCode::Esc), code(KeyCode::Enter)],
                A::ClosePopup,
            ),
            bind(
                C::HelpPopup,
                &[code(KeyCode::Esc), ch('?'), ch('q'), code(KeyCode::Enter)],
                A::ClosePopup,
            ),
            bind(C::Prompt, &[code(KeyCode::Enter)], A::Submit),
        ],
    },
    Entry {
        group: Some(Group::Popups),
        keys: "{Tab}",
        help: "complete a file or shipped scenario name",
        bindings: &[bind(C::Prompt, &[code(KeyCode::Tab)], A::Complete)],
    },
    Entry {
        group: Some(Group::Popups),
        keys: "{y} / {n}",
        help: "answer a question ({Enter} yes, {Esc} no)",
        bindings: &[
            bind(C::ConfirmPopup, &[ch('y'), code(KeyCode::Enter)], A::Yes),
            bind(C::ConfirmPopup, &[ch('n'), code(KeyCode::Esc)], A::No),
        ],
    },
    Entry {
        group: Some(Group::Popups),
        keys: "in the scan",
        help: "{↑↓←→} cell, {Enter} take it into the leg, {Esc} stop / close",
        bindings: &[
            bind(C::Scan, &[code(KeyCode::Up), ch('k')], A::Up).hint_as("←↑↓→", "cell"),
            bind(C::Scan, &[code(KeyCode::Down), ch('j')], A::Down),
            bind(C::Scan, &[code(KeyCode::Left), ch('h')], A::Left),
            bind(C::Scan, &[code(KeyCode::Right), ch('l')], A::Right),
            bind(C::Scan, &[code(KeyCode::Enter)], A::TakeCell).hint("take"),
            bind(C::Scan, &[code(KeyCode::Esc)], A::Cancel).hint("stop, then close"),
        ],
    },
    Entry {
        group: Some(Group::Popups),
        keys: "in the scan: {v} / {V}, {c}",
        help: "next / previous quantity (Δv, v∞, flyby mismatch); layer J2, Keplerian, J2 − Keplerian",
        bindings: &[
            bind(C::Scan, &[ch('v')], A::NextQuantity).hint("quantity"),
            bind(C::Scan, &[ch('V')], A::PrevQuantity),
            bind(C::Scan, &[ch('c')], A::NextLayer).hint("J2/Kepler"),
        ],
    },
    Entry {
        group: None,
        keys: "{q} / {Esc}, {t}",
        help: "quit the Fig. 3 view / training or validation curves",
        bindings: &[
            bind(C::Fig3, &[ch('q'), code(KeyCode::Esc)], A::Quit).hint_as("q/Esc", "quit"),
            bind(C::Fig3, &[ch('t')], A::ToggleCurve).hint("curves"),
        ],
    },
];

/// Every binding, in table order.
pub fn bindings() -> impl Iterator<Item = &'static Binding> {
    TABLE.iter().flat_map(|e| e.bindings.iter())
}

/// The action of `ev` in the first of `contexts` that binds it.
pub fn lookup(contexts: &[Context], ev: &KeyEvent) -> Option<Action> {
    contexts.iter().find_map(|&c| {
        bindings()
            .filter(|b| b.context == c)
            .find(|b| b.keys.iter().any(|k| k.matches(ev)))
            .map(|b| b.action)
    })
}

/// The name of the first key of `action` in `context` (for text that names it: "Enter opens").
pub fn key_name(context: Context, action: Action) -> String {
    bindings()
        .find(|b| b.context == context && b.action == action)
        .and_then(|b| b.keys.first())
        .map_or_else(|| "?".into(), |k| k.name())
}

/// One item of a hint line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HintItem {
    pub keys: String,
    pub text: &'static str,
    pub action: Action,
}

/// The hints of `context`'s bindings, in table order; with `running`, those shown while a job
/// runs come before the others (the key that stops the job first), else those shown while idle.
pub fn hints(context: Context, running: bool) -> Vec<HintItem> {
    let of = |when: &[When]| -> Vec<HintItem> {
        bindings()
            .filter(|b| b.context == context)
            .filter_map(|b| b.hint.map(|h| (b, h)))
            .filter(|(_, h)| when.contains(&h.when))
            .map(|(b, h)| HintItem {
                keys: h.keys.map_or_else(
                    || b.keys.first().map_or(String::new(), |k| k.name()),
                    Into::into,
                ),
                text: h.text,
                action: b.action,
            })
            .collect()
    };
    if running {
        let mut v = of(&[When::Running]);
        v.extend(of(&[When::Always]));
        v
    } else {
        of(&[When::Always, When::Idle])
    }
}

/// The entries of a help section.
pub fn group(g: Group) -> impl Iterator<Item = &'static Entry> {
    TABLE.iter().filter(move |e| e.group == Some(g))
}

/// `keys` or `help` text as the help popup shows it (key marks dropped).
pub fn plain(s: &str) -> String {
    s.replace(['{', '}'], "")
}

/// `keys` or `help` text as Markdown, key names as code.
pub fn markdown(s: &str) -> String {
    s.replace(['{', '}'], "`")
}

/// The README's key table: the help's rows, a bold row per section.
pub fn markdown_table() -> String {
    let mut out = String::from("| key | what it does |\n|---|---|\n");
    for g in Group::ALL {
        out.push_str(&format!("| **{}** | |\n", g.title()));
        for e in group(g) {
            out.push_str(&format!(
                "| {} | {} |\n",
                markdown(e.keys),
                markdown(e.help)
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contexts each screen looks keys up in, as the handlers do.
    fn chains() -> Vec<Vec<Context>> {
        let mut v: Vec<Vec<Context>> = Pane::ALL
            .iter()
            .map(|&p| vec![C::Anywhere, C::Main, C::Pane(p), C::AnyPane])
            .collect();
        for c in [
            C::HelpPopup,
            C::Prompt,
            C::Form,
            C::ErrorPopup,
            C::ConfirmPopup,
            C::Fig3,
            C::Scan,
        ] {
            v.push(vec![C::Anywhere, c]);
        }
        v
    }

    #[test]
    fn no_key_is_bound_twice_where_one_lookup_sees_both() {
        for chain in chains() {
            let mut seen: Vec<(Key, Action)> = Vec::new();
            for b in bindings().filter(|b| chain.contains(&b.context)) {
                for k in b.keys {
                    if let Some((_, a)) = seen.iter().find(|(s, _)| s == k) {
                        panic!(
                            "{} is bound to {a:?} and {:?} in {chain:?}",
                            k.name(),
                            b.action
                        );
                    }
                    seen.push((*k, b.action));
                }
            }
        }
    }

    #[test]
    fn the_digits_follow_the_tab_order() {
        for (k, p) in Pane::ALL.iter().enumerate() {
            let digit = char::from(b'1' + k as u8);
            let ev = KeyEvent::new(KeyCode::Char(digit), KeyModifiers::NONE);
            assert_eq!(lookup(&[C::Main], &ev), Some(A::Focus(*p)));
        }
    }

    #[test]
    fn the_more_specific_context_wins() {
        let shift_up = KeyEvent::new(KeyCode::Up, KeyModifiers::SHIFT);
        let legs = [C::Main, C::Pane(Pane::Legs), C::AnyPane];
        let results = [C::Main, C::Pane(Pane::Results), C::AnyPane];
        assert_eq!(lookup(&legs, &shift_up), Some(A::MoveLegUp));
        assert_eq!(lookup(&results, &shift_up), Some(A::Up));
        let ctrl_s = KeyEvent::new(KeyCode::Char('s'), KeyModifiers::CONTROL);
        assert_eq!(lookup(&[C::Form], &ctrl_s), Some(A::Apply));
        let s = KeyEvent::new(KeyCode::Char('s'), KeyModifiers::NONE);
        assert_eq!(lookup(&[C::Form], &s), None, "typed into the field");
        let ctrl_r = KeyEvent::new(KeyCode::Char('r'), KeyModifiers::CONTROL);
        assert_eq!(lookup(&[C::Main], &ctrl_r), Some(A::Redo), "not r");
    }

    #[test]
    fn hints_and_names() {
        let keys = |v: Vec<HintItem>| v.into_iter().map(|h| h.keys).collect::<Vec<_>>();
        assert_eq!(
            keys(hints(C::Main, false)),
            ["?", "Tab", "r", "R", "s", "o", "q"]
        );
        assert_eq!(keys(hints(C::Main, true)), ["Esc", "?"]);
        assert_eq!(
            keys(hints(C::Pane(Pane::Legs), false)),
            ["Enter", "a", "d", "x", "J/K"]
        );
        assert_eq!(key_name(C::Form, A::Apply), "Ctrl-S");
        assert_eq!(key_name(C::ErrorPopup, A::ClosePopup), "Esc");
        assert_eq!(key_name(C::ConfirmPopup, A::Yes), "y");
        assert_eq!(plain("{q}, {Ctrl-C}"), "q, Ctrl-C");
        assert_eq!(markdown("{q}, {Ctrl-C}"), "`q`, `Ctrl-C`");
    }
}
