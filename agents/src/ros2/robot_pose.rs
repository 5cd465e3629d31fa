//! A robot's pose on its way from the host's launcher, which hears it on ROS 2, to the
//! robot's vehicle: one state sample on `robot/<id>/pose`
//! ([`PoseOutlet`](formation_runtime::transport::PoseOutlet)) per pose, with
//!
//! | field | what it carries |
//! |---|---|
//! | `pose` | the robot's pose in the world frame |
//! | `twist` | its body twist (Odometry's), zero if the message has none |
//! | `step` | the pose's number, from 1 |
//! | `sent_ns` | when the pose was taken, CLOCK_MONOTONIC ([`PoseSample::measured_ns`]) |
//! | `input_step` | [`HAS_TWIST`] if the message had a twist, else 0 |
//! | `input_age_ns` | when it arrived, CLOCK_MONOTONIC |
//!
//! The vehicle carries the newest one to its step's time with that twist (or with
//! its own last command where there is none), `m = g exp(xi age)`.

use super::robot_link::PoseSample;
use crate::Msg;
use formation_runtime::RunGroup;
use formation_runtime::control::kinematics::propagate;
use formation_runtime::transport::StateSample;

/// `input_step` of a pose that came with its twist.
pub const HAS_TWIST: u64 = 1;

/// A robot's pose as its vehicle reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotPose<G: RunGroup> {
    /// Its number among the robot's poses, from 1.
    pub number: u64,
    pub world: G,
    /// Its body twist, if the message had one.
    pub twist: Option<G::Tangent>,
    /// When it was taken (CLOCK_MONOTONIC ns).
    pub measured_ns: u64,
    /// When it arrived (CLOCK_MONOTONIC ns).
    pub received_ns: u64,
}

impl<G: RunGroup> RobotPose<G> {
    /// Pose number `number` as it arrived.
    pub fn of(sample: &PoseSample<G>, number: u64) -> Self {
        RobotPose {
            number,
            world: sample.world,
            twist: sample.twist,
            measured_ns: sample.measured_ns(),
            received_ns: sample.received_ns,
        }
    }

    /// As it travels (see the module's table).
    pub fn to_msg(&self) -> Msg<G> {
        Msg::<G>::new(self.number, 0.0, self.world, self.twist.unwrap_or_default())
            .stamped(self.measured_ns)
            .with_input(
                if self.twist.is_some() { HAS_TWIST } else { 0 },
                self.received_ns,
            )
    }

    /// The inverse of [`RobotPose::to_msg`]; `None` for a sample that fails its
    /// check (not finite, not rigid, another layout).
    pub fn from_msg(m: &Msg<G>) -> Option<Self> {
        m.check().ok()?;
        Some(RobotPose {
            number: m.step(),
            world: m.pose(),
            twist: (m.input_step() == HAS_TWIST).then(|| m.twist()),
            measured_ns: m.sent_ns(),
            received_ns: m.input_age_ns(),
        })
    }

    /// The pose at `now_ns` (CLOCK_MONOTONIC) and its age (ns): carried forward with
    /// its twist, or with `last_command` where it has none.
    pub fn measured(&self, now_ns: u64, last_command: G::Tangent) -> (G, u64) {
        let age = now_ns.saturating_sub(self.measured_ns);
        let xi = self.twist.unwrap_or(last_command);
        (propagate(&self.world, xi, age as f64 * 1e-9), age)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::lie::{Se2, Twist};

    fn sample(twist: Option<Twist>, stamp_ns: i64, received_rt_ns: i64) -> PoseSample<Se2> {
        PoseSample {
            world: Se2::new(1.0, -2.0, 0.5),
            twist,
            received_ns: 5_000_000_000,
            stamp_ns,
            received_rt_ns,
        }
    }

    #[test]
    fn a_pose_travels_whole_with_or_without_its_twist() {
        for twist in [Some(Twist::new(0.5, 0.0, -0.25)), None] {
            let p = RobotPose::of(&sample(twist, 0, 7), 3);
            let back = RobotPose::from_msg(&p.to_msg()).expect("a valid sample");
            assert_eq!(back, p);
        }
    }

    #[test]
    fn a_pose_is_of_its_stamp_when_that_is_plausible_and_of_its_arrival_otherwise() {
        let rt = 1_700_000_000_000_000_000;
        // Stamped 2 ms before it arrived.
        let p = RobotPose::of(&sample(None, rt - 2_000_000, rt), 1);
        assert_eq!(p.measured_ns, 5_000_000_000 - 2_000_000);
        // A stamp ahead of the arrival, or more than a second behind, or none.
        for stamp in [rt + 1, rt - 2_000_000_000, 0] {
            assert_eq!(
                RobotPose::of(&sample(None, stamp, rt), 1).measured_ns,
                5_000_000_000
            );
        }
    }

    #[test]
    fn the_measured_pose_moves_on_with_the_twist_it_has_or_the_last_command() {
        let own = Twist::new(1.0, 0.0, 0.0);
        let p = RobotPose::of(&sample(Some(own), 0, 7), 1);
        let (m, age) = p.measured(5_100_000_000, Twist::new(0.0, 0.0, 9.0));
        assert_eq!(age, 100_000_000);
        assert_eq!(m, propagate(&p.world, own, 0.1));
        let without = RobotPose::of(&sample(None, 0, 7), 1);
        let last = Twist::new(0.0, 0.0, 1.0);
        let (m, _) = without.measured(5_100_000_000, last);
        assert_eq!(m, propagate(&without.world, last, 0.1));
        // A sample from the future of this clock is of age 0.
        assert_eq!(p.measured(4_000_000_000, own).1, 0);
    }

    #[test]
    fn a_sample_that_is_no_pose_is_refused() {
        let mut m = RobotPose::of(&sample(None, 0, 7), 1).to_msg();
        m.x = f64::NAN;
        assert_eq!(RobotPose::<Se2>::from_msg(&m), None);
    }
}
