//! `formation replay`: realtime runs (with and without kills and stops) computed again
//! in one process from their `inputs.csv` reproduce their `trajectory.csv` byte for
//! byte; a malformed record is bad input (exit 2, file:line), a tampered one is named
//! where it first differs (exit 1); `--law` writes another law's run on the same delays.

mod common;

use common::*;
use std::path::{Path, PathBuf};

/// `launch FILE --mode realtime --speed 4 --out OUT EXTRA...`; the run must finish
/// (its verdict may be either) and leave nothing behind.
fn realtime(file: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "launch",
        file.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "4",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let r = formation(&args);
    assert!(
        matches!(code(&r), 0 | 1),
        "{} {extra:?}: exit {}: {}{}",
        file.display(),
        code(&r),
        stdout(&r),
        stderr(&r)
    );
    assert!(
        out.join("inputs.csv").is_file(),
        "a realtime run writes inputs.csv"
    );
    assert_nothing_left(out);
}

/// `formation replay ARGS...`.
fn replay(args: &[&str]) -> std::process::Output {
    let mut all = vec!["replay"];
    all.extend_from_slice(args);
    formation(&all)
}

/// Replays the run in `out` into its default folder: identical, exit 0.
fn assert_replays_identically(out: &Path) {
    let r = replay(&[out.to_str().unwrap()]);
    assert_eq!(
        code(&r),
        0,
        "{}: {}{}",
        out.display(),
        stdout(&r),
        stderr(&r)
    );
    assert!(stdout(&r).contains("identical"), "{}", stdout(&r));
    assert_eq!(
        bytes(&out.join("trajectory.csv")),
        bytes(&out.join("replay/trajectory.csv")),
        "{}",
        out.display()
    );
}

/// The lines of `inputs.csv` whose input column is `kind`.
fn count_inputs(out: &Path, kind: &str) -> usize {
    std::fs::read_to_string(out.join("inputs.csv"))
        .unwrap()
        .lines()
        .filter(|l| l.split(',').nth(2) == Some(kind))
        .count()
}

