//! The solver worker: one background thread that runs [`Job`]s and streams [`WorkerMsg`]s back
//! through a callback, so the UI keeps drawing and taking keys while it solves. It does not
//! know the UI's event type: the TUI's callback wraps each message into its events
//! ([`super::spawn_worker`]).
//!
//! A job is cancelled through its flag ([`Worker::cancel`]); the worker checks it between two
//! solves (one leg by one method) and between two revolution counts of a benchmark, so a
//! cancel takes effect within one solve. Results that arrived before the cancel are kept by the
//! app. Nothing here is physics: it calls the library's solve, trajectory sampling and bench.

use crate::Vector3;
use crate::bench;
use crate::body::Body;
use crate::dynamics::{PropagationOptions, State, sample_trajectory};
use crate::learn::library::ModelLibrary;
use crate::learn::ranges::SampleRanges;
use crate::scan::{Cell, ScanGrid, ScanProblem, scan};
use crate::scenario::{LegResult, PlannedLeg, Scenario, solve_leg};
use crate::solve::{Method, Solution, SolveOptions};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::Instant;

/// Identifies a job; the app numbers them.
pub type JobId = u64;

/// One leg of a solve job.
#[derive(Clone, Debug)]
pub struct SolveItem {
    /// The app's stable id of the leg and the revision of its definition that was planned.
    pub leg_id: u64,
    pub revision: u64,
    pub planned: PlannedLeg,
    /// The previous leg's results (one per method) when the app has them, for chained Δv;
    /// replaced by the previous item's results when that item is the previous leg.
    pub previous: Vec<LegResult>,
}

/// Work for the worker.
#[derive(Clone, Debug)]
pub enum Job {
    /// Solve legs with methods, in order (leg by leg, each leg method by method), then sample
    /// the trajectories of every variant.
    Solve {
        items: Vec<SolveItem>,
        methods: Vec<Method>,
        opts: SolveOptions,
    },
    /// Run the benchmark one revolution count at a time (so it can be cancelled between them).
    Bench { config: bench::Config },
    /// Scan leg `leg` (0-based) of `scenario` over `grid` (the library's porkchop scan, in
    /// parallel), streaming each cell as it finishes; with `kepler`, each variant's Keplerian
    /// solution too (the library's, per cell), for the view's Keplerian and J2 − Keplerian
    /// layers.
    Scan {
        scenario: Box<Scenario>,
        leg: usize,
        grid: ScanGrid,
        kepler: bool,
    },
}

impl Job {
    /// The number of steps [`WorkerMsg::Progress`] counts to.
    pub fn steps(&self) -> usize {
        match self {
            Job::Solve { items, methods, .. } => items.len() * methods.len(),
            Job::Bench { config } => config.cases.revs.len(),
            Job::Scan { grid, .. } => grid.cells(),
        }
    }
}

/// Sampled arcs of one variant for the trajectory plot, km in the inertial frame. Each arc is
/// the J2 propagation of one departure velocity over the leg's tof, so the guesses' misses
/// show at the arrival end.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySet {
    pub body_radius_km: f64,
    pub r0: Vector3<f64>,
    pub rf: Vector3<f64>,
    /// From the Keplerian Lambert velocity.
    pub kepler: Vec<[f64; 3]>,
    /// From the network's guess (absent without a model).
    pub guess: Option<Vec<[f64; 3]>>,
    /// From the converged J2 solution (absent when no method converged).
    pub solution: Option<Vec<[f64; 3]>>,
}

/// What the worker reports.
#[derive(Clone, Debug)]
pub enum WorkerMsg {
    /// `done` of `total` steps finished; `what` is the step now running.
    Progress {
        job: JobId,
        done: usize,
        total: usize,
        what: String,
    },
    /// One leg solved by one method.
    LegMethod {
        job: JobId,
        leg_id: u64,
        revision: u64,
        result: LegResult,
    },
    /// One variant's sampled arcs.
    Trajectory {
        job: JobId,
        leg_id: u64,
        revision: u64,
        variant: usize,
        set: TrajectorySet,
    },
    /// Benchmark rows of one revolution count.
    BenchRows { job: JobId, rows: Vec<bench::Row> },
    /// One cell of a scan, solved.
    ScanCell { job: JobId, cell: Box<Cell> },
    /// The scan could not start (the leg cannot be scanned): why.
    ScanError { job: JobId, message: String },
    /// The job panicked (a bug): the message, before its [`WorkerMsg::Finished`].
    Failed { job: JobId, message: String },
    /// The job ended (after its last message), cancelled or not.
    Finished {
        job: JobId,
        cancelled: bool,
        seconds: f64,
    },
}

