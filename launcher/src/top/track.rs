//! What `formation top` keeps of one agent from the states it reads: its newest
//! state, a window of recent poses (to judge a vehicle against its parent at the same
//! step), its input's message ages, its deadline misses and its stalls. Written once
//! over the group: the states are its [`RunGroup::Msg`].

use formation_agents::monitor::stalls::StallClock;
use formation_runtime::RunGroup;
use formation_runtime::lie::LieGroup;
use formation_runtime::record::percentile;
use formation_runtime::transport::StateSample;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Poses kept per agent: enough for a vehicle's state to find its parent's of the
/// same step in either mode (a deterministic sample holds up to 512 states).
const POSES_KEPT: usize = 1024;
/// Input ages kept per vehicle for its percentiles (the newest ones).
const AGES_KEPT: usize = 1000;

/// One agent as seen through its observer port.
#[derive(Debug)]
pub struct Track<G: RunGroup> {
    /// The newest state read (by step).
    pub newest: Option<G::Msg>,
    /// (step, pose) of the recent states, ascending by step.
    poses: VecDeque<(u64, G)>,
    /// The newest input ages (ns), oldest first.
    ages: VecDeque<u64>,
    /// States read (valid, newer than the newest before).
    pub states: u64,
    /// Samples that failed the layout, finiteness or rigidity check.
    pub rejected: u64,
    /// Among the states read: computed from a parent state more than 2 steps old, or
    /// from none (realtime, as the monitor counts them per edge).
    pub deadline_misses: u64,
    pub stalls: StallClock,
}

impl<G: RunGroup> Default for Track<G> {
    fn default() -> Self {
        Track {
            newest: None,
            poses: VecDeque::with_capacity(POSES_KEPT),
            ages: VecDeque::with_capacity(AGES_KEPT),
            states: 0,
            rejected: 0,
            deadline_misses: 0,
            stalls: StallClock::default(),
        }
    }
}

impl<G: RunGroup> Track<G> {
    /// Takes state `m` of this agent; `paced`: whether its input's age and deadline
    /// count (a vehicle of a realtime run). A state not newer than the newest is
    /// ignored. Returns whether it was taken.
    pub fn take(&mut self, m: &G::Msg, paced: bool) -> bool {
        if m.check().is_err() {
            self.rejected += 1;
            return false;
        }
        if self.newest.is_some_and(|n| m.step() <= n.step()) {
            return false;
        }
        self.newest = Some(*m);
        if self.poses.len() == POSES_KEPT {
            self.poses.pop_front();
        }
        self.poses.push_back((m.step(), m.pose()));
        self.states += 1;
        if paced {
            let input = m.input_step();
            if input == u64::MAX || m.step().saturating_sub(input) > 2 {
                self.deadline_misses += 1;
            }
            if input != u64::MAX {
                if self.ages.len() == AGES_KEPT {
                    self.ages.pop_front();
                }
                self.ages.push_back(m.input_age_ns());
            }
        }
        true
    }

    /// The pose this agent held at `step`, if it is among the recent ones.
    pub fn pose_at(&self, step: u64) -> Option<G> {
        let i = self.poses.binary_search_by_key(&step, |&(s, _)| s).ok()?;
        Some(self.poses[i].1)
    }

    /// The recent steps, newest first.
    pub fn steps_newest_first(&self) -> impl Iterator<Item = (u64, G)> + '_ {
        self.poses.iter().rev().copied()
    }

    /// The body twist of the newest state.
    pub fn twist(&self) -> Option<<G as LieGroup>::Tangent> {
        self.newest.map(|m| m.twist())
    }

    /// p50 and p99 of the kept input ages (ns), if any.
    pub fn age_percentiles(&self) -> Option<(u64, u64)> {
        if self.ages.is_empty() {
            return None;
        }
        let mut ages: Vec<u64> = self.ages.iter().copied().collect();
        let p50 = percentile(&mut ages, 0.50);
        let p99 = percentile(&mut ages, 0.99);
        Some((p50, p99))
    }

    /// After a read: the agent progressed (`took` some states), or could have and did
    /// not (`due`), against the stall `limit`.
    pub fn clock(&mut self, took: bool, due: bool, now: Instant, limit: Duration) {
        if took {
            self.stalls.progressed(now);
        } else if due {
            self.stalls.idle(now, limit);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::lie::{Se2, Se3, Twist, Twist3};
    use formation_runtime::transport::{StateMsg, StateMsg3};

    fn state(step: u64, input_step: u64, age: u64) -> StateMsg {
        let mut m = StateMsg::new(
            step,
            step as f64 * 0.01,
            Se2::new(1.0, 2.0, 0.5),
            Twist::default(),
        );
        m.input_step = input_step;
        m.input_age_ns = age;
        m
    }

    #[test]
    fn newer_states_are_taken_and_their_inputs_judged() {
        let mut t = Track::<Se2>::default();
        assert!(t.take(&state(10, 10, 100), true));
        assert!(!t.take(&state(10, 10, 100), true), "the same step twice");
        assert!(!t.take(&state(9, 9, 100), true), "an older step");
        assert!(
            t.take(&state(11, 8, 300), true),
            "three steps behind: a miss"
        );
        assert!(
            t.take(&state(12, u64::MAX, 0), true),
            "no input: a miss, no age"
        );
        let mut bad = state(13, 13, 200);
        bad.layout = 0;
        assert!(!t.take(&bad, true));
        assert_eq!((t.states, t.deadline_misses, t.rejected), (3, 2, 1));
        assert_eq!(t.age_percentiles(), Some((100, 300)));
        assert_eq!(t.newest.map(|m| m.step), Some(12));
        assert!(t.pose_at(11).is_some() && t.pose_at(9).is_none());
        // Not paced (deterministic): no ages, no misses.
        let mut d = Track::<Se2>::default();
        d.take(&state(5, u64::MAX, 7), false);
        assert_eq!((d.deadline_misses, d.age_percentiles()), (0, None));
    }

    #[test]
    fn only_the_newest_poses_are_kept() {
        let mut t = Track::<Se2>::default();
        for step in 0..(POSES_KEPT as u64 + 10) {
            t.take(&state(step, step, 1), true);
        }
        assert!(t.pose_at(9).is_none() && t.pose_at(10).is_some());
        assert_eq!(
            t.steps_newest_first().next().map(|(s, _)| s),
            Some(POSES_KEPT as u64 + 9)
        );
    }

    #[test]
    fn se3_states_are_kept_with_their_poses_and_twists() {
        let mut t = Track::<Se3>::default();
        let twist = Twist3::new([1.0, 0.0, 0.2], [0.0, 0.0, -0.15]);
        let pose = Se3::exp(Twist3::new([1.0, 2.0, 3.0], [0.1, -0.2, 0.3]));
        let state = |step: u64, input_step: u64| {
            StateMsg3::new(step, step as f64 * 0.01, pose, twist).with_input(input_step, 50)
        };
        assert!(t.take(&state(4, 4), true));
        assert!(!t.take(&state(3, 3), true), "an older step");
        assert!(t.take(&state(7, 4), true), "three steps behind: a miss");
        assert_eq!((t.states, t.deadline_misses), (2, 1));
        assert_eq!(t.pose_at(4), Some(pose));
        assert_eq!(t.twist(), Some(twist));
        assert_eq!(t.age_percentiles(), Some((50, 50)));
    }
}