#[test]
fn the_paper_examples_replay_byte_for_byte_with_and_without_faults() {
    let dir = TestDir::new("replay-paper");
    let runs: [(&str, &[&str]); 5] = [
        ("paper-example-1.toml", &[]),
        ("paper-example-2.toml", &[]),
        ("paper-example-3.toml", &[]),
        (
            "paper-example-3.toml",
            &[
                "--kill",
                "v3@1.0",
                "--stop",
                "v2@2.0+0.5",
                "--kill",
                "reference@3.0",
            ],
        ),
        (
            "paper-example-1.toml",
            &[
                "--kill",
                "v1@1.5",
                "--kill",
                "monitor@2.5",
                "--stop",
                "v2@3.0+0.3",
            ],
        ),
    ];
    // Paced runs barely load the CPU: run them together.
    let outs: Vec<PathBuf> = std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .iter()
            .enumerate()
            .map(|(i, (file, extra))| {
                let out = dir.path(&format!("run-{i}"));
                scope.spawn(move || {
                    realtime(&scenario(file), &out, extra);
                    out
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for out in &outs {
        assert_replays_identically(out);
    }
    // The faulty runs did record what makes them hard: a coasting restart, and a
    // stopped vehicle that then used parent states newer than its own step.
    let faulty = &outs[3];
    assert!(count_inputs(faulty, "coasted") > 0, "v3 coasted while down");
    let ahead = std::fs::read_to_string(faulty.join("inputs.csv"))
        .unwrap()
        .lines()
        .filter(|l| {
            let f: Vec<&str> = l.split(',').collect();
            f[2] == "parent" && f[3].parse::<u64>().unwrap() > f[0].parse::<u64>().unwrap()
        })
        .count();
    assert!(ahead > 0, "the stopped v2 caught up on newer parent states");
}

#[test]
fn a_generated_tree_of_16_with_kills_and_stops_replays_byte_for_byte() {
    let dir = TestDir::new("replay-tree");
    let file = dir.path("tree-16.toml");
    let g = formation(&[
        "generate",
        "--shape",
        "random",
        "--vehicles",
        "16",
        "--seed",
        "5",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&g), 0, "{}", stderr(&g));
    let out = dir.path("run");
    realtime(
        &file,
        &out,
        &[
            "--kill",
            "v2@0.8",
            "--kill",
            "v5@1.6",
            "--kill",
            "v9@2.4",
            "--kill",
            "reference@3.0",
            "--stop",
            "v4@1.2+0.4",
            "--stop",
            "v11@2.0+0.3",
        ],
    );
    let report = json(&out.join("report.json"));
    for id in ["v2", "v5", "v9"] {
        assert_eq!(vehicle(&report, id)["restarts"], 1, "{id}: {report}");
    }
    assert!(count_inputs(&out, "coasted") > 0);
    assert_replays_identically(&out);
}

/// A realtime run of Example 3 with a kill, and copies of its record to tamper with.
struct Recorded {
    dir: TestDir,
    run: PathBuf,
}

impl Recorded {
    fn new(name: &str) -> Recorded {
        let dir = TestDir::new(name);
        let run = dir.path("run");
        realtime(
            &scenario("paper-example-3.toml"),
            &run,
            &["--kill", "v2@1.0"],
        );
        Recorded { dir, run }
    }

    /// A copy of the run's record (scenario, report, trajectory, inputs) named `name`.
    fn copy(&self, name: &str) -> PathBuf {
        let to = self.dir.path(name);
        std::fs::create_dir(&to).unwrap();
        for f in [
            "scenario.toml",
            "report.json",
            "trajectory.csv",
            "inputs.csv",
        ] {
            std::fs::copy(self.run.join(f), to.join(f)).unwrap();
        }
        to
    }
}

/// `text` with line `n` (1-based) given by `edit`.
fn edit_line(path: &Path, n: usize, edit: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { edit(l) } else { l.to_string() })
        .collect();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_malformed_or_tampered_record_is_refused_or_named_where_it_differs() {
    let rec = Recorded::new("replay-bad");
    assert_replays_identically(&rec.run);

    // Malformed: a row whose input_step is not a number, at line 9.
    let bad = rec.copy("malformed");
    edit_line(&bad.join("inputs.csv"), 9, |l| {
        let f: Vec<&str> = l.split(',').collect();
        format!("{},{},parent,seven,5,{}", f[0], f[1], f[5])
    });
    let r = replay(&[bad.to_str().unwrap()]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("inputs.csv:9: input_step = \"seven\" is not a whole number"),
        "{}",
        stderr(&r)
    );
    assert!(!bad.join("replay").exists(), "bad input writes nothing");

    // Tampered: one vehicle's input_step at step 300 moved one step back.
    let tampered = rec.copy("tampered");
    let inputs = std::fs::read_to_string(tampered.join("inputs.csv")).unwrap();
    let (n, row) = inputs
        .lines()
        .enumerate()
        .find(|(_, l)| l.starts_with("300,v3,parent,"))
        .expect("v3 used a parent state at step 300");
    let used: u64 = row.split(',').nth(3).unwrap().parse().unwrap();
    edit_line(&tampered.join("inputs.csv"), n + 1, |l| {
        let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
        f[3] = (used - 1).to_string();
        f.join(",")
    });
    let r = replay(&[tampered.to_str().unwrap()]);
    assert_eq!(code(&r), 1, "{}{}", stdout(&r), stderr(&r));
    assert!(
        stderr(&r).contains("step 300, v3, column v"),
        "the first difference is v3's twist at step 300: {}",
        stderr(&r)
    );

    // Missing record, and a folder that is not a realtime run's.
    let none = rec.copy("no-inputs");
    std::fs::remove_file(none.join("inputs.csv")).unwrap();
    let r = replay(&[none.to_str().unwrap()]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("inputs.csv: cannot read the run's inputs"),
        "{}",
        stderr(&r)
    );
    let det = rec.dir.path("deterministic");
    let l = formation(&[
        "launch",
        scenario("paper-example-1.toml").to_str().unwrap(),
        "--out",
        det.to_str().unwrap(),
    ]);
    assert_eq!(code(&l), 0, "{}", stderr(&l));
    assert!(
        !det.join("inputs.csv").exists(),
        "deterministic runs write no inputs.csv"
    );
    let r = replay(&[det.to_str().unwrap()]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("not a realtime one"), "{}", stderr(&r));
    let r = replay(&[rec.run.to_str().unwrap(), "--law", "fastest"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("not a law"), "{}", stderr(&r));
}

#[test]
fn another_law_replays_the_same_delays_into_out() {
    let rec = Recorded::new("replay-law");
    let out = rec.dir.path("geodesic");
    let r = replay(&[
        rec.run.to_str().unwrap(),
        "--law",
        "geodesic",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let report = json(&out.join("report.json"));
    assert_eq!(report["law"], "geodesic");
    assert_eq!(report["mode"], "replay");
    assert_eq!(report["passed"], true, "{report}");
    let (run, other) = (
        bytes(&rec.run.join("trajectory.csv")),
        bytes(&out.join("trajectory.csv")),
    );
    assert!(!other.is_empty());
    assert_ne!(run, other, "another law moves the vehicles otherwise");
    // The reference is the same function of time under any law.
    let reference = |b: &[u8]| -> Vec<String> {
        String::from_utf8_lossy(b)
            .lines()
            .filter(|l| l.split(',').nth(2) == Some("reference"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(reference(&run), reference(&other));
    assert!(
        !rec.run.join("replay").exists(),
        "--out was used, not RUN_DIR/replay"
    );
}
