//! The quick modes of `formation bench throughput`, `tree`, `outputs` and `plant` run and
//! write well-formed JSON. No timing is asserted: the machine may be anything.

mod common;

use std::process::Output;

use common::{TestDir, formation, json};
use serde_json::Value;

fn ran(out: &Output) {
    assert!(
        out.status.success(),
        "{}\n--- stdout ---\n{}\n--- stderr ---\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `v[key]` is a finite number greater than zero.
fn positive(v: &Value, key: &str) -> f64 {
    let x = v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"));
    assert!(
        x.is_finite() && x > 0.0,
        "`{key}` = {x} is not finite and positive"
    );
    x
}

#[test]
fn throughput_quick_writes_its_json() {
    let dir = TestDir::new("bench-throughput");
    let file = dir.path("throughput.json");
    let out = formation(&[
        "bench",
        "throughput",
        "--agents",
        "4",
        "--steps",
        "200",
        "--shape",
        "binary",
        "--floor",
        "--json",
        file.to_str().unwrap(),
    ]);
    ran(&out);
    let v = json(&file);
    for key in [
        "vehicle_steps_per_s",
        "simulate_vehicle_steps_per_s",
        "ratio_to_simulate",
        "startup_s",
    ] {
        positive(&v, key);
    }
    // The pipeline's floor ran on the same tree (it checks its own count of states).
    // And again with every batch journaled (the bench checks the journals held every
    // state the monitor's place counted).
    for floor in ["floor", "floor_with_journal"] {
        for key in [
            "vehicle_steps_per_s",
            "wall_s",
            "launch_ratio_to_floor",
            "bound_ratio_to_simulate",
        ] {
            positive(&v[floor], key);
        }
        assert_eq!(v[floor]["cpu"]["by_role"]["vehicle"]["processes"], 4);
    }
    // Every process's loop is in both CPU summaries: the launch's (with the
    // launcher's) and the floor's.
    assert_eq!(v["cpu"]["by_role"]["vehicle"]["processes"], 4);
    assert_eq!(v["floor"]["cpu"]["by_role"]["vehicle"]["processes"], 4);
    assert_eq!(v["floor"]["cpu"]["by_role"]["monitor"]["processes"], 1);
    assert_eq!(v["agents"], 4);
    assert_eq!(v["steps"], 200);
    assert_eq!(v["shape"], "binary");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("vehicle-steps/s"),
        "no table printed"
    );
}

#[test]
fn tree_quick_writes_its_json() {
    let dir = TestDir::new("bench-tree");
    let file = dir.path("tree.json");
    let out = formation(&[
        "bench",
        "tree",
        "--shape",
        "chain",
        "--agents",
        "3",
        "--seconds",
        "1",
        "--json",
        file.to_str().unwrap(),
    ]);
    ran(&out);
    let v = json(&file);
    assert_eq!(v["agents"], 3);
    assert_eq!(v["shape"], "chain");
    assert_eq!(v["steps"], 100);
    assert_eq!(v["depth"], 3);
    for key in ["period_ns", "startup_s", "wall_s", "edge_steps"] {
        positive(&v, key);
    }
    let rate = v["deadline_miss_rate"]
        .as_f64()
        .expect("deadline_miss_rate");
    assert!(
        rate.is_finite() && (0.0..=1.0).contains(&rate),
        "deadline_miss_rate = {rate}"
    );
    // CPU per process-tick against the floor: sane values, not timings.
    let cpu = positive(&v, "cpu_per_process_tick_ns");
    let floor = positive(&v, "floor_cpu_per_process_tick_ns");
    let ratio = positive(&v, "cpu_ratio_to_floor");
    assert!(
        (ratio - cpu / floor).abs() <= 1e-9 * ratio,
        "cpu_ratio_to_floor = {ratio}, cpu / floor = {}",
        cpu / floor
    );
    positive(&v, "wakeups_per_process_tick");
    positive(&v, "floor_wakeups_per_process_tick");
    positive(&v, "floor_worst_edge_p99_ns");
    // The floor woken by the wake board: the same processes, every child's ages.
    let board = &v["board_floor"];
    positive(board, "worst_edge_p99_ns");
    positive(board, "cpu_per_process_tick_ns");
    positive(board, "wakeups_per_process_tick");
    assert_eq!(board["cpu"]["processes"], 5, "board floor: {board}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("floor woken by the wake board"), "{stdout}");
    assert!(
        stdout.contains(
            "floor (one wake-up and one publish per process and tick, same tree): worst edge p99"
        ),
        "{stdout}"
    );
    let roles = v["cpu_by_role"].as_object().expect("cpu_by_role");
    for role in ["reference", "vehicle", "monitor", "launcher"] {
        positive(&v["cpu_by_role"], role);
        assert!(
            v["wakeups_by_role"][role]
                .as_f64()
                .is_some_and(f64::is_finite),
            "wakeups_by_role.{role} in {v}"
        );
    }
    assert_eq!(roles.len(), 4, "cpu_by_role: {roles:?}");
    assert_eq!(v["cpu"]["processes"], 5, "3 vehicles, reference, monitor");
    assert_eq!(v["cpu"]["ticks"], 101);
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("CPU per process-tick"),
        "no CPU line printed"
    );
    let levels = v["levels"].as_array().expect("levels");
    assert_eq!(levels.len(), 3, "one level per depth of the chain");
    let edges = v["edges"].as_array().expect("edges");
    assert_eq!(edges.len(), 3, "one edge per vehicle");
    for e in edges {
        for key in ["samples", "p50_ns", "p99_ns", "max_ns"] {
            positive(e, key);
        }
        assert!(
            e["deadline_misses"].as_u64().is_some(),
            "deadline_misses in {e}"
        );
    }
}

#[test]
fn throughput_across_two_hosts_writes_its_json() {
    let dir = TestDir::new("bench-throughput-hosts");
    let file = dir.path("throughput.json");
    let out = formation(&[
        "bench",
        "throughput",
        "--agents",
        "4",
        "--steps",
        "200",
        "--hosts",
        "2",
        "--json",
        file.to_str().unwrap(),
    ]);
    ran(&out);
    let v = json(&file);
    // The single-host launch against simulate, as without --hosts.
    positive(&v, "vehicle_steps_per_s");
    positive(&v, "ratio_to_simulate");
    let h = &v["across_hosts"];
    assert_eq!(h["hosts"], 2, "{h}");
    let per_host: Vec<u64> = h["vehicles_per_host"]
        .as_array()
        .expect("vehicles_per_host")
        .iter()
        .map(|n| n.as_u64().unwrap())
        .collect();
    assert_eq!(per_host, [2, 2]);
    assert!(h["cross_host_edges"].as_u64().unwrap() >= 1, "{h}");
    for key in [
        "vehicle_steps_per_s",
        "single_host_vehicle_steps_per_s",
        "ratio_to_single_host",
        "startup_s",
    ] {
        positive(h, key);
    }
    let pairs = h["pairs"].as_array().expect("pairs");
    assert_eq!(pairs.len(), 1);
    for key in [
        "single_host_wall_s",
        "wall_s",
        "ratio",
        "startup_s",
        "run_s",
    ] {
        positive(&pairs[0], key);
    }
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("2 hosts / 1 host"),
        "no comparison printed"
    );
}

