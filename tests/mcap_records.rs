//! MCAP records (`--mcap`, `formation export`), read back with the `mcap` crate: the
//! channels and schemas, one transform, pose and state per agent per step holding
//! `trajectory.csv`'s bits (SE(2) runs, and SE(3) runs with z and the full
//! quaternion), the events of `supervision.json`, the scenario as the attachment and
//! the report as metadata; and bad exports refused, changing nothing.

mod common;

use common::{TestDir, assert_nothing_left, code, formation, json, scenario, stderr, stdout};
use formation_runtime::control::kinematics::{formation_error, relative_twist};
use formation_runtime::lie::Se2;
use foxglove::Encode;
use foxglove::messages::{FrameTransform, Log, PoseInFrame};
use prost::Message as _;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One row of trajectory.csv, as parsed floats.
#[derive(Debug, Clone, Copy)]
struct CsvRow {
    t: f64,
    x: f64,
    y: f64,
    theta: f64,
    vx: f64,
    vy: f64,
    omega: f64,
}

/// trajectory.csv as `rows[id][step]`, and the ids in file order.
fn read_csv(path: &Path) -> (Vec<String>, BTreeMap<String, Vec<CsvRow>>) {
    let text = std::fs::read_to_string(path).expect("trajectory.csv");
    let mut ids = Vec::new();
    let mut rows: BTreeMap<String, Vec<CsvRow>> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let n = |i: usize| f[i].parse::<f64>().expect("a float");
        let step: usize = f[0].parse().expect("step");
        let id = f[2].to_string();
        if step == 0 {
            ids.push(id.clone());
        }
        let agent = rows.entry(id).or_default();
        assert_eq!(agent.len(), step, "rows in step order");
        agent.push(CsvRow {
            t: n(1),
            x: n(3),
            y: n(4),
            theta: n(5),
            vx: n(6),
            vy: n(7),
            omega: n(8),
        });
    }
    (ids, rows)
}

/// The record stores a -0.0 of a protobuf field as 0.0 (documented).
fn stored(v: f64) -> u64 {
    (v + 0.0).to_bits()
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// A message as read: sequence, log time, publish time, data.
type Stored = (u32, u64, u64, Vec<u8>);

/// Everything of a record, read with the `mcap` crate.
struct Record {
    /// topic -> (schema name, schema encoding, schema data, message encoding)
    channels: BTreeMap<String, (String, String, Vec<u8>, String)>,
    /// topic -> messages (sequence, log time, publish time, data), in file order
    messages: BTreeMap<String, Vec<Stored>>,
    /// (name, media type, data)
    attachments: Vec<(String, String, Vec<u8>)>,
    metadata: Vec<(String, BTreeMap<String, String>)>,
}

fn read_record(path: &Path) -> Record {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut channels = BTreeMap::new();
    let mut messages: BTreeMap<String, Vec<Stored>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        let c = &m.channel;
        let schema = c.schema.as_ref().expect("every channel has a schema");
        channels.insert(
            c.topic.clone(),
            (
                schema.name.clone(),
                schema.encoding.clone(),
                schema.data.to_vec(),
                c.message_encoding.clone(),
            ),
        );
        messages.entry(c.topic.clone()).or_default().push((
            m.sequence,
            m.log_time,
            m.publish_time,
            m.data.to_vec(),
        ));
    }
    let summary = mcap::Summary::read(&bytes)
        .expect("a summary")
        .expect("the file has a summary");
    // Channels without messages (the events of a quiet run) are in the summary.
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().expect("every channel has a schema");
        channels.entry(c.topic.clone()).or_insert((
            schema.name.clone(),
            schema.encoding.clone(),
            schema.data.to_vec(),
            c.message_encoding.clone(),
        ));
    }
    let attachments = summary
        .attachment_indexes
        .iter()
        .map(|i| {
            let a = mcap::read::attachment(&bytes, i).expect("attachment");
            (a.name, a.media_type, a.data.to_vec())
        })
        .collect();
    let metadata = summary
        .metadata_indexes
        .iter()
        .map(|i| {
            let m = mcap::read::metadata(&bytes, i).expect("metadata");
            (m.name, m.metadata)
        })
        .collect();
    Record {
        channels,
        messages,
        attachments,
        metadata,
    }
}

