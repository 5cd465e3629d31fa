//! Writes a run's MCAP record: the scenario as an attachment, the report as
//! metadata, then step by step every agent's transform, pose and state, with the
//! events merged in at their times.

use super::channels::Channels;
use super::events::Event;
use super::fields::StateRow;
use super::state::{self, Judged};
use super::time::{check_span, nanos, timestamp};
use super::{ATTACHMENT, METADATA, McapError, messages};
use crate::atomic::write_atomic;
use crate::rows::Rows;
use crate::{InputSource, RecordGroup, Report};
use ::mcap::records::{MessageHeader, Metadata};
use ::mcap::{Attachment, WriteOptions, Writer};
use formation_core::scenario::Scenario;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{self, Seek, Write};
use std::path::Path;

/// Everything a record is made of, on the run's group.
pub struct RunRecord<'a, G: RecordGroup> {
    /// The validated scenario of the run.
    pub scenario: &'a Scenario<G>,
    /// The trajectory as `trajectory.csv` holds it (a [`Trajectory`](crate::Trajectory)
    /// in memory, or a [`Table`](crate::Table) read back).
    pub rows: &'a dyn Rows<G>,
    pub report: &'a Report,
    /// `report.json` exactly as written.
    pub report_json: &'a str,
    /// The scenario file's text.
    pub scenario_text: &'a str,
    /// The run's events ([`events`](super::events())).
    pub events: &'a [Event],
    /// A realtime run's `inputs.csv`, read back: each state message then says what
    /// its state was computed from (parent step and its age).
    pub inputs: Option<&'a dyn InputSource>,
    /// A run with bodies: what each vehicle measured (`plant.csv`'s rows, in a table of
    /// every agent), written as its own channel per vehicle.
    pub measured: Option<&'a dyn Rows<G>>,
}

/// Writes `run` as the MCAP file `path`, atomically (a temporary name, renamed into
/// place once complete; a failure leaves nothing). A run that cannot be recorded
/// (times outside MCAP's range, a trajectory of other agents or steps than the
/// scenario's) is refused before anything is written.
pub fn write_mcap<G: RecordGroup>(path: &Path, run: &RunRecord<'_, G>) -> Result<(), McapError> {
    check(run)?;
    write_atomic(path, |w| encode(run, w).map_err(io::Error::other))?;
    Ok(())
}

/// Refuses a run that [`encode`] cannot record.
fn check<G: RecordGroup>(run: &RunRecord<'_, G>) -> Result<(), McapError> {
    let s = run.scenario;
    check_span(s.t0, s.time(s.steps_total))?;
    let expected = std::iter::once("reference").chain(s.vehicles.iter().map(|v| v.id.as_str()));
    let same_agents = run.rows.ids().iter().map(String::as_str).eq(expected);
    if !same_agents || run.rows.len() as u64 != s.steps_total + 1 {
        return Err(McapError::Mismatch(format!(
            "the trajectory has {} steps of agents {:?}; the scenario {:?} has {} steps of \
             reference and {} vehicles",
            run.rows.len(),
            run.rows.ids(),
            s.name,
            s.steps_total + 1,
            s.vehicles.len()
        )));
    }
    Ok(())
}

/// Writes the record of `run` to `out` (see [`write_mcap`], which checks it first).
pub fn encode<G: RecordGroup, W: Write + Seek>(
    run: &RunRecord<'_, G>,
    out: W,
) -> Result<(), McapError> {
    let s = run.scenario;
    let options = WriteOptions::new()
        .compression(None)
        .library(format!("formation {}", env!("CARGO_PKG_VERSION")));
    let mut w = Writer::with_options(out, options)?;
    let start = nanos(s.t0);
    w.attach(&Attachment {
        log_time: start,
        create_time: start,
        name: ATTACHMENT.to_string(),
        media_type: "application/toml".to_string(),
        data: Cow::Borrowed(run.scenario_text.as_bytes()),
    })?;
    w.write_metadata(&Metadata {
        name: METADATA.to_string(),
        metadata: report_metadata(run.report, run.report_json),
    })?;
    let ids = run.rows.ids();
    let channels = Channels::add(&mut w, ids, G::Row::schema(), run.measured.is_some())?;
    let mut tracks = state::tracks(s, run.report, ids);
    let tf_step = s.steps_to_tf as usize;
    let mut judged: Vec<Option<Judged>> = vec![None; ids.len()];
    let mut events = run.events.iter().enumerate().peekable();
    let mut buf = Vec::new();
    for step in 0..run.rows.len() {
        let t = run.rows.time(step);
        let (ns, stamp) = (nanos(t), timestamp(nanos(t)));
        // Log time: when the monitor took the state (realtime runs), else the step's time.
        let header = |channel_id, agent: usize| MessageHeader {
            channel_id,
            sequence: u32::try_from(step).unwrap_or(u32::MAX),
            log_time: run
                .inputs
                .and_then(|i| i.received_ns(agent, step))
                .unwrap_or(ns),
            publish_time: ns,
        };
        for track in &mut tracks {
            judged[track.agent] = Some(track.step(run.rows, step, tf_step, s.dt));
        }
        for (agent, id) in ids.iter().enumerate() {
            let row = run.rows.row(agent, step);
            messages::encode(&messages::transform(id, &row, stamp), &mut buf)?;
            w.write_to_known_channel(&header(channels.transform[agent], agent), &buf)?;
            messages::encode(&messages::pose(&row, stamp), &mut buf)?;
            w.write_to_known_channel(&header(channels.pose[agent], agent), &buf)?;
            let input = run.inputs.map(|i| i.input(agent, step));
            messages::state(&mut buf, step, t, &row, judged[agent], input)?;
            w.write_to_known_channel(&header(channels.state[agent], agent), &buf)?;
            if let (Some(measured), Some(k)) = (run.measured, agent.checked_sub(1)) {
                let row = measured.row(agent, step);
                messages::encode(&messages::pose(&row, stamp), &mut buf)?;
                w.write_to_known_channel(&header(channels.measured_pose[k], agent), &buf)?;
            }
        }
        // Events up to this step's time, after the step's states.
        while let Some((n, e)) = events.next_if(|(_, e)| nanos(e.t) <= ns) {
            write_event(&mut w, channels.events, n, e, &mut buf)?;
        }
    }
    for (n, e) in events {
        write_event(&mut w, channels.events, n, e, &mut buf)?;
    }
    w.finish()?;
    Ok(())
}

fn write_event<W: Write + Seek>(
    w: &mut Writer<W>,
    channel_id: u16,
    n: usize,
    event: &Event,
    buf: &mut Vec<u8>,
) -> Result<(), McapError> {
    let ns = nanos(event.t);
    messages::encode(&messages::log(event, timestamp(ns)), buf)?;
    let header = MessageHeader {
        channel_id,
        sequence: u32::try_from(n).unwrap_or(u32::MAX),
        log_time: ns,
        publish_time: ns,
    };
    Ok(w.write_to_known_channel(&header, buf)?)
}

/// The report's metadata: `report.json` in full, and its summary fields.
fn report_metadata(report: &Report, json: &str) -> BTreeMap<String, String> {
    BTreeMap::from([
        ("report.json".to_string(), json.to_string()),
        ("scenario".to_string(), report.scenario.clone()),
        ("mode".to_string(), report.mode.clone()),
        ("law".to_string(), report.law.clone()),
        ("discretization".to_string(), report.discretization.clone()),
        ("passed".to_string(), report.passed.to_string()),
        ("tolerance".to_string(), report.tolerance.to_string()),
    ])
}
