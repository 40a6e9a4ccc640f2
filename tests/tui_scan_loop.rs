//! The Scan view inside the real event loop: the real worker thread and tick thread, a
//! TestBackend and an event source that acts on a clock. Two bars of issue 16, measured: the
//! TUI keeps drawing at least 10 frames a second while a scan runs, and Esc stops the scan
//! within 100 ms. Run with `--nocapture` to see the numbers.
//!
//! A binary of its own, so that no other test's solves share the cores while these measure.

use crossterm::event::KeyCode;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::scenario::Scenario;
use j2lambert::tui::app::{App, Source};
use j2lambert::tui::event::{Event, spawn_ticks};
use j2lambert::tui::theme::Theme;
use j2lambert::tui::worker::WorkerMsg;
use j2lambert::tui::{EventSource, Runner, run_loop, spawn_worker};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const JOVIAN_LEGS: &str = include_str!("data/jovian-legs.toml");

/// The tests measure time: one at a time, so that neither loads the other's cores.
static SERIAL: Mutex<()> = Mutex::new(());

/// What the source saw.
#[derive(Debug, Default)]
struct Measured {
    /// Over the window while the scan ran: frames drawn, cells received, its length.
    frames: usize,
    cells: usize,
    window: Duration,
    /// Esc, handed to the loop; the worker's Finished message, received after it.
    esc_at: Option<Instant>,
    finished_at: Option<Instant>,
    cancelled: Option<bool>,
    /// Cells received between the Esc and the Finished (queued before it, or in flight).
    cells_after_esc: usize,
}

#[derive(Clone, Copy)]
enum Phase {
    /// Press `g`.
    Open,
    /// Pass worker and tick events on until the first cell is in.
    Warm,
    /// Count frames and cells for `window`, then press Esc.
    Window {
        start: Instant,
        frames: usize,
        cells: usize,
    },
    /// Pass events on until the scan's Finished, then Esc again (closes the view).
    Stopping,
    /// End the loop.
    Closing,
}

/// A user who opens the Scan view, watches it for a while, then presses Esc.
struct Timed {
    rx: Receiver<Event>,
    phase: Phase,
    window: Duration,
    cells_seen: usize,
    m: Measured,
    /// A scan that never reports ends the loop (and fails the test) instead of hanging it.
    deadline: Instant,
}

impl Timed {
    /// A worker or tick event on its way to the loop, noted.
    fn pass(&mut self, ev: Event) -> Event {
        match &ev {
            Event::Worker(WorkerMsg::ScanCell { .. }) => {
                self.cells_seen += 1;
                if self.m.esc_at.is_some() {
                    self.m.cells_after_esc += 1;
                }
            }
            Event::Worker(WorkerMsg::Finished { cancelled, .. }) => {
                self.m.finished_at = Some(Instant::now());
                self.m.cancelled = Some(*cancelled);
            }
            _ => {}
        }
        ev
    }
}

impl EventSource for Timed {
    fn next_event(&mut self, app: &App) -> Option<Event> {
        if Instant::now() > self.deadline {
            return None;
        }
        match self.phase {
            Phase::Open => {
                self.phase = Phase::Warm;
                return Some(Event::char('g'));
            }
            Phase::Warm if self.cells_seen > 0 => {
                self.phase = Phase::Window {
                    start: Instant::now(),
                    frames: app.frames,
                    cells: self.cells_seen,
                };
            }
            Phase::Window {
                start,
                frames,
                cells,
            } if start.elapsed() >= self.window => {
                self.m.frames = app.frames - frames;
                self.m.cells = self.cells_seen - cells;
                self.m.window = start.elapsed();
                self.phase = Phase::Stopping;
                self.m.esc_at = Some(Instant::now());
                return Some(Event::key(KeyCode::Esc));
            }
            Phase::Stopping if self.m.finished_at.is_some() => {
                self.phase = Phase::Closing;
                return Some(Event::key(KeyCode::Esc));
            }
            Phase::Closing => return None,
            _ => {}
        }
        let ev = self.rx.recv_timeout(Duration::from_secs(5)).ok()?;
        Some(self.pass(ev))
    }

    fn try_next_event(&mut self, _app: &App) -> Option<Event> {
        // As the real receiver does; the script's own keys come from next_event.
        let ev = self.rx.try_recv().ok()?;
        Some(self.pass(ev))
    }
}

/// Opens the Scan view of the fixture's first leg (Ganymede to Europa, N = 0: a fifth of a
/// millisecond a cell on this VM's cores) on a grid of 20,000 cells per core, some four
/// seconds of work on any machine, watches it for `window`, presses Esc and waits for the
/// worker to stop.
fn scan_in_the_loop(window: Duration) -> (Measured, App) {
    let _one_at_a_time = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let lib = Arc::new(ModelLibrary::builtin());
    let (tx, rx) = channel();
    let mut worker = spawn_worker(lib.clone(), tx.clone());
    spawn_ticks(tx);
    let mut app = App::new(
        lib,
        Theme::default(),
        Scenario::parse(JOVIAN_LEGS, "jovian-legs.toml").unwrap(),
        Source::Shipped("jovian-tour".into()),
    );
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let side = ((20_000 * cores) as f64).sqrt().ceil() as usize;
    app.scan_size = (side, side);
    let mut source = Timed {
        rx,
        phase: Phase::Open,
        window,
        cells_seen: 0,
        m: Measured::default(),
        deadline: Instant::now() + window + Duration::from_secs(30),
    };
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let start = Instant::now();
    let clock = move || start.elapsed();
    run_loop(
        &mut term,
        &mut app,
        &mut source,
        &mut Runner {
            worker: &mut worker,
        },
        &clock,
    )
    .unwrap();
    (source.m, app)
}

#[test]
fn the_event_loop_draws_at_least_10_frames_a_second_while_a_scan_runs() {
    let (m, app) = scan_in_the_loop(Duration::from_millis(1000));
    let fps = m.frames as f64 / m.window.as_secs_f64();
    eprintln!(
        "scan in the loop: {} frames and {} cells in {:.3} s: {fps:.1} frames/s",
        m.frames,
        m.cells,
        m.window.as_secs_f64()
    );
    assert_eq!(m.cancelled, Some(true), "the scan was still running: {m:?}");
    assert!(m.cells > 0, "cells streamed during the window: {m:?}");
    // The floor is the 80 ms tick (12.5 a second) even if no cell came; streaming cells add a
    // frame per batch of them. 10 leaves the tick some margin on a loaded machine.
    assert!(fps >= 10.0, "{fps:.1} frames/s: {m:?}");
    assert!(app.scan.is_none(), "the second Esc closed the view");
}

#[test]
fn esc_stops_a_running_scan_within_100_ms() {
    let (m, app) = scan_in_the_loop(Duration::from_millis(300));
    let (esc, done) = (m.esc_at.unwrap(), m.finished_at.expect("the scan finished"));
    let latency = done.duration_since(esc);
    eprintln!(
        "Esc to the worker's Finished: {:.1} ms, {} cells after the Esc",
        latency.as_secs_f64() * 1e3,
        m.cells_after_esc
    );
    assert_eq!(
        m.cancelled,
        Some(true),
        "stopped by the Esc, not finished: {m:?}"
    );
    // The cells after the Esc are those already on their way to the loop and the ones being
    // solved when the flag was set (one per thread): reported, not a bar.
    assert!(latency < Duration::from_millis(100), "{latency:?}");
    assert!(app.scan.is_none());
    assert!(app.running.is_none());
    let notice = app.notice.clone().unwrap();
    assert!(notice.text.contains("scan cancelled"), "{notice:?}");
}
