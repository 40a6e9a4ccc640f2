//! The app's state and its update function: every key, mouse event, worker message and file
//! result goes
//! through [`App::update`], which changes the state and returns the [`Effect`]s (start a job,
//! cancel it, open or save a file, quit) for the run loop to carry out. No I/O happens here, so
//! the whole app can be driven and inspected in tests. A key acts through the [`Action`] the
//! key table ([`super::keys`]) binds it to in the screen, pane or popup it is pressed in. A
//! click or a wheel turn is resolved against [`App::hits`], where the last frame drew the
//! panes and their rows: a click focuses the pane (or the header's tab) under it and selects
//! the row clicked in a list; the wheel moves the selection of the pane under the pointer, as
//! ↑↓ there would, without moving the focus. While a popup is open the mouse does nothing
//! (the wheel scrolls the help).
//!
//! Results are kept per leg under a stable id, so they follow a leg that is moved; a leg's
//! revision goes up with each edit, and results of an older revision stay on screen marked
//! stale until the leg is solved again. A bad edit or a file that fails to open changes
//! nothing.

use super::event::Event;
use super::form::EditForm;
use super::history::History;
use super::hit::HitMap;
use super::input::TextInput;
use super::keys::{self, Action, Context};
pub use super::pane::{Pane, PlotKind};
use super::scan_view::{self, ScanView};
pub use super::source::Source;
use super::theme::Theme;
use super::worker::{Job, JobId, SolveItem, TrajectorySet, WorkerMsg, bench_config};
use crate::bench;
use crate::body::Body;
use crate::learn::library::ModelLibrary;
use crate::scenario::time::{Date, EpochSpec};
use crate::scenario::{
    BodySpec, BranchChoice, Endpoint, LegResult, LegSpec, Loaded, PlannedLeg, Revs, Scenario,
};
use crate::solve::{Method, SolveOptions};
use crossterm::event::{KeyEvent, MouseButton, MouseEvent, MouseEventKind};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// How a message in the status line reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    Info,
    Warn,
    Error,
}

/// The status line's message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Notice {
    pub level: Level,
    pub text: String,
}

/// What a text prompt is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PromptKind {
    Open,
    SaveAs,
    /// The scenario's name.
    Rename,
}

/// A one-line prompt (a path to open or save to, a name).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Prompt {
    pub kind: PromptKind,
    pub input: TextInput,
    /// What the last Tab found for the text (when it was more than one).
    pub candidates: Vec<String>,
}

impl Prompt {
    pub fn new(kind: PromptKind, text: impl Into<String>) -> Prompt {
        Prompt {
            kind,
            input: TextInput::new(text),
            candidates: Vec::new(),
        }
    }
}

/// What a yes to a question does.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    /// Quit without saving.
    Quit,
    /// Make body row `k` of the Bodies pane the scenario's body.
    PickBody(usize),
    /// Save to this path, replacing what is there.
    Save(PathBuf),
}

/// A window over the panes.
#[derive(Clone, Debug, PartialEq)]
pub enum Popup {
    /// Every key.
    Help,
    /// A path prompt.
    Prompt(Prompt),
    /// The leg edit form.
    Edit(Box<EditForm>),
    /// An error that needs reading (a file that failed to load or save).
    Error { title: String, text: String },
    /// A yes / no question; yes does `on_yes`.
    Confirm {
        title: String,
        text: String,
        on_yes: Pending,
    },
}

/// One leg of the scenario as the app tracks it: a stable id, a revision bumped by each edit,
/// what the Legs table shows, and its plan or the reason it cannot be solved.
#[derive(Clone, Debug, PartialEq)]
pub struct LegSlot {
    pub id: u64,
    pub revision: u64,
    pub name: String,
    pub summary: LegSummary,
    pub planned: Result<PlannedLeg, String>,
}

/// The columns of a leg in the Legs table, as text.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LegSummary {
    pub departure: String,
    pub arrival: String,
    pub tof: String,
    pub revs: String,
}

impl LegSummary {
    /// The table text of a leg definition.
    pub fn of(spec: &LegSpec) -> LegSummary {
        let tof = match (&spec.tof, &spec.arrive_epoch) {
            (Some(t), _) => t.text.clone().unwrap_or_else(|| format!("{} s", t.seconds)),
            (None, Some(a)) => format!("→{a}"),
            (None, None) => "?".into(),
        };
        let revs = match spec.revs {
            Revs::Count(n) => n.to_string(),
            Revs::All => format!("0-{}", spec.max_revs.unwrap_or(10)),
        };
        let branch = match (spec.revs, spec.branch) {
            (Revs::Count(0), _) => "",
            (_, Some(BranchChoice::Left)) => " L",
            (_, Some(BranchChoice::Right)) => " R",
            (_, _) => " LR",
        };
        LegSummary {
            departure: endpoint_label(&spec.departure),
            arrival: endpoint_label(&spec.arrival),
            tof,
            revs: format!("{revs}{branch}"),
        }
    }
}

/// A short name of an endpoint: the moon, "previous", "point" or "orbit".
pub fn endpoint_label(e: &Endpoint) -> String {
    match e {
        Endpoint::Previous => "previous".into(),
        Endpoint::Moon(m) => m.clone(),
        Endpoint::Flyby { moon, .. } => format!("{moon} flyby"),
        Endpoint::Position { velocity: None, .. } => "point".into(),
        Endpoint::Position { .. } => "point+v".into(),
        Endpoint::Elements(_) => "orbit".into(),
    }
}

/// What the app has for one leg: results per method of one revision, and sampled arcs per
/// variant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LegResults {
    pub revision: u64,
    /// At most one per method, in [`Method::ALL`] order.
    pub by_method: Vec<LegResult>,
    pub trajectories: BTreeMap<usize, TrajectorySet>,
}

impl LegResults {
    /// The result of `method`, if solved.
    pub fn get(&self, method: Method) -> Option<&LegResult> {
        self.by_method.iter().find(|r| r.method == method)
    }
}

/// What the worker is doing.
#[derive(Clone, Debug, PartialEq)]
pub struct Running {
    pub job: JobId,
    pub bench: bool,
    /// [`App::now`] when it started.
    pub started: Duration,
    pub done: usize,
    pub total: usize,
    pub what: String,
    pub cancelling: bool,
}

/// What the run loop must do after an update.
#[derive(Clone, Debug)]
pub enum Effect {
    /// Hand a job to the worker.
    Start(JobId, Box<Job>),
    /// Cancel the running job.
    Cancel,
    /// Load a scenario as the command line names one (a path, a file of the user scenario
    /// directory, a shipped name) and answer with [`Event::Opened`].
    Open(String),
    /// Save this scenario to a file and answer with [`Event::Saved`]; unless `replace`, a file
    /// already there (other than the scenario's own) is left alone and answered with
    /// [`Event::WouldReplace`].
    Save {
        path: PathBuf,
        scenario: Box<Scenario>,
        replace: bool,
    },
    /// List the file names the prompt's text can complete to; answer with
    /// [`Event::Completed`].
    Complete(String),
    /// Leave.
    Quit,
}

