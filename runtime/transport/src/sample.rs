//! What the transport needs of a state sample, written once for both groups: the
//! SE(2) [`StateMsg`](super::StateMsg) and the SE(3) [`StateMsg3`](super::StateMsg3)
//! implement [`StateSample`], and each group names its sample through [`WireGroup`].
//!
//! The process layer (publisher, subscriber, journal, wire batches, the agents) is
//! generic over the sample type; the two are distinct iceoryx2 payload types with
//! their own type names and layout words, so a port of one group never connects to a
//! service of the other, and a sample of the other group that reaches a receiver by
//! another path (a journal, a wire batch) fails [`StateSample::check`] on its layout
//! word.

use std::fmt::Debug;

use iceoryx2::prelude::ZeroCopySend;

use super::SampleFault;
use formation_lie::LieGroup;

/// A malformed sample a test vehicle publishes on purpose (tests/bad_samples.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spoil {
    /// A position coordinate NaN.
    NonFinite,
    /// The rotation's first stored component set to 2: not a rotation.
    NotRigid,
    /// The layout word of no sender.
    WrongLayout,
}

/// One agent's state at one step as it travels: plain 64-bit words, fixed size.
///
/// # Safety
///
/// An implementor is `#[repr(C)]`, holds only `u64` and `f64` fields, exactly
/// [`StateSample::WORDS`] of them, and so has size `8 * WORDS`, alignment 8 and no
/// padding: every byte is initialised and every bit pattern is a valid value. The
/// journal reads and writes samples as raw bytes on that promise.
pub unsafe trait StateSample:
    Copy + Debug + PartialEq + Default + ZeroCopySend + Send + Sync + 'static
{
    /// The group of the pose.
    type Group: LieGroup;
    /// Every field as a 64-bit word (floats by their bits), in declaration order.
    type Words: AsRef<[u64]> + AsMut<[u64]> + Default + Copy + Debug;

    /// The layout word (magic, group, version and size) every sample carries first.
    const LAYOUT: u64;
    /// The iceoryx2 type name of the payload.
    const TYPE_NAME: &'static str;
    /// Words of one sample (its size in bytes over 8).
    const WORDS: usize;

    /// A state with `input_step = step`, zero age, not yet stamped.
    fn new(step: u64, t: f64, pose: Self::Group, twist: <Self::Group as LieGroup>::Tangent)
    -> Self;

    fn pose(&self) -> Self::Group;
    fn twist(&self) -> <Self::Group as LieGroup>::Tangent;
    fn step(&self) -> u64;
    fn t(&self) -> f64;
    /// `CLOCK_MONOTONIC` ns when the sample was sent (0 until published).
    fn sent_ns(&self) -> u64;
    /// The parent's step this state was computed from (see [`StateMsg`](super::StateMsg)).
    fn input_step(&self) -> u64;
    /// Age of that parent sample on arrival, ns.
    fn input_age_ns(&self) -> u64;

    /// The same state with `sent_ns` set.
    fn stamped(self, sent_ns: u64) -> Self;
    /// The same state with what it was computed from.
    fn with_input(self, input_step: u64, input_age_ns: u64) -> Self;
    /// The same state with another step number.
    fn with_step(self, step: u64) -> Self;
    /// The same state made malformed as `how` says.
    fn spoiled(self, how: Spoil) -> Self;

    /// Layout, finiteness and rigidity. Step ordering is the receiver's business.
    fn check(&self) -> Result<(), SampleFault>;

    fn words(&self) -> Self::Words;
    /// The inverse of [`StateSample::words`].
    fn from_words(w: Self::Words) -> Self;

    /// The same state with every f64 compared by its bits (NaN-safe, -0.0 != 0.0).
    fn bit_eq(&self, other: &Self) -> bool {
        self.words().as_ref() == other.words().as_ref()
    }
}

/// The accessors of the fields every sample has, in the same names (`step`, `t`,
/// `sent_ns`, `input_step`, `input_age_ns`), for the body of an `impl StateSample`.
macro_rules! common_fields {
    () => {
        fn step(&self) -> u64 {
            self.step
        }
        fn t(&self) -> f64 {
            self.t
        }
        fn sent_ns(&self) -> u64 {
            self.sent_ns
        }
        fn input_step(&self) -> u64 {
            self.input_step
        }
        fn input_age_ns(&self) -> u64 {
            self.input_age_ns
        }
        fn stamped(self, sent_ns: u64) -> Self {
            Self { sent_ns, ..self }
        }
        fn with_input(self, input_step: u64, input_age_ns: u64) -> Self {
            Self {
                input_step,
                input_age_ns,
                ..self
            }
        }
        fn with_step(self, step: u64) -> Self {
            Self { step, ..self }
        }
    };
}
pub(super) use common_fields;

/// A group whose states the transport carries between processes: its sample type and
/// the stored components of its poses. (What a whole run needs of a group, its plan
/// and its record too, is `formation_runtime::RunGroup`.)
pub trait WireGroup: LieGroup<Tangent: Send + Sync> + Send + Sync + 'static {
    type Msg: StateSample<Group = Self>;

    /// The stored components of a pose, in the order a protocol line writes them
    /// (SE(2): `x, y, cos, sin`; SE(3): `x, y, z, qw, qx, qy, qz`), bit for bit.
    fn pose_fields(&self) -> Vec<f64>;

    /// The inverse of [`WireGroup::pose_fields`]; `None` for the wrong count.
    fn from_pose_fields(fields: &[f64]) -> Option<Self>;
}
