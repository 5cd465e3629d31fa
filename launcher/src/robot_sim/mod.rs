//! `formation robot`'s simulated robots: each ROS 2 vehicle of a scenario played as
//! a robot over rmw_zenoh's wire format, with its in-tree plant (lag, max_twist,
//! disturbance, process noise) integrated at a fixed rate, its pose published at
//! that rate in its odometry frame, and a command watchdog like ros2_controllers'
//! `cmd_vel_timeout` (a robot whose last command is older than it stops).
//!
//! The sensor side of the plant (pose noise, delay, dropout) is the vehicle's in
//! `simulate`; a robot's odometry here is its true pose.

mod robot;

pub use robot::{RobotReport, SimRobot};

use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::monotonic_ns;

/// How `formation robot` runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotPace {
    /// Integration and publication rate (Hz).
    pub rate: f64,
    /// A command older than this (s) stops the robot.
    pub cmd_timeout: f64,
}

/// Ticks every robot once a period of `rate` (Hz), on CLOCK_MONOTONIC, until `done`
/// says so: it is asked with each tick's due time (ns) before the tick.
pub fn serve<G: RunGroup>(
    robots: &mut [SimRobot<G>],
    rate: f64,
    mut done: impl FnMut(u64) -> bool,
) -> Result<(), formation_agents::AgentError> {
    let period_ns = (1e9 / rate) as u64;
    let start = monotonic_ns();
    for tick in 0u64.. {
        let due = start + tick * period_ns;
        if done(due) {
            break;
        }
        let now = monotonic_ns();
        if due > now {
            std::thread::sleep(std::time::Duration::from_nanos(due - now));
        }
        for r in robots.iter_mut() {
            r.tick()?;
        }
    }
    Ok(())
}

/// One simulated robot per ROS 2 vehicle of `s`, on `session`, each at its
/// scenario pose.
pub fn robots_of<G: RunGroup>(
    session: &zenoh::Session,
    s: &Scenario<G>,
    pace: RobotPace,
) -> Result<Vec<SimRobot<G>>, formation_agents::AgentError> {
    s.robots()
        .map(|(_, v, r)| SimRobot::new(session, v, r, pace))
        .collect()
}
