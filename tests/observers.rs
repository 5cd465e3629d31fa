//! Readers outside a run (issue 12, "Third-party clients"): run.json states how to
//! attach, readers attach to the agents' observer services (`formation observe`, a
//! reader like any iceoryx2 client) and get the states of trajectory.csv, and a
//! reader that never reads holds no run back, in deterministic mode either.

mod common;

use common::observe::*;
use common::*;
use formation_runtime::transport::{JournalReader, StateMsg};
use std::time::Duration;

const LONG: Duration = Duration::from_secs(120);

/// The reference of a deterministic launch starts this late: long enough for a
/// reader to attach to every vehicle before any state is sent.
const SLOW_REFERENCE: &str = "reference=slow-start@2000";

#[test]
fn run_json_states_prefix_root_path_message_and_services() {
    let dir = TestDir::new("obs-runjson");
    let out = dir.path("run");
    let example = scenario("paper-example-1.toml");
    let args = ["launch", example.to_str().unwrap(), "--out"];
    let r = formation(&[&args[..], &[out.to_str().unwrap(), "--observers", "5"]].concat());
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let run = json(&out.join("run.json"));
    let id = run["run_id"].as_str().expect("run_id");
    let att = &run["iceoryx2"];
    // Exactly as iceoryx2's config takes them: the bare prefix, the root with its `/`.
    assert_eq!(att["prefix"], format!("fm{id}_"));
    let root = run["iceoryx2_root"].as_str().expect("iceoryx2_root");
    assert!(root.ends_with(id), "{root}");
    assert_eq!(att["root_path"], format!("{root}/"));
    assert_eq!(att["observers"], 5);
    assert_eq!(att["observer_borrows"], 2);
    let message = &att["message"];
    assert_eq!(message["type_name"], "FormationStateV2");
    assert_eq!(message["size"], 104);
    assert_eq!(message["alignment"], 8);
    assert_eq!(message["layout"], 0x464D_5354_0002_0068_u64);
    assert_eq!(message["user_header"], "()");
    let agents: Vec<(String, serde_json::Value, serde_json::Value)> = att["agents"]
        .as_array()
        .expect("agents")
        .iter()
        .map(|a| {
            (
                a["id"].as_str().unwrap().to_string(),
                a["parent"].clone(),
                a["services"].clone(),
            )
        })
        .collect();
    let ids: Vec<&str> = agents.iter().map(|(id, _, _)| id.as_str()).collect();
    assert_eq!(ids, ["reference", "v1", "v2"]);
    for (id, parent, services) in &agents {
        let want_parent = if id == "reference" {
            serde_json::Value::Null
        } else {
            "reference".into()
        };
        assert_eq!(*parent, want_parent, "{id}");
        assert_eq!(services["state"], format!("state/{id}"));
        assert_eq!(services["event"], format!("state/{id}/ev"));
        assert_eq!(services["observer"], format!("observe/{id}"));
    }

    // No observer slots: no observer service, and a reader says so (exit 2).
    let none = dir.path("none");
    let r = formation(&[&args[..], &[none.to_str().unwrap(), "--observers", "0"]].concat());
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let run = json(&none.join("run.json"));
    for a in run["iceoryx2"]["agents"].as_array().expect("agents") {
        assert!(a["services"]["observer"].is_null(), "{a}");
    }
    let r = formation(&["observe", none.to_str().unwrap()]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("no observer service"), "{}", stderr(&r));
    // A run that has ended: nothing to attach to, and nothing created by trying.
    let r = formation(&["observe", out.to_str().unwrap()]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("not live"), "{}", stderr(&r));
    assert_nothing_left(&out);
    assert_nothing_left(&none);
}

#[test]
fn observers_out_of_range_are_refused_as_bad_input() {
    let dir = TestDir::new("obs-range");
    let example = scenario("paper-example-1.toml");
    for n in ["17", "1000", "-1", "two"] {
        let out = dir.path(&format!("run-{n}"));
        let r = formation(&[
            "launch",
            example.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            &format!("--observers={n}"),
        ]);
        assert_eq!(code(&r), 2, "--observers {n}: {}", stderr(&r));
        assert!(
            stderr(&r).contains("--observers"),
            "--observers {n}: {}",
            stderr(&r)
        );
        assert!(!out.join("run.json").exists(), "--observers {n} launched");
    }
}

