//! Input and output that lose nothing (issue 18): safe writes of every report, export and
//! save (devices, FIFOs, directories and dangling links refused, planted links at guessable
//! names ignored, permissions kept, a failed write leaving the old file byte-identical), the
//! model library's limits and notes, and the TUI restoring the terminal on a signal.

#![cfg(unix)]

use j2lambert::atomic_file::{WriteError, check_target, write_atomic};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::model_file::MAX_MODEL_FILE_BYTES;
use std::os::unix::fs::{FileTypeExt, PermissionsExt, symlink};
use std::path::Path;
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_j2lambert");

/// The binary with a private, empty user data directory.
fn j2l(home: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env("J2LAMBERT_HOME", home)
        .current_dir(home)
        .output()
        .expect("binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn mkfifo(path: &Path) {
    let st = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(st.success(), "mkfifo {}", path.display());
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn mode(path: &Path) -> u32 {
    std::fs::metadata(path).unwrap().permissions().mode() & 0o7777
}

#[test]
fn a_fifo_is_refused_and_stays_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.json");
    mkfifo(&fifo);
    let e = write_atomic(&fifo, b"x").unwrap_err();
    assert!(matches!(e, WriteError::NotAFile { .. }), "{e}");
    assert!(e.to_string().contains("FIFO"), "{e}");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(names_in(dir.path()), ["pipe.json"]);
}

#[test]
fn a_device_is_refused() {
    // check_target only: a regression must not get the chance to replace /dev/null.
    let e = check_target(Path::new("/dev/null")).unwrap_err();
    assert!(e.to_string().contains("character device"), "{e}");
}

#[test]
fn a_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("out.json");
    std::fs::create_dir(&sub).unwrap();
    let e = write_atomic(&sub, b"x").unwrap_err();
    assert!(e.to_string().contains("a directory"), "{e}");
    assert!(sub.is_dir());
    assert_eq!(names_in(dir.path()), ["out.json"]);
}

/// The old implementation wrote `.NAME.tmp-PID` with File::create, which follows a link
/// planted there: the victim would have been overwritten and then the link renamed away.
#[test]
fn a_link_planted_at_a_guessable_temporary_name_has_no_effect() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let target = dir.path().join("report.json");
    let planted = dir
        .path()
        .join(format!(".report.json.tmp-{}", std::process::id()));
    symlink(&victim, &planted).unwrap();
    write_atomic(&target, b"new report").unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(std::fs::read_link(&planted).unwrap(), victim);
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "new report");
    assert_eq!(
        names_in(dir.path()),
        [
            ".report.json.tmp-".to_string() + &std::process::id().to_string(),
            "report.json".into(),
            "victim".into()
        ]
    );
}

#[test]
fn permissions_are_kept_and_a_new_file_gets_the_usual_ones() {
    let dir = tempfile::tempdir().unwrap();
    for m in [0o600, 0o640, 0o604] {
        let p = dir.path().join(format!("f{m:o}"));
        std::fs::write(&p, "old").unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(m)).unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(mode(&p), m, "{}", p.display());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    }
    // A new file: what File::create gives under this umask.
    let plain = dir.path().join("plain");
    std::fs::File::create(&plain).unwrap();
    let new = dir.path().join("new");
    write_atomic(&new, b"x").unwrap();
    assert_eq!(mode(&new), mode(&plain));
}

#[test]
fn a_symbolic_link_is_written_through_and_kept_and_a_dangling_one_refused() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.toml");
    std::fs::write(&real, "old").unwrap();
    std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o600)).unwrap();
    let link = dir.path().join("link.toml");
    symlink("real.toml", &link).unwrap();
    write_atomic(&link, b"new").unwrap();
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
    assert_eq!(mode(&real), 0o600);

    let dangling = dir.path().join("dangling.toml");
    symlink("nowhere/else.toml", &dangling).unwrap();
    let e = write_atomic(&dangling, b"x").unwrap_err();
    assert!(matches!(e, WriteError::DanglingLink { .. }), "{e}");
    assert!(e.to_string().contains("nowhere/else.toml"), "{e}");
    assert!(!dir.path().join("nowhere").exists());
    // A link to a FIFO is refused like the FIFO.
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    let to_fifo = dir.path().join("to-fifo");
    symlink(&fifo, &to_fifo).unwrap();
    assert!(matches!(
        write_atomic(&to_fifo, b"x").unwrap_err(),
        WriteError::NotAFile { .. }
    ));
}

