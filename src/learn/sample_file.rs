//! Sample files: a compact binary form (default) or CSV with a header (when the path ends in
//! `.csv`). Both hold the same 24 columns per sample, in [`COLUMNS`] order. Column `j2` was
//! `reserved0` (always 0) before universal sample sets; in a one-body file it is read as the
//! header body's J2 whatever it holds, so older files read the same.
//!
//! Binary layout: the 8 bytes `J2LSAMP1`, a little-endian u32 length, that many bytes of JSON
//! header ([`SampleHeader`]), then rows of 24 little-endian f64. Files are written safely
//! ([`crate::atomic_file`]): to a temporary file renamed over the target when complete, so an
//! interrupted run never leaves a truncated file behind.

use super::ranges::SampleRanges;
use super::samples::Sample;
use crate::Vector3;
use crate::atomic_file::AtomicFile;
use crate::kepler::Branch;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"J2LSAMP1";

/// Column names, in file order. `branch` is 0 single, 1 left, 2 right.
pub const COLUMNS: [&str; 24] = [
    "r0_x",
    "r0_y",
    "r0_z",
    "v0_x",
    "v0_y",
    "v0_z",
    "rf_x",
    "rf_y",
    "rf_z",
    "vf_x",
    "vf_y",
    "vf_z",
    "vd_x",
    "vd_y",
    "vd_z",
    "rfd_x",
    "rfd_y",
    "rfd_z",
    "tof_s",
    "revs",
    "branch",
    "period_s",
    "j2",
    "reserved1",
];

/// What produced a sample file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleHeader {
    pub body: crate::body::Body,
    pub ranges: SampleRanges,
    pub seed: u64,
    pub count: usize,
    pub rel_tol: f64,
    pub columns: Vec<String>,
    pub code_version: String,
}

/// Errors reading or writing sample files; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum SampleFileError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {what}")]
    Format { path: PathBuf, what: String },
    #[error("{path}: cannot write the file: {source}")]
    Write {
        path: PathBuf,
        source: crate::atomic_file::WriteError,
    },
}

fn branch_code(b: Branch) -> f64 {
    match b {
        Branch::Single => 0.0,
        Branch::Left => 1.0,
        Branch::Right => 2.0,
    }
}

fn to_row(s: &Sample) -> [f64; 24] {
    let mut row = [0.0; 24];
    for (k, v) in [s.r0, s.v0, s.rf, s.vf, s.v_d, s.r_fd].iter().enumerate() {
        row[3 * k..3 * k + 3].copy_from_slice(v.as_slice());
    }
    row[18] = s.tof_s;
    row[19] = s.revs as f64;
    row[20] = branch_code(s.branch);
    row[21] = s.period_s;
    row[22] = s.j2;
    row
}

fn from_row(row: &[f64]) -> Result<Sample, String> {
    if let Some(k) = row.iter().position(|v| !v.is_finite()) {
        return Err(format!("column {} is not finite ({})", COLUMNS[k], row[k]));
    }
    let v = |k: usize| Vector3::new(row[3 * k], row[3 * k + 1], row[3 * k + 2]);
    let branch = match row[20] as i64 {
        0 => Branch::Single,
        1 => Branch::Left,
        2 => Branch::Right,
        _ => return Err(format!("branch code {} is not 0, 1 or 2", row[20])),
    };
    if row[19] < 0.0 || row[19].fract() != 0.0 {
        return Err(format!("revs {} is not a whole number >= 0", row[19]));
    }
    Ok(Sample {
        r0: v(0),
        v0: v(1),
        rf: v(2),
        vf: v(3),
        v_d: v(4),
        r_fd: v(5),
        tof_s: row[18],
        revs: row[19] as u32,
        branch,
        period_s: row[21],
        j2: row[22],
    })
}

fn is_csv(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
}

/// Streams samples to a file: create, `write` batches, then `finish` renames it into place
/// (dropped unfinished, it leaves the target as it was).
pub struct SampleWriter {
    path: PathBuf,
    out: BufWriter<AtomicFile>,
    csv: bool,
    written: usize,
}

impl SampleWriter {
    pub fn create(path: &Path, header: &SampleHeader) -> Result<Self, SampleFileError> {
        let io = |source| SampleFileError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = AtomicFile::create(path).map_err(|source| SampleFileError::Write {
            path: path.to_path_buf(),
            source,
        })?;
        let mut out = BufWriter::new(file);
        let csv = is_csv(path);
        if csv {
            let meta = serde_json::to_string(header).expect("header serialises");
            writeln!(out, "# {meta}").map_err(io)?;
            writeln!(out, "{}", COLUMNS.join(",")).map_err(io)?;
        } else {
            let meta = serde_json::to_vec(header).expect("header serialises");
            out.write_all(MAGIC).map_err(io)?;
            out.write_all(&(meta.len() as u32).to_le_bytes())
                .map_err(io)?;
            out.write_all(&meta).map_err(io)?;
        }
        Ok(SampleWriter {
            path: path.to_path_buf(),
            out,
            csv,
            written: 0,
        })
    }