#[test]
fn observe_refuses_bad_seconds_and_an_idle_wait_for_a_step() {
    let dir = TestDir::new("obs-args");
    let run = dir.path("no-run");
    let run = run.to_str().unwrap();
    for s in ["-1", "0", "NaN", "inf", "1e300"] {
        let r = formation(&["observe", run, &format!("--seconds={s}")]);
        assert_eq!(code(&r), 2, "--seconds {s}: {}", stderr(&r));
        assert!(
            stderr(&r).contains("--seconds"),
            "--seconds {s}: {}",
            stderr(&r)
        );
    }
    let r = formation(&["observe", run, "--idle", "--until-step", "5"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("--until-step"), "{}", stderr(&r));
}

/// The slow reader: attached to every agent's observer service before the first
/// state is sent, it never reads. The run's publishers are lossless towards their
/// children and the monitor; had the reader been one of their subscribers, the
/// first publisher would have waited for it after 4 batches (of 40) and failed
/// after its 30 s stall timeout (exit 3). What the reader costs the run's time is
/// measured in benches/observers.sh.
#[test]
fn a_reader_that_never_reads_holds_no_deterministic_run_back() {
    let dir = TestDir::new("obs-idle");
    // 20,000 steps: 40 batches of 512 states per agent.
    let file = example_1_until(&dir, "200.0");
    let simulated = simulated(&file, &dir);
    let out = dir.path("run");
    let launch = Background::formation(
        "launch",
        &[
            "launch",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--misbehave",
            SLOW_REFERENCE,
        ],
    );
    await_file(&out.join("run.json"), LONG);
    let mut idle = Background::formation(
        "observe --idle",
        &["observe", out.to_str().unwrap(), "--idle"],
    );
    for v in ["v1", "v2"] {
        idle.await_line(&format!("attached to {v}"), LONG);
    }
    // The vehicles publish only after the reference has: nothing was sent yet.
    let reference_journal = out.join("journal").join("reference.states");
    let journaled = JournalReader::<StateMsg>::new(&reference_journal).records();
    assert_eq!(
        journaled, 0,
        "the reference had sent states before the reader attached"
    );

    let (status, _, launch_err) = launch.finish(LONG);
    assert_eq!(status.code(), Some(0), "{launch_err}");
    assert!(
        bytes(&out.join("trajectory.csv")) == bytes(&simulated.join("trajectory.csv")),
        "trajectory.csv differs from simulate's"
    );
    // No publisher stalled and failed meanwhile: no agent was restarted.
    let report = json(&out.join("report.json"));
    let faults = report["supervision"]["faults"].as_array().expect("faults");
    assert!(faults.is_empty(), "{faults:?}");

    // The reader's queues filled up with the newest batches: it was attached all along.
    let (status, _, idle_err) = idle.finish(LONG);
    assert_eq!(status.code(), Some(0), "{idle_err}");
    for v in ["v1", "v2"] {
        let line = format!("observe: {v} queued 4 samples,");
        assert!(idle_err.contains(&line), "no {line:?} in:\n{idle_err}");
    }
    assert!(idle_err.contains("last step 20000"), "{idle_err}");
    assert_nothing_left(&out);
}

/// A reader that reads a deterministic run gets batches of the states the run
/// records, bit for bit (it may miss batches while it is behind, never alter one).
#[test]
fn a_reader_of_a_deterministic_run_gets_the_states_of_trajectory_csv() {
    let dir = TestDir::new("obs-det");
    let file = example_1_until(&dir, "200.0");
    let out = dir.path("run");
    let launch = Background::formation(
        "launch",
        &[
            "launch",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--misbehave",
            SLOW_REFERENCE,
        ],
    );
    await_file(&out.join("run.json"), LONG);
    let mut reader = Background::formation("observe", &["observe", out.to_str().unwrap()]);
    for v in ["v1", "v2"] {
        reader.await_line(&format!("attached to {v}"), LONG);
    }
    let (status, _, launch_err) = launch.finish(LONG);
    assert_eq!(status.code(), Some(0), "{launch_err}");
    let (status, read, reader_err) = reader.finish(LONG);
    assert_eq!(status.code(), Some(0), "{reader_err}");
    let counts = assert_read_states_match(&read, &out.join("trajectory.csv"));
    for v in ["v1", "v2"] {
        assert!(
            counts.get(v).copied().unwrap_or(0) >= 512,
            "{v}: {counts:?}"
        );
    }
    assert_nothing_left(&out);
}

/// Realtime, with every observer slot taken (two readers) and a vehicle killed and
/// restarted under them: the restart finds its spare slots, the run passes, and both
/// readers get the states of trajectory.csv, the restarted vehicle's included.
#[test]
fn two_readers_of_a_realtime_run_with_a_restart_get_the_states_of_trajectory_csv() {
    let dir = TestDir::new("obs-rt");
    let example = scenario("paper-example-1.toml");
    let out = dir.path("run");
    let launch = realtime_run(&example, &out, "4", &["--kill", "v1@4.0"], LONG);
    let mut readers: Vec<Background> = (0..2)
        .map(|i| {
            Background::formation(&format!("observe {i}"), &["observe", out.to_str().unwrap()])
        })
        .collect();
    for r in &mut readers {
        r.await_line("attached to v1", LONG);
    }
    let (status, _, launch_err) = launch.finish(LONG);
    assert_eq!(status.code(), Some(0), "{launch_err}");
    let report = json(&out.join("report.json"));
    assert_eq!(vehicle(&report, "v1")["restarts"], 1, "{report}");
    // Step 400 is t = 4.0: the restarted v1 published after it.
    let killed_at = 400;
    for r in readers {
        let (status, read, err) = r.finish(LONG);
        assert_eq!(status.code(), Some(0), "{err}");
        let counts = assert_read_states_match(&read, &out.join("trajectory.csv"));
        for a in ["reference", "v1", "v2"] {
            // 1001 steps in 2.5 s; a reader attaches within a few hundred ms.
            assert!(counts.get(a).copied().unwrap_or(0) > 500, "{a}: {counts:?}");
        }
        let after_restart = rows(&read)
            .iter()
            .filter(|((step, id), _)| id == "v1" && *step > killed_at + 10)
            .count();
        assert!(
            after_restart > 100,
            "v1 after its restart: {after_restart} states"
        );
    }
    assert_nothing_left(&out);
}
