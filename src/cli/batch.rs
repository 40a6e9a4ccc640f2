//! `j2lambert batch`: solves a JSON-lines stream of legs in parallel and prints one JSON line
//! per input line, in input order.
//!
//! Input line: `{"id": "c1", "body": "jupiter", "r0": [x, y, z], "rf": [x, y, z], "tof": s,
//! "revs": N}` with optional `"branch": "left" | "right" | "both" | "single"` (default: both
//! for N >= 1), `"prograde": true | false` (default true), `"normal": [x, y, z]` and
//! `"min_radius_km": r`. A custom body: `"mu"` (km^3/s^2), `"radius"` (km) and `"j2"` together
//! instead of a built-in `"body"` (which may then name it); its legs are seeded by the universal
//! guess model. Input is strict: an unknown key (e.g. a misspelt `"prograd"`, which
//! would otherwise silently give the prograde solution) or a key given twice is an error that
//! names it. Output line: `{"id": .., "method": .., "solutions": [{"branch", "converged",
//! "v0", "vf", "miss_km", "iterations", "propagations", "seconds", "kepler_v0", "guess_v0",
//! "message", ...}, ...]}`, one solution per branch; a line that cannot be solved (not UTF-8,
//! longer than [`MAX_LINE_BYTES`], not JSON, an unknown, repeated, missing or malformed field,
//! a value out of range, an unknown body, an invalid leg, a failed Keplerian start) gives
//! `{"id": .. or null, "error": "line N: ..."}` and the batch goes on. N is the line's number
//! in the input (1-based, also under `--shard`). Numbers are printed by serde_json (shortest
//! round-trip form, full precision). Each line is parsed in `batch/line.rs`.
//!
//! Streaming: a reader thread reads line by line (`--input -` or no `--input`: standard
//! input) and hands each line to a rayon pool (`--threads`, default: all cores); at most
//! [`WINDOW_LINES`] lines (and [`WINDOW_BYTES`] of their text) are between being read and
//! their result being written, so memory does not grow with the input. Each result is
//! written and flushed as soon as every earlier line's is. `--shard K/N` solves only the
//! lines whose 0-based index is K mod N.
//!
//! Exit status: 2 for unusable arguments or an input that cannot be opened or read at all
//! (nothing was done); 1 when standard output cannot be written (the batch stops at once),
//! when reading fails part way (the lines read are all answered first), or when a line failed
//! or has a solution that did not converge (every line is still written); 0 otherwise. A
//! progress count is drawn on stderr only when stderr is a terminal.

mod line;

pub use line::{Case, FIELDS, MAX_POSITION_KM, MAX_TOF_S, parse_line};

use super::{BadInput, CmdResult, Outcome};
use crate::learn::library::ModelLibrary;
use crate::solve::{Method, SolveOptions, solve_with_model};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{BufRead, IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError, mpsc};

/// Most lines between being read and their result being written; enough to keep every core
/// busy past a slow leg without holding more than a few MB of text and results.
pub const WINDOW_LINES: usize = 4096;
/// Most bytes of input text held in that window (long lines fill it before the line count).
pub const WINDOW_BYTES: usize = 32 << 20;
/// Longest line accepted, in bytes without its newline; a longer line is an error line,
/// skipped without being held in memory (a leg is well under 1 kB).
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// Most worker threads per core `--threads` may ask for; more only adds contention, and a
/// number beyond it is more likely a typo than a wish.
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Arguments of `j2lambert batch`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// JSON-lines file of legs (`-`, the default: standard input).
    #[arg(long, default_value = "-")]
    pub input: String,
    /// Method (one of them).
    #[arg(long)]
    pub method: Method,
    /// Convergence tolerance on the terminal miss (km).
    #[arg(long, default_value_t = SolveOptions::default().tol_km, value_parser = super::parse::positive)]
    pub tol_km: f64,
    /// Iteration cap (default: the method's).
    #[arg(long)]
    pub max_iterations: Option<usize>,
    /// Worker threads (default: one per core; at most 4 per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Solve only the lines whose 0-based index is K modulo N (K in 0..N), e.g. one task of
    /// a job array; output lines keep their id and their input line number.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Count arcs through the body (below a line's minimum radius) as converged.
    #[arg(long)]
    pub allow_impact: bool,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