#[test]
fn tree_across_two_hosts_writes_its_json() {
    let dir = TestDir::new("bench-tree-hosts");
    let file = dir.path("tree.json");
    let out = formation(&[
        "bench",
        "tree",
        "--shape",
        "binary",
        "--agents",
        "4",
        "--seconds",
        "1",
        "--hosts",
        "2",
        "--json",
        file.to_str().unwrap(),
    ]);
    ran(&out);
    let v = json(&file);
    assert_eq!(v["agents"], 4);
    assert_eq!(v["steps"], 100);
    // Four vehicles, reference, monitor and a gateway per host.
    assert_eq!(v["cpu"]["processes"], 8);
    positive(&v["cpu_by_role"], "gateway");
    // No floor across hosts.
    assert!(v.get("floor_cpu").is_none() && v.get("cpu_ratio_to_floor").is_none());
    let h = &v["across_hosts"];
    assert_eq!(h["hosts"], 2);
    let (cross, local) = (&h["cross_host"], &h["local"]);
    let count = |g: &Value| g["edges"].as_u64().unwrap();
    assert!(count(cross) >= 1, "{h}");
    assert_eq!(count(cross) + count(local), 4);
    for g in [cross, local, &h["single_host"]] {
        let rate = g["deadline_miss_rate"]
            .as_f64()
            .expect("deadline_miss_rate");
        assert!((0.0..=1.0).contains(&rate), "{g}");
        assert!(g["worst_edge_p99_ns"].as_u64().is_some(), "{g}");
        assert!(
            g["misses_without_sample"].as_u64().unwrap() <= g["deadline_misses"].as_u64().unwrap(),
            "{g}"
        );
    }
    assert_eq!(h["single_host"]["edge_steps"], 4 * 101);
    // Each host measured the other's clock.
    assert_eq!(h["clocks"].as_array().expect("clocks").len(), 2);
    let edges = v["edges"].as_array().expect("edges");
    let crossing: Vec<&Value> = edges
        .iter()
        .filter(|e| e["parent_host"] != e["child_host"])
        .collect();
    assert_eq!(crossing.len() as u64, count(cross));
    for e in edges {
        assert!(
            e["parent_host"].is_string() && e["child_host"].is_string(),
            "{e}"
        );
    }
    for e in crossing {
        assert!(e["clock_offset_ns"].is_i64(), "{e}");
    }
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("cross-host"),
        "no cross-host table printed"
    );
}

