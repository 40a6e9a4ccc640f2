//! The terminal UI (`j2lambert`, `j2lambert tui [FILE]`): pick bodies and legs, solve in the
//! background, compare the methods at a glance.
//!
//! - [`app`]: the state and its update function (no I/O; returns [`app::Effect`]s);
//!   [`form`]: the leg edit form's state; [`input`]: a one-line text input; [`pane`]: the
//!   panes and plots, cycled in order;
//! - [`keys`]: the key table, which every key handler, the help, the hints and the README's
//!   key table are read from;
//! - [`event`]: keys, mouse clicks and wheel, resizes, ticks and worker messages on one
//!   channel; [`hit`]: where the last frame drew the tabs, panes and rows, for the mouse;
//! - [`worker`]: the solver thread, with a cancel flag; it knows nothing of [`event`], the run
//!   loop wraps its messages ([`spawn_worker`]);
//! - [`ui`]: rendering, one file per pane or popup; [`theme`]: every style; [`tour`]: the
//!   whole tour (Δv terms, flybys, the variants it takes) as the library works it out from the
//!   results the app has;
//! - [`terminal`]: raw mode and the alternate screen, restored on exit, error and panic;
//! - this file: the run loop, generic over the backend and the event source so tests drive
//!   it headless, and [`capture`] for a text screenshot.
//!
//! `j2lambert tui --forms FILE` opens a separate, read-only view instead: the Fig. 3 training
//! curves of a `j2lambert forms` report. [`fig3`]: its data, read from the JSON;
//! [`fig3_view`]: its state and update; [`ui::fig3`]: its rendering; [`fig3_run`]: its run
//! loop and capture.
//!
//! Nothing here is physics: solving, trajectory sampling and the benchmark are library calls
//! made by the worker.

pub mod app;
pub mod complete;
pub mod event;
pub mod fig3;
pub mod fig3_run;
pub mod fig3_view;
pub mod form;
pub mod history;
pub mod hit;
pub mod input;
pub mod keys;
pub mod pane;
pub mod scan_view;
pub mod source;
pub mod terminal;
pub mod theme;
pub mod tour;
pub mod ui;
pub mod worker;

use crate::learn::library::ModelLibrary;
use crate::scenario::resolve::{ScenarioOrigin, load_scenario};
use crate::scenario::{Loaded, Scenario};
use app::{App, Effect, Source};
use event::Event;
use ratatui::Terminal;
use ratatui::backend::{Backend, CrosstermBackend, TestBackend};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};
use theme::Theme;
use worker::Worker;

/// Where the run loop gets its next event.
pub trait EventSource {
    /// The next event, or None to stop. `app` is the state after the previous event (a
    /// scripted source can wait for a condition on it).
    fn next_event(&mut self, app: &App) -> Option<Event>;

    /// An event that is already waiting, without blocking (None: none is). The run loop takes
    /// these before it draws, so a fast stream of worker messages is drawn once per batch
    /// instead of piling up behind one frame each (and a key behind them).
    fn try_next_event(&mut self, _app: &App) -> Option<Event> {
        None
    }
}

impl EventSource for Receiver<Event> {
    fn next_event(&mut self, _app: &App) -> Option<Event> {
        self.recv().ok()
    }

    fn try_next_event(&mut self, _app: &App) -> Option<Event> {
        self.try_recv().ok()
    }
}

/// The longest the run loop takes waiting events before it draws: a flood of them is still
/// drawn at 40 frames per second or more.
pub const BATCH: Duration = Duration::from_millis(25);

/// The run loop draws what the worker sent at most this often (keys, resizes and ticks are
/// drawn at once): a scan streams thousands of cells a second, and a frame for each would
/// take a core from the solver.
pub const WORKER_FRAME: Duration = Duration::from_millis(33);

/// Starts the solver worker with its messages sent to `events` as [`Event::Worker`]; it
/// stops once the receiver is gone.
pub fn spawn_worker(library: Arc<ModelLibrary>, events: Sender<Event>) -> Worker {
    Worker::spawn(library, move |m| events.send(Event::Worker(m)).is_ok())
}