/// `--shard K/N`: the lines with 0-based index ≡ K (mod N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Whether the line with 0-based index `line` belongs to this shard.
    pub fn holds(&self, line: u64) -> bool {
        line % self.count == self.index
    }
}

/// Parses `K/N` with 0 <= K < N.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let Some((k, n)) = s.split_once('/') else {
        return Err(format!(
            "expected K/N, two integers with 0 <= K < N (e.g. 0/4), got '{s}'"
        ));
    };
    let count: u64 = n
        .trim()
        .parse()
        .map_err(|_| format!("shard count N = '{n}' is not a positive integer"))?;
    if count == 0 {
        return Err("shard count N must be at least 1, got 0".into());
    }
    let index: u64 = k
        .trim()
        .parse()
        .map_err(|_| format!("shard index K = '{k}' is not a non-negative integer"))?;
    if index >= count {
        return Err(format!(
            "shard index K = {index} must be below the shard count N = {count} (K in 0..N; \
             job arrays numbered from 1 need K - 1)"
        ));
    }
    Ok(Shard { index, count })
}

/// How a line went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStatus {
    /// Every solution converged.
    Solved,
    /// Solved, but a solution did not converge.
    NotConverged,
    /// An error line.
    Failed,
}

fn error_line(line_no: u64, id: Value, e: &str) -> String {
    json!({"id": id, "error": format!("line {line_no}: {e}")}).to_string()
}

/// Solves one input line (without its newline; `line_no` is 1-based) into its output line
/// (without the newline): what `batch` writes for that line.
pub fn process_line(
    line_no: u64,
    line: &[u8],
    method: Method,
    opts: &SolveOptions,
    lib: &ModelLibrary,
) -> (String, LineStatus) {
    let case = match parse_line(line) {
        Ok(case) => case,
        Err((id, e)) => return (error_line(line_no, id, &e), LineStatus::Failed),
    };
    let mut sols = Vec::with_capacity(case.legs.len());
    let mut converged = true;
    for leg in &case.legs {
        let model = lib.guess_for(&leg.body);
        match solve_with_model(leg, method, opts, model) {
            Ok(s) => {
                converged &= s.converged;
                // The solve contract without what the line already says (method) or what
                // would bloat a results file (the residual history).
                let mut j = super::solve::solution_json(&s);
                if let Some(o) = j.as_object_mut() {
                    o.remove("method");
                    o.remove("residual_history");
                }
                sols.push(j);
            }
            Err(e) => {
                let e = format!("branch {}: {e}", leg.branch);
                return (error_line(line_no, case.id, &e), LineStatus::Failed);
            }
        }
    }
    let out = json!({"id": case.id, "method": method.to_string(), "solutions": sols});
    let status = if converged {
        LineStatus::Solved
    } else {
        LineStatus::NotConverged
    };
    (out.to_string(), status)
}

/// One line as read: its text, or only its length when it is over [`MAX_LINE_BYTES`].
enum RawLine {
    Text(Vec<u8>),
    TooLong(u64),
}

/// Reads the next line (without `\n` or `\r\n`) into `buf`; `keep` false only skips it.
/// Returns `None` at the end of input, `Some(len)` with the line's length in bytes, and
/// leaves `buf` empty when `keep` is false or the line is over `max` bytes: a long line is
/// consumed a buffer at a time, never held whole.
fn next_line<R: BufRead + ?Sized>(
    r: &mut R,
    buf: &mut Vec<u8>,
    keep: bool,
    max: usize,
) -> std::io::Result<Option<u64>> {
    buf.clear();
    let mut len = 0u64;
    let mut over = false;
    let mut any = false;
    let mut last = None;
    loop {
        let avail = match r.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if avail.is_empty() {
            if !any {
                return Ok(None);
            }
            break;
        }
        any = true;
        let newline = avail.iter().position(|&b| b == b'\n');
        let part = &avail[..newline.unwrap_or(avail.len())];
        len += part.len() as u64;
        last = part.last().copied().or(last);
        // One byte of slack for the '\r' of a CRLF line.
        if keep && !over {
            if buf.len() + part.len() > max + 1 {
                over = true;
                *buf = Vec::new();
            } else {
                buf.extend_from_slice(part);
            }
        }
        let used = newline.map_or(avail.len(), |i| i + 1);
        r.consume(used);
        if newline.is_some() {
            break;
        }
    }
    if last == Some(b'\r') {
        len -= 1;
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    }
    if buf.len() > max {
        *buf = Vec::new();
    }
    Ok(Some(len))
}

