//! `j2lambert samples`: generate training samples with the paper's five-step method.

use super::parse;
use super::progress::bar;
use super::{BadInput, CliError, CmdResult, Outcome};
use crate::body::Body;
use crate::dynamics::PropagationOptions;
use crate::learn::ranges::SampleRanges;
use crate::learn::sample_file::{COLUMNS, SampleHeader, SampleWriter};
use crate::learn::samples::generate_range;
use std::path::PathBuf;

/// Options shared by every command that draws samples: the sampling box, overridable per flag.
#[derive(clap::Args, Debug, Clone)]
pub struct RangeArgs {
    /// Lowest periapsis radius, in body radii (default: the body's own).
    #[arg(long, value_parser = parse::finite)]
    pub rp_min: Option<f64>,
    /// Highest periapsis radius, in body radii.
    #[arg(long, value_parser = parse::finite)]
    pub rp_max: Option<f64>,
    /// Highest apoapsis radius, in body radii.
    #[arg(long, value_parser = parse::finite)]
    pub ra_max: Option<f64>,
    /// Highest inclination, rad.
    #[arg(long, value_parser = parse::finite)]
    pub inc_max: Option<f64>,
    /// Longest time of flight, in periods of the initial orbit.
    #[arg(long, value_parser = parse::finite)]
    pub tof_max_periods: Option<f64>,
}

impl RangeArgs {
    /// The body's default box with the flags applied, validated (a bad box is bad input).
    pub fn ranges(&self, body: &Body) -> Result<SampleRanges, CliError> {
        self.ranges_from(SampleRanges::default_for(&body.name))
    }

    /// The box `base` with the flags applied, validated (a bad box is bad input).
    pub fn ranges_from(&self, base: SampleRanges) -> Result<SampleRanges, CliError> {
        let mut r = base;
        if let Some(v) = self.rp_min {
            r.rp_min_r = v;
        }
        if let Some(v) = self.rp_max {
            r.rp_max_r = v;
            r.ra_max_r = r.ra_max_r.max(v);
        }
        if let Some(v) = self.ra_max {
            r.ra_max_r = v;
        }
        if let Some(v) = self.inc_max {
            r.inc_max_rad = v;
        }
        if let Some(v) = self.tof_max_periods {
            r.tof_max_periods = v;
        }
        r.validate().bad_input()?;
        Ok(r)
    }
}

/// Arguments of `j2lambert samples`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body (built-in name), or `any`: the universal set, J2 drawn per sample.
    #[arg(long, value_parser = parse::sample_body)]
    pub body: Body,
    /// Number of samples.
    #[arg(long)]
    pub count: usize,
    /// Random seed; the same seed gives the same file for any thread count.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output file: binary, or CSV with a header when the name ends in .csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub ranges: RangeArgs,
}

pub fn run(args: &Args) -> CmdResult {
    let ranges = args.ranges.ranges(&args.body)?;
    let pool = super::thread_pool(args.threads)?;
    let t0 = std::time::Instant::now();
    let n = write_samples(&args.body, &ranges, args.count, args.seed, &args.out, &pool)?;
    let secs = t0.elapsed().as_secs_f64();
    eprintln!(
        "wrote {n} {} samples to {} in {secs:.1} s ({:.0} samples/s, {} threads)",
        args.body.name,
        args.out.display(),
        n as f64 / secs,
        pool.current_num_threads()
    );
    Ok(Outcome::Success)
}

/// Generates `count` samples in parallel and streams them, in order, to `out`. An `out` that
/// cannot be created is bad input; a failure after that is not.
pub fn write_samples(
    body: &Body,
    ranges: &SampleRanges,
    count: usize,
    seed: u64,
    out: &std::path::Path,
    pool: &rayon::ThreadPool,
) -> Result<usize, CliError> {
    let opts = PropagationOptions::default();
    let header = SampleHeader {
        body: body.clone(),
        ranges: ranges.clone(),
        seed,
        count,
        rel_tol: opts.rel_tol,
        columns: COLUMNS.iter().map(|s| s.to_string()).collect(),
        code_version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let mut writer = SampleWriter::create(out, &header).bad_input()?;
    let pb = bar(count as u64, "samples");
    const CHUNK: usize = 2048;
    let mut done = 0;
    while done < count {
        let n = CHUNK.min(count - done);
        let batch = pool.install(|| generate_range(body, ranges, seed, done as u64, n, &opts))?;
        writer.write(&batch)?;
        done += n;
        pb.set_position(done as u64);
    }
    pb.finish_and_clear();
    Ok(writer.finish()?)
}