/// The benchmark the Plots pane runs with `b`: cases per revolution count.
pub const BENCH_CASES_PER_REV: usize = 3;

/// Smallest terminal the panes are drawn in; below it the UI says so.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 20;

/// What undo restores: the scenario and the app's leg ids and revisions, so results follow
/// their legs back.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub scenario: Scenario,
    /// (id, revision) per leg.
    pub legs: Vec<(u64, u64)>,
    pub leg_sel: usize,
}

/// The whole state of the TUI.
pub struct App {
    pub theme: Theme,
    pub library: Arc<ModelLibrary>,
    /// Every built-in body, then bodies only a model knows, with their model entry.
    pub bodies: Vec<(Body, Option<usize>)>,
    pub scenario: Scenario,
    pub source: Source,
    /// Where a shipped scenario is saved by default (the user scenario directory).
    pub user_scenario_dir: Option<PathBuf>,
    /// Edited since it was loaded or saved.
    pub dirty: bool,
    /// The scenario as it was loaded or last saved (undo back to it is not an unsaved change).
    clean: Scenario,
    /// Undo and redo of the scenario's edits.
    pub history: History<Snapshot>,
    /// The scenario's body (None when it does not resolve).
    pub body: Option<Body>,
    /// A scenario-wide problem (bad body, bad solver settings): no leg can be planned.
    pub scenario_issue: Option<String>,
    /// Problems found when the scenario was loaded (legs that did not parse).
    pub load_issues: Vec<String>,
    pub solve_opts: SolveOptions,
    /// One per `scenario.legs`, in order.
    pub legs: Vec<LegSlot>,
    pub results: BTreeMap<u64, LegResults>,
    pub bench_rows: Vec<bench::Row>,
    pub focus: Pane,
    /// The pane of each column in the two-column layout: the last focused of Bodies / Legs,
    /// and of Results / Plots.
    pub left_pane: Pane,
    pub right_pane: Pane,
    pub body_sel: usize,
    pub leg_sel: usize,
    /// Selected method row of the Results table.
    pub method_sel: usize,
    /// Selected variant (revs x branch) of the selected leg.
    pub variant_sel: usize,
    pub plot: PlotKind,
    pub popup: Option<Popup>,
    /// First line of the help popup shown (↑↓ scroll it).
    pub help_scroll: u16,
    pub notice: Option<Notice>,
    pub running: Option<Running>,
    /// Time since start, set by the run loop before each update (tests set it themselves).
    pub now: Duration,
    /// Ticks seen (the spinner's frame).
    pub ticks: u64,
    /// Terminal size (columns, rows) at the last draw.
    pub size: (u16, u16),
    /// Where the last frame drew the tabs, panes and rows (set by whoever draws it).
    pub hits: HitMap,
    /// Frames the run loop has drawn (ratatui's count), for the tests of the frame rate.
    pub frames: usize,
    /// An action asked for once that must be asked for again to act (quit with unsaved
    /// changes, delete a leg).
    armed: Option<Action>,
    next_job: JobId,
    next_leg_id: u64,
    /// Revisions are never reused, so results of an undone edit cannot pass for the
    /// restored leg's.
    next_revision: u64,
    /// The Scan view of a leg, when open (it takes the keys and the screen below the popups).
    pub scan: Option<ScanView>,
    /// The size of the Scan view's grid (departures, tofs).
    pub scan_size: (usize, usize),
    pub should_quit: bool,
    /// The screen must be redrawn from scratch (something else wrote to it).
    pub redraw_all: bool,
}

/// `0.43 ms`, `12 ms`, `1.6 s`.
pub fn human_seconds(s: f64) -> String {
    if s < 0.1 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{s:.1} s")
    }
}

fn body_rows(library: &ModelLibrary) -> Vec<(Body, Option<usize>)> {
    let mut rows: Vec<(Body, Option<usize>)> = Body::all_builtin()
        .into_iter()
        .map(|b| {
            // The model that serves the body (its own, or the universal one).
            let name = library.choose(&b).map(|c| c.entry.name.clone());
            let entry = library
                .entries
                .iter()
                .position(|e| Some(&e.name) == name.as_ref());
            (b, entry)
        })
        .collect();
    for (k, e) in library.entries.iter().enumerate() {
        // The universal model is not a body: it serves custom ones.
        if !e.guess.is_universal() && !rows.iter().any(|(b, _)| b.name == e.name) {
            let mut b = e.guess.body.clone();
            b.name = e.name.clone();
            rows.push((b, Some(k)));
        }
    }
    rows
}

impl App {
    /// The app on `loaded` (from `source`), no results yet.
    pub fn new(library: Arc<ModelLibrary>, theme: Theme, loaded: Loaded, source: Source) -> App {
        let bodies = body_rows(&library);
        let mut app = App {
            theme,
            library,
            bodies,
            scenario: loaded.scenario.clone(),
            source: source.clone(),
            user_scenario_dir: None,
            dirty: false,
            clean: loaded.scenario.clone(),
            history: History::default(),
            body: None,
            scenario_issue: None,
            load_issues: Vec::new(),
            solve_opts: SolveOptions::default(),
            legs: Vec::new(),
            results: BTreeMap::new(),
            bench_rows: Vec::new(),
            focus: Pane::Legs,
            left_pane: Pane::Legs,
            right_pane: Pane::Results,
            body_sel: 0,
            leg_sel: 0,
            method_sel: 0,
            variant_sel: 0,
            plot: PlotKind::Residual,
            popup: None,
            help_scroll: 0,
            notice: None,
            running: None,
            now: Duration::ZERO,
            ticks: 0,
            size: (80, 24),
            hits: HitMap::default(),
            frames: 0,
            armed: None,
            next_job: 1,
            next_leg_id: 1,
            next_revision: 1,
            scan: None,
            scan_size: scan_view::DEFAULT_SIZE,
            should_quit: false,
            redraw_all: false,
        };
        app.load(loaded, source);
        app
    }

    /// Replaces the scenario with `loaded` (new leg ids, no results).
    pub fn load(&mut self, loaded: Loaded, source: Source) {
        self.load_issues = loaded.issues.iter().map(|i| i.to_string()).collect();
        self.scenario = loaded.scenario;
        self.clean = self.scenario.clone();
        self.history.clear();
        self.source = source;
        self.dirty = false;
        self.results.clear();
        self.legs.clear();
        self.leg_sel = 0;
        self.variant_sel = 0;
        self.scan = None;
        self.replan();
        if let Some(b) = &self.body
            && let Some(k) = self.bodies.iter().position(|(x, _)| x.name == b.name)
        {
            self.body_sel = k;
        }
    }