/// What the reader thread and the workers tell the writer.
enum Msg {
    /// A line to solve; `seq` counts the lines of this run (of this shard) from 0.
    Line {
        seq: usize,
        line_no: u64,
        raw: RawLine,
    },
    /// A line's result; `bytes` of input text leave the window when it is written.
    Done {
        seq: usize,
        out: String,
        status: LineStatus,
        bytes: usize,
    },
    /// The end of input (or a read error): `lines` were sent, of `read` lines read.
    End {
        lines: usize,
        read: u64,
        error: Option<std::io::Error>,
    },
}

/// The window of lines between being read and written, in lines and bytes of text.
struct Window {
    used: Mutex<(usize, usize)>,
    freed: Condvar,
    stop: AtomicBool,
}

impl Window {
    /// Waits for room for one more line of `bytes`; false once the batch is stopping. A line
    /// always gets in when the window is empty, whatever its size.
    fn enter(&self, bytes: usize) -> bool {
        let mut used = self.used.lock().unwrap_or_else(PoisonError::into_inner);
        while !self.stop.load(Ordering::Relaxed)
            && used.0 > 0
            && (used.0 >= WINDOW_LINES || used.1 + bytes > WINDOW_BYTES)
        {
            used = self
                .freed
                .wait(used)
                .unwrap_or_else(PoisonError::into_inner);
        }
        if self.stop.load(Ordering::Relaxed) {
            return false;
        }
        used.0 += 1;
        used.1 += bytes;
        true
    }

    fn leave(&self, lines: usize, bytes: usize) {
        let mut used = self.used.lock().unwrap_or_else(PoisonError::into_inner);
        used.0 -= lines;
        used.1 -= bytes;
        self.freed.notify_all();
    }

    fn halt(&self) {
        // Under the lock, so that a reader between its check and its wait sees it.
        let _used = self.used.lock().unwrap_or_else(PoisonError::into_inner);
        self.stop.store(true, Ordering::Relaxed);
        self.freed.notify_all();
    }
}

/// Where the lines come from.
enum Source {
    Stdin,
    File(std::fs::File),
}

/// The reader thread: reads every line, sends this shard's to the writer through the window,
/// then the end of input. It is not joined: a read blocked on a silent pipe must not keep a
/// batch whose output failed from exiting.
fn read_lines(source: Source, shard: Option<Shard>, window: Arc<Window>, tx: mpsc::Sender<Msg>) {
    // Lines sent and lines read, kept outside the reading so that they survive a panic.
    let (mut seq, mut index) = (0usize, 0u64);
    let run = || -> Option<std::io::Error> {
        let mut stdin_lock;
        let mut file_reader;
        let reader: &mut dyn BufRead = match source {
            Source::Stdin => {
                stdin_lock = std::io::stdin().lock();
                &mut stdin_lock
            }
            Source::File(f) => {
                file_reader = std::io::BufReader::with_capacity(1 << 16, f);
                &mut file_reader
            }
        };
        let mut buf = Vec::new();
        loop {
            let keep = shard.is_none_or(|s| s.holds(index));
            let len = match next_line(reader, &mut buf, keep, MAX_LINE_BYTES) {
                Ok(Some(len)) => len,
                Ok(None) => return None,
                Err(e) => return Some(e),
            };
            if keep {
                let raw = if len > MAX_LINE_BYTES as u64 {
                    RawLine::TooLong(len)
                } else {
                    RawLine::Text(buf.clone())
                };
                if !window.enter(buf.len()) {
                    return None;
                }
                let line_no = index + 1;
                if tx.send(Msg::Line { seq, line_no, raw }).is_err() {
                    return None;
                }
                seq += 1;
            }
            index += 1;
        }
    };
    let error = std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).unwrap_or_else(|_| {
        // Never expected; ends the batch with an error instead of a hang.
        Some(std::io::Error::other("the input reader panicked"))
    });
    let _ = tx.send(Msg::End {
        lines: seq,
        read: index,
        error,
    });
}

/// What every worker task shares.
struct Work {
    method: Method,
    opts: SolveOptions,
    lib: ModelLibrary,
    window: Arc<Window>,
}