/// The channels are exactly those of the ids, with Foxglove's schemas.
fn assert_channels(r: &Record, ids: &[String]) {
    let schema_of = |s: Option<foxglove::Schema>| {
        let s = s.expect("a well-known schema");
        (s.name, s.encoding, s.data.into_owned())
    };
    let (ft, pif, log) = (
        schema_of(FrameTransform::get_schema()),
        schema_of(PoseInFrame::get_schema()),
        schema_of(Log::get_schema()),
    );
    let mut want = BTreeSet::new();
    for id in ids {
        for what in ["transform", "pose", "state"] {
            want.insert(format!("/formation/{id}/{what}"));
        }
        let (n, e, d, m) = &r.channels[&format!("/formation/{id}/transform")];
        assert_eq!((n, e, d, m.as_str()), (&ft.0, &ft.1, &ft.2, "protobuf"));
        assert_eq!(n, "foxglove.FrameTransform");
        let (n, e, d, m) = &r.channels[&format!("/formation/{id}/pose")];
        assert_eq!((n, e, d, m.as_str()), (&pif.0, &pif.1, &pif.2, "protobuf"));
        assert_eq!(n, "foxglove.PoseInFrame");
        let (n, e, d, m) = &r.channels[&format!("/formation/{id}/state")];
        assert_eq!(
            (n.as_str(), e.as_str(), m.as_str()),
            ("formation.AgentState", "jsonschema", "json")
        );
        let schema: serde_json::Value = serde_json::from_slice(d).expect("a JSON schema");
        assert_eq!(schema["title"], "formation.AgentState");
    }
    want.insert("/formation/events".to_string());
    let (n, e, d, m) = &r.channels["/formation/events"];
    assert_eq!((n, e, d, m.as_str()), (&log.0, &log.1, &log.2, "protobuf"));
    assert_eq!(n, "foxglove.Log");
    let got: BTreeSet<String> = r.channels.keys().cloned().collect();
    assert_eq!(got, want);
}

