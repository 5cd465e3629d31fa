//! The SE(2) state sample: one agent's pose and held twist at one control step, as 104
//! plain bytes. (The SE(3) sample is [`StateMsg3`](super::StateMsg3).)

use iceoryx2::prelude::ZeroCopySend;

use super::SampleFault;
use super::sample::{Spoil, StateSample, WireGroup, common_fields};
use formation_lie::{Se2, Twist};

/// Magic, group and version of the [`StateMsg`] layout: "FMST", group byte 0 (SE(2)),
/// layout version 2, size 104 bytes (`0x68`). A receiver that finds another value in
/// [`StateMsg::layout`] talks to an incompatible sender (or one of the other group:
/// the SE(3) word has group byte 3).
pub const LAYOUT: u64 = 0x464D_5354_0002_0068;

/// The iceoryx2 type name of [`StateMsg`] (its `#[type_name]` below), which a
/// client's payload type must declare to open the run's services.
pub const TYPE_NAME: &str = "FormationStateV2";

/// Tolerance of the rigidity check `|cos^2 + sin^2 - 1|`.
pub const RIGID_TOL: f64 = 1e-9;

/// One agent's state at one step, exactly as it travels through shared memory.
///
/// The pose fields are [`Se2`]'s fields bit for bit, the twist is the one held over
/// `[t, t + dt)`. `sent_ns` is stamped by [`StatePublisher::publish`](super::StatePublisher::publish).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("FormationStateV2")]
pub struct StateMsg {
    /// Always [`LAYOUT`] when built by [`StateMsg::new`].
    pub layout: u64,
    pub step: u64,
    pub t: f64,
    pub cos: f64,
    pub sin: f64,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    /// `CLOCK_MONOTONIC` ns when the sample was sent (0 until published).
    pub sent_ns: u64,
    /// The parent's step this state was computed from (realtime: may lag or lead
    /// `step`; `NO_PARENT_SAMPLE` (`formation_core::trajectory`) = `u64::MAX` when
    /// no parent sample had arrived, `COASTED_WHILE_DOWN` = `u64::MAX - 1` for a step a restarted vehicle coasted through; equal to
    /// `step` in deterministic mode).
    pub input_step: u64,
    /// Age of that parent sample on arrival: receive minus send time, ns.
    pub input_age_ns: u64,
}

const _: () = assert!(core::mem::size_of::<StateMsg>() == 104);
const _: () = assert!(core::mem::align_of::<StateMsg>() == 8);

impl Default for StateMsg {
    /// Step 0 at t = 0, identity pose, zero twist, with the right layout word.
    fn default() -> Self {
        StateMsg::new(0, 0.0, Se2::IDENTITY, Twist::ZERO)
    }
}

impl WireGroup for Se2 {
    type Msg = StateMsg;

    fn pose_fields(&self) -> Vec<f64> {
        vec![self.x, self.y, self.cos, self.sin]
    }

    fn from_pose_fields(fields: &[f64]) -> Option<Se2> {
        match *fields {
            [x, y, cos, sin] => Some(Se2 { cos, sin, x, y }),
            _ => None,
        }
    }
}

// SAFETY: #[repr(C)], 13 u64/f64 fields, size 104 = 13 * 8 and alignment 8 (asserted
// above): no padding.
unsafe impl StateSample for StateMsg {
    type Group = Se2;
    type Words = [u64; 13];
    const LAYOUT: u64 = LAYOUT;
    const TYPE_NAME: &'static str = TYPE_NAME;
    const WORDS: usize = 13;

    fn new(step: u64, t: f64, pose: Se2, twist: Twist) -> Self {
        StateMsg::new(step, t, pose, twist)
    }
    fn pose(&self) -> Se2 {
        StateMsg::pose(self)
    }
    fn twist(&self) -> Twist {
        StateMsg::twist(self)
    }
    common_fields!();
    fn spoiled(self, how: Spoil) -> Self {
        match how {
            Spoil::NonFinite => StateMsg {
                x: f64::NAN,
                ..self
            },
            Spoil::NotRigid => StateMsg { cos: 2.0, ..self },
            Spoil::WrongLayout => StateMsg {
                layout: self.layout ^ 0xdead,
                ..self
            },
        }
    }
    fn check(&self) -> Result<(), SampleFault> {
        StateMsg::check(self)
    }
    fn words(&self) -> [u64; 13] {
        StateMsg::words(self)
    }
    fn from_words(w: [u64; 13]) -> Self {
        StateMsg::from_words(w)
    }
}

impl StateMsg {
    pub fn new(step: u64, t: f64, pose: Se2, twist: Twist) -> Self {
        StateMsg {
            layout: LAYOUT,
            step,
            t,
            cos: pose.cos,
            sin: pose.sin,
            x: pose.x,
            y: pose.y,
            vx: twist.vx,
            vy: twist.vy,
            omega: twist.omega,
            sent_ns: 0,
            input_step: step,
            input_age_ns: 0,
        }
    }

    pub fn pose(&self) -> Se2 {
        Se2 {
            cos: self.cos,
            sin: self.sin,
            x: self.x,
            y: self.y,
        }
    }

    pub fn twist(&self) -> Twist {
        Twist {
            vx: self.vx,
            vy: self.vy,
            omega: self.omega,
        }
    }

    /// Layout, finiteness and rigidity. Step ordering is the receiver's business.
    pub fn check(&self) -> Result<(), SampleFault> {
        if self.layout != LAYOUT {
            return Err(SampleFault::WrongLayout {
                found: self.layout,
                expected: LAYOUT,
            });
        }
        let fields = [
            self.t, self.cos, self.sin, self.x, self.y, self.vx, self.vy, self.omega,
        ];
        if !fields.iter().all(|v| v.is_finite()) {
            return Err(SampleFault::NonFinite);
        }
        let residual = self.cos * self.cos + self.sin * self.sin - 1.0;
        if residual.abs() > RIGID_TOL {
            return Err(SampleFault::NotRigid { residual });
        }
        Ok(())
    }

    /// The same state with every f64 compared by its bits (NaN-safe, -0.0 != 0.0).
    pub fn bit_eq(&self, other: &StateMsg) -> bool {
        let a = self.words();
        let b = other.words();
        a == b
    }

    /// Every field as a 64-bit word (floats by their bits), in declaration order.
    pub fn words(&self) -> [u64; 13] {
        [
            self.layout,
            self.step,
            self.t.to_bits(),
            self.cos.to_bits(),
            self.sin.to_bits(),
            self.x.to_bits(),
            self.y.to_bits(),
            self.vx.to_bits(),
            self.vy.to_bits(),
            self.omega.to_bits(),
            self.sent_ns,
            self.input_step,
            self.input_age_ns,
        ]
    }

    /// The inverse of [`StateMsg::words`].
    pub fn from_words(w: [u64; 13]) -> StateMsg {
        StateMsg {
            layout: w[0],
            step: w[1],
            t: f64::from_bits(w[2]),
            cos: f64::from_bits(w[3]),
            sin: f64::from_bits(w[4]),
            x: f64::from_bits(w[5]),
            y: f64::from_bits(w[6]),
            vx: f64::from_bits(w[7]),
            vy: f64::from_bits(w[8]),
            omega: f64::from_bits(w[9]),
            sent_ns: w[10],
            input_step: w[11],
            input_age_ns: w[12],
        }
    }
}
