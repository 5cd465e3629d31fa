//! A machine shared by users and namespaces (issue 8): each user's runs are
//! invisible to and untouchable by the others, odd entries in /dev/shm never stop a
//! launch or a clean, liveness holds across PID namespaces, a base folder that is
//! not the caller's is refused, and a watching user never gets hold of a run's
//! shared memory. Every test runs in a private mount namespace with its own
//! /dev/shm (see `privileged`), as root, and runs `formation` as other users.

mod common;
mod privileged;

use common::*;
use privileged::*;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The binary and the scenarios, copied where every user may read and run them.
struct Shared {
    _dir: tempfile::TempDir,
    exe: PathBuf,
    root: PathBuf,
}

impl Shared {
    fn new() -> Shared {
        let dir = tempfile::Builder::new()
            .prefix("formation-test-shared-")
            .tempdir()
            .expect("temp dir");
        let root = dir.path().to_path_buf();
        std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o755)).unwrap();
        let exe = root.join("formation");
        // With the agents' executable beside it, as a build leaves them.
        for name in ["formation", "formation-agent"] {
            let to = root.join(name);
            std::fs::copy(Path::new(FORMATION).with_file_name(name), &to)
                .expect("copying the binary");
            std::fs::set_permissions(&to, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        for name in ["paper-example-1.toml", "paper-example-3.toml"] {
            let to = root.join(name);
            std::fs::copy(scenario(name), &to).unwrap();
            std::fs::set_permissions(&to, std::fs::Permissions::from_mode(0o644)).unwrap();
        }
        Shared {
            _dir: dir,
            exe,
            root,
        }
    }

    fn scenario(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// An output folder owned by `uid`.
    fn out_of(&self, uid: u32, name: &str) -> PathBuf {
        let home = self.root.join(format!("home-{uid}"));
        if !home.exists() {
            folder_of(uid, &home);
        }
        home.join(name)
    }

    /// `formation launch` of Example 1 (deterministic) into `out`, as user `uid`.
    fn launch_example_1(&self, uid: u32, out: &Path) -> std::process::Output {
        let example = self.scenario("paper-example-1.toml");
        output(self.formation(
            uid,
            &[
                "launch",
                example.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        ))
    }

    fn formation(&self, uid: u32, args: &[&str]) -> Command {
        let mut c = as_user(uid, &self.exe);
        c.args(args).current_dir(&self.root);
        c
    }
}

fn text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Waits until `path` exists (a run's run.json or agents.json).
fn wait_for(path: &Path) {
    let began = Instant::now();
    while !path.exists() {
        assert!(
            began.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A realtime launch of Example 3 in the background (10 s of scenario time).
fn background(mut cmd: impl std::borrow::BorrowMut<Command>) -> Child {
    cmd.borrow_mut()
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting a launch")
}

fn run_prefix(out: &Path) -> String {
    let run = json(&out.join("run.json"));
    let prefix = Path::new(run["shm_prefix"].as_str().unwrap());
    prefix.file_name().unwrap().to_string_lossy().to_string()
}

fn files_of(prefix: &str) -> Vec<String> {
    shm_names()
        .into_iter()
        .filter(|n| n.starts_with(prefix))
        .collect()
}

/// The run's files once its agents have opened their ports.
fn files_once_running(prefix: &str) -> Vec<String> {
    let began = Instant::now();
    loop {
        let files = files_of(prefix);
        if files.len() > 5 || began.elapsed() > Duration::from_secs(20) {
            return files;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Every file of `before` is still there (a live run only adds files).
fn kept(before: &[String], prefix: &str) -> bool {
    let now = files_of(prefix);
    before.iter().all(|f| now.contains(f))
}

#[test]
fn two_users_never_see_or_touch_each_others_runs() {
    if !isolated("two_users_never_see_or_touch_each_others_runs") {
        return;
    }
    let s = Shared::new();
    let a_out = s.out_of(USER_A, "a");
    let mut a = background(s.formation(
        USER_A,
        &[
            "launch",
            s.scenario("paper-example-3.toml").to_str().unwrap(),
            "--mode",
            "realtime",
            "--out",
            a_out.to_str().unwrap(),
        ],
    ));
    wait_for(&a_out.join("agents.json"));
    let a_prefix = run_prefix(&a_out);
    let a_files = files_once_running(&a_prefix);
    assert!(a_files.len() > 5, "user A's run has shared memory");
    // B launches and cleans while A's run is live.
    let b_out = s.out_of(USER_B, "b1");
    let b = s.launch_example_1(USER_B, &b_out);
    assert_eq!(b.status.code(), Some(0), "B's launch: {}", text(&b));
    assert_nothing_left(&b_out);
    let clean = output(s.formation(USER_B, &["clean"]));
    assert_eq!(clean.status.code(), Some(0), "B's clean: {}", text(&clean));
    assert!(
        text(&clean).contains("removed 0 files of 0 dead runs"),
        "A's live run is invisible to B: {}",
        text(&clean)
    );
    assert!(kept(&a_files, &a_prefix), "B's clean touched A's run");
    // A's launcher dies; its remains are A's to clean, not B's.
    a.kill().unwrap();
    a.wait().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let left = files_of(&a_prefix);
    assert!(
        !left.is_empty(),
        "a SIGKILLed run leaves files (or this proves nothing)"
    );
    let b2_out = s.out_of(USER_B, "b2");
    let b2 = s.launch_example_1(USER_B, &b2_out);
    assert_eq!(b2.status.code(), Some(0), "B after A died: {}", text(&b2));
    let clean = output(s.formation(USER_B, &["clean"]));
    assert_eq!(clean.status.code(), Some(0), "{}", text(&clean));
    assert_eq!(files_of(&a_prefix), left, "B removed A's files");
    let clean = output(s.formation(USER_A, &["clean"]));
    assert_eq!(clean.status.code(), Some(0), "{}", text(&clean));
    assert!(
        files_of(&a_prefix).is_empty(),
        "A's clean: {}",
        text(&clean)
    );
    assert!(!Path::new(&format!("/dev/shm/formation-{USER_A}")).exists());
    assert!(!Path::new(&format!("/dev/shm/formation-{USER_B}")).exists());
}

#[test]
fn odd_entries_are_reported_and_never_stop_a_launch_or_a_clean() {
    if !isolated("odd_entries_are_reported_and_never_stop_a_launch_or_a_clean") {
        return;
    }
    let s = Shared::new();
    let me = rustix::process::geteuid().as_raw();
    // A folder named like shared memory, of this user and of another.
    std::fs::create_dir("/dev/shm/fmabc_def").unwrap();
    let foreign = Path::new("/dev/shm/fmzzz_q");
    std::fs::create_dir(foreign).unwrap();
    std::os::unix::fs::chown(foreign, Some(USER_C), Some(USER_C)).unwrap();
    // In this user's base folder: a symlinked run folder pointing at files that must
    // survive, and an unparsable owner record.
    let base = PathBuf::from(format!("/dev/shm/formation-{me}"));
    std::fs::create_dir(&base).unwrap();
    std::fs::set_permissions(&base, std::fs::Permissions::from_mode(0o700)).unwrap();
    let target = tempfile::tempdir().unwrap();
    for i in 0..3 {
        std::fs::write(target.path().join(format!("precious-{i}")), "keep").unwrap();
    }
    std::os::unix::fs::symlink(target.path(), base.join("linkedrun")).unwrap();
    std::fs::write(base.join("garbled.owner"), "not a pid\n").unwrap();
    let dry = formation_as_root(&s, &["clean", "--dry-run"]);
    assert_eq!(dry.status.code(), Some(0), "{}", text(&dry));
    let said = text(&dry);
    assert!(said.contains("would remove 0 files"), "{said}");
    for odd in ["fmabc_def", "linkedrun", "garbled.owner"] {
        assert!(said.contains(odd), "clean --dry-run reports {odd}: {said}");
    }
    assert!(
        !said.contains("fmzzz_q"),
        "another user's entry is not looked at: {said}"
    );
    let out = s.out_of(me, "run");
    let launch = s.launch_example_1(me, &out);
    assert_eq!(launch.status.code(), Some(0), "{}", text(&launch));
    assert!(text(&launch).contains("left alone"), "{}", text(&launch));
    assert_nothing_left(&out);
    let clean = formation_as_root(&s, &["clean"]);
    assert_eq!(clean.status.code(), Some(0), "{}", text(&clean));
    assert_eq!(std::fs::read_dir(target.path()).unwrap().count(), 3);
    for kept in ["/dev/shm/fmabc_def", "/dev/shm/fmzzz_q"] {
        assert!(Path::new(kept).is_dir(), "{kept} was left alone");
    }
}

fn formation_as_root(s: &Shared, args: &[&str]) -> std::process::Output {
    output(Command::new(&s.exe).args(args).current_dir(&s.root))
}

#[test]
fn a_base_folder_that_is_not_the_callers_own_is_refused() {
    if !isolated("a_base_folder_that_is_not_the_callers_own_is_refused") {
        return;
    }
    let s = Shared::new();
    let me = rustix::process::geteuid().as_raw();
    let base = PathBuf::from(format!("/dev/shm/formation-{me}"));
    let launch = |name: &str| {
        let out = s.out_of(me, name);
        let r = s.launch_example_1(me, &out);
        (r, out)
    };
    // Created first by another user, open to all.
    std::fs::create_dir(&base).unwrap();
    std::fs::set_permissions(&base, std::fs::Permissions::from_mode(0o777)).unwrap();
    std::os::unix::fs::chown(&base, Some(USER_C), Some(USER_C)).unwrap();
    let (r, _) = launch("foreign");
    assert_eq!(r.status.code(), Some(3), "{}", text(&r));
    assert!(
        text(&r).contains(&format!("belongs to uid {USER_C}")),
        "{}",
        text(&r)
    );
    assert!(
        shm_names().iter().all(|n| !n.starts_with("fm")),
        "nothing was created: {:?}",
        shm_names()
    );
    // The caller's own, but open to others.
    std::os::unix::fs::chown(&base, Some(me), Some(me)).unwrap();
    let (r, _) = launch("open");
    assert_eq!(r.status.code(), Some(3), "{}", text(&r));
    assert!(text(&r).contains("mode 0777"), "{}", text(&r));
    // Fixed: it runs.
    std::fs::set_permissions(&base, std::fs::Permissions::from_mode(0o700)).unwrap();
    let (r, out) = launch("fixed");
    assert_eq!(r.status.code(), Some(0), "{}", text(&r));
    assert_nothing_left(&out);
}

#[test]
fn a_launcher_in_another_pid_namespace_is_alive_for_clean() {
    if !isolated("a_launcher_in_another_pid_namespace_is_alive_for_clean") {
        return;
    }
    let s = Shared::new();
    let me = rustix::process::geteuid().as_raw();
    let out = s.out_of(me, "container");
    // The launcher sees itself as pid 1 of a new PID namespace; /dev/shm is shared.
    let run = background(
        Command::new("unshare")
            .args(["--pid", "--fork", "--mount-proc", "--"])
            .arg(&s.exe)
            .args([
                "launch",
                s.scenario("paper-example-3.toml").to_str().unwrap(),
                "--mode",
                "realtime",
                "--speed",
                "2",
                "--out",
                out.to_str().unwrap(),
            ]),
    );
    wait_for(&out.join("agents.json"));
    let prefix = run_prefix(&out);
    let before = files_once_running(&prefix);
    assert!(before.len() > 5);
    let launcher_pid = json(&out.join("run.json"))["launcher_pid"]
        .as_u64()
        .unwrap();
    assert_eq!(
        launcher_pid, 1,
        "the launcher lives in its own PID namespace"
    );
    let clean = formation_as_root(&s, &["clean"]);
    assert_eq!(clean.status.code(), Some(0), "{}", text(&clean));
    assert!(
        text(&clean).contains("1 runs still alive"),
        "{}",
        text(&clean)
    );
    assert!(kept(&before, &prefix), "clean wiped a live run");
    let done = run.wait_with_output().unwrap();
    assert_eq!(done.status.code(), Some(0), "{}", text(&done));
    let report = json(&out.join("report.json"));
    assert_eq!(report["passed"], true);
    assert!(files_of(&prefix).is_empty());
}

/// Another user watches /dev/shm with inotify and tries to open every file a run
/// creates, read-write, while this user launches 20 runs: it never succeeds.
#[test]
fn a_watching_user_never_opens_a_runs_shared_memory() {
    if !isolated("a_watching_user_never_opens_a_runs_shared_memory") {
        return;
    }
    let s = Shared::new();
    let me = rustix::process::geteuid().as_raw();
    let spy = s.root.join("spy");
    folder_of(USER_C, &spy);
    let exe = std::env::current_exe().unwrap();
    let shared_exe = s.root.join("tests-bin");
    std::fs::copy(&exe, &shared_exe).unwrap();
    std::fs::set_permissions(&shared_exe, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mut watcher = as_user(USER_C, &shared_exe)
        .args(["--exact", "watcher", "--ignored", "--nocapture"])
        .env("FORMATION_SPY_DIR", &spy)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&spy.join("watching"));
    for i in 0..20 {
        let out = s.out_of(me, &format!("run-{i}"));
        let r = s.launch_example_1(me, &out);
        assert_eq!(r.status.code(), Some(0), "launch {i}: {}", text(&r));
    }
    std::fs::write(spy.join("stop"), "").unwrap();
    let w = watcher.wait().unwrap();
    assert!(w.success(), "the watcher ran");
    let seen: u64 = std::fs::read_to_string(spy.join("seen"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let opened = std::fs::read_to_string(spy.join("opened")).unwrap();
    assert!(
        seen > 20,
        "the watcher saw the runs' files being created ({seen})"
    );
    assert!(opened.trim().is_empty(), "the watcher opened: {opened}");
}

/// The spy of `a_watching_user_never_opens_a_runs_shared_memory`, run as another
/// user by that test (never on its own).
#[test]
#[ignore = "run by a_watching_user_never_opens_a_runs_shared_memory as another user"]
fn watcher() {
    let dir = PathBuf::from(std::env::var_os("FORMATION_SPY_DIR").expect("FORMATION_SPY_DIR"));
    use rustix::fs::inotify;
    let fd = inotify::init(inotify::CreateFlags::NONBLOCK).unwrap();
    inotify::add_watch(&fd, "/dev/shm", inotify::WatchFlags::CREATE).unwrap();
    std::fs::write(dir.join("watching"), "").unwrap();
    let (mut seen, mut opened) = (0u64, Vec::new());
    let mut buf = [std::mem::MaybeUninit::<u8>::uninit(); 8192];
    let began = Instant::now();
    while !dir.join("stop").exists() && began.elapsed() < Duration::from_secs(120) {
        let mut reader = inotify::Reader::new(&fd, &mut buf);
        while let Ok(event) = reader.next() {
            let Some(name) = event.file_name() else {
                continue;
            };
            let name = name.to_string_lossy().to_string();
            if !name.starts_with("fm") {
                continue;
            }
            seen += 1;
            let path = Path::new("/dev/shm").join(&name);
            // Try a few times: the window, if any, follows the creation.
            for _ in 0..50 {
                if std::fs::OpenOptions::new()
                    .read(true)
                    .write(true)
                    .open(&path)
                    .is_ok()
                {
                    opened.push(name.clone());
                    break;
                }
                std::thread::yield_now();
            }
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    std::fs::write(dir.join("seen"), seen.to_string()).unwrap();
    std::fs::write(dir.join("opened"), opened.join("\n")).unwrap();
}

/// A namespace used without a launcher (the transport's own tests, a benchmark)
/// makes the base folder and its run folder 0700 itself, never iceoryx2 (which
/// would make them group-readable, and a later launch would refuse them), and its
/// wipe leaves no base folder behind.
#[test]
fn a_namespace_without_a_launcher_keeps_the_base_folder_private_and_leaves_none() {
    if !isolated("a_namespace_without_a_launcher_keeps_the_base_folder_private_and_leaves_none") {
        return;
    }
    use formation_runtime::transport::{RunNamespace, base_dir};
    use std::os::unix::fs::MetadataExt;
    let ns = RunNamespace::fresh();
    let node = ns.create_node("probe").expect("a node");
    for dir in [base_dir(), ns.root().to_path_buf()] {
        let mode = std::fs::symlink_metadata(&dir).unwrap().mode() & 0o777;
        assert_eq!(mode, 0o700, "{} is {mode:o}", dir.display());
    }
    drop(node);
    ns.wipe().expect("wiped");
    assert!(!base_dir().exists(), "the base folder is gone");
    assert!(files_of(ns.prefix()).is_empty(), "{:?}", shm_names());
}