/// One transform, pose and state per agent per step, holding trajectory.csv's bits;
/// the vehicles' errors and costs are those of the rows' poses, exactly.
fn assert_poses_and_states(r: &Record, dir: &Path, scenario_file: &Path) {
    let (ids, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_channels(r, &ids);
    let s = formation_runtime::scenario::load(scenario_file).expect("scenario");
    let report = json(&dir.join("report.json"));
    let steps = rows["reference"].len();
    assert_eq!(steps as u64, s.steps_total + 1);
    let received = received_times(dir);
    for (agent, id) in ids.iter().enumerate() {
        let agent_rows = &rows[id];
        let transforms = &r.messages[&format!("/formation/{id}/transform")];
        let poses = &r.messages[&format!("/formation/{id}/pose")];
        let states = &r.messages[&format!("/formation/{id}/state")];
        assert_eq!(
            (transforms.len(), poses.len(), states.len()),
            (steps, steps, steps),
            "{id}: one message of each per step"
        );
        // A vehicle: its parent's rows and its desired configuration.
        let judged = (agent > 0).then(|| {
            let v = &s.vehicles[agent - 1];
            (&rows[s.parent_id(v.parent)], v.desired)
        });
        let mut sum = 0.0;
        for (step, row) in agent_rows.iter().enumerate() {
            let ns = nanos(row.t);
            // Realtime: logged when the monitor took the state (inputs.csv's received_ns).
            let logged = received.get(&(id.clone(), step)).copied().unwrap_or(ns);
            for (what, m) in [
                ("transform", &transforms[step]),
                ("pose", &poses[step]),
                ("state", &states[step]),
            ] {
                assert_eq!(
                    (m.0 as usize, m.1, m.2),
                    (step, logged, ns),
                    "{id} {what} step {step}: sequence, log and publish time"
                );
            }
            let (hs, hc) = (row.theta / 2.0).sin_cos();
            let position = [stored(row.x), stored(row.y), 0.0f64.to_bits()];
            let rotation = [0.0f64.to_bits(), 0.0f64.to_bits(), stored(hs), stored(hc)];

            let ft = FrameTransform::decode(&transforms[step].3[..]).expect("FrameTransform");
            assert_eq!(
                (ft.parent_frame_id.as_str(), ft.child_frame_id.as_str()),
                ("world", id.as_str())
            );
            let ts = ft.timestamp.expect("timestamp");
            assert_eq!(ts.total_nanos(), ns);
            let tr = ft.translation.expect("translation");
            assert_eq!(
                [tr.x, tr.y, tr.z].map(f64::to_bits),
                position,
                "{id} step {step}"
            );
            let q = ft.rotation.expect("rotation");
            assert_eq!(
                [q.x, q.y, q.z, q.w].map(f64::to_bits),
                rotation,
                "{id} step {step}"
            );

            let p = PoseInFrame::decode(&poses[step].3[..]).expect("PoseInFrame");
            assert_eq!(p.frame_id, "world");
            assert_eq!(p.timestamp.expect("timestamp").total_nanos(), ns);
            let pose = p.pose.expect("pose");
            let (pp, pq) = (
                pose.position.expect("position"),
                pose.orientation.expect("orientation"),
            );
            assert_eq!([pp.x, pp.y, pp.z].map(f64::to_bits), position);
            assert_eq!([pq.x, pq.y, pq.z, pq.w].map(f64::to_bits), rotation);

            let st: serde_json::Value = serde_json::from_slice(&states[step].3).expect("JSON");
            let f = |k: &str| {
                st[k]
                    .as_f64()
                    .unwrap_or_else(|| panic!("{id} step {step}: {k}"))
            };
            assert_eq!(st["step"].as_u64(), Some(step as u64));
            assert_eq!(
                [f("t"), f("vx"), f("vy"), f("omega")].map(f64::to_bits),
                [row.t, row.vx, row.vy, row.omega].map(f64::to_bits),
                "{id} step {step}: the state's numbers keep every bit"
            );
            match judged {
                None => assert!(st.get("error").is_none() && st.get("cost").is_none()),
                Some((parent, desired)) => {
                    let pr = parent[step];
                    let g = Se2::new(row.x, row.y, row.theta);
                    let gp = Se2::new(pr.x, pr.y, pr.theta);
                    let error = formation_error(&desired, &gp, &g);
                    assert_eq!(f("error").to_bits(), error.to_bits(), "{id} step {step}");
                    assert_eq!(
                        f("cost").to_bits(),
                        (0.5 * s.dt * sum).to_bits(),
                        "{id} step {step}"
                    );
                    if step < s.steps_to_tf as usize {
                        let own = formation_runtime::lie::Twist::new(row.vx, row.vy, row.omega);
                        let theirs = formation_runtime::lie::Twist::new(pr.vx, pr.vy, pr.omega);
                        sum += relative_twist(&gp.between(&g), own, theirs).norm_squared();
                    }
                    let reported = common::vehicle(&report, id);
                    if step == s.steps_to_tf as usize {
                        let terminal = reported["terminal_error"].as_f64().expect("error");
                        assert!(
                            (f("error") - terminal).abs() < 1e-12,
                            "{id}: {} vs {terminal}",
                            f("error")
                        );
                    }
                    if step == steps - 1 {
                        let cost = reported["cost"].as_f64().expect("cost");
                        assert!(
                            (f("cost") - cost).abs() <= 1e-12 * cost,
                            "{id}: {} vs {cost}",
                            f("cost")
                        );
                    }
                }
            }
        }
    }
}

/// The scenario is the one attachment; the report (as written) the one metadata.
fn assert_attachment_and_metadata(r: &Record, dir: &Path, scenario_file: &Path) {
    let text = std::fs::read(scenario_file).expect("scenario text");
    assert_eq!(r.attachments.len(), 1);
    let (name, media, data) = &r.attachments[0];
    assert_eq!(
        (name.as_str(), media.as_str()),
        ("scenario.toml", "application/toml")
    );
    assert_eq!(data, &text, "the attachment is the scenario file's text");
    assert_eq!(r.metadata.len(), 1);
    let (name, meta) = &r.metadata[0];
    assert_eq!(name, "report");
    let report_text = std::fs::read_to_string(dir.join("report.json")).expect("report");
    assert_eq!(
        meta["report.json"], report_text,
        "the metadata holds report.json as written"
    );
    let report: serde_json::Value = serde_json::from_str(&report_text).expect("report JSON");
    for key in ["scenario", "mode", "law", "discretization"] {
        assert_eq!(meta[key], report[key].as_str().expect(key), "{key}");
    }
    assert_eq!(meta["passed"], report["passed"].to_string());
}

/// The events of the record: (log time, publish time, Log).
fn events(r: &Record) -> Vec<(u64, u64, Log)> {
    r.messages
        .get("/formation/events")
        .map_or(&[][..], Vec::as_slice)
        .iter()
        .map(|(_, log, publish, data)| (*log, *publish, Log::decode(&data[..]).expect("Log")))
        .collect()
}

#[test]
fn simulate_records_every_pose_and_state_with_the_csvs_bits_and_export_rewrites_it_identically() {
    let dir = TestDir::new("mcap-simulate");
    let out = dir.path("run");
    let file = scenario("paper-example-3.toml");
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--mcap",
    ]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let record = read_record(&out.join("run.mcap"));
    assert_poses_and_states(&record, &out, &file);
    assert_attachment_and_metadata(&record, &out, &file);
    assert!(events(&record).is_empty(), "a simulation has no faults");
    for (topic, states) in record
        .messages
        .iter()
        .filter(|(t, _)| t.ends_with("/state"))
    {
        for m in states {
            let v: serde_json::Value = serde_json::from_slice(&m.3).expect("state JSON");
            assert!(v.get("input").is_none(), "{topic}: {v}");
        }
    }

    // The record is a function of the run's files: export rewrites the same bytes.
    let first = std::fs::read(out.join("run.mcap")).expect("record");
    let r = formation(&[
        "export",
        out.to_str().unwrap(),
        "--mcap",
        "--scenario",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert!(stdout(&r).contains("run.mcap: written"), "{}", stdout(&r));
    assert!(
        std::fs::read(out.join("run.mcap")).expect("record") == first,
        "export differs from simulate --mcap"
    );

    // A new run into the folder removes the previous run's record.
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert!(
        !out.join("run.mcap").exists(),
        "the previous run's record is cleared"
    );
}

#[test]
fn a_launch_with_a_kill_records_its_fault_and_restart_as_events() {
    let dir = TestDir::new("mcap-launch");
    let out = dir.path("run");
    let file = scenario("paper-example-3.toml");
    let r = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--kill",
        "v2@2",
        "--mcap",
    ]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert_nothing_left(&out);
    let record = read_record(&out.join("run.mcap"));
    assert_poses_and_states(&record, &out, &file);
    assert_attachment_and_metadata(&record, &out, &file);
    assert!(
        std::fs::read(out.join("scenario.toml")).expect("copy")
            == std::fs::read(&file).expect("file"),
        "the launch folder's scenario.toml is the file given"
    );

    let supervision = json(&out.join("supervision.json"));
    let report = json(&out.join("report.json"));
    let s = formation_runtime::scenario::load(&file).expect("scenario");
    let faults = supervision["faults"].as_array().expect("faults");
    assert!(
        faults
            .iter()
            .any(|f| f["kind"] == "kill" && f["agent"] == "v2" && f["outcome"] == "restarted"),
        "the kill landed: {faults:?}"
    );
    let logs = events(&record);
    for (log, publish, e) in &logs {
        assert_eq!(log, publish);
        assert_eq!(e.timestamp.expect("timestamp").total_nanos(), *log);
    }
    let mut expected = 0;
    for f in faults {
        let agent = f["agent"].as_str().expect("agent");
        let kind = f["kind"].as_str().expect("kind");
        let outcome = f["outcome"].as_str().expect("outcome");
        // Deterministic: the step the fault landed at.
        let step = f["step"]
            .as_u64()
            .expect("a deterministic fault has its step");
        let ns = nanos(s.time(step));
        let prefix = format!("{kind} {agent} at t = ");
        let fault = logs.iter().find(|(t, _, e)| {
            *t == ns
                && e.name == agent
                && e.message.starts_with(&prefix)
                && e.message.contains(&format!(": {outcome}"))
        });
        let (_, _, fault) = fault.unwrap_or_else(|| panic!("no event for {f}: {logs:?}"));
        assert_eq!(fault.level, foxglove::messages::log::Level::Warning as i32);
        assert!(
            fault
                .message
                .contains(&format!("(step {step}), pid {}", f["pid"])),
            "{}",
            fault.message
        );
        expected += 1;
        if outcome == "restarted" {
            let restart = logs.iter().find(|(t, _, e)| {
                *t == ns && e.name == agent && e.message.starts_with(&format!("restart {agent}: "))
            });
            let (_, _, restart) =
                restart.unwrap_or_else(|| panic!("no restart event for {f}: {logs:?}"));
            assert_eq!(restart.level, foxglove::messages::log::Level::Info as i32);
            expected += 1;
        }
    }
    // Stalls and rejections are counted in the report (without a time): one event
    // per vehicle that had any, at the end of the run.
    let end = nanos(s.time(s.steps_total));
    for v in report["vehicles"].as_array().expect("vehicles") {
        let id = v["id"].as_str().expect("id");
        for (key, word) in [("stalls", "stall"), ("rejected", "rejected")] {
            if v[key].as_u64().expect(key) > 0 {
                assert!(
                    logs.iter().any(|(t, _, e)| *t == end
                        && e.message.starts_with(&format!("{word} {id}: {}", v[key]))),
                    "no {word} event for {id}: {logs:?}"
                );
                expected += 1;
            }
        }
    }
    assert_eq!(logs.len(), expected, "no other events: {logs:?}");

    // The launch folder holds its scenario: export finds it and rewrites the same bytes.
    let first = std::fs::read(out.join("run.mcap")).expect("record");
    let r = formation(&["export", out.to_str().unwrap(), "--mcap"]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert!(
        std::fs::read(out.join("run.mcap")).expect("record") == first,
        "export differs from launch --mcap"
    );
}

#[test]
fn a_realtime_record_holds_the_csvs_bits_at_scenario_times() {
    let dir = TestDir::new("mcap-realtime");
    let out = dir.path("run");
    let file = scenario("paper-example-1.toml");
    let r = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "8",
        "--mcap",
    ]);
    // The verdict of a realtime run depends on the machine's load; the record does not.
    assert!(matches!(code(&r), 0 | 1), "{}{}", stdout(&r), stderr(&r));
    assert_nothing_left(&out);
    let record = read_record(&out.join("run.mcap"));
    assert_poses_and_states(&record, &out, &file);
    assert_attachment_and_metadata(&record, &out, &file);
    assert_eq!(json(&out.join("report.json"))["mode"], "realtime");
    assert_inputs(&record, &out.join("inputs.csv"));
    let first = std::fs::read(out.join("run.mcap")).expect("record");
    let r = formation(&["export", out.to_str().unwrap(), "--mcap"]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert!(
        std::fs::read(out.join("run.mcap")).expect("record") == first,
        "export differs from launch --mcap"
    );
}

/// `inputs.csv`'s `received_ns` by (agent, step), where it has one (none without the file).
fn received_times(dir: &Path) -> BTreeMap<(String, usize), u64> {
    let Ok(text) = std::fs::read_to_string(dir.join("inputs.csv")) else {
        return BTreeMap::new();
    };
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let t: u64 = f[5].parse().ok()?;
            Some(((f[1].to_string(), f[0].parse().ok()?), t))
        })
        .collect()
}