#[test]
fn outputs_quick_writes_its_json_and_times_the_before_binary() {
    let dir = TestDir::new("bench-outputs");
    let file = dir.path("outputs.json");
    // The same binary as its own "before": the row is there, its ratio near 1.
    let exe = env!("CARGO_BIN_EXE_formation");
    let out = formation(&[
        "bench",
        "outputs",
        "--agents",
        "4",
        "--steps",
        "300",
        "--repeat",
        "1",
        "--before",
        exe,
        "--json",
        file.to_str().unwrap(),
    ]);
    ran(&out);
    let v = json(&file);
    for key in [
        "trajectory_bytes",
        "simulate_s",
        "simulate_before_s",
        "launch_s",
        "launch_to_last_state_s",
        "simulation_alone_s",
        "outputs_alone_s",
        "format_floor_s",
        "write_floor_s",
        "cat_floor_s",
    ] {
        positive(&v, key);
    }
    // 4 vehicles and the reference over 301 steps, one line each, and the header.
    let csv_lines = 5 * 301 + 1;
    assert!(
        v["trajectory_bytes"].as_u64().unwrap() > csv_lines * 20,
        "{v}"
    );
    assert_eq!(v["steps"], 300);
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.contains("floor: cat to /dev/null"), "{printed}");
    assert!(printed.contains("simulate of --before"), "{printed}");
    // Nothing of the benchmark's is left in the temp folder.
    let left: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("formation-bench-outputs-")
        })
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn bad_arguments_exit_with_2() {
    for args in [
        &["bench", "throughput", "--agents", "0"][..],
        &["bench", "throughput", "--agents", "2", "--steps", "0"],
        &[
            "bench",
            "tree",
            "--shape",
            "chain",
            "--agents",
            "2",
            "--seconds",
            "0",
        ],
        &[
            "bench", "tree", "--shape", "chain", "--agents", "2", "--speed", "0",
        ],
        &["bench", "tree", "--shape", "random", "--agents", "2"],
        &["bench", "sweep", "--max", "0"],
        &["bench", "outputs", "--agents", "0"],
        &["bench", "outputs", "--agents", "4", "--repeat", "0"],
        &[
            "bench",
            "outputs",
            "--agents",
            "4",
            "--before",
            "/no/such/formation",
        ],
        &["bench", "throughput", "--agents", "4", "--hosts", "0"],
        &["bench", "throughput", "--agents", "4", "--hosts", "5"],
        &["bench", "throughput", "--agents", "4", "--repeat", "2"],
        &[
            "bench",
            "throughput",
            "--agents",
            "4",
            "--hosts",
            "2",
            "--floor",
        ],
        &[
            "bench",
            "throughput",
            "--agents",
            "4",
            "--hosts",
            "2",
            "--repeat",
            "0",
        ],
        &[
            "bench", "tree", "--shape", "chain", "--agents", "2", "--hosts", "3",
        ],
    ] {
        let out = formation(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn plant_quick_prints_every_body_and_its_floors_and_writes_its_json() {
    let dir = TestDir::new("bench-plant");
    for simulate_only in [false, true] {
        let file = dir.path(&format!("plant-{simulate_only}.json"));
        let mut args = vec![
            "bench",
            "plant",
            "--agents",
            "4",
            "--steps",
            "50",
            "--repeat",
            "1",
            "--json",
            file.to_str().unwrap(),
        ];
        if simulate_only {
            args.push("--simulate-only");
        }
        let out = formation(&args);
        ran(&out);
        let v = json(&file);
        let bodies = v["bodies"].as_array().expect("bodies");
        let names: Vec<&str> = bodies.iter().filter_map(|b| b["body"].as_str()).collect();
        assert_eq!(names, ["ideal", "actuators", "typical", "full"]);
        for b in bodies {
            positive(b, "simulate_ns_per_vehicle_step");
            positive(b, "simulate_ratio_to_ideal");
            if simulate_only {
                assert!(b["launch_ns_per_vehicle_step"].is_null(), "{b}");
            } else {
                positive(b, "launch_ns_per_vehicle_step");
                positive(b, "launch_ratio_to_ideal");
                // The loops' CPU of 66 processes, read from their records.
                positive(b, "launch_cpu_ns_per_vehicle_step");
                positive(b, "launch_cpu_floor_ratio");
                positive(b, "launch_floor_ratio");
            }
        }
        assert_eq!(bodies[0]["simulate_ratio_to_ideal"].as_f64(), Some(1.0));
        if !simulate_only {
            // A launch's floor is the ideal launch's CPU and the body's noise and delay
            // line: the actuators add neither, the full body its delay line to the noise.
            let launch_floor = |b: usize| positive(&bodies[b], "launch_floor_ratio");
            assert_eq!(launch_floor(1), launch_floor(0));
            assert!(launch_floor(0) < launch_floor(2) && launch_floor(2) < launch_floor(3));
        }
        for key in [
            "noise_floor_ns",
            "record_floor_ns",
            "measured_record_floor_ns",
            "compensation_floor_ns",
        ] {
            positive(&v, key);
        }
        // Each floor adds to the ideal run: every floor ratio is above 1, and the
        // noisy body's (record and noise) above both of the others.
        let floors = [
            "noisy_floor_ratio",
            "body_floor_ratio",
            "noisy_body_floor_ratio",
            "full_body_floor_ratio",
        ]
        .map(|k| positive(&v, k));
        assert!(floors.iter().all(|&f| f > 1.0), "{floors:?}");
        assert!(floors[2] > floors[0] && floors[2] > floors[1], "{floors:?}");
        // The full body's floor adds its delay line to the noisy body's.
        assert!(floors[3] > floors[2], "{floors:?}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        for line in [
            "noise floor:",
            "record floor:",
            "both: a noisy body",
            "compensation floor:",
        ] {
            assert!(stdout.contains(line), "no `{line}` in\n{stdout}");
        }
        assert_eq!(stdout.contains("launch CPU"), !simulate_only, "{stdout}");
    }
}