/// Solves one line on the pool and sends its result; a panic in a solver becomes the line's
/// error instead of taking the batch down.
fn solve_task(work: &Work, tx: &mpsc::Sender<Msg>, seq: usize, line_no: u64, raw: RawLine) {
    if work.window.stop.load(Ordering::Relaxed) {
        return;
    }
    let (out, status, bytes) = match raw {
        RawLine::TooLong(len) => (
            error_line(
                line_no,
                Value::Null,
                &format!(
                    "too long: {len} bytes, over the limit of {MAX_LINE_BYTES} bytes for one \
                     line (skipped without being read into memory)"
                ),
            ),
            LineStatus::Failed,
            0,
        ),
        RawLine::Text(text) => {
            let solved = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                process_line(line_no, &text, work.method, &work.opts, &work.lib)
            }));
            let (out, status) = solved.unwrap_or_else(|_| {
                let e = "internal error: the solver panicked on this line (please report it)";
                (error_line(line_no, Value::Null, e), LineStatus::Failed)
            });
            (out, status, text.len())
        }
    };
    let _ = tx.send(Msg::Done {
        seq,
        out,
        status,
        bytes,
    });
}

/// Checks `--threads` against the machine: 0 or more than [`MAX_THREADS_PER_CORE`] per core
/// is bad input (an error, not a silent clamp: the run would not be the one asked for).
fn check_threads(threads: Option<usize>) -> Result<(), super::CliError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = cores * MAX_THREADS_PER_CORE;
    if let Some(t) = threads
        && t > most
    {
        bail_input!(
            "--threads {t} is more than {MAX_THREADS_PER_CORE} per core of this machine's \
             {cores} core(s) (at most {most})"
        );
    }
    Ok(())
}