/// `run` and `bench` refuse a bad --json / --csv before their work: exit status 2, the
/// flag and the path named.
#[test]
fn run_and_bench_refuse_a_fifo_or_a_directory_before_working() {
    let home = tempfile::tempdir().unwrap();
    mkfifo(&home.path().join("pipe"));
    std::fs::create_dir(home.path().join("folder")).unwrap();
    let cases: [&[&str]; 4] = [
        &["run", "earth-rendezvous", "--json", "pipe"],
        &["run", "earth-rendezvous", "--csv", "folder"],
        &[
            "bench",
            "--revs",
            "0..=0",
            "--cases-per-rev",
            "1",
            "--json",
            "folder",
        ],
        &[
            "bench",
            "--revs",
            "0..=0",
            "--cases-per-rev",
            "1",
            "--csv",
            "pipe",
        ],
    ];
    for args in cases {
        let out = j2l(home.path(), args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        let (flag, path) = (args[args.len() - 2], args[args.len() - 1]);
        assert!(
            err.contains(&format!("{flag} {path}: cannot write the file: it is a")),
            "{args:?}: {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}: nothing was done");
    }
}

/// A write that runs out of space (here a 1-block file-size limit) fails with exit status 1
/// and the error, leaves the old file byte-identical and no temporary file behind.
#[test]
fn a_write_past_a_file_size_limit_keeps_the_old_file() {
    let home = tempfile::tempdir().unwrap();
    let old: Vec<u8> = (0..=255u8).cycle().take(300).collect();
    let cases: [(&str, &[&str]); 3] = [
        (
            "tour.json",
            &[
                "run",
                "earth-rendezvous",
                "--method",
                "fast",
                "--json",
                "tour.json",
            ],
        ),
        (
            "tour.csv",
            &["run", "jovian-tour", "--method", "all", "--csv", "tour.csv"],
        ),
        (
            "s.bin",
            &[
                "samples", "--body", "jupiter", "--count", "200", "--seed", "1", "--out", "s.bin",
            ],
        ),
    ];
    for (file, args) in cases {
        let path = home.path().join(file);
        std::fs::write(&path, &old).unwrap();
        let out = Command::new("sh")
            .arg("-c")
            .arg(r#"ulimit -f 1 && exec "$0" "$@""#)
            .arg(BIN)
            .args(args)
            .env("J2LAMBERT_HOME", home.path())
            .current_dir(home.path())
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(file) && err.contains("File too large"),
            "{args:?}: {err}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), old, "{file} changed");
        let mut left = names_in(home.path());
        left.retain(|n| n.starts_with('.'));
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
    // Without the limit the same command replaces the file.
    let out = j2l(
        home.path(),
        &[
            "run",
            "earth-rendezvous",
            "--method",
            "fast",
            "--json",
            "tour.json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(home.path().join("tour.json")).unwrap()).unwrap();
    assert_eq!(j["body"], "earth");
}

/// The TUI's save (`s`) and the scenario save go through the same writer.
#[test]
fn a_scenario_save_refuses_a_fifo_and_keeps_permissions() {
    let text = j2lambert::scenario::shipped::find("jovian-tour").unwrap();
    let loaded = j2lambert::scenario::Scenario::parse(text, "jovian-tour").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("tour.toml");
    mkfifo(&fifo);
    let e = loaded.scenario.save(&fifo).unwrap_err().to_string();
    assert!(
        e.contains("cannot write scenario") && e.contains("FIFO"),
        "{e}"
    );
    let private = dir.path().join("private.toml");
    std::fs::write(&private, "old").unwrap();
    std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
    loaded.scenario.save(&private).unwrap();
    assert_eq!(mode(&private), 0o600);
    let again = j2lambert::scenario::Scenario::load(&private).unwrap();
    assert_eq!(again.scenario, loaded.scenario);
}

/// A model save checks both targets before writing either.
#[test]
fn a_model_save_with_a_refused_target_writes_neither_file() {
    let lib = ModelLibrary::builtin();
    let model = &lib.get("jupiter").unwrap().guess.model;
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("jupiter.json")).unwrap();
    let e = model.save(dir.path(), "jupiter").unwrap_err().to_string();
    assert!(
        e.contains("jupiter.json") && e.contains("a directory"),
        "{e}"
    );
    assert_eq!(names_in(dir.path()), ["jupiter.json"]);
}

#[test]
fn a_models_path_that_is_missing_or_not_a_directory_is_a_usage_error() {
    let home = tempfile::tempdir().unwrap();
    std::fs::write(home.path().join("file"), "x").unwrap();
    for (path, why) in [
        ("no-such-dir", "does not exist"),
        ("file", "is not a directory"),
    ] {
        for args in [
            vec!["models", "--models", path],
            vec!["run", "earth-rendezvous", "--models", path],
        ] {
            let out = j2l(home.path(), &args);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.contains("--models") && err.contains(path) && err.contains(why),
                "{err}"
            );
        }
    }
}

/// A sparse file one byte over the limit: refused on its length, named, and the built-in
/// model used instead.
#[test]
fn a_model_file_above_the_size_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let st = dir.path().join("jupiter.safetensors");
    std::fs::File::create(&st)
        .unwrap()
        .set_len(MAX_MODEL_FILE_BYTES + 1)
        .unwrap();
    std::fs::copy("models/jupiter.json", dir.path().join("jupiter.json")).unwrap();
    let lib = ModelLibrary::load(&[dir.path().to_path_buf()]);
    assert_eq!(lib.problems.len(), 1, "{:?}", lib.problems);
    let p = &lib.problems[0];
    assert!(
        p.contains("jupiter.safetensors") && p.contains("67108865 bytes"),
        "{p}"
    );
    assert_eq!(lib.get("jupiter").unwrap().source.to_string(), "built-in");
    assert_eq!(
        lib.fallbacks(),
        [format!("{p}; using the built-in model for jupiter")]
    );
}

/// A broken model file: `run` says once on stderr that the built-in model stands in, however
/// many legs use it; `models` lists the problem on stdout instead.
#[test]
fn the_fallback_to_a_built_in_model_is_said_once() {
    let home = tempfile::tempdir().unwrap();
    let models = home.path().join("mine");
    std::fs::create_dir(&models).unwrap();
    std::fs::write(models.join("jupiter.safetensors"), b"nope").unwrap();
    std::fs::write(models.join("jupiter.json"), b"{}").unwrap();
    let dir = models.to_str().unwrap();
    let out = j2l(
        home.path(),
        &["run", "jovian-tour", "--method", "dnn", "--models", dir],
    );
    let err = stderr(&out);
    let note = "using the built-in model for jupiter";
    assert_eq!(err.matches(note).count(), 1, "{err}");
    assert!(err.contains("mine/jupiter."), "{err}");
    let legs = String::from_utf8_lossy(&out.stdout)
        .matches(" dnn ")
        .count();
    assert!(
        legs > 1,
        "several legs used the model:\n{}",
        String::from_utf8_lossy(&out.stdout)
    );

    let out = j2l(home.path(), &["models", "--models", dir]);
    assert_eq!(out.status.code(), Some(1));
    assert!(!stderr(&out).contains(note), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("mine/jupiter."));
}

/// The TUI under a pseudo-terminal (`script`), killed by each signal: the terminal's settings
/// are as before (raw mode off), the screen sequences that undo the setup were written after
/// it, and the process ended by the signal (status 128 + signal).
#[test]
fn the_tui_restores_the_terminal_on_each_terminating_signal() {
    for (name, number) in [("TERM", 15), ("HUP", 1), ("INT", 2), ("QUIT", 3)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // stty works on the pseudo-terminal; the TUI reads it through /dev/tty (a background
        // job's stdin is /dev/null); `ulimit -c 0`: no core file for SIGQUIT.
        let inner = format!(
            "ulimit -c 0; stty cols 100 rows 30; stty -g > before\n\
             '{BIN}' tui </dev/tty &\necho $! > pid\nwait $!\necho $? > status\n\
             stty -g > after\n"
        );
        std::fs::write(d.join("inner.sh"), inner).unwrap();
        let mut script = Command::new("script")
            .args(["-qfec", "sh inner.sh", "typescript"])
            .current_dir(d)
            .env("J2LAMBERT_HOME", d)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("script (util-linux) runs");
        let transcript = || std::fs::read(d.join("typescript")).unwrap_or_default();
        let started = wait_for(|| contains(&transcript(), b"\x1b[?1049h"));
        assert!(
            started,
            "SIG{name}: the TUI did not start: {:?}",
            String::from_utf8_lossy(&transcript())
        );
        assert!(wait_for(|| d.join("pid").exists()));
        let pid = std::fs::read_to_string(d.join("pid")).unwrap();
        let kill = Command::new("kill")
            .args([&format!("-{name}"), pid.trim()])
            .status()
            .unwrap();
        assert!(kill.success());
        // script ends with its shell, once it has copied the last output to the transcript.
        let ended = wait_for(|| script.try_wait().unwrap().is_some());
        if !ended {
            let _ = script.kill();
            let _ = script.wait();
        }
        assert!(ended, "SIG{name}: the TUI or script did not end");
        let status = std::fs::read_to_string(d.join("status")).unwrap();
        assert_eq!(status.trim(), (128 + number).to_string(), "SIG{name}");
        let before = std::fs::read_to_string(d.join("before")).unwrap();
        let after = std::fs::read_to_string(d.join("after")).unwrap();
        assert_eq!(
            before, after,
            "SIG{name}: terminal settings changed (raw mode left on?)"
        );
        let t = transcript();
        let entered = find_last(&t, b"\x1b[?1049h").unwrap();
        let rest = &t[entered..];
        for seq in [&b"\x1b[?1049l"[..], b"\x1b[?25h"] {
            assert!(
                contains(rest, seq),
                "SIG{name}: {:?} not written",
                String::from_utf8_lossy(seq)
            );
        }
    }
}

fn wait_for(mut done: impl FnMut() -> bool) -> bool {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while std::time::Instant::now() < deadline {
        if done() {
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    false
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

fn find_last(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).rposition(|w| w == needle)
}
