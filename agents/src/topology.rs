//! Who talks to whom: the state service of each agent, how many subscribers it
//! must see before it publishes, and the limits every process opens it with.

use crate::config::Mode;
use formation_runtime::RunGroup;
use formation_runtime::scenario::{Agent, Parent, Scenario};
use formation_runtime::transport::{Delivery, ServiceLimits, StateSample};
use std::time::Duration;

/// Deterministic mode: states per sample (batches travel down the tree whole).
pub const DETERMINISTIC_BATCH: usize = 512;
/// Deterministic mode: samples queued per subscriber before the publisher blocks.
pub const DETERMINISTIC_BUFFER: usize = 4;
/// Realtime mode: samples queued per subscriber (the oldest is overwritten beyond).
pub const REALTIME_BUFFER: usize = 64;

/// Number of subscribers of an agent's state service on its own host: its children
/// and the monitor there, the host's gateway if any of them lives elsewhere, and the
/// host's launcher if the agent is a robot's vehicle.
pub fn subscribers_of<G: RunGroup>(scenario: &Scenario<G>, agent: Parent) -> usize {
    let home = scenario.placement.host_index(agent.into());
    subscribers_on(scenario, agent, home)
}

/// Number of subscribers of `agent`'s state service in host `host`'s namespace (a
/// gateway republishes a remote agent's states for the subscribers of its host).
pub fn subscribers_on<G: RunGroup>(scenario: &Scenario<G>, agent: Parent, host: usize) -> usize {
    let p = &scenario.placement;
    let on = |a: Agent| p.host_index(a) == host;
    let children = scenario
        .children(agent)
        .filter(|&c| on(Agent::Vehicle(c)))
        .count();
    let monitor = usize::from(on(Agent::Monitor));
    let home = p.host_index(agent.into()) == host;
    let away = scenario.children(agent).any(|c| !on(Agent::Vehicle(c))) || !on(Agent::Monitor);
    children + monitor + usize::from(home && away) + usize::from(home && is_robot(scenario, agent))
}

/// Whether `agent` is a ROS 2 robot's vehicle: the launcher of its host reads its
/// states too (each one's twist is the robot's command, see `launcher::robots`).
pub fn is_robot<G: RunGroup>(scenario: &Scenario<G>, agent: Parent) -> bool {
    matches!(agent, Parent::Vehicle(k) if scenario.vehicles[k].ros2.is_some())
}

/// The agents whose state services exist in host `host`'s namespace, in agent order:
/// those that live there, and those whose states its gateway republishes there (a
/// child or the monitor lives there). A single-host run: every agent.
pub fn published_on<G: RunGroup>(scenario: &Scenario<G>, host: usize) -> Vec<Parent> {
    let p = &scenario.placement;
    agents(scenario)
        .filter(|&a| p.host_index(a.into()) == host || subscribers_on(scenario, a, host) > 0)
        .collect()
}

/// The limits of the state service of `agent`, the same in every process of a run.
pub fn limits_of<G: RunGroup>(scenario: &Scenario<G>, agent: Parent, mode: Mode) -> ServiceLimits {
    let delivery = match mode {
        Mode::Deterministic => Delivery::Lossless,
        Mode::Realtime => Delivery::Latest,
    };
    let mut limits = ServiceLimits::for_fanout(scenario.children(agent).count(), true, delivery);
    if scenario.is_multi_host() {
        // Room for the gateway, the same in every process of every host.
        limits.max_subscribers += 1;
        limits.max_nodes += 1;
    }
    if is_robot(scenario, agent) {
        // Room for the launcher that sends the robot its commands.
        limits.max_subscribers += 1;
        limits.max_nodes += 1;
    }
    match mode {
        Mode::Deterministic => {
            limits.max_batch = DETERMINISTIC_BATCH;
            limits.buffer = DETERMINISTIC_BUFFER;
            // A child that stops consuming blocks its parent; give up after this long.
            limits.stall_timeout = Duration::from_secs(30);
        }
        Mode::Realtime => {
            limits.max_batch = 1;
            limits.buffer = REALTIME_BUFFER;
        }
    }
    limits
}

/// The vehicle index of an agent id, or `Parent::Reference` for "reference".
pub fn agent_of<G: RunGroup>(scenario: &Scenario<G>, id: &str) -> Option<Parent> {
    if id == formation_runtime::scenario::REFERENCE {
        return Some(Parent::Reference);
    }
    scenario
        .vehicles
        .iter()
        .position(|v| v.id == id)
        .map(Parent::Vehicle)
}

/// Every agent of the run: the reference, then the vehicles in file order.
pub fn agents<G: RunGroup>(scenario: &Scenario<G>) -> impl Iterator<Item = Parent> + '_ {
    std::iter::once(Parent::Reference).chain((0..scenario.vehicles.len()).map(Parent::Vehicle))
}

/// The state of `agent` at t0 (for receivers that have heard nothing yet).
pub fn initial_state<G: RunGroup>(scenario: &Scenario<G>, agent: Parent) -> crate::Msg<G> {
    let s = formation_runtime::sim::initial_state(scenario, agent);
    StateSample::new(0, scenario.t0, s.pose, s.twist)
}

