//! An agent's plan: what one process needs of the scenario's tree (which agent it
//! is, whose states it hears and where they start, how many subscribers must hear it
//! before it publishes, the limits of every service it opens), resolved once when the
//! process starts and handed to its loop, instead of asked of [`topology`] again and
//! again. (The launcher's *run plan*, `plan.json`, is the scenario itself resolved;
//! this is one agent's view of it.)

use crate::config::{AgentConfig, Mode};
use crate::topology::{self, agent_of, initial_state, limits_of, subscribers_of};
use crate::{AgentError, Msg};
use formation_runtime::RunGroup;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::ServiceLimits;

/// A state service an agent subscribes to: whose it is, the limits every process
/// opens it with, and the state assumed before its first sample (the agent's state
/// at t0).
pub struct Feed<G: RunGroup> {
    pub agent: Parent,
    pub limits: ServiceLimits,
    pub initial: Msg<G>,
}

impl<G: RunGroup> Feed<G> {
    /// The feed of `agent`'s states in a run of mode `mode`.
    pub fn of(scenario: &Scenario<G>, agent: Parent, mode: Mode) -> Feed<G> {
        Feed {
            agent,
            limits: limits_of(scenario, agent, mode),
            initial: initial_state(scenario, agent),
        }
    }

    /// The feed of every agent of the run, in agent order (what the monitor hears).
    pub fn every(scenario: &Scenario<G>, mode: Mode) -> Vec<Feed<G>> {
        topology::agents(scenario)
            .map(|a| Feed::of(scenario, a, mode))
            .collect()
    }
}

/// What a publishing agent (the reference or a vehicle) works with.
pub struct AgentPlan<G: RunGroup> {
    /// Which agent the process is.
    pub agent: Parent,
    /// The limits of its own state service, with the run's observer slots.
    pub publish: ServiceLimits,
    /// How many subscribers of its host must be connected before it publishes (its
    /// children and the monitor there, and the gateway if any of them lives away).
    pub subscribers: usize,
    /// The parent it follows (`None` for the reference); a `reparent` order
    /// replaces it.
    pub parent: Option<Feed<G>>,
}

impl<G: RunGroup> AgentPlan<G> {
    /// The plan of the agent `config.id` names; an id the scenario does not have is
    /// an error.
    pub fn resolve(config: &AgentConfig, scenario: &Scenario<G>) -> Result<Self, AgentError> {
        let agent = agent_of(scenario, &config.id).ok_or_else(|| AgentError::UnknownAgent {
            id: config.id.clone(),
        })?;
        let parent = match agent {
            Parent::Reference => None,
            Parent::Vehicle(k) => {
                Some(Feed::of(scenario, scenario.vehicles[k].parent, config.mode))
            }
        };
        Ok(AgentPlan {
            agent,
            publish: ServiceLimits {
                observers: config.observers,
                ..limits_of(scenario, agent, config.mode)
            },
            subscribers: subscribers_of(scenario, agent),
            parent,
        })
    }

    /// The vehicle index, if the agent is a vehicle.
    pub fn vehicle(&self) -> Option<usize> {
        match self.agent {
            Parent::Vehicle(k) => Some(k),
            Parent::Reference => None,
        }
    }

    /// Follows the agent `parent` names from now on (a supervisor's `reparent`);
    /// returns the new parent. An id the scenario does not have is an error and
    /// changes nothing.
    pub fn reparent(
        &mut self,
        scenario: &Scenario<G>,
        mode: Mode,
        parent: &str,
    ) -> Result<&Feed<G>, AgentError> {
        let agent = agent_of(scenario, parent).ok_or_else(|| AgentError::UnknownAgent {
            id: parent.to_string(),
        })?;
        Ok(self.parent.insert(Feed::of(scenario, agent, mode)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Role;
    use formation_runtime::lie::Se2;

    fn example() -> Scenario<Se2> {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/two-hosts.toml");
        formation_runtime::scenario::load(&path).expect("two-hosts.toml")
    }

    fn config(id: &str) -> AgentConfig {
        AgentConfig {
            observers: 3,
            ..AgentConfig::new(
                Role::Vehicle,
                id,
                "r1",
                "/s.toml",
                Mode::Deterministic,
                "/out",
            )
        }
    }

    /// The plan holds what the topology's queries answer, asked once.
    #[test]
    fn a_plan_is_the_topology_of_one_agent() {
        let s = example();
        let mode = Mode::Deterministic;
        let v3 = AgentPlan::resolve(&config("v3"), &s).expect("v3");
        let k = s.vehicles.iter().position(|v| v.id == "v3").unwrap();
        assert_eq!(v3.agent, Parent::Vehicle(k));
        assert_eq!(v3.vehicle(), Some(k));
        assert_eq!(v3.subscribers, subscribers_of(&s, Parent::Vehicle(k)));
        assert_eq!(v3.publish.observers, 3);
        assert_eq!(
            ServiceLimits {
                observers: 0,
                ..v3.publish
            },
            ServiceLimits {
                observers: 0,
                ..limits_of(&s, Parent::Vehicle(k), mode)
            }
        );
        let parent = v3.parent.as_ref().expect("a vehicle has a parent");
        assert_eq!(parent.agent, s.vehicles[k].parent);
        assert_eq!(parent.limits, limits_of(&s, s.vehicles[k].parent, mode));
        let reference = AgentPlan::resolve(&config("reference"), &s).expect("reference");
        assert!(reference.parent.is_none() && reference.vehicle().is_none());
    }

    #[test]
    fn an_unknown_id_is_an_error_and_a_bad_reparent_changes_nothing() {
        let s = example();
        assert!(matches!(
            AgentPlan::resolve(&config("v9"), &s),
            Err(AgentError::UnknownAgent { id }) if id == "v9"
        ));
        let mut v2 = AgentPlan::resolve(&config("v2"), &s).expect("v2");
        let before = v2.parent.as_ref().map(|f| f.agent);
        assert!(v2.reparent(&s, Mode::Deterministic, "nobody").is_err());
        assert_eq!(v2.parent.as_ref().map(|f| f.agent), before);
        let to = v2
            .reparent(&s, Mode::Deterministic, "reference")
            .expect("reference");
        assert_eq!(to.agent, Parent::Reference);
    }
}