/// A backend that can be told the terminal's new size (the real one finds out by itself).
pub trait Resize {
    fn resize_to(&mut self, width: u16, height: u16);
}

impl<W: std::io::Write> Resize for CrosstermBackend<W> {
    fn resize_to(&mut self, _width: u16, _height: u16) {}
}

impl Resize for TestBackend {
    fn resize_to(&mut self, width: u16, height: u16) {
        self.resize(width, height);
    }
}

/// Carries out effects that touch the world: the worker, files.
pub struct Runner<'a> {
    pub worker: &'a mut Worker,
}

impl Runner<'_> {
    /// Runs `effects`, feeding what they produce (file results) back into `app`.
    pub fn apply(&mut self, app: &mut App, effects: Vec<Effect>) {
        let mut queue = std::collections::VecDeque::from(effects);
        while let Some(e) = queue.pop_front() {
            let follow = match e {
                Effect::Start(id, job) => {
                    self.worker.submit(id, *job);
                    continue;
                }
                Effect::Cancel => {
                    self.worker.cancel();
                    continue;
                }
                Effect::Quit => continue,
                Effect::Open(name) => {
                    // What the command line accepts: a path, a file of the user scenario
                    // directory, a shipped name.
                    let result = load_scenario(&name)
                        .map(|(loaded, origin)| {
                            let source = match origin {
                                ScenarioOrigin::File(p) => Source::File(p),
                                ScenarioOrigin::Shipped(s) => Source::Shipped(s),
                            };
                            (Box::new(loaded), source)
                        })
                        .map_err(|e| crate::error_text::error_chain(&e));
                    Event::Opened(name, result)
                }
                Effect::Save {
                    path,
                    scenario,
                    replace,
                } => {
                    if !replace && path.exists() {
                        Event::WouldReplace(path)
                    } else {
                        let result = save(&path, &scenario);
                        Event::Saved(path, result)
                    }
                }
                Effect::Complete(text) => Event::Completed {
                    candidates: complete::candidates(&text, crate::paths::user_scenario_dir()),
                    text,
                },
            };
            queue.extend(app.update(follow));
        }
    }
}

/// Saves atomically, creating the directory (e.g. the user scenario directory) if needed.
fn save(path: &Path, scenario: &Scenario) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create directory {}: {e}", dir.display()))?;
    }
    scenario.save(path).map_err(|e| e.to_string())
}

/// Draws, then handles events until the app quits or the source ends.
pub fn run_loop<B>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &mut dyn EventSource,
    runner: &mut Runner,
    clock: &dyn Fn() -> Duration,
) -> anyhow::Result<()>
where
    B: Backend + Resize,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    draw(terminal, app)?;
    let mut last_draw = Instant::now();
    // Changes not drawn yet (worker messages that came within WORKER_FRAME of a frame).
    let mut dirty = false;
    while !app.should_quit {
        let Some(ev) = events.next_event(app) else {
            break;
        };
        let mut now = handle(terminal, app, runner, clock, ev, &mut dirty);
        let batch = Instant::now();
        while !app.should_quit && batch.elapsed() < BATCH {
            let Some(ev) = events.try_next_event(app) else {
                break;
            };
            now |= handle(terminal, app, runner, clock, ev, &mut dirty);
        }
        if !app.should_quit && dirty && (now || last_draw.elapsed() >= WORKER_FRAME) {
            draw(terminal, app)?;
            last_draw = Instant::now();
            dirty = false;
        }
    }
    Ok(())
}

/// Applies one event of the run loop, setting `dirty` when the screen may have changed (a
/// tick changes nothing while no job runs: nothing on screen moves then); returns whether to
/// draw at once (anything but a worker message; a tick draws what is left undrawn).
fn handle<B: Backend + Resize>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    runner: &mut Runner,
    clock: &dyn Fn() -> Duration,
    ev: Event,
    dirty: &mut bool,
) -> bool {
    app.now = clock();
    let idle_tick = matches!(ev, Event::Tick) && app.running.is_none();
    let from_worker = matches!(ev, Event::Worker(_));
    if let Event::Resize(w, h) = ev {
        terminal.backend_mut().resize_to(w, h);
    }
    let effects = app.update(ev);
    runner.apply(app, effects);
    *dirty |= !idle_tick;
    !from_worker
}