    pub fn write(&mut self, samples: &[Sample]) -> Result<(), SampleFileError> {
        let io = |source| SampleFileError::Io {
            path: self.path.clone(),
            source,
        };
        for s in samples {
            let row = to_row(s);
            if self.csv {
                let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
                writeln!(self.out, "{}", cells.join(",")).map_err(io)?;
            } else {
                for v in row {
                    self.out.write_all(&v.to_le_bytes()).map_err(io)?;
                }
            }
        }
        self.written += samples.len();
        Ok(())
    }

    /// Flushes and moves the file into place; returns the number of samples written.
    pub fn finish(self) -> Result<usize, SampleFileError> {
        let SampleWriter {
            path, out, written, ..
        } = self;
        let file = match out.into_inner() {
            Ok(file) => file,
            Err(e) => {
                return Err(SampleFileError::Io {
                    path,
                    source: e.into_error(),
                });
            }
        };
        file.commit()
            .map_err(|source| SampleFileError::Write { path, source })?;
        Ok(written)
    }
}

/// Reads a whole sample file (binary or CSV by extension).
pub fn read_samples(path: &Path) -> Result<(SampleHeader, Vec<Sample>), SampleFileError> {
    let io = |source| SampleFileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let fmt = |what: String| SampleFileError::Format {
        path: path.to_path_buf(),
        what,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut input = BufReader::new(file);
    let mut samples = Vec::new();
    if is_csv(path) {
        let mut lines = input.lines();
        let meta = lines
            .next()
            .ok_or_else(|| fmt("empty file".into()))?
            .map_err(io)?;
        let header: SampleHeader = serde_json::from_str(meta.trim_start_matches("# "))
            .map_err(|e| fmt(format!("line 1: bad header: {e}")))?;
        let cols = lines
            .next()
            .ok_or_else(|| fmt("no column line".into()))?
            .map_err(io)?;
        let old = COLUMNS.map(|c| if c == "j2" { "reserved0" } else { c });
        let got = cols.split(',').collect::<Vec<_>>();
        if got != COLUMNS && got != old {
            return Err(fmt(format!(
                "line 2: columns are not {}",
                COLUMNS.join(",")
            )));
        }
        for (n, line) in lines.enumerate() {
            let line = line.map_err(io)?;
            if line.trim().is_empty() {
                continue;
            }
            let row: Result<Vec<f64>, _> = line.split(',').map(|c| c.trim().parse()).collect();
            let row = row.map_err(|e| fmt(format!("line {}: {e}", n + 3)))?;
            if row.len() != COLUMNS.len() {
                return Err(fmt(format!(
                    "line {}: {} columns, expected {}",
                    n + 3,
                    row.len(),
                    COLUMNS.len()
                )));
            }
            samples.push(from_row(&row).map_err(|e| fmt(format!("line {}: {e}", n + 3)))?);
        }
        one_body_j2(&header, &mut samples);
        return Ok((header, samples));
    }
    let mut magic = [0u8; 8];
    input
        .read_exact(&mut magic)
        .map_err(|_| fmt("too short to be a sample file".into()))?;
    if &magic != MAGIC {
        return Err(fmt("not a j2lambert sample file (bad magic)".into()));
    }
    let mut len = [0u8; 4];
    input
        .read_exact(&mut len)
        .map_err(|_| fmt("truncated header".into()))?;
    let mut meta = vec![0u8; u32::from_le_bytes(len) as usize];
    input
        .read_exact(&mut meta)
        .map_err(|_| fmt("truncated header".into()))?;
    let header: SampleHeader =
        serde_json::from_slice(&meta).map_err(|e| fmt(format!("bad header: {e}")))?;
    let mut body = Vec::new();
    input.read_to_end(&mut body).map_err(io)?;
    let width = 8 * COLUMNS.len();
    if body.len() % width != 0 {
        return Err(fmt(format!(
            "truncated: {} bytes of rows is not a multiple of {width}",
            body.len()
        )));
    }
    let mut row = [0.0; 24];
    for (n, chunk) in body.chunks_exact(width).enumerate() {
        for (k, b) in chunk.chunks_exact(8).enumerate() {
            row[k] = f64::from_le_bytes(b.try_into().expect("8 bytes"));
        }
        samples.push(from_row(&row).map_err(|e| fmt(format!("sample {n}: {e}")))?);
    }
    one_body_j2(&header, &mut samples);
    Ok((header, samples))
}

/// A one-body file's samples have its body's J2 (older files hold 0 in that column).
fn one_body_j2(header: &SampleHeader, samples: &mut [Sample]) {
    if header.ranges.j2.is_none() {
        for s in samples {
            s.j2 = header.body.j2;
        }
    }
}
