//! The crash policy as a pure function: given `[supervision]`, what the agent went
//! through so far and its role, what the supervisor does about one more death.

use formation_agents::Role;
use formation_runtime::scenario::{OnCrash, Supervision};
use std::time::Duration;

/// What an agent has been through, as far as the policy cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct History {
    /// Restarts so far.
    pub restarts: u32,
    /// The run has not started yet (not every agent was ready): nothing is lost by
    /// a restart, and orphans still in their start-up handshake could not follow a
    /// new parent, so reparenting waits until the run runs.
    pub in_start_up: bool,
}

/// Why the run must stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AbortReason {
    /// `on_crash = "abort"`.
    Policy,
    /// `max_restarts` used up.
    TooManyRestarts { restarts: u32, max: u32 },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Start a new process for the agent after `backoff`.
    Restart {
        backoff: Duration,
    },
    /// Drop the vehicle; its children follow its parent.
    Reparent,
    Abort(AbortReason),
}

/// One more death of an agent of `role` with `history` under `policy`.
pub fn decide(policy: &Supervision, history: History, role: Role) -> Decision {
    match policy.on_crash {
        OnCrash::Abort => Decision::Abort(AbortReason::Policy),
        // Only vehicles can be dropped: the reference and the monitor are restarted.
        OnCrash::Reparent if role == Role::Vehicle && !history.in_start_up => Decision::Reparent,
        OnCrash::Restart | OnCrash::Reparent if history.restarts >= policy.max_restarts => {
            Decision::Abort(AbortReason::TooManyRestarts {
                restarts: history.restarts,
                max: policy.max_restarts,
            })
        }
        OnCrash::Restart | OnCrash::Reparent => Decision::Restart {
            backoff: Duration::from_millis(policy.restart_backoff_ms),
        },
    }
}

impl std::fmt::Display for AbortReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AbortReason::Policy => write!(f, "supervision.on_crash = \"abort\""),
            AbortReason::TooManyRestarts { restarts, max } => {
                write!(
                    f,
                    "after {restarts} restarts (supervision.max_restarts = {max})"
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn policy(on_crash: OnCrash, max_restarts: u32) -> Supervision {
        Supervision {
            on_crash,
            max_restarts,
            restart_backoff_ms: 25,
            ..Supervision::default()
        }
    }

    const ROLES: [Role; 3] = [Role::Reference, Role::Vehicle, Role::Monitor];

    #[test]
    fn restart_until_the_budget_is_spent_then_abort() {
        let p = policy(OnCrash::Restart, 2);
        for role in ROLES {
            for restarts in 0..2 {
                assert_eq!(
                    decide(
                        &p,
                        History {
                            restarts,
                            ..History::default()
                        },
                        role
                    ),
                    Decision::Restart {
                        backoff: Duration::from_millis(25)
                    }
                );
            }
            assert_eq!(
                decide(
                    &p,
                    History {
                        restarts: 2,
                        ..History::default()
                    },
                    role
                ),
                Decision::Abort(AbortReason::TooManyRestarts {
                    restarts: 2,
                    max: 2
                })
            );
        }
    }

    #[test]
    fn reparent_drops_vehicles_only() {
        let p = policy(OnCrash::Reparent, 1);
        assert_eq!(
            decide(
                &p,
                History {
                    restarts: 9,
                    ..History::default()
                },
                Role::Vehicle
            ),
            Decision::Reparent
        );
        let starting = History {
            restarts: 0,
            in_start_up: true,
        };
        assert!(matches!(
            decide(&p, starting, Role::Vehicle),
            Decision::Restart { .. }
        ));
        for role in [Role::Reference, Role::Monitor] {
            assert!(matches!(
                decide(&p, History::default(), role),
                Decision::Restart { .. }
            ));
            assert!(matches!(
                decide(
                    &p,
                    History {
                        restarts: 1,
                        ..History::default()
                    },
                    role
                ),
                Decision::Abort(AbortReason::TooManyRestarts { .. })
            ));
        }
    }

    #[test]
    fn abort_policy_aborts_every_role_at_once() {
        let p = policy(OnCrash::Abort, 5);
        for role in ROLES {
            assert_eq!(
                decide(&p, History::default(), role),
                Decision::Abort(AbortReason::Policy)
            );
        }
        assert_eq!(
            AbortReason::TooManyRestarts {
                restarts: 3,
                max: 3
            }
            .to_string(),
            "after 3 restarts (supervision.max_restarts = 3)"
        );
    }
}