/// The handle the run loop keeps: submits jobs, cancels the running one.
pub struct Worker {
    jobs: Sender<(JobId, Job, Arc<AtomicBool>)>,
    cancel: Option<Arc<AtomicBool>>,
}

impl Worker {
    /// Starts the worker thread; it hands every message to `sink` (false: nobody listens
    /// any more, stop the job) and ends when this handle is dropped.
    pub fn spawn(
        library: Arc<ModelLibrary>,
        sink: impl Fn(WorkerMsg) -> bool + Send + 'static,
    ) -> Worker {
        let (tx, rx) = channel();
        std::thread::Builder::new()
            .name(super::terminal::WORKER_THREAD.into())
            .spawn(move || worker_loop(rx, &library, &sink))
            .expect("spawn the worker thread");
        Worker {
            jobs: tx,
            cancel: None,
        }
    }

    /// Queues a job (the app starts one only when none runs).
    pub fn submit(&mut self, id: JobId, job: Job) {
        let flag = Arc::new(AtomicBool::new(false));
        self.cancel = Some(flag.clone());
        let _ = self.jobs.send((id, job, flag));
    }

    /// Asks the running job to stop.
    pub fn cancel(&self) {
        if let Some(f) = &self.cancel {
            f.store(true, Ordering::Relaxed);
        }
    }
}