/// The slot of `agent`'s word on the run's [`WakeBoard`](formation_runtime::transport::WakeBoard):
/// the reference 0, vehicle k at k + 1 (in file order, as [`agents`] lists them).
pub fn wake_slot(agent: Parent) -> usize {
    match agent {
        Parent::Reference => 0,
        Parent::Vehicle(k) => k + 1,
    }
}

/// Whose start-up mailbox: a word on the run's board that is rung when something an
/// agent's handshake waits for happens, so that it sleeps until then instead of
/// waking every few milliseconds to look (at 1024 agents starting over seconds on
/// two cores, those looks were an eighth of a vehicle's start-up CPU).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mailbox {
    /// The reference's or a vehicle's: rung when one of its subscribers connects and
    /// when its parent's publisher is created.
    Agent(Parent),
    /// The monitor's: rung when any publisher is created.
    Monitor,
}

/// Wake words of the run's board: one per publishing agent (its mailboxes follow).
pub fn wake_slots<G: RunGroup>(scenario: &Scenario<G>) -> usize {
    scenario.vehicles.len() + 1
}

/// Slots of the run's board: the wake words, then a start-up mailbox per publishing
/// agent and the monitor's.
pub fn board_slots<G: RunGroup>(scenario: &Scenario<G>) -> usize {
    2 * wake_slots(scenario) + 1
}

/// The slot of `who`'s start-up mailbox: after the wake words, in the same order,
/// the monitor's last.
pub fn mailbox_slot<G: RunGroup>(scenario: &Scenario<G>, who: Mailbox) -> usize {
    wake_slots(scenario)
        + match who {
            Mailbox::Agent(agent) => wake_slot(agent),
            Mailbox::Monitor => wake_slots(scenario),
        }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids<G: RunGroup>(s: &Scenario<G>, agents: &[Parent]) -> Vec<String> {
        agents.iter().map(|&a| s.parent_id(a).to_string()).collect()
    }

    /// scenarios/two-hosts.toml: alpha has the reference, v1, v4 and the monitor;
    /// bravo has v2 and v3 (children of v1; v4 is v3's child).
    #[test]
    fn each_host_publishes_its_agents_and_the_mirrors_its_subscribers_need() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/two-hosts.toml");
        let s = formation_runtime::scenario::load(&path).expect("two-hosts.toml");
        // The monitor's host mirrors everyone.
        let alpha = published_on(&s, 0);
        assert_eq!(ids(&s, &alpha), ["reference", "v1", "v2", "v3", "v4"]);
        // bravo: its own two and their parent.
        let bravo = published_on(&s, 1);
        assert_eq!(ids(&s, &bravo), ["v1", "v2", "v3"]);
    }

    /// scenarios/ros2-example-3.toml: four robots around the reference; each robot's
    /// vehicle has the monitor and the launcher (its robot's commands) to wait for.
    #[test]
    fn a_robots_vehicle_waits_for_the_launcher_too() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios/ros2-example-3.toml");
        let s = formation_runtime::scenario::load(&path).expect("ros2 example 3");
        let plain = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios/paper-example-3.toml");
        let p = formation_runtime::scenario::load(&plain).expect("example 3");
        for k in 0..s.vehicles.len() {
            let v = Parent::Vehicle(k);
            assert!(is_robot(&s, v) && !is_robot(&p, v));
            assert_eq!(subscribers_of(&s, v), subscribers_of(&p, v) + 1);
            let (with, without) = (
                limits_of(&s, v, Mode::Realtime),
                limits_of(&p, v, Mode::Realtime),
            );
            assert_eq!(with.max_subscribers, without.max_subscribers + 1);
        }
        assert_eq!(
            subscribers_of(&s, Parent::Reference),
            subscribers_of(&p, Parent::Reference)
        );
    }

    /// The board's layout: every agent's wake word, then a mailbox per publishing
    /// agent and the monitor's, each slot used once and all within the board.
    #[test]
    fn wake_words_and_mailboxes_take_distinct_slots_of_the_board() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/two-hosts.toml");
        let s = formation_runtime::scenario::load(&path).expect("two-hosts.toml");
        let mut slots: Vec<usize> = agents(&s).map(wake_slot).collect();
        slots.extend(agents(&s).map(|a| mailbox_slot(&s, Mailbox::Agent(a))));
        slots.push(mailbox_slot(&s, Mailbox::Monitor));
        let mut distinct = slots.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), slots.len(), "a slot used twice: {slots:?}");
        assert_eq!(distinct, (0..board_slots(&s)).collect::<Vec<_>>());
        assert_eq!(mailbox_slot(&s, Mailbox::Monitor), board_slots(&s) - 1);
    }

    #[test]
    fn a_single_host_publishes_every_agent() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios/paper-example-1.toml");
        let s = formation_runtime::scenario::load(&path).expect("example 1");
        assert_eq!(ids(&s, &published_on(&s, 0)), ["reference", "v1", "v2"]);
    }
}