fn draw<B>(terminal: &mut Terminal<B>, app: &mut App) -> anyhow::Result<()>
where
    B: Backend,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let _screen = terminal::screen_lock();
    if std::mem::take(&mut app.redraw_all) {
        terminal.clear()?;
    }
    let mut hits = hit::HitMap::default();
    let frame = terminal.draw(|f| hits = ui::draw(f, app))?;
    app.size = (frame.area.width, frame.area.height);
    app.frames = frame.count + 1;
    app.hits = hits;
    Ok(())
}

/// The text of one frame of `app` at `width` x `height` (trailing spaces trimmed), as
/// `j2lambert tui --capture` prints it; the app keeps where the frame drew things, as after a
/// frame of the run loop (so a test's mouse events hit what it captured).
pub fn capture(app: &mut App, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("test backend");
    let mut hits = hit::HitMap::default();
    terminal
        .draw(|f| hits = ui::draw(f, app))
        .expect("draw to a test backend");
    app.hits = hits;
    buffer_text(terminal.backend().buffer())
}

/// A buffer's symbols, row by row, trailing spaces trimmed.
pub fn buffer_text(buf: &ratatui::buffer::Buffer) -> String {
    let area = buf.area;
    let mut out = String::new();
    for y in area.top()..area.bottom() {
        let mut line = String::new();
        let mut skip = 0usize;
        for x in area.left()..area.right() {
            if skip > 0 {
                skip -= 1;
                continue;
            }
            let sym = buf[(x, y)].symbol();
            line.push_str(sym);
            skip = unicode_width_of(sym).saturating_sub(1);
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

fn unicode_width_of(s: &str) -> usize {
    ratatui::text::Span::raw(s).width().max(1)
}

/// Runs the TUI on the real terminal until the user quits. `startup_error` (title, text) is
/// shown in a popup first, e.g. a file named on the command line that failed to load (the app
/// then shows `loaded`, the default scenario).
pub fn run(
    library: Arc<ModelLibrary>,
    loaded: Loaded,
    source: Source,
    startup_error: Option<(String, String)>,
) -> anyhow::Result<()> {
    let mut app = App::new(library.clone(), Theme::from_env(), loaded, source);
    app.user_scenario_dir = crate::paths::user_scenario_dir();
    if let Some((title, text)) = startup_error {
        app.popup = Some(app::Popup::Error { title, text });
    }
    let mut guard = terminal::setup()?;
    let (tx, mut rx) = channel();
    event::spawn_input_and_ticks(tx.clone());
    let mut worker = spawn_worker(library, tx);
    let start = Instant::now();
    let clock = move || start.elapsed();
    run_loop(
        &mut guard.terminal,
        &mut app,
        &mut rx,
        &mut Runner {
            worker: &mut worker,
        },
        &clock,
    )
}

/// `j2lambert tui --capture WxH`: solves the first leg that can be solved (every method, on
/// this thread), selects it and returns one frame of the main screen as text.
pub fn capture_after_solving(
    library: Arc<ModelLibrary>,
    loaded: Loaded,
    source: Source,
    width: u16,
    height: u16,
) -> String {
    let mut app = App::new(library.clone(), Theme::from_env(), loaded, source);
    if let Some(k) = app.legs.iter().position(|l| l.planned.is_ok()) {
        app.leg_sel = k;
        let effects = app.update(Event::char('r'));
        for e in effects {
            if let Effect::Start(id, job) = e {
                let (tx, rx) = channel();
                let cancel = AtomicBool::new(false);
                let t = Instant::now();
                let cancelled =
                    worker::run_job(id, &job, &cancel, &library, &|m| tx.send(m).is_ok());
                drop(tx);
                for m in rx {
                    app.update(Event::Worker(m));
                }
                app.update(Event::Worker(worker::WorkerMsg::Finished {
                    job: id,
                    cancelled,
                    seconds: t.elapsed().as_secs_f64(),
                }));
            }
        }
    }
    capture(&mut app, width, height)
}