fn worker_loop(
    rx: Receiver<(JobId, Job, Arc<AtomicBool>)>,
    library: &ModelLibrary,
    send: &dyn Fn(WorkerMsg) -> bool,
) {
    while let Ok((id, job, cancel)) = rx.recv() {
        let start = Instant::now();
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_job(id, &job, &cancel, library, send)
        }));
        let cancelled = match run {
            Ok(c) => c,
            Err(payload) => {
                let hooked = super::terminal::WORKER_PANIC
                    .lock()
                    .ok()
                    .and_then(|mut s| s.take());
                let message = hooked.unwrap_or_else(|| {
                    payload
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| payload.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "the solver panicked".into())
                });
                send(WorkerMsg::Failed { job: id, message });
                true
            }
        };
        send(WorkerMsg::Finished {
            job: id,
            cancelled,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
}

/// Runs one job to its end or its cancel, sending through `send`; returns whether it was
/// cancelled. Public so that tests and `--capture` can run a job on their own thread.
pub fn run_job(
    id: JobId,
    job: &Job,
    cancel: &AtomicBool,
    library: &ModelLibrary,
    send: &dyn Fn(WorkerMsg) -> bool,
) -> bool {
    let total = job.steps();
    let stopped = || cancel.load(Ordering::Relaxed);
    match job {
        Job::Solve {
            items,
            methods,
            opts,
        } => {
            let mut done = 0;
            let mut prev_index: Option<usize> = None;
            let mut prev_results: Vec<LegResult> = Vec::new();
            for item in items {
                let mut results: Vec<LegResult> = Vec::new();
                let chained = prev_index.is_some_and(|i| i + 1 == item.planned.index);
                for &m in methods {
                    if stopped() {
                        return true;
                    }
                    send(WorkerMsg::Progress {
                        job: id,
                        done,
                        total,
                        what: format!("{} by {m}", item.planned.name),
                    });
                    let previous = if chained {
                        &prev_results
                    } else {
                        &item.previous
                    };
                    let previous = previous.iter().find(|r| r.method == m);
                    let result = solve_leg(&item.planned, m, previous, opts, library);
                    done += 1;
                    results.push(result.clone());
                    if !send(WorkerMsg::LegMethod {
                        job: id,
                        leg_id: item.leg_id,
                        revision: item.revision,
                        result,
                    }) {
                        return true;
                    }
                }
                for v in 0..item.planned.variants.len() {
                    if stopped() {
                        return true;
                    }
                    if let Some(set) = trajectories(&results, v) {
                        send(WorkerMsg::Trajectory {
                            job: id,
                            leg_id: item.leg_id,
                            revision: item.revision,
                            variant: v,
                            set,
                        });
                    }
                }
                prev_index = Some(item.planned.index);
                prev_results = results;
            }
            send(WorkerMsg::Progress {
                job: id,
                done,
                total,
                what: "done".into(),
            });
            false
        }
        Job::Bench { config } => {
            let model = library.guess_for(&config.cases.body);
            for (k, &n) in config.cases.revs.iter().enumerate() {
                if stopped() {
                    return true;
                }
                send(WorkerMsg::Progress {
                    job: id,
                    done: k,
                    total,
                    what: format!("benchmark N = {n}"),
                });
                let mut one = config.clone();
                one.cases.revs = vec![n];
                let rows = bench::run(&one, model, &|| {});
                if !send(WorkerMsg::BenchRows { job: id, rows }) {
                    return true;
                }
            }
            false
        }
        Job::Scan {
            scenario,
            leg,
            grid,
            kepler,
        } => run_scan(id, (scenario, *leg, grid, *kepler), cancel, library, send),
    }
}

/// A scan job: the library's parallel scan on a thread of its own, its cells passed on
/// through `send` as they finish (so a cancel or a closed sink stops it between cells). The
/// job is [`Job::Scan`]'s scenario, leg, grid and Keplerian flag.
fn run_scan(
    id: JobId,
    (scenario, leg, grid, kepler): (&Scenario, usize, &ScanGrid, bool),
    cancel: &AtomicBool,
    library: &ModelLibrary,
    send: &dyn Fn(WorkerMsg) -> bool,
) -> bool {
    let mut problem = match scenario.plan().map_err(|e| e.to_string()).and_then(|plan| {
        ScanProblem::from_plan(scenario, &plan, leg, library).map_err(|e| e.to_string())
    }) {
        Ok(p) => p,
        Err(message) => {
            send(WorkerMsg::ScanError { job: id, message });
            return false;
        }
    };
    problem.kepler = kepler;
    let model = library.guess_for(&problem.body);
    let total = grid.cells();
    let (tx, rx) = channel::<Cell>();
    let tx = std::sync::Mutex::new(tx);
    std::thread::scope(|s| {
        s.spawn(move || {
            scan(&problem, grid, model, cancel, &|c: &Cell| {
                if let Ok(t) = tx.lock() {
                    let _ = t.send(c.clone());
                }
            });
            // Dropping the sender ends the loop below.
            drop(tx);
        });
        let mut done = 0;
        for cell in rx.iter() {
            done += 1;
            let listening = send(WorkerMsg::ScanCell {
                job: id,
                cell: Box::new(cell),
            });
            if !listening {
                cancel.store(true, Ordering::Relaxed);
            }
            if done % 16 == 0 || done == total {
                send(WorkerMsg::Progress {
                    job: id,
                    done,
                    total,
                    what: "scan".into(),
                });
            }
        }
    });
    cancel.load(Ordering::Relaxed)
}

/// The benchmark the Plots pane runs: `cases_per_rev` random legs of `body` per N = 0..=10,
/// every method, in the model's sample ranges (or the body's default box).
pub fn bench_config(body: &Body, library: &ModelLibrary, cases_per_rev: usize) -> bench::Config {
    let ranges = library
        .guess_for(body)
        .filter(|g| !g.is_universal())
        .map(|g| g.ranges.clone())
        .unwrap_or_else(|| SampleRanges::default_for(&body.name));
    bench::Config {
        cases: bench::Cases {
            body: body.clone(),
            ranges,
            revs: (0..=10).collect(),
            cases_per_rev,
            methods: Method::ALL.to_vec(),
            seed: bench::DEFAULT_SEED,
            solve: SolveOptions::default(),
        },
        // The benchmark plot shows the paper's protocol: one branch per case.
        variants: bench::Variants::Truth,
    }
}

/// Points per arc: enough for smooth revolutions, bounded for many.
fn points_for(revs: u32) -> usize {
    (160 * (revs as usize + 1)).clamp(160, 1800)
}

/// The arcs of variant `v` from the methods' solutions of it: the Keplerian velocity and the
/// network guess from whichever solution has them, the converged v0 of the first converged
/// method in `Method::ALL` order.
pub fn trajectories(results: &[LegResult], v: usize) -> Option<TrajectorySet> {
    let sols: Vec<&Solution> = results
        .iter()
        .filter_map(|r| r.variants.get(v))
        .filter_map(|vr| vr.solution.as_ref().ok())
        .collect();
    let leg = &results.iter().find_map(|r| r.variants.get(v))?.leg;
    let first = sols.first()?;
    let opts = PropagationOptions::default();
    let n = points_for(leg.revs);
    let arc = |v0: &Vector3<f64>| -> Option<Vec<[f64; 3]>> {
        sample_trajectory(&leg.body, &State::new(leg.r0, *v0), leg.tof_s, n, &opts)
            .ok()
            .map(|s| s.iter().map(|(_, st)| [st.r.x, st.r.y, st.r.z]).collect())
    };
    let guess = sols
        .iter()
        .find(|s| s.method.uses_network() && s.guess_v0 != s.kepler_v0)
        .and_then(|s| arc(&s.guess_v0));
    let solution = Method::ALL
        .iter()
        .find_map(|m| sols.iter().find(|s| s.method == *m && s.converged))
        .and_then(|s| arc(&s.v0));
    Some(TrajectorySet {
        body_radius_km: leg.body.radius_km,
        r0: leg.r0,
        rf: leg.rf,
        kepler: arc(&first.kepler_v0)?,
        guess,
        solution,
    })
}
