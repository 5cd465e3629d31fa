//! Hostile files in place of a finished run's files (issue 18, item 5): `/dev/zero`
//! behind a symbolic link, a FIFO without a writer, a loop of symbolic links, a line
//! longer than a CSV line may be, and a (sparse) file over its kind's size bound, each
//! in place of `report.json`, `scenario.toml`, `inputs.csv`, `trajectory.csv` or
//! `run.json` of a real realtime launch. Every command that reads the file
//! (`replay`, `export --mcap`, `top --once`) refuses it at once, exit code 2, naming
//! the file and the reason, and writes nothing. And `export` writes only into a run's
//! folder: a folder without the marker keeps its `run.mcap` as it was.

mod common;

use common::*;
use formation_runtime::record::bounded_read::bounds;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A small realtime run (41 steps of 2 agents, 0.4 s of scenario time).
const SCENARIO: &str = r#"name = "hostile-files"
t0 = 0.0
tf = 0.3
t_end = 0.4
dt = 0.01

[law]
kind = "switching"

[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, theta = 0.3 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }
"#;

/// Far more than any refusal takes; a command still running then is killed and the
/// test fails (it would have hung).
const LIMIT: Duration = Duration::from_secs(60);

/// A command that reads a finished run's folder.
#[derive(Debug, Clone, Copy)]
enum Reader {
    Replay,
    Export,
    Top,
}

impl Reader {
    fn args(self, dir: &Path) -> Vec<String> {
        let dir = dir.to_str().expect("utf-8 path").to_string();
        let words: &[&str] = match self {
            Reader::Replay => &["replay"],
            Reader::Export => &["export"],
            Reader::Top => &["top"],
        };
        let mut args: Vec<String> = words.iter().map(|w| w.to_string()).collect();
        args.push(dir);
        match self {
            Reader::Replay => {}
            Reader::Export => args.push("--mcap".into()),
            Reader::Top => args.push("--once".into()),
        }
        args
    }
}

/// Each run file and the commands that read it.
const READ_BY: [(&str, &[Reader]); 5] = [
    ("report.json", &[Reader::Replay, Reader::Export]),
    (
        "scenario.toml",
        &[Reader::Replay, Reader::Export, Reader::Top],
    ),
    ("inputs.csv", &[Reader::Replay, Reader::Export]),
    ("trajectory.csv", &[Reader::Replay, Reader::Export]),
    ("run.json", &[Reader::Top]),
];

/// The files of the run that are copied for each case: those read back, and the
/// marker that makes the copy a run's folder (so that `export` writes into it).
const COPIED: [&str; 6] = [
    ".formation-run",
    "report.json",
    "scenario.toml",
    "inputs.csv",
    "trajectory.csv",
    "run.json",
];

/// A finished realtime launch of [`SCENARIO`] in `dir/run`, that every reader reads.
fn launched(dir: &TestDir) -> PathBuf {
    let file = dir.path("hostile-files.toml");
    std::fs::write(&file, SCENARIO).expect("writing the scenario");
    let run = dir.path("run");
    let r = formation_within(
        &[
            "launch",
            file.to_str().expect("utf-8"),
            "--mode",
            "realtime",
            "--out",
            run.to_str().expect("utf-8"),
        ],
        LIMIT,
    );
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert_nothing_left(&run);
    // The run's folder reads back: replay and export as they always did.
    let r = formation_within(&["replay", run.to_str().expect("utf-8")], LIMIT);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    run
}