    /// Plans the scenario again after a change, keeping each leg's id and revision (the
    /// caller has already moved or bumped them).
    fn replan(&mut self) {
        let ids: Vec<(u64, u64)> = (0..self.scenario.legs.len())
            .map(|k| match self.legs.get(k) {
                Some(s) => (s.id, s.revision),
                None => {
                    let id = self.next_leg_id;
                    self.next_leg_id += 1;
                    (id, 0)
                }
            })
            .collect();
        let (planned, body, opts, issue): (Vec<Result<PlannedLeg, String>>, _, _, _) =
            match self.scenario.plan() {
                Ok(plan) => (
                    plan.legs
                        .into_iter()
                        .map(|l| l.map_err(|i| i.to_string()))
                        .collect(),
                    Some(plan.body),
                    plan.options,
                    None,
                ),
                Err(issue) => {
                    let text = issue.to_string();
                    (
                        self.scenario
                            .legs
                            .iter()
                            .map(|_| Err(format!("the scenario has a problem: {text}")))
                            .collect(),
                        self.scenario.resolve_body().ok(),
                        SolveOptions::default(),
                        Some(text),
                    )
                }
            };
        self.body = body;
        self.solve_opts = opts;
        self.scenario_issue = issue;
        self.legs = self
            .scenario
            .legs
            .iter()
            .zip(planned)
            .zip(ids)
            .map(|((spec, planned), (id, revision))| LegSlot {
                id,
                revision,
                name: spec.name.clone(),
                summary: LegSummary::of(spec),
                planned,
            })
            .collect();
        // Results are kept for legs that undo or redo can bring back.
        let mut live: Vec<u64> = self.legs.iter().map(|l| l.id).collect();
        live.extend(
            self.history
                .snapshots()
                .flat_map(|s| s.legs.iter().map(|(id, _)| *id)),
        );
        self.results.retain(|id, _| live.contains(id));
        self.leg_sel = self.leg_sel.min(self.legs.len().saturating_sub(1));
        self.variant_sel = self.variant_sel.min(self.variant_count().saturating_sub(1));
    }

    // ---- queries the UI uses ------------------------------------------------------------

    /// The selected leg.
    pub fn selected_leg(&self) -> Option<&LegSlot> {
        self.legs.get(self.leg_sel)
    }

    /// The results of the selected leg.
    pub fn selected_results(&self) -> Option<&LegResults> {
        self.selected_leg().and_then(|l| self.results.get(&l.id))
    }

    /// Whether a leg's results are of an older definition.
    pub fn is_stale(&self, slot: &LegSlot) -> bool {
        self.results
            .get(&slot.id)
            .is_some_and(|r| r.revision != slot.revision)
    }

    /// The number of variants of the selected leg (from its results, else its plan).
    pub fn variant_count(&self) -> usize {
        let Some(slot) = self.selected_leg() else {
            return 0;
        };
        let solved = self
            .results
            .get(&slot.id)
            .and_then(|r| r.by_method.first())
            .map_or(0, |r| r.variants.len());
        if solved > 0 {
            return solved;
        }
        slot.planned.as_ref().map_or(0, |p| p.variants.len())
    }

