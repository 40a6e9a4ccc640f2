//! `j2lambert batch` as a script sees it: streaming in input order, sharding, strict input,
//! output failures, and the memory and latency bars of issue 18.

use j2lambert::cli::batch::{MAX_LINE_BYTES, parse_line, process_line};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::rng::Rng;
use j2lambert::solve::{Method, SolveOptions};
use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const JUPITER_R_KM: f64 = 71492.0;
const JUPITER_MU: f64 = 1.26686534e8;
const GOOD: &str = r#"{"id":"g","body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":500000,"revs":0}"#;

/// The binary, with an empty user directory so that its model library is the built-in one.
fn j2l_cmd() -> Command {
    let home = std::env::temp_dir().join(format!("j2l-batch-home-{}", std::process::id()));
    std::fs::create_dir_all(&home).unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_j2lambert"));
    c.env("J2LAMBERT_HOME", home);
    c
}

fn j2l(args: &[&str]) -> Output {
    j2l_cmd().args(args).output().expect("binary runs")
}

/// Runs `batch` with `input` on standard input (written from a thread, as a pipe).
fn batch_stdin(input: Vec<u8>, args: &[&str]) -> Output {
    let mut child = j2l_cmd()
        .arg("batch")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs");
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

fn temp_file(name: &str, contents: &[u8]) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("j2lambert-{}-{name}", std::process::id()));
    std::fs::write(&path, contents).unwrap();
    path
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The output lines as JSON.
fn results(out: &Output) -> Vec<Value> {
    String::from_utf8(out.stdout.clone())
        .expect("output is UTF-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("each output line is JSON"))
        .collect()
}

/// A result without its timings, the one part that differs from run to run.
fn untimed(mut v: Value) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                m.remove("seconds");
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("array");
    assert_eq!(a.len(), 3);
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

fn norm(r: &[f64; 3]) -> f64 {
    r.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn position(rng: &mut Rng, scale: f64) -> [f64; 3] {
    let r = rng.range(2.0, 6.0) * scale;
    let th = rng.range(0.0, std::f64::consts::TAU);
    let z: f64 = rng.range(-0.2, 0.2);
    let c = (1.0 - z * z).sqrt();
    [r * c * th.cos(), r * c * th.sin(), r * z]
}

/// Line `i` of a mixed input: mostly quick Jupiter legs (some retrograde, some N = 1 on one
/// branch or both), and every kind of bad line, with a CRLF ending now and then.
fn mixed_line(rng: &mut Rng, i: usize) -> Vec<u8> {
    let mut line = match rng.below(20) {
        0 => Vec::new(),
        1 => br#"{"id":"#.to_vec(),
        2 => format!(r#"{{"id":{i},"body":"jupiter","prograd":false}}"#).into_bytes(),
        3 => format!(r#"{{"id":{i},"id":{i},"body":"jupiter"}}"#).into_bytes(),
        4 => format!(
            r#"{{"id":{i},"body":"jupiter","r0":[1e308,0,0],"rf":[0,7e5,0],"tof":5e5,"revs":0}}"#
        )
        .into_bytes(),
        5 => {
            let mut l = format!(r#"{{"id":"{i}"#).into_bytes();
            l.extend_from_slice(&[0xff, 0xfe]);
            l.extend_from_slice(br#"","body":"jupiter"}"#);
            l
        }
        _ => {
            let r0 = position(rng, JUPITER_R_KM);
            let rf = position(rng, JUPITER_R_KM);
            // Times of flight in units of the circular period at the mean radius: short arcs
            // for N = 0, and now and then an N = 1 leg (both branches, ~30 times dearer).
            let a = (norm(&r0) + norm(&rf)) / 2.0;
            let period = std::f64::consts::TAU * (a.powi(3) / JUPITER_MU).sqrt();
            let (revs, tof) = if rng.below(200) == 0 {
                (1, rng.range(1.4, 1.8) * period)
            } else {
                (0, rng.range(0.1, 0.45) * period)
            };
            let mut l = format!(
                r#"{{"id":"c{i}","body":"jupiter","r0":{r0:?},"rf":{rf:?},"tof":{tof},"revs":{revs}"#
            );
            if rng.below(5) == 0 {
                l += r#","prograde":false"#;
            }
            if revs == 1 && rng.below(2) == 0 {
                l += r#","branch":"right""#;
            }
            l.push('}');
            l.into_bytes()
        }
    };
    if rng.below(10) == 0 {
        line.push(b'\r');
    }
    line
}

fn mixed_input(seed: u64, lines: usize) -> Vec<u8> {
    let mut rng = Rng::new(seed);
    let mut input = Vec::new();
    for i in 0..lines {
        input.extend(mixed_line(&mut rng, i));
        input.push(b'\n');
    }
    input
}

/// What `batch` must print for `input`: each line solved alone, in order, through the same
/// per-line function the command uses, without the streaming around it.
fn expected(input: &[u8], method: Method) -> Vec<Value> {
    let lib = ModelLibrary::builtin();
    let opts = SolveOptions::default();
    let body = input.strip_suffix(b"\n").unwrap_or(input);
    body.split(|&b| b == b'\n')
        .enumerate()
        .map(|(k, l)| {
            let l = l.strip_suffix(b"\r").unwrap_or(l);
            let (out, _) = process_line(k as u64 + 1, l, method, &opts, &lib);
            untimed(serde_json::from_str(&out).unwrap())
        })
        .collect()
}

#[test]
fn streaming_output_equals_each_line_solved_alone_on_10000_lines() {
    // More lines than the window (4096), so that reading waits for writing.
    let input = mixed_input(11, 10_000);
    let want = expected(&input, Method::Fast);
    let path = temp_file("stream10k.jsonl", &input);
    let from_file = j2l(&[
        "batch",
        "--input",
        path.to_str().unwrap(),
        "--method",
        "fast",
        "--threads",
        "2",
    ]);
    std::fs::remove_file(&path).ok();
    let from_pipe = batch_stdin(input, &["--method", "fast", "--threads", "1"]);
    for out in [from_file, from_pipe] {
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        let got: Vec<Value> = results(&out).into_iter().map(untimed).collect();
        assert_eq!(got.len(), want.len());
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(g, w, "line {}", k + 1);
        }
        // Both kinds are there, in input order (ids c<i> of the legs increase).
        let solved = got.iter().filter(|r| r["solutions"].is_array()).count();
        assert!(solved > 5000 && solved < 10_000, "{solved} lines solved");
        let ids: Vec<usize> = got
            .iter()
            .filter_map(|r| r["id"].as_str()?.strip_prefix('c')?.parse().ok())
            .collect();
        assert!(ids.windows(2).all(|w| w[0] < w[1]));
    }
}

#[test]
fn order_is_kept_when_later_lines_finish_first() {
    // A 2-revolution leg (both branches) ahead of many instant error lines.
    let slow = r#"{"id":"slow","body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":5000000,"revs":2}"#;
    let mut input = format!("{slow}\n");
    for i in 0..200 {
        input += &format!("{{\"id\":{i}}}\n");
    }
    input += GOOD;
    input.push('\n');
    let out = batch_stdin(input.into_bytes(), &["--method", "hl", "--threads", "2"]);
    let r = results(&out);
    assert_eq!(r.len(), 202, "{}", stderr(&out));
    assert_eq!(r[0]["id"], "slow");
    assert_eq!(r[0]["solutions"].as_array().unwrap().len(), 2);
    for (i, line) in r[1..201].iter().enumerate() {
        assert_eq!(line["id"], i);
        assert_eq!(
            line["error"],
            format!(
                "line {}: field body: missing (a built-in name, or give mu, radius and j2 for a \
                 custom body)",
                i + 2
            )
        );
    }
    assert_eq!(r[201]["solutions"][0]["converged"], true);
}

#[test]
fn shards_partition_the_lines_and_merge_back_in_order() {
    let input = mixed_input(5, 301);
    let path = temp_file("shards.jsonl", &input);
    let run = |shard: &str| {
        let out = j2l(&[
            "batch",
            "--input",
            path.to_str().unwrap(),
            "--method",
            "fast",
            "--shard",
            shard,
        ]);
        assert_ne!(out.status.code(), Some(2), "{}", stderr(&out));
        results(&out).into_iter().map(untimed).collect::<Vec<_>>()
    };
    let whole = run("0/1");
    assert_eq!(whole, expected(&input, Method::Fast));
    let shards: Vec<Vec<Value>> = (0..3).map(|k| run(&format!("{k}/3"))).collect();
    assert_eq!(
        shards.iter().map(Vec::len).collect::<Vec<_>>(),
        [101, 100, 100]
    );
    // Shard k holds lines k, k + 3, ...: taking one line of each in turn (what `paste -d
    // '\n'` does) gives the whole batch back, error lines numbered as in the whole file.
    let mut merged = Vec::new();
    for row in 0..101 {
        for s in &shards {
            if let Some(r) = s.get(row) {
                merged.push(r.clone());
            }
        }
    }
    assert_eq!(merged, whole);
    std::fs::remove_file(&path).ok();

    for (shard, what) in [
        (
            "3/3",
            "shard index K = 3 must be below the shard count N = 3",
        ),
        ("0/0", "shard count N must be at least 1, got 0"),
        ("1", "expected K/N"),
        ("x/2", "shard index K = 'x' is not a non-negative integer"),
    ] {
        let out = batch_stdin(GOOD.into(), &["--method", "fast", "--shard", shard]);
        assert_eq!(out.status.code(), Some(2), "{shard}");
        assert!(stderr(&out).contains(what), "{shard}: {}", stderr(&out));
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn strict_input_names_unknown_and_repeated_keys_and_values_out_of_range() {
    let leg = r#""body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":500000,"revs":0"#;
    let cases: Vec<(String, &str)> = vec![
        (
            format!(r#"{{"id":1,{leg},"prograd":false}}"#),
            r#"line 1: unknown field "prograd" (did you mean prograde?); a batch line has the fields id, body, mu, radius, j2, r0, rf, tof, revs, branch, prograde, normal, min_radius_km"#,
        ),
        (
            format!(r#"{{"id":2,{leg},"note":"x"}}"#),
            r#"line 2: unknown field "note"; a batch line"#,
        ),
        (
            format!(r#"{{"id":3,{leg},"r0":[1,2,3]}}"#),
            "line 3: field r0: given twice (a key may appear once in a line)",
        ),
        (
            r#"{"id":4,"body":"jupiter","r0":[1e308,0,0],"rf":[0,700000,0],"tof":500000,"revs":0}"#
                .into(),
            "line 4: field r0: out of range: |r0| must be at most 1e12 km, got [1e+308,0,0]",
        ),
        (
            r#"{"id":5,"body":"jupiter","r0":[700000,0,0],"rf":[0,-2e12,0],"tof":500000,"revs":0}"#
                .into(),
            "line 5: field rf: out of range: |rf| must be at most 1e12 km",
        ),
        (
            r#"{"id":6,"body":"jupiter","r0":[700000,0,1],"rf":[0,700000,0],"tof":1e13,"revs":0}"#
                .into(),
            "line 6: field tof: out of range: must be at most 1e12 s, got 10000000000000",
        ),
        (
            format!(r#"{{"id":7,{leg},"normal":[1e300,1e300,0]}}"#),
            "line 7: field normal: out of range",
        ),
        (
            "[1,2,3]".into(),
            "line 8: expected a JSON object, got [1,2,3]",
        ),
        (
            format!(r#"{{"id":9,{leg},"revs":1}}"#),
            "line 9: field revs: given twice",
        ),
    ];
    let mut input = String::new();
    for (line, _) in &cases {
        input += line;
        input.push('\n');
    }
    // The retrograde solution is still there for the key spelt right.
    input += &format!("{{\"id\":\"r\",{leg},\"prograde\":false}}\n");
    let out = batch_stdin(input.into_bytes(), &["--method", "fast"]);
    assert_eq!(out.status.code(), Some(1));
    let r = results(&out);
    assert_eq!(r.len(), cases.len() + 1);
    for (k, ((_, what), got)) in cases.iter().zip(&r).enumerate() {
        let e = got["error"].as_str().unwrap_or_else(|| panic!("{got}"));
        assert!(e.starts_with(what), "{e}\nwanted: {what}");
        // Even a line refused for its keys keeps its id (for merging shards by id).
        if k != 7 {
            assert_eq!(got["id"], k + 1, "{got}");
        }
    }
    let retro = &r[cases.len()]["solutions"][0];
    assert_eq!(retro["converged"], true);
    assert_eq!(retro["reached"]["direction"], "retrograde");
}

#[test]
fn an_invalid_utf8_line_is_named_and_the_rest_processed() {
    let mut input = format!("{GOOD}\n").into_bytes();
    input.extend_from_slice(b"{\"id\xff\":1}\n");
    input.extend_from_slice(format!("{GOOD}\n").as_bytes());
    let out = batch_stdin(input, &["--method", "fast"]);
    assert_eq!(out.status.code(), Some(1));
    let r = results(&out);
    assert_eq!(r.len(), 3);
    assert_eq!(
        r[1]["error"],
        "line 2: not valid UTF-8 at byte column 5 (a batch line is UTF-8 JSON)"
    );
    assert!(r[1]["id"].is_null());
    assert_eq!(r[0]["solutions"][0]["converged"], true);
    assert_eq!(r[2]["solutions"][0]["converged"], true);
}

#[test]
fn a_line_over_the_limit_is_an_error_and_the_rest_processed() {
    let long = format!(r#"{{"id":"{}"}}"#, "x".repeat(MAX_LINE_BYTES));
    let input = format!("{GOOD}\n{long}\n{GOOD}");
    let out = batch_stdin(input.into_bytes(), &["--method", "fast"]);
    assert_eq!(out.status.code(), Some(1));
    let r = results(&out);
    assert_eq!(r.len(), 3);
    let e = r[1]["error"].as_str().unwrap();
    assert!(
        e.starts_with(&format!(
            "line 2: too long: {} bytes, over the limit of {MAX_LINE_BYTES} bytes",
            long.len()
        )),
        "{e}"
    );
    // The last line has no newline and is still a line.
    assert_eq!(r[2]["solutions"][0]["converged"], true);
}

/// Waits for a child that should end by itself, killing it after `limit` (a hang guard, not
/// a timing bar).
fn wait_or_kill(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if t0.elapsed() > limit {
            child.kill().unwrap();
            panic!("the batch did not stop within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_closed_or_full_stdout_stops_the_batch_with_exit_1() {
    // Standard input stays open: the batch must stop on the failed write, not at its end.
    for full in [false, true] {
        let stdout = if full {
            Stdio::from(std::fs::File::create("/dev/full").unwrap())
        } else {
            Stdio::piped()
        };
        let mut child = j2l_cmd()
            .args(["batch", "--method", "fast"])
            .stdin(Stdio::piped())
            .stdout(stdout)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let mut stdin = child.stdin.take().unwrap();
        stdin
            .write_all(format!("{GOOD}\n{GOOD}\n").as_bytes())
            .unwrap();
        stdin.flush().unwrap();
        let status = wait_or_kill(&mut child, Duration::from_secs(60));
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        drop(stdin);
        assert_eq!(status.code(), Some(1), "{err}");
        let why = if full {
            "No space left on device"
        } else {
            "Broken pipe"
        };
        assert!(
            err.contains("error: cannot write the results to standard output: ")
                && err.contains(why)
                && err.contains("stopped after writing 0 line(s)"),
            "{err}"
        );
    }
}

#[test]
fn threads_beyond_four_per_core_and_zero_are_bad_input() {
    let cores = std::thread::available_parallelism().unwrap().get();
    let too_many = (cores * 4 + 1).to_string();
    let out = batch_stdin(GOOD.into(), &["--method", "fast", "--threads", &too_many]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains(&format!(
            "--threads {too_many} is more than 4 per core of this machine's {cores} core(s) (at \
             most {})",
            cores * 4
        )),
        "{}",
        stderr(&out)
    );
    let out = batch_stdin(GOOD.into(), &["--method", "fast", "--threads", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--threads must be at least 1, got 0"));
    let most = (cores * 4).to_string();
    let out = batch_stdin(GOOD.into(), &["--method", "fast", "--threads", &most]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

/// A random JSON value of depth at most `depth`, numbers of every size.
fn random_value(rng: &mut Rng, depth: u32) -> Value {
    match rng.below(if depth == 0 { 5 } else { 7 }) {
        0 => Value::Null,
        1 => Value::Bool(rng.below(2) == 0),
        2 => {
            let x = rng.normal() * 10f64.powi(rng.below(40) as i32 * 8 - 160);
            serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
        }
        3 => Value::from(rng.next_u64() as i64 >> rng.below(64)),
        4 => Value::String(
            ["jupiter", "left", "right", "both", "single", "", "é\u{0}"][rng.below(7) as usize]
                .into(),
        ),
        5 => Value::Array(
            (0..rng.below(5))
                .map(|_| random_value(rng, depth - 1))
                .collect(),
        ),
        _ => Value::Object(
            (0..rng.below(4))
                .map(|k| (format!("k{k}"), random_value(rng, depth - 1)))
                .collect(),
        ),
    }
}

/// A random batch line: raw bytes, or an object whose fields are each sometimes left out,
/// sometimes of the right kind and sometimes anything, with unknown and repeated keys now and
/// then, and now and then cut short.
fn random_line(rng: &mut Rng) -> Vec<u8> {
    if rng.below(4) == 0 {
        return (0..rng.below(80))
            .map(|_| rng.below(256) as u8)
            .filter(|&b| b != b'\n')
            .collect();
    }
    let mut parts = Vec::new();
    for key in j2lambert::cli::batch::FIELDS {
        let required = ["body", "r0", "rf", "tof", "revs"].contains(&key);
        // A custom body's constants are rare, so most lines still name a body.
        let custom = ["mu", "radius", "j2"].contains(&key);
        if rng.below(20)
            >= if required {
                19
            } else if custom {
                2
            } else {
                6
            }
        {
            continue;
        }
        let value = if rng.below(8) == 0 {
            random_value(rng, 3)
        } else {
            match key {
                "r0" | "rf" | "normal" => {
                    let scale = JUPITER_R_KM * 10f64.powi(rng.below(3) as i32);
                    Value::from(position(rng, scale).to_vec())
                }
                "tof" => Value::from(rng.range(-1e4, 3e6)),
                "revs" => Value::from(rng.below(4) * rng.below(8)),
                "body" => Value::from(["jupiter", "Saturn", "vulcan"][rng.below(3) as usize]),
                "branch" => {
                    Value::from(["left", "right", "both", "single", "up"][rng.below(5) as usize])
                }
                "prograde" => Value::from(rng.below(2) == 0),
                "min_radius_km" => Value::from(rng.range(0.0, 3e5)),
                "mu" => Value::from(rng.range(-1e3, 2e8)),
                "radius" => Value::from(rng.range(-1e3, 8e4)),
                "j2" => Value::from(rng.range(-0.01, 0.06)),
                _ => random_value(rng, 2),
            }
        };
        parts.push(format!("{}:{value}", Value::from(key)));
    }
    if rng.below(10) == 0 {
        parts.push(format!(r#""prograd":{}"#, random_value(rng, 1)));
    }
    if rng.below(10) == 0 && !parts.is_empty() {
        let again = parts[rng.below(parts.len() as u64) as usize].clone();
        parts.push(again);
    }
    rng.shuffle(&mut parts);
    let mut line = format!("{{{}}}", parts.join(",")).into_bytes();
    if rng.below(10) == 0 {
        let cut = rng.below(line.len() as u64 + 1) as usize;
        line.truncate(cut);
    }
    line
}

#[test]
fn fuzzed_lines_never_panic_and_each_gets_an_error_or_a_result() {
    let mut rng = Rng::new(2024);
    let lines: Vec<Vec<u8>> = (0..4000).map(|_| random_line(&mut rng)).collect();
    let mut parsed = 0;
    for line in &lines {
        match parse_line(line) {
            Ok(case) => {
                parsed += 1;
                assert!(!case.legs.is_empty());
                for leg in &case.legs {
                    leg.validate().unwrap();
                }
            }
            Err((_, e)) => assert!(!e.is_empty()),
        }
    }
    eprintln!("{parsed} of {} random lines made legs", lines.len());
    // Enough of each kind to matter: a fuzzer whose lines all fail to parse tests little.
    assert!(parsed > 100, "only {parsed} random lines made a leg");
    let mut input = lines.join(&b'\n');
    input.push(b'\n');
    // A short iteration cap: the point is the parsing, not the solving.
    let out = batch_stdin(input, &["--method", "hl", "--max-iterations", "2"]);
    let err = stderr(&out);
    assert!(!err.contains("panicked"), "{err}");
    assert!(matches!(out.status.code(), Some(0 | 1)), "{err}");
    let r = results(&out);
    assert_eq!(r.len(), lines.len());
    for (k, line) in r.iter().enumerate() {
        match (&line["error"], &line["solutions"]) {
            (Value::String(e), Value::Null) => {
                assert!(e.starts_with(&format!("line {}: ", k + 1)), "{e}")
            }
            (Value::Null, Value::Array(s)) => assert!(!s.is_empty()),
            _ => panic!("line {}: neither an error nor a result: {line}", k + 1),
        }
    }
}

/// VmHWM (peak resident set) of a running process, in kB.
fn peak_rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let line = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .expect("VmHWM in /proc/PID/status");
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn a_million_lines_from_a_pipe_peak_below_100_mb() {
    const LINES: usize = 1_000_000;
    let mut child = j2l_cmd()
        .args(["batch", "--method", "fast"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        // Cheap lines (a missing field), with a real leg every 1000th.
        let mut chunk = String::new();
        for i in 0..LINES {
            if i % 1000 == 0 {
                chunk += GOOD;
            } else {
                chunk += &format!("{{\"id\":{i},\"body\":\"jupiter\"}}");
            }
            chunk.push('\n');
            if chunk.len() > 1 << 16 {
                stdin.write_all(chunk.as_bytes()).unwrap();
                chunk.clear();
            }
        }
        stdin.write_all(chunk.as_bytes()).unwrap();
        // Kept open until the peak is read: the batch cannot end (and lose its /proc entry)
        // before.
        stdin
    });
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let (mut n, mut solved) = (0, 0);
    let mut line = String::new();
    while n < LINES && out.read_line(&mut line).unwrap() > 0 {
        solved += usize::from(line.contains("\"converged\":true"));
        n += 1;
        line.clear();
    }
    assert_eq!(n, LINES);
    assert_eq!(solved, LINES / 1000);
    let peak_kb = peak_rss_kb(pid);
    drop(writer.join().unwrap());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(1));
    eprintln!("1,000,000 lines from a pipe: peak RSS {peak_kb} kB");
    assert!(peak_kb < 100 * 1024, "peak RSS {peak_kb} kB");
}

#[test]
fn an_endless_line_is_read_in_bounded_memory() {
    // /dev/zero is one line that never ends: it is consumed, never held.
    let mut child = j2l_cmd()
        .args(["batch", "--method", "fast", "--input", "/dev/zero"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let peak_kb = peak_rss_kb(child.id());
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(peak_kb < 100 * 1024, "peak RSS {peak_kb} kB");
}

#[test]
fn the_first_result_comes_within_1_s_of_the_first_line() {
    let mut child = j2l_cmd()
        .args(["batch", "--method", "fast"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let (tx, rx) = mpsc::channel();
    let stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if tx.send(line.unwrap()).is_err() {
                break;
            }
        }
    });
    let t0 = Instant::now();
    stdin.write_all(format!("{GOOD}\n").as_bytes()).unwrap();
    stdin.flush().unwrap();
    // The pipe stays open: the result must not wait for the end of input.
    let first = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("a first result");
    let latency = t0.elapsed();
    let r: Value = serde_json::from_str(&first).unwrap();
    assert_eq!(r["solutions"][0]["converged"], true, "{r}");
    vec3(&r["solutions"][0]["v0"]);
    eprintln!("first result after {latency:?}");
    assert!(latency < Duration::from_secs(1), "{latency:?}");
    // A second line is answered too, then the end of input ends the batch.
    stdin.write_all(b"{}\n").unwrap();
    stdin.flush().unwrap();
    let second = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("a second result");
    assert!(second.contains("line 2: field body: missing"), "{second}");
    drop(stdin);
    assert_eq!(
        wait_or_kill(&mut child, Duration::from_secs(30)).code(),
        Some(1)
    );
    reader.join().unwrap();
}

// The tests below were in tests/cli.rs before batch streamed; the first one's input had an
// unknown key, which strict input now refuses (line 15 here).

#[test]
fn batch_keeps_order_and_reports_bad_lines() {
    let good0 = r#"{"id":"g0","body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":500000,"revs":0}"#;
    let good2 = r#"{"id":"g2","body":"Jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":5000000,"revs":2}"#;
    let good2l = r#"{"id":7,"body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":5000000,"revs":2,"branch":"left","prograde":true}"#;
    let degenerate_ok = r#"{"id":"d1","body":"jupiter","r0":[700000,0,0],"rf":[-500000,0,0],"tof":500000,"revs":0,"normal":[0,0,1]}"#;
    let lines = [
        (good0, None),
        (r#"{"id":"j","body":"jupiter""#, Some("not valid JSON")),
        (
            r#"{"id":"m","body":"jupiter","r0":[700000,0,1],"rf":[0,700000,0],"revs":0}"#,
            Some("field tof: missing"),
        ),
        (
            r#"{"id":"t","body":"jupiter","r0":[700000,0,1],"rf":[0,700000,0],"tof":-5,"revs":0}"#,
            Some("field tof"),
        ),
        (good2, None),
        (
            r#"{"id":"b","body":"vulcan","r0":[700000,0,1],"rf":[0,700000,0],"tof":5,"revs":0}"#,
            Some("field body"),
        ),
        (
            r#"{"id":"i","body":"jupiter","r0":[7000,0,1],"rf":[0,700000,0],"tof":500,"revs":0}"#,
            Some("field r0"),
        ),
        (
            r#"{"id":"n","body":"jupiter","r0":[700000,0,0],"rf":[-500000,0,0],"tof":500000,"revs":0}"#,
            Some("normal"),
        ),
        (
            r#"{"id":"f","body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":500000,"revs":5}"#,
            Some("minimum time of flight"),
        ),
        (
            r#"{"id":"x","body":"jupiter","r0":[1e999,0,0],"rf":[0,700000,0],"tof":500,"revs":0}"#,
            Some("line 10"),
        ),
        (
            r#"{"id":"v","body":"jupiter","r0":[700000,"a",0],"rf":[0,700000,0],"tof":500,"revs":0}"#,
            Some("field r0: must be an array of 3 finite numbers"),
        ),
        ("", Some("empty line")),
        (good2l, None),
        (degenerate_ok, None),
        (
            r#"{"id":"g0","body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"tof":500000,"revs":0,"note":"no longer ignored"}"#,
            Some(r#"unknown field "note""#),
        ),
    ];
    let input: String = lines.iter().map(|(l, _)| format!("{l}\n")).collect();
    let path = temp_file("batch.jsonl", input.as_bytes());
    for threads in ["1", "2"] {
        let out = j2l(&[
            "batch",
            "--input",
            path.to_str().unwrap(),
            "--method",
            "hl",
            "--threads",
            threads,
        ]);
        // Bad lines: exit 1, every line still written.
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("11 of 15 line(s) not solved: 11 failed, 0 did not converge"),
            "{err}"
        );
        let results = results(&out);
        assert_eq!(results.len(), lines.len());
        for (k, ((line, want_err), r)) in lines.iter().zip(&results).enumerate() {
            match want_err {
                Some(what) => {
                    let e = r["error"]
                        .as_str()
                        .unwrap_or_else(|| panic!("line {k}: {r}"));
                    assert!(
                        e.starts_with(&format!("line {}: ", k + 1)) && e.contains(what),
                        "line {}: {e}",
                        k + 1
                    );
                }
                None => {
                    let input: Value = serde_json::from_str(line).unwrap();
                    assert_eq!(r["id"], input["id"]);
                    assert_eq!(r["method"], "hl");
                    let sols = r["solutions"].as_array().unwrap();
                    let want = if input["revs"] == 0 || input.get("branch").is_some() {
                        1
                    } else {
                        2
                    };
                    assert_eq!(sols.len(), want, "{r}");
                    for s in sols {
                        assert_eq!(s["converged"], true, "{s}");
                        for key in ["v0", "vf", "kepler_v0", "guess_v0"] {
                            vec3(&s[key]);
                        }
                        assert!(s["miss_km"].as_f64().unwrap() < 1e-3);
                        assert!(s["iterations"].is_u64() && s["propagations"].is_u64());
                        assert!(s["seconds"].as_f64().unwrap() > 0.0);
                    }
                }
            }
        }
        // Ids of erroneous lines are kept when known, null when not.
        assert_eq!(results[2]["id"], "m");
        assert!(results[1]["id"].is_null());
        assert_eq!(results[12]["id"], 7);
    }
    std::fs::remove_file(&path).ok();
}

#[test]
fn batch_fails_only_on_unusable_arguments() {
    // An unreadable input file is bad input (2), and the OS says why.
    let out = j2l(&[
        "batch",
        "--input",
        "/nonexistent/j2lambert/cases.jsonl",
        "--method",
        "sn",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains(
            "error: cannot read input file '/nonexistent/j2lambert/cases.jsonl': No such file or \
             directory"
        ),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    // So is one that opens but cannot be read at all.
    let dir = std::env::temp_dir();
    let out = j2l(&["batch", "--input", dir.to_str().unwrap(), "--method", "sn"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("Is a directory"), "{}", stderr(&out));

    let path = temp_file("one.jsonl", b"{}\n");
    let out = j2l(&[
        "batch",
        "--input",
        path.to_str().unwrap(),
        "--method",
        "bogus",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = j2l(&["batch", "--input", path.to_str().unwrap(), "--method", "sn"]);
    assert_eq!(out.status.code(), Some(1));
    let line: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(line["id"].is_null());
    assert!(
        line["error"]
            .as_str()
            .unwrap()
            .contains("line 1: field body: missing")
    );
    std::fs::remove_file(&path).ok();
}

#[test]
fn batch_exit_status_is_1_when_a_line_is_not_solved_and_every_line_is_written() {
    let bad = r#"{"id":"b","body":"jupiter","r0":[700000,100000,20000],"rf":[-500000,900000,-60000],"revs":0}"#;
    let run = |input: String, extra: &[&str]| {
        let mut args = vec!["--method", "sn"];
        args.extend_from_slice(extra);
        let out = batch_stdin(input.into_bytes(), &args);
        let lines = results(&out);
        (out, lines)
    };
    let (out, lines) = run(format!("{GOOD}\n{GOOD}\n"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(lines.len(), 2);

    // One bad line: exit 1, the good lines around it still solved and written in order.
    let (out, lines) = run(format!("{GOOD}\n{bad}\n{GOOD}\n"), &[]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("1 of 3 line(s) not solved: 1 failed"), "{err}");
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0]["solutions"][0]["converged"], true);
    assert!(
        lines[1]["error"]
            .as_str()
            .unwrap()
            .contains("line 2: field tof: missing")
    );
    assert_eq!(lines[2]["solutions"][0]["converged"], true);

    // A line whose solve did not converge counts as not solved too.
    let (out, lines) = run(
        format!("{GOOD}\n"),
        &["--max-iterations", "1", "--tol-km", "1e-9"],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("1 did not converge"), "{err}");
    assert_eq!(lines[0]["solutions"][0]["converged"], false);
}
