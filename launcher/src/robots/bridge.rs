//! Where a host's robots meet the run's shared memory: one ROS 2 session per host
//! (the launcher's) carries every robot of the host, so that no vehicle process
//! opens a Zenoh session of its own (at 64 robots on 2 cores, 64 sessions were most
//! of the machine, BENCHMARKS "Robots over ROS 2").
//!
//! - **Poses in**: each readable pose, in the Zenoh callback that received it, goes on
//!   to the robot's vehicle on `robot/<id>/pose` ([`RobotPose`]).
//! - **Commands out**: a thread waits on the robot vehicles' state services (woken by
//!   each state's notification) and sends the twist of each vehicle's newest state to
//!   its robot, stamped with the time the vehicle published it; the state of the run's
//!   last step stops the robot instead (nothing is held past the end).
//! - A dead vehicle's robot is stopped by the supervisor ([`super::Robots`]), and
//!   nothing its vehicle published before it died is sent after that stop; its
//!   restarted process's states are sent again.
//! - A signal to the launcher stops every robot from this thread at its next wake
//!   (a state's arrival, or 10 ms), ahead of the supervisor's own stop.

use crate::robots::Entry;
use formation_agents::Mode;
use formation_agents::ports::Mailbox;
use formation_agents::ros2::RobotPose;
use formation_agents::topology::{agent_of, limits_of};
use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::iceoryx2::prelude::{Node, ipc_threadsafe};
use formation_runtime::transport::{
    PoseOutlet, RunNamespace, StateSample, StateSubscriber, Waiter, monotonic_ns,
    realtime_minus_monotonic_ns,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// How long the command thread sleeps at most between looks at its stop flag and at
/// the launcher's signals.
const WAKE: std::time::Duration = std::time::Duration::from_millis(10);

/// The first failure of the bridge, for the supervisor (which then aborts the run).
pub type Failure = Arc<Mutex<Option<String>>>;

fn fail(failure: &Failure, why: String) {
    let mut f = failure.lock().unwrap_or_else(|e| e.into_inner());
    f.get_or_insert(why);
}

/// The bridge of a running launch; stopped (thread joined, poses no longer
/// forwarded, ports closed) by [`Bridge::stop`] or its drop.
pub struct Bridge<G: RunGroup> {
    entries: Arc<[Entry<G>]>,
    stop: Arc<AtomicBool>,
    commands: Option<JoinHandle<()>>,
    _poses: Node<ipc_threadsafe::Service>,
}

impl<G: RunGroup> Bridge<G> {
    /// Starts forwarding in the run's namespace `ns`. Once `interrupted` says so (a
    /// signal to the launcher), every robot is stopped at once and nothing more is
    /// sent, before the supervisor has even seen the signal.
    pub fn start(
        entries: Arc<[Entry<G>]>,
        ns: &RunNamespace,
        s: &Scenario<G>,
        failure: Failure,
        interrupted: fn() -> bool,
    ) -> anyhow::Result<Self> {
        let poses = ns.create_node_of::<ipc_threadsafe::Service>("launcher-robot-poses")?;
        let mut bridge = Bridge {
            entries,
            stop: Arc::new(AtomicBool::new(false)),
            commands: None,
            _poses: poses,
        };
        // A failure half-way drops what was made (the drop stops the forwarding).
        for e in bridge.entries.iter() {
            let outlet = PoseOutlet::<formation_agents::Msg<G>, _>::create(&bridge._poses, &e.id)?;
            let (failure, mut number) = (failure.clone(), 0u64);
            e.link.forward_poses(Box::new(move |sample| {
                number += 1;
                if let Err(err) = outlet.send(RobotPose::of(sample, number).to_msg()) {
                    fail(&failure, format!("passing a pose on to its vehicle: {err}"));
                }
            }));
        }
        let (entries, stop, ns, s) = (
            bridge.entries.clone(),
            bridge.stop.clone(),
            ns.clone(),
            s.clone(),
        );
        let thread = std::thread::Builder::new()
            .name("robot-commands".into())
            .spawn(move || {
                if let Err(why) = forward_commands(&entries, &ns, &s, &stop, interrupted) {
                    fail(&failure, why);
                }
            })?;
        bridge.commands = Some(thread);
        Ok(bridge)
    }

    /// Stops forwarding.
    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.commands.take() {
            let _ = t.join();
        }
        for e in self.entries.iter() {
            e.link.stop_forwarding();
        }
    }
}

impl<G: RunGroup> Drop for Bridge<G> {
    fn drop(&mut self) {
        self.stop();
    }
}

/// The command thread's loop, until `stop`.
fn forward_commands<G: RunGroup>(
    entries: &[Entry<G>],
    ns: &RunNamespace,
    s: &Scenario<G>,
    stop: &AtomicBool,
    interrupted: fn() -> bool,
) -> Result<(), String> {
    let node = ns
        .create_node("launcher-robot-commands")
        .map_err(|e| e.to_string())?;
    // Each robot's vehicle counts this subscriber among those it waits for at start-up:
    // its mailbox is rung once the subscription connects.
    let board = formation_agents::ports::open_board(ns, s).map_err(|e| e.to_string())?;
    let mut subs = Vec::with_capacity(entries.len());
    let mut mailboxes = Vec::with_capacity(entries.len());
    for e in entries {
        let agent = agent_of(s, &e.id).ok_or_else(|| format!("no vehicle {}", e.id))?;
        let limits = limits_of(s, agent, Mode::Realtime);
        let sub = StateSubscriber::<formation_agents::Msg<G>>::open(&node, &e.id, &limits)
            .map_err(|err| format!("reading vehicle {}'s states: {err}", e.id))?;
        subs.push(sub);
        let mailbox = formation_agents::ports::mailbox(&board, s, Mailbox::Agent(agent))
            .map_err(|e| e.to_string())?;
        mailboxes.push(Some(mailbox));
    }
    let all: Vec<&StateSubscriber<_>> = subs.iter().collect();
    let waiter = Waiter::new().map_err(|e| e.to_string())?;
    let offset = realtime_minus_monotonic_ns();
    let mut sent = vec![None::<u64>; entries.len()];
    while !stop.load(Ordering::Relaxed) {
        waiter
            .wait_until(&all, monotonic_ns() + WAKE.as_nanos() as u64)
            .map_err(|e| e.to_string())?;
        if interrupted() {
            for e in entries {
                e.stop_for_good();
            }
            return Ok(());
        }
        for (k, (e, sub)) in entries.iter().zip(&subs).enumerate() {
            if mailboxes[k].is_some() {
                // A look that fails is made again at the next wake; the ring, once.
                let _ = formation_agents::ports::connect_ringing(sub, &mut mailboxes[k]);
            }
            let mut newest = None;
            sub.drain(|m| newest = Some(*m))
                .map_err(|err| format!("reading vehicle {}'s states: {err}", e.id))?;
            let Some(m) = newest else { continue };
            if sent[k].is_some_and(|step| m.step() <= step) || m.check().is_err() {
                continue;
            }
            sent[k] = Some(m.step());
            let xi = if m.step() >= s.steps_total {
                G::Tangent::default()
            } else {
                m.twist()
            };
            e.send_for_vehicle(xi, m.sent_ns() as i64 + offset)
                .map_err(|err| format!("commanding robot {}: {err}", e.id))?;
        }
    }
    Ok(())
}