/// Every state message says what `inputs.csv` says its state was computed from.
fn assert_inputs(r: &Record, inputs: &Path) {
    let text = std::fs::read_to_string(inputs).expect("inputs.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("step,id,input,input_step,input_age_ns,received_ns")
    );
    let mut parents = 0;
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let (step, id, input) = (f[0].parse::<usize>().expect("step"), f[1], f[2]);
        let m = &r.messages[&format!("/formation/{id}/state")][step];
        let v: serde_json::Value = serde_json::from_slice(&m.3).expect("state JSON");
        assert_eq!(v["step"], step as u64, "{line}");
        assert_eq!(v["input"], input, "{line}");
        if input == "parent" {
            parents += 1;
            assert_eq!(v["input_step"].to_string(), f[3], "{line}");
            assert_eq!(v["input_age_ns"].to_string(), f[4], "{line}");
        } else {
            assert!(v.get("input_step").is_none(), "{line}: {v}");
        }
        rows += 1;
    }
    let states: usize = r
        .messages
        .iter()
        .filter(|(topic, _)| topic.ends_with("/state"))
        .map(|(_, m)| m.len())
        .sum();
    assert_eq!(rows, states, "one row of inputs.csv per state message");
    assert!(parents > 0, "no state computed from a parent sample");
    assert!(
        !received_times(inputs.parent().expect("folder")).is_empty(),
        "no state taken from a stream"
    );
}