/// A copy of the run's files in `dir/<name>`.
fn copy_of(run: &Path, dir: &TestDir, name: &str) -> PathBuf {
    let to = dir.path(name);
    std::fs::create_dir(&to).expect("creating the copy");
    for f in COPIED {
        std::fs::copy(run.join(f), to.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    to
}

/// The names in a folder, sorted (a hostile entry is listed, never followed).
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("listing")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Puts a hostile file in place of `path`.
type Make = fn(&Path);

fn dev_zero(path: &Path) {
    std::fs::remove_file(path).expect("remove");
    std::os::unix::fs::symlink("/dev/zero", path).expect("symlink to /dev/zero");
}

fn fifo(path: &Path) {
    std::fs::remove_file(path).expect("remove");
    let made = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo");
    assert!(made.success(), "mkfifo {}", path.display());
}

fn symlink_loop(path: &Path) {
    std::fs::remove_file(path).expect("remove");
    std::os::unix::fs::symlink(path.file_name().expect("name"), path).expect("symlink");
}

/// `path` made a sparse file of `size` bytes (no disk taken, no time).
fn sparse(path: &Path, size: u64) {
    let file = std::fs::OpenOptions::new()
        .write(true)
        .truncate(true)
        .open(path)
        .expect("open");
    file.set_len(size).expect("set_len");
}

/// Line 3 of the CSV file at `path` one byte longer than a line may be.
fn long_line(path: &Path) {
    let text = std::fs::read_to_string(path).expect("read");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let pad = bounds::MAX_CSV_LINE + 1 - lines[2].len();
    lines[2].push_str(&"0".repeat(pad));
    assert_eq!(lines[2].len(), bounds::MAX_CSV_LINE + 1);
    std::fs::write(path, lines.join("\n") + "\n").expect("write");
}

/// For each file of `files`, a fresh copy of the run with `make` in its place: every
/// command that reads it exits 2 naming the file and `reason` (`{file}` stands for
/// its path), and the copy's listing is what it was.
fn assert_refused(run: &Path, dir: &TestDir, files: &[&str], make: Make, reason: &str) {
    for (file, readers) in READ_BY.iter().filter(|(f, _)| files.contains(f)) {
        let case = copy_of(run, dir, &format!("case-{file}"));
        let path = case.join(file);
        make(&path);
        let before = listing(&case);
        let reason = reason.replace("{file}", &path.display().to_string());
        for reader in *readers {
            let args = reader.args(&case);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let r = formation_within(&args, LIMIT);
            let err = stderr(&r);
            assert_eq!(code(&r), 2, "{reader:?} with {file}: {err}");
            assert!(
                err.contains(&reason),
                "{reader:?} with {file}: expected {reason:?}: {err}"
            );
            assert!(
                err.contains(&path.display().to_string()),
                "{reader:?} with {file}: the file is named: {err}"
            );
            assert_eq!(
                listing(&case),
                before,
                "{reader:?} with {file}: nothing is written"
            );
        }
    }
}

const ALL: [&str; 5] = [
    "report.json",
    "scenario.toml",
    "inputs.csv",
    "trajectory.csv",
    "run.json",
];

#[test]
fn dev_zero_in_place_of_a_run_file_is_refused_as_a_device() {
    let dir = TestDir::new("hostile-dev-zero");
    let run = launched(&dir);
    assert_refused(
        &run,
        &dir,
        &ALL,
        dev_zero,
        "{file}: not a regular file (a character device)",
    );
}

#[test]
fn a_fifo_in_place_of_a_run_file_is_refused_without_waiting_for_a_writer() {
    let dir = TestDir::new("hostile-fifo");
    let run = launched(&dir);
    assert_refused(
        &run,
        &dir,
        &ALL,
        fifo,
        "{file}: not a regular file (a FIFO)",
    );
}

#[test]
fn a_loop_of_symbolic_links_in_place_of_a_run_file_is_refused() {
    let dir = TestDir::new("hostile-loop");
    let run = launched(&dir);
    assert_refused(
        &run,
        &dir,
        &ALL,
        symlink_loop,
        "{file}: a loop of symbolic links",
    );
}

#[test]
fn a_csv_line_longer_than_its_bound_is_refused_at_its_line() {
    let dir = TestDir::new("hostile-long-line");
    let run = launched(&dir);
    assert_refused(
        &run,
        &dir,
        &["inputs.csv", "trajectory.csv"],
        long_line,
        &format!(
            "{{file}}:3: a line longer than the limit of {} bytes",
            bounds::MAX_CSV_LINE
        ),
    );
}

#[test]
fn a_run_file_over_its_size_bound_is_refused_by_its_size_before_it_is_read() {
    let dir = TestDir::new("hostile-huge");
    let run = launched(&dir);
    // A CSV is bounded by the run's rows (82 here, at most 8 KiB a line); 5 GiB is
    // far more, and would be one huge line of zeros if it were read.
    const HUGE: u64 = 5 << 30;
    let rows = 41 * 2 + 1;
    let csv = rows * bounds::MAX_CSV_LINE as u64;
    for (file, limit, size) in [
        ("inputs.csv", csv, HUGE),
        ("trajectory.csv", csv, HUGE),
        (
            "report.json",
            bounds::REPORT.max_bytes,
            bounds::REPORT.max_bytes + 1,
        ),
        (
            "scenario.toml",
            bounds::SCENARIO.max_bytes,
            bounds::SCENARIO.max_bytes + 1,
        ),
        (
            "run.json",
            bounds::RUN_FILE.max_bytes,
            bounds::RUN_FILE.max_bytes + 1,
        ),
    ] {
        let make: Make = match file {
            "inputs.csv" | "trajectory.csv" => |p| sparse(p, HUGE),
            "report.json" => |p| sparse(p, bounds::REPORT.max_bytes + 1),
            "scenario.toml" => |p| sparse(p, bounds::SCENARIO.max_bytes + 1),
            _ => |p| sparse(p, bounds::RUN_FILE.max_bytes + 1),
        };
        assert_refused(
            &run,
            &dir,
            &[file],
            make,
            &format!("{{file}}: {size} bytes, larger than the limit of {limit} bytes"),
        );
    }
}

#[test]
fn export_writes_only_into_a_runs_folder_and_leaves_another_folders_record_unchanged() {
    let dir = TestDir::new("hostile-export-folder");
    let file = scenario("paper-example-1.toml");
    let run = dir.path("run");
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    // The outputs copied into a folder of another program, which has a run.mcap.
    let other = dir.path("other");
    std::fs::create_dir(&other).expect("mkdir");
    for f in ["report.json", "trajectory.csv"] {
        std::fs::copy(run.join(f), other.join(f)).expect("copy");
    }
    let theirs = b"another program's record, not a formation run's".to_vec();
    std::fs::write(other.join("run.mcap"), &theirs).expect("their run.mcap");
    let before = listing(&other);
    let r = formation_within(
        &[
            "export",
            other.to_str().unwrap(),
            "--mcap",
            "--scenario",
            file.to_str().unwrap(),
        ],
        LIMIT,
    );
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains(&format!(
            "{}: not a run's output folder (it has no .formation-run)",
            other.display()
        )),
        "{}",
        stderr(&r)
    );
    assert_eq!(
        bytes(&other.join("run.mcap")),
        theirs,
        "their run.mcap is kept"
    );
    assert_eq!(listing(&other), before, "nothing is written");
    // The run's own folder is exported as always.
    let r = formation_within(
        &[
            "export",
            run.to_str().unwrap(),
            "--mcap",
            "--scenario",
            file.to_str().unwrap(),
        ],
        LIMIT,
    );
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert!(run.join("run.mcap").is_file());
}