    /// The methods the Results table lists and every solve runs.
    pub fn methods(&self) -> &'static [Method] {
        Method::ALL
    }

    /// The method of the Results table's selected row (whose tour the flyby marks show).
    pub fn selected_method(&self) -> Method {
        let methods = self.methods();
        methods[self.method_sel.min(methods.len() - 1)]
    }

    /// The spinner's current frame.
    pub fn spinner(&self) -> &'static str {
        const FRAMES: [&str; 10] = ["⠋", "⠙", "⠹", "⠸", "⠼", "⠴", "⠦", "⠧", "⠇", "⠏"];
        FRAMES[(self.ticks % FRAMES.len() as u64) as usize]
    }

    /// Seconds the running job has taken so far.
    pub fn elapsed_s(&self) -> Option<f64> {
        self.running
            .as_ref()
            .map(|r| self.now.saturating_sub(r.started).as_secs_f64())
    }

    /// Where the scenario is from, for the header.
    pub fn origin_label(&self) -> String {
        match &self.source {
            Source::File(p) => p.display().to_string(),
            Source::Shipped(stem) => format!("built-in {stem}"),
        }
    }

    /// Moves the focus (and the column that shows the pane).
    pub fn set_focus(&mut self, pane: Pane) {
        self.focus = pane;
        match pane {
            Pane::Bodies | Pane::Legs => self.left_pane = pane,
            Pane::Results | Pane::Plots => self.right_pane = pane,
        }
    }

    // ---- update ------------------------------------------------------------------------

    pub(super) fn notify(&mut self, level: Level, text: impl Into<String>) {
        self.notice = Some(Notice {
            level,
            text: text.into(),
        });
    }

    fn info(&mut self, text: impl Into<String>) {
        self.notify(Level::Info, text);
    }

    fn warn(&mut self, text: impl Into<String>) {
        self.notify(Level::Warn, text);
    }

    fn error(&mut self, text: impl Into<String>) {
        self.notify(Level::Error, text);
    }

    /// Applies one event; returns what the run loop must do.
    pub fn update(&mut self, event: Event) -> Vec<Effect> {
        match event {
            Event::Tick => {
                self.ticks = self.ticks.wrapping_add(1);
                Vec::new()
            }
            Event::Resize(w, h) => {
                self.size = (w, h);
                Vec::new()
            }
            Event::Worker(msg) => {
                self.on_worker(msg);
                Vec::new()
            }
            Event::Paste(text) => {
                match &mut self.popup {
                    Some(Popup::Prompt(p)) => p.input.insert_str(&text),
                    Some(Popup::Edit(f)) => f.paste(&text),
                    _ => {}
                }
                Vec::new()
            }
            Event::Opened(path, result) => {
                self.on_opened(path, result);
                Vec::new()
            }
            Event::Saved(path, result) => {
                match result {
                    Ok(()) => {
                        self.dirty = false;
                        self.clean = self.scenario.clone();
                        self.info(format!("saved {}", path.display()));
                        self.source = Source::File(path);
                    }
                    Err(e) => {
                        self.popup = Some(Popup::Error {
                            title: format!("Cannot save {}", path.display()),
                            text: format!(
                                "{e}\n\nThe file was not changed; the scenario is still unsaved."
                            ),
                        });
                    }
                }
                Vec::new()
            }
            Event::WouldReplace(path) => {
                self.popup = Some(Popup::Confirm {
                    title: "Replace a file?".into(),
                    text: format!(
                        "{} exists already and is not the file this scenario came from.\n\
                         Replace it with this scenario?",
                        path.display()
                    ),
                    on_yes: Pending::Save(path),
                });
                Vec::new()
            }
            Event::Completed { text, candidates } => {
                self.on_completed(&text, candidates);
                Vec::new()
            }
            Event::Key(key) => self.on_key(key),
            Event::Mouse(m) => {
                self.on_mouse(m);
                Vec::new()
            }
        }
    }

    /// A click focuses the pane or tab under it and selects the row clicked; the wheel moves
    /// the selection of the pane under the pointer. Both against the last frame's
    /// [`App::hits`]; with a popup open only the help's wheel scrolls, nothing else happens.
    fn on_mouse(&mut self, m: MouseEvent) {
        let (x, y) = (m.column, m.row);
        let down = match m.kind {
            MouseEventKind::ScrollDown => Some(true),
            MouseEventKind::ScrollUp => Some(false),
            MouseEventKind::Down(MouseButton::Left) => None,
            _ => return,
        };
        match (&self.popup, down) {
            (Some(Popup::Help), Some(true)) => {
                self.help_scroll = self.help_scroll.saturating_add(1);
                return;
            }
            (Some(Popup::Help), Some(false)) => {
                self.help_scroll = self.help_scroll.saturating_sub(1);
                return;
            }
            (Some(_), _) => return,
            (None, _) => {}
        }
        // Like a key, any click or turn disarms a pending second press.
        self.armed = None;
        if let Some(down) = down {
            if let Some(hit) = self.hits.pane_at(x, y).copied() {
                let action = if down { Action::Down } else { Action::Up };
                self.on_pane_action(hit.pane, action, None);
            }
            return;
        }
        if let Some(pane) = self.hits.tab_at(x, y) {
            self.set_focus(pane);
            return;
        }
        let Some(hit) = self.hits.pane_at(x, y).copied() else {
            return;
        };
        self.set_focus(hit.pane);
        let Some(k) = hit.rows.and_then(|r| r.at(x, y)) else {
            return;
        };
        match hit.pane {
            Pane::Bodies => self.body_sel = k.min(self.bodies.len().saturating_sub(1)),
            Pane::Legs if k < self.legs.len() => {
                if k != self.leg_sel {
                    self.leg_sel = k;
                    self.variant_sel = 0;
                }
            }
            Pane::Results => self.method_sel = k.min(self.methods().len() - 1),
            Pane::Legs | Pane::Plots => {}
        }
    }

    fn on_completed(&mut self, text: &str, candidates: Vec<String>) {
        let Some(Popup::Prompt(p)) = &mut self.popup else {
            return; // closed while the names were listed
        };
        if p.input.text != text {
            return; // typed on since
        }
        let none = candidates.is_empty();
        let common = common_prefix(&candidates);
        if common.chars().count() > text.chars().count() {
            p.input = TextInput::new(common);
        }
        p.candidates = if candidates.len() > 1 {
            candidates
        } else {
            Vec::new()
        };
        if none {
            self.warn(format!("no file or shipped scenario starts with '{text}'"));
        }
    }

    fn on_opened(&mut self, name: String, result: Result<(Box<Loaded>, Source), String>) {
        match result {
            Ok((loaded, source)) => {
                // Results of a job still running belong to legs that no longer exist and are
                // dropped when they arrive.
                let n = loaded.issues.len();
                let what = match &source {
                    Source::File(p) => p.display().to_string(),
                    Source::Shipped(stem) => format!("the built-in {stem}"),
                };
                self.load(*loaded, source);
                if n > 0 {
                    self.warn(format!(
                        "opened {what} with {n} problem(s): see the Legs pane"
                    ));
                } else {
                    self.info(format!("opened {what}"));
                }
                self.set_focus(Pane::Legs);
            }
            Err(e) => {
                self.popup = Some(Popup::Error {
                    title: format!("Cannot open {name}"),
                    text: format!("{e}\n\nThe scenario on screen is unchanged."),
                });
            }
        }
    }

    fn on_worker(&mut self, msg: WorkerMsg) {
        let current = self.running.as_ref().map(|r| r.job);
        match msg {
            WorkerMsg::Progress {
                job,
                done,
                total,
                what,
            } => {
                if let Some(r) = self.running.as_mut().filter(|r| r.job == job) {
                    r.done = done;
                    r.total = total;
                    r.what = what;
                }
            }
            WorkerMsg::LegMethod {
                leg_id,
                revision,
                result,
                ..
            } => {
                if !self.legs.iter().any(|l| l.id == leg_id) {
                    return; // deleted, or another scenario opened, while it was solved
                }
                let entry = self.results.entry(leg_id).or_default();
                if entry.revision != revision || entry.by_method.is_empty() {
                    *entry = LegResults {
                        revision,
                        ..LegResults::default()
                    };
                }
                entry.by_method.retain(|r| r.method != result.method);
                entry.by_method.push(result);
                entry
                    .by_method
                    .sort_by_key(|r| Method::ALL.iter().position(|m| *m == r.method));
                self.variant_sel = self.variant_sel.min(self.variant_count().saturating_sub(1));
            }
            WorkerMsg::Trajectory {
                leg_id,
                revision,
                variant,
                set,
                ..
            } => {
                if let Some(entry) = self.results.get_mut(&leg_id)
                    && entry.revision == revision
                {
                    entry.trajectories.insert(variant, set);
                }
            }
            WorkerMsg::BenchRows { rows, .. } => {
                for row in rows {
                    self.bench_rows
                        .retain(|r| !(r.revs == row.revs && r.method == row.method));
                    self.bench_rows.push(row);
                }
                self.bench_rows.sort_by_key(|r| {
                    (
                        r.revs,
                        Method::ALL.iter().position(|m| *m == r.method).unwrap_or(0),
                    )
                });
            }
            WorkerMsg::ScanCell { job, cell } => {
                if let Some(v) = self.scan.as_mut().filter(|v| v.job == Some(job)) {
                    v.insert(*cell);
                }
            }
            WorkerMsg::ScanError { job, message } => {
                if let Some(v) = self.scan.as_mut().filter(|v| v.job == Some(job)) {
                    v.error = Some(message.clone());
                }
                self.error(format!("cannot scan: {message}"));
            }
            WorkerMsg::Failed { message, .. } => {
                self.popup = Some(Popup::Error {
                    title: "The solver failed".into(),
                    text: format!(
                        "{message}\n\nThis is a bug in j2lambert; the results so far are kept."
                    ),
                });
                self.redraw_all = true;
            }
            WorkerMsg::Finished {
                job,
                cancelled,
                seconds,
            } => {
                let scan = self.scan.as_mut().filter(|v| v.job == Some(job));
                let is_scan = scan.is_some();
                if let Some(v) = scan {
                    v.job = None;
                    v.cancelled = cancelled;
                }
                if current == Some(job) {
                    let r = self.running.take().expect("running");
                    let what = if r.bench {
                        "benchmark"
                    } else if is_scan {
                        "scan"
                    } else {
                        "solve"
                    };
                    let took = human_seconds(seconds);
                    if cancelled {
                        self.warn(format!(
                            "{what} cancelled after {took}: {} of {} steps had finished (kept)",
                            r.done, r.total
                        ));
                    } else {
                        self.info(format!("{what} done in {took}"));
                    }
                }
            }
        }
    }

    fn on_key(&mut self, key: KeyEvent) -> Vec<Effect> {
        if keys::lookup(&[Context::Anywhere], &key) == Some(Action::ForceQuit) {
            // From any popup: a second Ctrl-C at the question quits.
            let asked = matches!(
                self.popup,
                Some(Popup::Confirm {
                    on_yes: Pending::Quit,
                    ..
                })
            );
            return self.quit(asked);
        }
        if let Some(popup) = self.popup.take() {
            return self.on_popup_key(popup, key);
        }
        if self.scan.is_some() {
            return self.on_scan_key(key);
        }
        // Every key disarms a pending second press; the action still sees what was armed.
        let armed = self.armed.take();
        let chain = [Context::Main, Context::Pane(self.focus), Context::AnyPane];
        match keys::lookup(&chain, &key) {
            Some(action) => self.on_action(action, armed),
            None => Vec::new(),
        }
    }

    /// Carries out an action of the main screen; `armed` is the action asked for by the
    /// previous key, if it wanted confirming.
    fn on_action(&mut self, action: Action, armed: Option<Action>) -> Vec<Effect> {
        match action {
            Action::Quit | Action::ForceQuit => self.quit(false),
            Action::Undo => {
                self.undo(false);
                Vec::new()
            }
            Action::Redo => {
                self.undo(true);
                Vec::new()
            }
            Action::Rename => {
                self.popup = Some(Popup::Prompt(Prompt::new(
                    PromptKind::Rename,
                    self.scenario.name.clone(),
                )));
                Vec::new()
            }
            Action::Help => {
                self.popup = Some(Popup::Help);
                self.help_scroll = 0;
                Vec::new()
            }
            Action::Cancel => {
                if let Some(r) = &mut self.running {
                    r.cancelling = true;
                    self.info("cancelling…");
                    vec![Effect::Cancel]
                } else {
                    self.notice = None;
                    Vec::new()
                }
            }
            Action::NextPane => {
                self.set_focus(self.focus.next());
                Vec::new()
            }
            Action::PrevPane => {
                self.set_focus(self.focus.prev());
                Vec::new()
            }
            Action::Focus(pane) => {
                self.set_focus(pane);
                Vec::new()
            }
            Action::SolveLeg => self.solve_selected(),
            Action::SolveTour => self.solve_tour(),
            Action::Bench => self.start_bench(),
            Action::Scan => self.open_scan(),
            Action::Open => {
                let dir = match &self.source {
                    Source::File(p) => p
                        .parent()
                        .map(|d| d.display().to_string())
                        .filter(|s| !s.is_empty())
                        .map(|s| s + "/")
                        .unwrap_or_default(),
                    Source::Shipped(_) => String::new(),
                };
                self.popup = Some(Popup::Prompt(Prompt::new(PromptKind::Open, dir)));
                Vec::new()
            }
            Action::Save => match &self.source {
                Source::File(p) => vec![Effect::Save {
                    path: p.clone(),
                    scenario: Box::new(self.scenario.clone()),
                    replace: true,
                }],
                Source::Shipped(_) => {
                    self.save_as_prompt();
                    Vec::new()
                }
            },
            Action::SaveAs => {
                self.save_as_prompt();
                Vec::new()
            }
            _ => {
                self.on_pane_action(self.focus, action, armed);
                Vec::new()
            }
        }
    }

    fn save_as_prompt(&mut self) {
        let default = match &self.source {
            Source::File(p) => p.display().to_string(),
            Source::Shipped(stem) => match &self.user_scenario_dir {
                Some(d) => d.join(format!("{stem}.toml")).display().to_string(),
                None => format!("{stem}.toml"),
            },
        };
        self.popup = Some(Popup::Prompt(Prompt::new(PromptKind::SaveAs, default)));
    }

    /// Quits, or asks first when there are unsaved changes and `asked` is false.
    fn quit(&mut self, asked: bool) -> Vec<Effect> {
        if self.dirty && !asked {
            self.popup = Some(Popup::Confirm {
                title: "Unsaved changes".into(),
                text: format!(
                    "'{}' has changes that are not saved.\nQuit without saving them?",
                    self.scenario.name
                ),
                on_yes: Pending::Quit,
            });
            return Vec::new();
        }
        self.should_quit = true;
        vec![Effect::Cancel, Effect::Quit]
    }

    /// The user scenario directory's default tour (what `j2lambert` opens instead of the
    /// built-in one when it exists).
    fn default_tour_path(&self) -> Option<PathBuf> {
        let stem = crate::scenario::shipped::SHIPPED[0].0;
        self.user_scenario_dir
            .as_ref()
            .map(|d| d.join(format!("{stem}.toml")))
    }

    /// Saves to `path` from the save-as prompt: saving over the default tour asks first, and
    /// so (answered by the run loop) does replacing a file this scenario did not come from.
    fn save_to(&mut self, path: PathBuf, asked: bool) -> Vec<Effect> {
        let own = self.source == Source::File(path.clone());
        if !asked && !own && self.default_tour_path().as_ref() == Some(&path) {
            self.popup = Some(Popup::Confirm {
                title: "Save as the default tour?".into(),
                text: format!(
                    "{} is the tour j2lambert opens at start, instead of the built-in one.\n\
                     Save this scenario there (replacing the file if there is one)?",
                    path.display()
                ),
                on_yes: Pending::Save(path),
            });
            return Vec::new();
        }
        vec![Effect::Save {
            path,
            scenario: Box::new(self.scenario.clone()),
            replace: asked || own,
        }]
    }

    /// What undo restores.
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            scenario: self.scenario.clone(),
            legs: self.legs.iter().map(|l| (l.id, l.revision)).collect(),
            leg_sel: self.leg_sel,
        }
    }

    /// Records the state before an edit labelled `what`.
    fn checkpoint(&mut self, what: impl Into<String>) {
        let snap = self.snapshot();
        self.history.record(snap, what);
    }

    /// Undoes (or with `redo`, redoes) the last edit.
    fn undo(&mut self, redo: bool) {
        let present = self.snapshot();
        let got = if redo {
            self.history.redo(present)
        } else {
            self.history.undo(present)
        };
        let Some((snap, what)) = got else {
            self.info(if redo {
                "nothing to redo"
            } else {
                "nothing to undo"
            });
            return;
        };
        let body_before = self.scenario.body.clone();
        self.scenario = snap.scenario;
        self.legs = snap
            .legs
            .iter()
            .map(|&(id, revision)| LegSlot {
                id,
                revision,
                name: String::new(),
                summary: LegSummary::default(),
                planned: Err(String::new()),
            })
            .collect();
        self.leg_sel = snap.leg_sel;
        self.variant_sel = 0;
        if self.scenario.body != body_before {
            self.bench_rows.clear();
        }
        self.replan();
        self.sync_body_sel();
        self.dirty = self.scenario != self.clean;
        let (verb, left) = if redo {
            ("redid", self.history.can_redo())
        } else {
            ("undid", self.history.can_undo())
        };
        self.info(format!("{verb} {what} ({left} more)"));
    }

    fn sync_body_sel(&mut self) {
        if let Some(b) = &self.body
            && let Some(k) = self.bodies.iter().position(|(x, _)| x.name == b.name)
        {
            self.body_sel = k;
        }
    }

    fn fresh_revision(&mut self) -> u64 {
        let r = self.next_revision;
        self.next_revision += 1;
        r
    }

    fn on_popup_key(&mut self, popup: Popup, key: KeyEvent) -> Vec<Effect> {
        match popup {
            Popup::Help => {
                match keys::lookup(&[Context::HelpPopup], &key) {
                    Some(Action::ClosePopup) => return Vec::new(),
                    Some(Action::Up) => self.help_scroll = self.help_scroll.saturating_sub(1),
                    Some(Action::Down) => self.help_scroll = self.help_scroll.saturating_add(1),
                    _ => {}
                }
                self.popup = Some(Popup::Help);
                Vec::new()
            }
            Popup::Error { title, text } => {
                // Only its own keys close it; any other key does nothing at all.
                if keys::lookup(&[Context::ErrorPopup], &key) != Some(Action::ClosePopup) {
                    self.popup = Some(Popup::Error { title, text });
                }
                Vec::new()
            }
            Popup::Confirm {
                title,
                text,
                on_yes,
            } => match keys::lookup(&[Context::ConfirmPopup], &key) {
                Some(Action::Yes) => self.on_yes(on_yes),
                Some(Action::No) => {
                    self.info("nothing changed");
                    Vec::new()
                }
                _ => {
                    self.popup = Some(Popup::Confirm {
                        title,
                        text,
                        on_yes,
                    });
                    Vec::new()
                }
            },
            Popup::Prompt(mut p) => match keys::lookup(&[Context::Prompt], &key) {
                Some(Action::ClosePopup) => Vec::new(),
                Some(Action::Complete) if p.kind != PromptKind::Rename => {
                    let text = p.input.text.clone();
                    self.popup = Some(Popup::Prompt(p));
                    vec![Effect::Complete(text)]
                }
                Some(Action::Submit) => {
                    let text = p.input.text.trim().to_string();
                    if text.is_empty() {
                        self.popup = Some(Popup::Prompt(p));
                        return Vec::new();
                    }
                    match p.kind {
                        PromptKind::Open => vec![Effect::Open(text)],
                        PromptKind::SaveAs => self.save_to(PathBuf::from(text), false),
                        PromptKind::Rename => {
                            self.rename(text);
                            Vec::new()
                        }
                    }
                }
                _ => {
                    if p.input.handle(&key) {
                        p.candidates.clear();
                    }
                    self.popup = Some(Popup::Prompt(p));
                    Vec::new()
                }
            },
            Popup::Edit(mut form) => {
                let index = self
                    .legs
                    .iter()
                    .position(|l| l.id == form.leg_id)
                    .unwrap_or(usize::MAX);
                match form.handle(&key, &self.scenario, index) {
                    super::form::Outcome::Continue => self.popup = Some(Popup::Edit(form)),
                    super::form::Outcome::Discard => self.info("edit discarded"),
                    super::form::Outcome::Apply(spec) => self.apply_edit(form.leg_id, *spec),
                }
                Vec::new()
            }
        }
    }

    fn on_yes(&mut self, pending: Pending) -> Vec<Effect> {
        match pending {
            Pending::Quit => self.quit(true),
            Pending::PickBody(k) => {
                self.body_sel = k;
                self.pick_body(true);
                Vec::new()
            }
            Pending::Save(path) => self.save_to(path, true),
        }
    }

    fn rename(&mut self, name: String) {
        if name == self.scenario.name {
            self.info("no change");
            return;
        }
        self.checkpoint(format!("rename to '{name}'"));
        self.scenario.name = name.clone();
        self.dirty = true;
        self.info(format!("renamed to '{name}' (u undoes)"));
    }

    fn apply_edit(&mut self, leg_id: u64, spec: LegSpec) {
        let Some(k) = self.legs.iter().position(|l| l.id == leg_id) else {
            self.error("the leg was deleted while it was edited; edit discarded");
            return;
        };
        if self.scenario.legs[k] == spec {
            self.info("no change");
            return;
        }
        let name = spec.name.clone();
        self.checkpoint(format!("edit of '{name}'"));
        self.scenario.legs[k] = spec;
        self.bump_from(k);
        self.dirty = true;
        self.replan();
        match &self.legs[k].planned {
            Ok(_) => self.info(format!("leg '{name}' updated: r solves it")),
            Err(e) => {
                let e = e.clone();
                self.warn(format!("leg '{name}' updated but cannot be solved: {e}"));
            }
        }
    }

    /// Bumps the revision of leg `k` and of the legs after it that depart from the previous
    /// arrival (their departure moves with it).
    fn bump_from(&mut self, k: usize) {
        if k < self.legs.len() {
            self.legs[k].revision = self.fresh_revision();
        }
        for j in k + 1..self.legs.len() {
            if self.scenario.legs[j].departure != Endpoint::Previous
                && self.scenario.legs[j].depart_epoch.is_some()
            {
                break;
            }
            self.legs[j].revision = self.fresh_revision();
        }
    }

    /// An action of `pane` (the focused one, or the one under the wheel): the directions move
    /// what that pane selects.
    fn on_pane_action(&mut self, pane: Pane, action: Action, armed: Option<Action>) {
        let step = |sel: usize, n: usize| -> usize {
            match action {
                _ if n == 0 => 0,
                Action::Up => sel.saturating_sub(1),
                Action::Down => (sel + 1).min(n - 1),
                _ => sel.min(n - 1),
            }
        };
        let sideways = matches!(action, Action::Left | Action::Right);
        match (pane, action) {
            (Pane::Bodies, Action::PickBody) => self.pick_body(false),
            (Pane::Bodies, _) => self.body_sel = step(self.body_sel, self.bodies.len()),
            (Pane::Legs, Action::EditLeg) => self.open_form(),
            (Pane::Legs, Action::AddLeg) => self.add_leg(),
            (Pane::Legs, Action::DuplicateLeg) => self.duplicate_leg(),
            (Pane::Legs, Action::DeleteLeg) => self.delete_leg(armed == Some(Action::DeleteLeg)),
            (Pane::Legs, Action::MoveLegUp) => self.move_leg(true),
            (Pane::Legs, Action::MoveLegDown) => self.move_leg(false),
            (Pane::Legs, _) => {
                let before = self.leg_sel;
                self.leg_sel = step(self.leg_sel, self.legs.len());
                if before != self.leg_sel {
                    self.variant_sel = 0;
                }
                if sideways {
                    self.step_variant(action == Action::Right);
                }
            }
            (Pane::Results, _) => {
                self.method_sel = step(self.method_sel, self.methods().len());
                if sideways {
                    self.step_variant(action == Action::Right);
                }
            }
            (Pane::Plots, Action::Left) => self.plot = self.plot.prev(),
            (Pane::Plots, Action::Right | Action::NextPlot) => self.plot = self.plot.next(),
            (Pane::Plots, Action::Up | Action::Down) => self.step_variant(action == Action::Down),
            (Pane::Plots, _) => {}
        }
    }

    fn step_variant(&mut self, forward: bool) {
        let n = self.variant_count();
        if n == 0 {
            self.variant_sel = 0;
        } else if forward {
            self.variant_sel = (self.variant_sel + 1) % n;
        } else {
            self.variant_sel = (self.variant_sel + n - 1) % n;
        }
    }

    // ---- legs and body ------------------------------------------------------------------

    fn open_form(&mut self) {
        let Some(slot) = self.legs.get(self.leg_sel) else {
            self.warn("no leg to edit: a adds one");
            return;
        };
        let spec = &self.scenario.legs[self.leg_sel];
        self.popup = Some(Popup::Edit(Box::new(EditForm::new(slot.id, spec))));
    }

    fn insert_leg(&mut self, at: usize, spec: LegSpec) {
        self.checkpoint(format!("adding '{}'", spec.name));
        let id = self.next_leg_id;
        self.next_leg_id += 1;
        self.scenario.legs.insert(at, spec);
        self.legs.insert(
            at,
            LegSlot {
                id,
                revision: 0,
                name: String::new(),
                summary: LegSummary::default(),
                planned: Err(String::new()),
            },
        );
        self.bump_from(at + 1);
        self.leg_sel = at;
        self.variant_sel = 0;
        self.dirty = true;
        self.replan();
    }

    fn unique_name(&self, base: &str) -> String {
        let taken = |n: &str| self.scenario.legs.iter().any(|l| l.name == n);
        if !taken(base) {
            return base.to_string();
        }
        (2..)
            .map(|k| format!("{base} ({k})"))
            .find(|n| !taken(n))
            .expect("a free name")
    }

    fn add_leg(&mut self) {
        let body = self
            .body
            .clone()
            .unwrap_or_else(|| Body::builtin("jupiter").expect("built-in"));
        let name = self.unique_name("new leg");
        let at = if self.legs.is_empty() {
            0
        } else {
            self.leg_sel + 1
        };
        self.insert_leg(at, LegSpec::example(&name, &body));
        self.info(format!("added '{name}': Enter edits it"));
    }

    fn duplicate_leg(&mut self) {
        let Some(spec) = self.scenario.legs.get(self.leg_sel).cloned() else {
            self.warn("no leg to duplicate");
            return;
        };
        let mut copy = spec;
        copy.name = self.unique_name(&format!("{} copy", copy.name));
        let name = copy.name.clone();
        self.insert_leg(self.leg_sel + 1, copy);
        self.info(format!("duplicated as '{name}'"));
    }

    fn delete_leg(&mut self, confirmed: bool) {
        let Some(slot) = self.legs.get(self.leg_sel) else {
            self.warn("no leg to delete");
            return;
        };
        if !confirmed {
            self.armed = Some(Action::DeleteLeg);
            let solved = if self.results.contains_key(&slot.id) {
                " and its results"
            } else {
                ""
            };
            let text = format!("press x again to delete leg '{}'{solved}", slot.name);
            self.warn(text);
            return;
        }
        let k = self.leg_sel;
        let name = slot.name.clone();
        self.checkpoint(format!("deleting '{name}'"));
        self.scenario.legs.remove(k);
        self.legs.remove(k);
        self.bump_from(k);
        self.dirty = true;
        self.variant_sel = 0;
        self.replan();
        self.info(format!("deleted '{name}' (u undoes)"));
    }

    fn move_leg(&mut self, up: bool) {
        let k = self.leg_sel;
        let j = if up {
            match k.checked_sub(1) {
                Some(j) => j,
                None => return,
            }
        } else if k + 1 < self.legs.len() {
            k + 1
        } else {
            return;
        };
        self.checkpoint(format!("moving '{}'", self.legs[k].name));
        self.scenario.legs.swap(k, j);
        self.legs.swap(k, j);
        let lo = k.min(j);
        self.bump_from(lo);
        self.bump_from(lo + 1);
        self.leg_sel = j;
        self.dirty = true;
        self.replan();
    }

    /// Makes the selected body the scenario's, after asking (`asked`).
    fn pick_body(&mut self, asked: bool) {
        let Some((b, _)) = self.bodies.get(self.body_sel).cloned() else {
            return;
        };
        if self.body.as_ref().is_some_and(|x| x.name == b.name) {
            self.info(format!("{} is already the scenario's body", b.name));
            return;
        }
        if !asked {
            let current = self
                .body
                .as_ref()
                .map_or("no usable body".to_string(), |x| x.name.clone());
            self.popup = Some(Popup::Confirm {
                title: format!("Switch the body to {}?", b.name),
                text: format!(
                    "The scenario's body is {current}. Every leg is planned again around {}; \
                     legs whose moons or orbits do not fit it get errors, and results so far \
                     are marked stale (u undoes the switch).",
                    b.name
                ),
                on_yes: Pending::PickBody(self.body_sel),
            });
            return;
        }
        self.checkpoint(format!("switch to {}", b.name));
        self.scenario.body = if Body::builtin(&b.name).is_ok() {
            BodySpec::Named(b.name.clone())
        } else {
            BodySpec::Custom(crate::scenario::format::CustomBody {
                name: b.name.clone(),
                mu: b.mu_km3_s2,
                radius: b.radius_km,
                j2: b.j2,
            })
        };
        for k in 0..self.legs.len() {
            self.legs[k].revision = self.fresh_revision();
        }
        self.dirty = true;
        self.bench_rows.clear();
        self.replan();
        let bad = self.legs.iter().filter(|l| l.planned.is_err()).count();
        if bad > 0 {
            self.warn(format!(
                "body is now {}; {bad} leg(s) do not fit it (see Legs)",
                b.name
            ));
        } else {
            self.info(format!("body is now {}", b.name));
        }
    }

    // ---- jobs ---------------------------------------------------------------------------

    fn busy(&mut self) -> bool {
        if self.running.is_some() {
            self.warn("a job is running: wait for it or press Esc to cancel it");
            true
        } else {
            false
        }
    }

    fn item(&self, k: usize) -> Option<SolveItem> {
        let slot = &self.legs[k];
        let planned = slot.planned.as_ref().ok()?.clone();
        let previous = k
            .checked_sub(1)
            .and_then(|p| {
                self.results
                    .get(&self.legs[p].id)
                    .filter(|r| r.revision == self.legs[p].revision)
            })
            .map(|r| r.by_method.clone())
            .unwrap_or_default();
        Some(SolveItem {
            leg_id: slot.id,
            revision: slot.revision,
            planned,
            previous,
        })
    }

    fn start(&mut self, job: Job, bench: bool, what: String) -> Vec<Effect> {
        let id = self.next_job;
        self.next_job += 1;
        self.running = Some(Running {
            job: id,
            bench,
            started: self.now,
            done: 0,
            total: job.steps(),
            what,
            cancelling: false,
        });
        vec![Effect::Start(id, Box::new(job))]
    }

    fn solve_selected(&mut self) -> Vec<Effect> {
        if self.busy() {
            return Vec::new();
        }
        let Some(slot) = self.legs.get(self.leg_sel) else {
            self.warn("no leg to solve");
            return Vec::new();
        };
        if let Err(e) = &slot.planned {
            let text = format!("leg '{}' cannot be solved: {e}", slot.name);
            self.error(text);
            return Vec::new();
        }
        let name = slot.name.clone();
        let item = self.item(self.leg_sel).expect("planned");
        let job = Job::Solve {
            items: vec![item],
            methods: self.methods().to_vec(),
            opts: self.solve_opts,
        };
        self.notice = None;
        self.start(job, false, format!("solving {name}"))
    }

    fn solve_tour(&mut self) -> Vec<Effect> {
        if self.busy() {
            return Vec::new();
        }
        let items: Vec<SolveItem> = (0..self.legs.len()).filter_map(|k| self.item(k)).collect();
        let skipped = self.legs.len() - items.len();
        if items.is_empty() {
            self.error("no leg of this scenario can be solved (see the Legs pane)");
            return Vec::new();
        }
        let job = Job::Solve {
            items,
            methods: self.methods().to_vec(),
            opts: self.solve_opts,
        };
        self.notice = None;
        let effects = self.start(job, false, "solving the tour".into());
        if skipped > 0 {
            self.warn(format!(
                "solving the tour; {skipped} leg(s) with errors skipped"
            ));
        }
        effects
    }

    /// Opens the Scan view of the selected leg and starts its scan.
    fn open_scan(&mut self) -> Vec<Effect> {
        if self.busy() {
            return Vec::new();
        }
        let Some(slot) = self.legs.get(self.leg_sel) else {
            self.warn("no leg to scan");
            return Vec::new();
        };
        let planned = match &slot.planned {
            Ok(p) => p.clone(),
            Err(e) => {
                let text = format!("leg '{}' cannot be scanned: {e}", slot.name);
                self.error(text);
                return Vec::new();
            }
        };
        let mut view = ScanView::around(slot.id, slot.revision, &planned, self.scan_size);
        let job = Job::Scan {
            scenario: Box::new(self.scenario.clone()),
            leg: self.leg_sel,
            grid: view.grid.clone(),
            // Always: a Keplerian Lambert solve is cheap beside the J2 one, and the layer key
            // then switches at once.
            kepler: true,
        };
        let what = format!("scanning {}", slot.name);
        self.notice = None;
        let effects = self.start(job, false, what);
        view.job = self.running.as_ref().map(|r| r.job);
        self.scan = Some(view);
        effects
    }

    /// A key in the Scan view: the cursor, Enter takes the cell into the leg, Esc stops the
    /// scan (keeping what was solved) and a second Esc closes the view.
    fn on_scan_key(&mut self, key: KeyEvent) -> Vec<Effect> {
        let Some(view) = self.scan.as_mut() else {
            return Vec::new();
        };
        match keys::lookup(&[Context::Scan], &key) {
            Some(Action::Up) => view.step(0, 1),
            Some(Action::Down) => view.step(0, -1),
            Some(Action::Left) => view.step(-1, 0),
            Some(Action::Right) => view.step(1, 0),
            Some(Action::NextQuantity) => view.cycle_quantity(1),
            Some(Action::PrevQuantity) => view.cycle_quantity(-1),
            Some(Action::NextLayer) => view.layer = view.layer.next(),
            Some(Action::Cancel) => {
                if view.job.is_some() {
                    if let Some(r) = &mut self.running {
                        r.cancelling = true;
                    }
                    view.cancelled = true;
                    self.info("scan stopped: what was solved is kept (Esc closes)");
                    return vec![Effect::Cancel];
                }
                self.scan = None;
            }
            Some(Action::TakeCell) => return self.take_scan_cell(),
            _ => {}
        }
        Vec::new()
    }

    /// Takes the cursor cell's departure epoch and tof into its leg (an undoable edit) and
    /// closes the Scan view (stopping the scan if it runs).
    fn take_scan_cell(&mut self) -> Vec<Effect> {
        let Some(view) = self.scan.take() else {
            return Vec::new();
        };
        let (i, j) = view.cursor;
        let depart = view.grid.depart_tdb_s[i];
        let tof = view.grid.tof_s[j];
        let Some(k) = self.legs.iter().position(|l| l.id == view.leg_id) else {
            self.error("the leg is gone; nothing taken");
            return Vec::new();
        };
        let mut spec = self.scenario.legs[k].clone();
        // The epochs keep the form the file gave them: a date where the leg's departure was
        // one (or, without one, where the scenario's epoch is a date), else an offset.
        let as_date = match &spec.depart_epoch {
            Some(EpochSpec::Date(_)) => true,
            Some(EpochSpec::Offset(_)) => false,
            None => self.scenario.epoch.is_some(),
        };
        spec.depart_epoch = Some(if as_date {
            EpochSpec::Date(Date::from_tdb_s(depart))
        } else {
            EpochSpec::Offset(crate::scenario::Duration {
                seconds: depart - view.scenario_epoch_tdb_s,
                text: None,
            })
        });
        if let (Some(EpochSpec::Date(_)), None) = (&spec.arrive_epoch, &spec.tof) {
            // A leg that gave its arrival as a date keeps one.
            spec.arrive_epoch = Some(EpochSpec::Date(Date::from_tdb_s(depart + tof)));
        } else {
            spec.tof = Some(crate::scenario::Duration {
                seconds: tof,
                text: None,
            });
            spec.arrive_epoch = None;
        }
        self.apply_edit(view.leg_id, spec);
        if view.job.is_some() {
            if let Some(r) = &mut self.running {
                r.cancelling = true;
            }
            return vec![Effect::Cancel];
        }
        Vec::new()
    }

    fn start_bench(&mut self) -> Vec<Effect> {
        if self.busy() {
            return Vec::new();
        }
        let Some(body) = self.body.clone() else {
            self.error("the scenario has no usable body to benchmark");
            return Vec::new();
        };
        self.bench_rows.clear();
        self.plot = PlotKind::Bench;
        self.right_pane = Pane::Plots;
        let config = bench_config(&body, &self.library, BENCH_CASES_PER_REV);
        self.notice = None;
        self.start(
            Job::Bench { config },
            true,
            format!("benchmark on {}", body.name),
        )
    }
}

/// The longest prefix all of `names` share (whole characters).
fn common_prefix(names: &[String]) -> String {
    let Some(first) = names.first() else {
        return String::new();
    };
    let mut end = first.len();
    for n in &names[1..] {
        end = first
            .char_indices()
            .zip(n.chars())
            .take_while(|((_, a), b)| a == b)
            .last()
            .map_or(0, |((i, c), _)| i + c.len_utf8())
            .min(end);
    }
    first[..end].to_string()
}