/// The names in a folder, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn export_refuses_a_folder_it_cannot_record_naming_the_file_and_changing_nothing() {
    let dir = TestDir::new("mcap-export-bad");
    let out = dir.path("run");
    let file = scenario("paper-example-1.toml");
    let (file_s, out_s) = (file.to_str().unwrap(), out.to_str().unwrap());
    let r = formation(&["simulate", file_s, "--out", out_s]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let before = listing(&out);

    // A simulate folder has no scenario.toml.
    let r = formation(&["export", out_s, "--mcap"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("no scenario.toml") && stderr(&r).contains("--scenario FILE"),
        "{}",
        stderr(&r)
    );
    // Nothing asked for.
    let r = formation(&["export", out_s, "--scenario", file_s]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("give --mcap"), "{}", stderr(&r));
    // Another scenario's report.
    let other = scenario("paper-example-2.toml");
    let r = formation(&[
        "export",
        out_s,
        "--mcap",
        "--scenario",
        other.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("report.json: a report of scenario \"paper-example-1\""),
        "{}",
        stderr(&r)
    );

    // A truncated trajectory: the file and the line.
    let csv = out.join("trajectory.csv");
    let full = std::fs::read_to_string(&csv).expect("csv");
    let cut: String = full.lines().take(10).map(|l| format!("{l}\n")).collect();
    std::fs::write(&csv, &cut).expect("cut");
    let r = formation(&["export", out_s, "--mcap", "--scenario", file_s]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("trajectory.csv:11: the file ends after 9 rows"),
        "{}",
        stderr(&r)
    );
    // No trajectory at all.
    std::fs::remove_file(&csv).expect("remove");
    let r = formation(&["export", out_s, "--mcap", "--scenario", file_s]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("trajectory.csv: cannot read the trajectory"),
        "{}",
        stderr(&r)
    );
    std::fs::write(&csv, &full).expect("restore");
    assert_eq!(listing(&out), before, "a refused export changes nothing");

    // Not a folder.
    let r = formation(&["export", dir.path("none").to_str().unwrap(), "--mcap"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("not a run's output folder"),
        "{}",
        stderr(&r)
    );
}

#[test]
fn a_scenario_before_time_zero_is_refused_before_anything_runs() {
    let dir = TestDir::new("mcap-negative");
    let text = std::fs::read_to_string(scenario("paper-example-1.toml")).expect("scenario");
    assert!(text.contains("t0 = 0.0"), "the example starts at 0");
    let file = dir.path("early.toml");
    std::fs::write(&file, text.replace("t0 = 0.0", "t0 = -1.0")).expect("write");
    let out = dir.path("run");
    for command in ["simulate", "launch"] {
        let r = formation(&[
            command,
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--mcap",
        ]);
        assert_eq!(code(&r), 2, "{command}: {}", stderr(&r));
        assert!(stderr(&r).contains("t0 = -1"), "{command}: {}", stderr(&r));
        assert!(!out.exists(), "{command}: nothing is written");
    }
    // Without --mcap the scenario runs.
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
}

/// The SE(3) columns after `step,t,id`.
const SE3_COLUMNS: [&str; 13] = [
    "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz",
];

/// An SE(3) trajectory.csv: `rows[id][step]` = (t, the 13 columns).
type Se3Rows = BTreeMap<String, Vec<(f64, [f64; 13])>>;

/// An SE(3) trajectory.csv as [`Se3Rows`], and the ids in file order.
fn read_se3_csv(path: &Path) -> (Vec<String>, Se3Rows) {
    let text = std::fs::read_to_string(path).expect("trajectory.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(format!("step,t,id,{}", SE3_COLUMNS.join(",")).as_str())
    );
    let mut ids = Vec::new();
    let mut rows = Se3Rows::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 16, "{line}");
        let step: usize = f[0].parse().expect("step");
        let id = f[2].to_string();
        if step == 0 {
            ids.push(id.clone());
        }
        let values: [f64; 13] = std::array::from_fn(|i| f[3 + i].parse::<f64>().expect("a float"));
        let agent = rows.entry(id).or_default();
        assert_eq!(agent.len(), step, "rows in step order");
        agent.push((f[1].parse().expect("t"), values));
    }
    (ids, rows)
}

#[test]
fn an_se3_simulation_records_z_and_the_full_quaternion_row_for_row_and_export_rewrites_it() {
    use formation_runtime::lie::{Se3, Twist3};
    use formation_runtime::scenario::AnyScenario;
    let dir = TestDir::new("mcap-se3");
    let out = dir.path("run");
    let file = scenario("se3-helix-4.toml");
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--mcap",
    ]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let record = read_record(&out.join("run.mcap"));
    assert_attachment_and_metadata(&record, &out, &file);
    assert!(events(&record).is_empty(), "a simulation has no faults");
    let Ok(AnyScenario::Se3(s)) = formation_runtime::scenario::load_any(&file) else {
        panic!("se3-helix-4 is an SE(3) scenario");
    };
    let report = json(&out.join("report.json"));
    assert_eq!(report["group"], "SE3");
    let (ids, rows) = read_se3_csv(&out.join("trajectory.csv"));
    assert_eq!(ids, ["reference", "v1", "v2", "v3", "v4"]);

    // The channels: Foxglove's schemas for the poses, the SE(3) state schema.
    let ft_schema = FrameTransform::get_schema().expect("schema");
    let mut topics = BTreeSet::from(["/formation/events".to_string()]);
    for id in &ids {
        for what in ["transform", "pose", "state"] {
            topics.insert(format!("/formation/{id}/{what}"));
        }
        let (n, e, d, m) = &channel(&record, &format!("/formation/{id}/transform"));
        assert_eq!(
            (n.as_str(), e.as_str(), d, m.as_str()),
            (
                "foxglove.FrameTransform",
                "protobuf",
                &ft_schema.data.to_vec(),
                "protobuf"
            )
        );
        let (n, e, d, m) = &channel(&record, &format!("/formation/{id}/state"));
        assert_eq!(
            (n.as_str(), e.as_str(), m.as_str()),
            ("formation.AgentStateSE3", "jsonschema", "json")
        );
        let schema: serde_json::Value = serde_json::from_slice(d).expect("a JSON schema");
        let required: Vec<&str> = schema["required"]
            .as_array()
            .expect("required")
            .iter()
            .map(|k| k.as_str().expect("key"))
            .collect();
        assert_eq!(
            required[2..],
            SE3_COLUMNS,
            "the schema names the SE(3) fields"
        );
    }
    assert_eq!(
        record.channels.keys().cloned().collect::<BTreeSet<_>>(),
        topics
    );

    let steps = rows["reference"].len();
    assert_eq!(steps as u64, s.steps_total + 1);
    let (mut z_moves, mut tilted) = (false, false);
    for (agent, id) in ids.iter().enumerate() {
        let transforms = &record.messages[&format!("/formation/{id}/transform")];
        let poses = &record.messages[&format!("/formation/{id}/pose")];
        let states = &record.messages[&format!("/formation/{id}/state")];
        assert_eq!(
            (transforms.len(), poses.len(), states.len()),
            (steps, steps, steps),
            "{id}: one message of each per step"
        );
        let judged = (agent > 0).then(|| {
            let v = &s.vehicles[agent - 1];
            (&rows[s.parent_id(v.parent)], v.desired)
        });
        let mut sum = 0.0;
        for (step, (t, c)) in rows[id].iter().enumerate() {
            let ns = nanos(*t);
            let [x, y, z, qw, qx, qy, qz] = [c[0], c[1], c[2], c[3], c[4], c[5], c[6]];
            z_moves |= z != 0.0;
            tilted |= qx.abs() > 0.01 || qy.abs() > 0.01;
            let position = [stored(x), stored(y), stored(z)];
            let ft = FrameTransform::decode(&transforms[step].3[..]).expect("FrameTransform");
            assert_eq!(
                (transforms[step].0 as usize, transforms[step].2),
                (step, ns)
            );
            assert_eq!(
                (ft.parent_frame_id.as_str(), ft.child_frame_id.as_str()),
                ("world", id.as_str())
            );
            assert_eq!(ft.timestamp.expect("timestamp").total_nanos(), ns);
            let tr = ft.translation.expect("translation");
            assert_eq!(
                [tr.x, tr.y, tr.z].map(f64::to_bits),
                position,
                "{id} {step}"
            );
            let q = ft.rotation.expect("rotation");
            for (got, want) in [q.w, q.x, q.y, q.z].into_iter().zip([qw, qx, qy, qz]) {
                assert!((got - want).abs() <= 1e-12, "{id} step {step}: {q:?}");
            }
            let p = PoseInFrame::decode(&poses[step].3[..]).expect("PoseInFrame");
            let pose = p.pose.expect("pose");
            assert_eq!(pose.position, ft.translation, "{id} step {step}");
            assert_eq!(pose.orientation, ft.rotation, "{id} step {step}");

            // The state: the whole row with every bit, then error and cost.
            let st: serde_json::Value = serde_json::from_slice(&states[step].3).expect("JSON");
            let f = |k: &str| st[k].as_f64().unwrap_or_else(|| panic!("{id} {step}: {k}"));
            assert_eq!(st["step"].as_u64(), Some(step as u64));
            assert_eq!(f("t").to_bits(), t.to_bits());
            for (k, v) in SE3_COLUMNS.iter().zip(c) {
                assert_eq!(f(k).to_bits(), v.to_bits(), "{id} step {step}: {k}");
            }
            let Some((parent, desired)) = judged else {
                assert!(st.get("error").is_none() && st.get("cost").is_none());
                continue;
            };
            let pc = parent[step].1;
            let pose_of = |c: &[f64; 13]| Se3 {
                q: [c[3], c[4], c[5], c[6]],
                p: [c[0], c[1], c[2]],
            };
            let (g, gp) = (pose_of(c), pose_of(&pc));
            let error = formation_error(&desired, &gp, &g);
            assert_eq!(f("error").to_bits(), error.to_bits(), "{id} step {step}");
            assert_eq!(
                f("cost").to_bits(),
                (0.5 * s.dt * sum).to_bits(),
                "{id} {step}"
            );
            if step < s.steps_to_tf as usize {
                let twist = |c: &[f64; 13]| Twist3::new([c[7], c[8], c[9]], [c[10], c[11], c[12]]);
                sum += relative_twist(&gp.between(&g), twist(c), twist(&pc)).norm_squared();
            }
            let reported = common::vehicle(&report, id);
            if step == s.steps_to_tf as usize {
                let terminal = reported["terminal_error"].as_f64().expect("error");
                assert!(
                    (f("error") - terminal).abs() < 1e-12,
                    "{id}: {} vs {terminal}",
                    f("error")
                );
            }
            if step == steps - 1 {
                let cost = reported["cost"].as_f64().expect("cost");
                assert!(
                    (f("cost") - cost).abs() <= 1e-12 * cost,
                    "{id}: {} vs {cost}",
                    f("cost")
                );
            }
        }
    }
    assert!(z_moves && tilted, "the helix run climbs and tilts");

    // The record is a function of the run's files: export rewrites the same bytes.
    let first = std::fs::read(out.join("run.mcap")).expect("record");
    let r = formation(&[
        "export",
        out.to_str().unwrap(),
        "--mcap",
        "--scenario",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert!(
        std::fs::read(out.join("run.mcap")).expect("record") == first,
        "export differs from simulate --mcap"
    );
}

/// A channel's (schema name, schema encoding, schema data, message encoding).
fn channel(r: &Record, topic: &str) -> (String, String, Vec<u8>, String) {
    r.channels
        .get(topic)
        .unwrap_or_else(|| panic!("no channel {topic}"))
        .clone()
}

#[test]
fn export_refuses_a_scenario_on_another_group_than_the_reports() {
    let dir = TestDir::new("mcap-export-group");
    let out = dir.path("run");
    let se2 = scenario("paper-example-1.toml");
    let r = formation(&[
        "simulate",
        se2.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let before = listing(&out);
    // An SE(3) scenario of the same name.
    let text = std::fs::read_to_string(scenario("se3-helix-4.toml")).expect("scenario");
    assert!(text.contains("name = \"se3-helix-4\""));
    let se3 = dir.path("se3-named-like-example-1.toml");
    std::fs::write(&se3, text.replace("se3-helix-4", "paper-example-1")).expect("write");
    let r = formation(&[
        "export",
        out.to_str().unwrap(),
        "--mcap",
        "--scenario",
        se3.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("report.json: a report of an SE(2) run; the scenario (")
            && stderr(&r).contains("se3-named-like-example-1.toml) is on SE(3)"),
        "{}",
        stderr(&r)
    );
    assert_eq!(listing(&out), before, "a refused export changes nothing");
}

/// A run with bodies: each vehicle's measured pose is a channel of its own, the pose of
/// plant.csv's row at every step; `export` of the folder writes the same bytes as
/// `simulate --mcap`, and a launch's record has the channels too.
#[test]
fn a_run_with_bodies_records_each_vehicles_measured_pose() {
    let dir = TestDir::new("mcap-bodies");
    let file = scenario("plant-lag-noise.toml");
    let sim = dir.path("sim");
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
        "--mcap",
    ]);
    assert_eq!(code(&r), 1, "{}", stderr(&r)); // v2 misses by design
    let record = read_record(&sim.join("run.mcap"));
    let plant = std::fs::read_to_string(sim.join("plant.csv")).expect("plant.csv");
    let rows: Vec<Vec<f64>> = plant
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some("v3"))
        .map(|l| {
            l.split(',')
                .skip(3)
                .map(|v| v.parse().expect("a number"))
                .collect()
        })
        .collect();
    let poses = &record.messages["/formation/v3/measured_pose"];
    assert_eq!(poses.len(), 1001);
    assert_eq!(rows.len(), 1001);
    for step in [0, 250, 500, 1000] {
        let p = PoseInFrame::decode(&poses[step].3[..]).expect("PoseInFrame");
        let position = p.pose.expect("pose").position.expect("position");
        assert_eq!(
            (position.x, position.y),
            (rows[step][0], rows[step][1]),
            "step {step}"
        );
    }
    assert!(
        !record
            .messages
            .contains_key("/formation/reference/measured_pose")
    );
    // The true pose differs from the measured one (noise, delay).
    let true_pose = PoseInFrame::decode(&record.messages["/formation/v3/pose"][500].3[..])
        .expect("PoseInFrame");
    let x = true_pose.pose.expect("pose").position.expect("position").x;
    assert_ne!(x, rows[500][0]);
    // export == simulate --mcap, byte for byte.
    let written = std::fs::read(sim.join("run.mcap")).expect("run.mcap");
    std::fs::remove_file(sim.join("run.mcap")).expect("remove");
    let r = formation(&[
        "export",
        sim.to_str().unwrap(),
        "--mcap",
        "--scenario",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert!(std::fs::read(sim.join("run.mcap")).expect("run.mcap") == written);
    // A launch records them too.
    let launched = dir.path("launch");
    let r = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        launched.to_str().unwrap(),
        "--mcap",
    ]);
    assert_eq!(code(&r), 1, "{}{}", stdout(&r), stderr(&r));
    let record = read_record(&launched.join("run.mcap"));
    for id in ["v1", "v2", "v3", "v4"] {
        assert_eq!(
            record.messages[&format!("/formation/{id}/measured_pose")].len(),
            1001
        );
    }
    assert_nothing_left(&launched);
}