pub fn run(args: &Args) -> CmdResult {
    check_threads(args.threads)?;
    let pool = super::thread_pool(args.threads)?;
    let (source, input_name) = if args.input == "-" {
        if std::io::stdin().is_terminal() {
            eprintln!("batch: reading legs from standard input, one JSON line each (Ctrl-D ends)");
        }
        (Source::Stdin, "standard input".to_string())
    } else {
        let f = std::fs::File::open(&args.input)
            .map_err(|e| anyhow::anyhow!("cannot read input file '{}': {e}", args.input))
            .bad_input()?;
        (Source::File(f), format!("input file '{}'", args.input))
    };
    let method = args.method;
    let work = Arc::new(Work {
        method,
        opts: SolveOptions {
            tol_km: args.tol_km,
            max_iterations: args.max_iterations,
            allow_impact: args.allow_impact,
            ..SolveOptions::default()
        },
        lib: if method.uses_network() {
            args.models.library()
        } else {
            ModelLibrary::default()
        },
        window: Arc::new(Window {
            used: Mutex::new((0, 0)),
            freed: Condvar::new(),
            stop: AtomicBool::new(false),
        }),
    });
    let (tx, rx) = mpsc::channel::<Msg>();
    {
        let (window, tx, shard) = (work.window.clone(), tx.clone(), args.shard);
        std::thread::Builder::new()
            .name("batch-reader".into())
            .spawn(move || read_lines(source, shard, window, tx))
            .map_err(|e| anyhow::anyhow!("cannot start the input reader thread: {e}"))?;
    }
    let progress = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::no_length();
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{pos} lines, {elapsed} elapsed ({per_sec})")
        {
            bar.set_style(style);
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };

    let mut out = std::io::stdout().lock();
    let mut pending: BTreeMap<usize, (String, LineStatus, usize)> = BTreeMap::new();
    let (mut next, mut failed, mut not_converged) = (0usize, 0usize, 0usize);
    let mut end: Option<(usize, u64, Option<std::io::Error>)> = None;
    let mut chunk = String::new();
    loop {
        if end.as_ref().is_some_and(|(lines, _, _)| next == *lines) {
            break;
        }
        // This thread holds a sender (for the tasks it spawns): no disconnection before End.
        let Ok(first) = rx.recv() else { break };
        let mut msg = Some(first);
        while let Some(m) = msg {
            match m {
                Msg::Line { seq, line_no, raw } => {
                    let (work, tx) = (work.clone(), tx.clone());
                    pool.spawn(move || solve_task(&work, &tx, seq, line_no, raw));
                }
                Msg::Done {
                    seq,
                    out,
                    status,
                    bytes,
                } => {
                    pending.insert(seq, (out, status, bytes));
                }
                Msg::End { lines, read, error } => end = Some((lines, read, error)),
            }
            msg = rx.try_recv().ok();
        }
        chunk.clear();
        let (mut lines, mut bytes) = (0, 0);
        while let Some((line, status, b)) = pending.remove(&next) {
            chunk += &line;
            chunk.push('\n');
            match status {
                LineStatus::Solved => {}
                LineStatus::NotConverged => not_converged += 1,
                LineStatus::Failed => failed += 1,
            }
            next += 1;
            lines += 1;
            bytes += b;
        }
        if lines > 0 {
            if let Err(e) = out.write_all(chunk.as_bytes()).and_then(|()| out.flush()) {
                // Stop reading and solving now; the reader thread is left behind, blocked or
                // not, and ends with the process.
                work.window.halt();
                progress.finish_and_clear();
                return Err(anyhow::anyhow!(
                    "cannot write the results to standard output: {e}; stopped after writing \
                     {} line(s)",
                    next - lines
                )
                .into());
            }
            work.window.leave(lines, bytes);
            progress.inc(lines as u64);
        }
    }
    progress.finish_and_clear();
    let Some((lines, read, error)) = end else {
        return Err(anyhow::anyhow!("the input reader stopped without a word").into());
    };
    if let Some(e) = error {
        // Nothing read at all (e.g. a directory): bad input. Part way: the lines read were
        // answered, but the batch is incomplete.
        return Err(if read == 0 {
            super::CliError::Input(anyhow::anyhow!("cannot read {input_name}: {e}"))
        } else {
            super::CliError::Failed(anyhow::anyhow!(
                "cannot read {input_name} after line {read}: {e} (every line up to it was \
                 answered)"
            ))
        });
    }
    Ok(if failed + not_converged == 0 {
        Outcome::Success
    } else {
        Outcome::PartlyFailed(format!(
            "{} of {lines} line(s) not solved: {failed} failed, {not_converged} did not converge",
            failed + not_converged,
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines_of(input: &[u8], keep: bool, max: usize) -> Vec<(u64, Vec<u8>)> {
        let mut r = std::io::BufReader::with_capacity(7, input);
        let mut buf = Vec::new();
        let mut out = Vec::new();
        while let Some(len) = next_line(&mut r, &mut buf, keep, max).unwrap() {
            out.push((len, buf.clone()));
        }
        out
    }

    #[test]
    fn lines_are_split_like_str_lines_and_long_ones_are_not_kept() {
        let got = lines_of(b"ab\r\n\ncdefghijklmnop\nq", true, 10);
        let want: Vec<(u64, Vec<u8>)> = vec![
            (2, b"ab".to_vec()),
            (0, vec![]),
            (14, vec![]),
            (1, b"q".to_vec()),
        ];
        assert_eq!(got, want);
        // Exactly at the limit is kept, with or without a CR.
        assert_eq!(lines_of(b"0123456789\r\n", true, 10)[0].1, b"0123456789");
        assert_eq!(lines_of(b"0123456789a\r\n", true, 10)[0], (11, vec![]));
        assert_eq!(
            lines_of(b"x\ny\n", false, 10),
            vec![(1, vec![]), (1, vec![])]
        );
        assert!(lines_of(b"", true, 10).is_empty());
    }

    #[test]
    fn shards_parse_with_named_errors() {
        assert_eq!(parse_shard("1/4"), Ok(Shard { index: 1, count: 4 }));
        assert!(
            parse_shard("4/4")
                .unwrap_err()
                .contains("K = 4 must be below")
        );
        assert!(
            parse_shard("0/0")
                .unwrap_err()
                .contains("N must be at least 1")
        );
        assert!(
            parse_shard("a/2")
                .unwrap_err()
                .contains("shard index K = 'a'")
        );
        assert!(
            parse_shard("1/-2")
                .unwrap_err()
                .contains("shard count N = '-2'")
        );
        assert!(parse_shard("3").unwrap_err().contains("expected K/N"));
        let s = parse_shard("2/3").unwrap();
        assert!(s.holds(2) && s.holds(5) && !s.holds(3));
    }
}
