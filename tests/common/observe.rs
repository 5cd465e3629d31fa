//! Helpers of the observer tests: processes in the background (a launch, a reader
//! attached to it), and the states a reader printed checked against trajectory.csv.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A process in the background: its stderr lines as they come, its stdout kept;
/// killed and reaped on drop if still running.
pub struct Background {
    name: String,
    child: Option<Child>,
    lines: mpsc::Receiver<String>,
    stderr: Vec<String>,
    stdout: Option<std::thread::JoinHandle<String>>,
}

impl Background {
    pub fn start(name: &str, command: &mut Command) -> Background {
        let mut child = command
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("starting {name}: {e}"));
        let (tx, lines) = mpsc::channel();
        let err = child.stderr.take().expect("stderr");
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut out = child.stdout.take().expect("stdout");
        let stdout = std::thread::spawn(move || {
            let mut text = String::new();
            let _ = out.read_to_string(&mut text);
            text
        });
        Background {
            name: name.to_string(),
            child: Some(child),
            lines,
            stderr: Vec::new(),
            stdout: Some(stdout),
        }
    }

    /// `formation ARGS...` in the background.
    pub fn formation(name: &str, args: &[&str]) -> Background {
        Background::start(name, Command::new(super::FORMATION).args(args))
    }

    /// The first stderr line read so far that contains `text`.
    pub fn line_with(&self, text: &str) -> Option<&str> {
        self.stderr
            .iter()
            .find(|l| l.contains(text))
            .map(String::as_str)
    }

    /// Waits for a stderr line containing `text` (failing after `timeout`).
    pub fn await_line(&mut self, text: &str, timeout: Duration) {
        let began = Instant::now();
        while !self.stderr.iter().any(|l| l.contains(text)) {
            let left = timeout.saturating_sub(began.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(line) => self.stderr.push(line),
                Err(_) => panic!(
                    "{}: no line with {text:?} after {timeout:?}; stderr so far:\n{}",
                    self.name,
                    self.stderr.join("\n")
                ),
            }
        }
    }

    /// Waits for the process to end (failing after `timeout`): its status, stdout and
    /// every stderr line.
    pub fn finish(mut self, timeout: Duration) -> (ExitStatus, String, String) {
        let began = Instant::now();
        let status = loop {
            let child = self.child.as_mut().expect("running");
            if let Some(status) = child.try_wait().expect("waiting") {
                break status;
            }
            assert!(
                began.elapsed() < timeout,
                "{} still running after {timeout:?}",
                self.name
            );
            std::thread::sleep(Duration::from_millis(10));
        };
        self.child = None;
        let stdout = self
            .stdout
            .take()
            .expect("stdout")
            .join()
            .unwrap_or_default();
        // The reader thread ends with the pipe.
        self.stderr.extend(self.lines.iter());
        (status, stdout, self.stderr.join("\n"))
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        if let Some(child) = self.child.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// `formation launch FILE --out OUT --mode realtime --speed SPEED EXTRA...` in the
/// background, handed back once its run.json is there (a panic after `timeout`).
pub fn realtime_run(
    file: &Path,
    out: &Path,
    speed: &str,
    extra: &[&str],
    timeout: Duration,
) -> Background {
    let args = [
        &[
            "launch",
            file.to_str().expect("a UTF-8 path"),
            "--out",
            out.to_str().expect("a UTF-8 path"),
            "--mode",
            "realtime",
            "--speed",
            speed,
        ][..],
        extra,
    ]
    .concat();
    let launch = Background::formation("launch", &args);
    await_file(&out.join("run.json"), timeout);
    launch
}

/// Waits until `path` exists (a launch's run.json).
pub fn await_file(path: &Path, timeout: Duration) {
    let began = Instant::now();
    while !path.exists() {
        assert!(
            began.elapsed() < timeout,
            "no {} after {timeout:?}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Paper example 1 until `t_end` (so that a deterministic run sends many batches),
/// written into `dir`.
pub fn example_1_until(dir: &super::TestDir, t_end: &str) -> PathBuf {
    let text = std::fs::read_to_string(super::scenario("paper-example-1.toml")).expect("example");
    let text = text.replace("t_end = 10.0", &format!("t_end = {t_end}"));
    assert!(text.contains(&format!("t_end = {t_end}")));
    let path = dir.path("example-1-long.toml");
    std::fs::write(&path, text).expect("writing the scenario");
    path
}

/// The rows of a trajectory.csv text (or a reader's output in its columns): (step,
/// agent) -> the bits of t, x, y, theta, vx, vy, omega. Each float is parsed by
/// Rust's correctly rounded `f64::from_str`, so `1` and `1.0` are the same value.
pub fn rows(text: &str) -> Vec<((u64, String), [u64; 7])> {
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("step,t,id,x,y,theta,vx,vy,omega"),
        "not in trajectory.csv's columns"
    );
    lines
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 9, "row {line:?}");
            let bits = |s: &str| {
                s.parse::<f64>()
                    .unwrap_or_else(|e| panic!("{s:?} in {line:?}: {e}"))
                    .to_bits()
            };
            let step = f[0]
                .parse()
                .unwrap_or_else(|e| panic!("step in {line:?}: {e}"));
            let values = [f[1], f[3], f[4], f[5], f[6], f[7], f[8]].map(bits);
            ((step, f[2].to_string()), values)
        })
        .collect()
}

/// Asserts that every state a reader printed (`read`, in trajectory.csv's columns) is
/// the row of the same step and agent in `trajectory` bit for bit, and that no state
/// was read twice. Returns how many states of each agent were read.
pub fn assert_read_states_match(read: &str, trajectory: &Path) -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string(trajectory).expect("trajectory.csv");
    let recorded: BTreeMap<(u64, String), [u64; 7]> = rows(&text).into_iter().collect();
    let mut seen = std::collections::BTreeSet::new();
    let mut counts = BTreeMap::new();
    for (key, bits) in rows(read) {
        let Some(want) = recorded.get(&key) else {
            panic!(
                "read step {} of {}, which trajectory.csv lacks",
                key.0, key.1
            );
        };
        assert_eq!(
            &bits, want,
            "step {} of {}: read {bits:x?}, trajectory.csv has {want:x?}",
            key.0, key.1
        );
        assert!(
            seen.insert(key.clone()),
            "step {} of {} read twice",
            key.0,
            key.1
        );
        *counts.entry(key.1).or_insert(0) += 1;
    }
    counts
}
