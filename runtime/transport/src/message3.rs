//! The SE(3) state sample: one agent's pose (unit quaternion and position) and held
//! twist at one control step, as 152 plain bytes.

use iceoryx2::prelude::ZeroCopySend;

use super::SampleFault;
use super::message::RIGID_TOL;
use super::sample::{Spoil, StateSample, WireGroup, common_fields};
use formation_lie::{Se3, Twist3};

/// Magic, group and version of the [`StateMsg3`] layout: "FMST", group byte 3 (SE(3)),
/// layout version 2, size 152 bytes (`0x98`).
pub const LAYOUT3: u64 = 0x464D_5354_0302_0098;

/// The iceoryx2 type name of [`StateMsg3`].
pub const TYPE_NAME3: &str = "FormationStateSe3V2";

/// One agent's SE(3) state at one step, exactly as it travels through shared memory.
///
/// The pose fields are [`Se3`]'s (`q = (qw, qx, qy, qz)`, Hamilton, scalar first, as
/// the group holds it: the sign is not normalised on the way), the twist is the
/// body-frame one held over `[t, t + dt)`. The header and trailer fields mean what
/// they mean in the SE(2) [`StateMsg`](super::StateMsg).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("FormationStateSe3V2")]
pub struct StateMsg3 {
    /// Always [`LAYOUT3`] when built by [`StateSample::new`].
    pub layout: u64,
    pub step: u64,
    pub t: f64,
    pub qw: f64,
    pub qx: f64,
    pub qy: f64,
    pub qz: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub vx: f64,
    pub vy: f64,
    pub vz: f64,
    pub wx: f64,
    pub wy: f64,
    pub wz: f64,
    pub sent_ns: u64,
    pub input_step: u64,
    pub input_age_ns: u64,
}

const _: () = assert!(core::mem::size_of::<StateMsg3>() == 152);
const _: () = assert!(core::mem::align_of::<StateMsg3>() == 8);

impl Default for StateMsg3 {
    /// Step 0 at t = 0, identity pose, zero twist, with the right layout word.
    fn default() -> Self {
        StateSample::new(0, 0.0, Se3::IDENTITY, Twist3::ZERO)
    }
}

impl WireGroup for Se3 {
    type Msg = StateMsg3;

    fn pose_fields(&self) -> Vec<f64> {
        let ([x, y, z], [qw, qx, qy, qz]) = (self.p, self.q);
        vec![x, y, z, qw, qx, qy, qz]
    }

    fn from_pose_fields(fields: &[f64]) -> Option<Se3> {
        match *fields {
            [x, y, z, qw, qx, qy, qz] => Some(Se3 {
                q: [qw, qx, qy, qz],
                p: [x, y, z],
            }),
            _ => None,
        }
    }
}

// SAFETY: #[repr(C)], 19 u64/f64 fields, size 152 = 19 * 8 and alignment 8 (asserted
// above): no padding.
unsafe impl StateSample for StateMsg3 {
    type Group = Se3;
    type Words = [u64; 19];
    const LAYOUT: u64 = LAYOUT3;
    const TYPE_NAME: &'static str = TYPE_NAME3;
    const WORDS: usize = 19;

    fn new(step: u64, t: f64, pose: Se3, twist: Twist3) -> Self {
        let ([qw, qx, qy, qz], [x, y, z]) = (pose.q, pose.p);
        let ([vx, vy, vz], [wx, wy, wz]) = (twist.v, twist.w);
        StateMsg3 {
            layout: LAYOUT3,
            step,
            t,
            qw,
            qx,
            qy,
            qz,
            x,
            y,
            z,
            vx,
            vy,
            vz,
            wx,
            wy,
            wz,
            sent_ns: 0,
            input_step: step,
            input_age_ns: 0,
        }
    }
    fn pose(&self) -> Se3 {
        Se3 {
            q: [self.qw, self.qx, self.qy, self.qz],
            p: [self.x, self.y, self.z],
        }
    }
    fn twist(&self) -> Twist3 {
        Twist3 {
            v: [self.vx, self.vy, self.vz],
            w: [self.wx, self.wy, self.wz],
        }
    }
    common_fields!();
    fn spoiled(self, how: Spoil) -> Self {
        match how {
            Spoil::NonFinite => StateMsg3 {
                x: f64::NAN,
                ..self
            },
            Spoil::NotRigid => StateMsg3 { qw: 2.0, ..self },
            Spoil::WrongLayout => StateMsg3 {
                layout: self.layout ^ 0xdead,
                ..self
            },
        }
    }

    /// Layout, finiteness and a unit quaternion: `| |q|^2 - 1 |` within
    /// [`RIGID_TOL`].
    fn check(&self) -> Result<(), SampleFault> {
        if self.layout != LAYOUT3 {
            return Err(SampleFault::WrongLayout {
                found: self.layout,
                expected: LAYOUT3,
            });
        }
        let w = self.words();
        if !w[2..16].iter().all(|&b| f64::from_bits(b).is_finite()) {
            return Err(SampleFault::NonFinite);
        }
        let residual =
            self.qw * self.qw + self.qx * self.qx + self.qy * self.qy + self.qz * self.qz - 1.0;
        if residual.abs() > RIGID_TOL {
            return Err(SampleFault::NotUnit { residual });
        }
        Ok(())
    }

    fn words(&self) -> [u64; 19] {
        [
            self.layout,
            self.step,
            self.t.to_bits(),
            self.qw.to_bits(),
            self.qx.to_bits(),
            self.qy.to_bits(),
            self.qz.to_bits(),
            self.x.to_bits(),
            self.y.to_bits(),
            self.z.to_bits(),
            self.vx.to_bits(),
            self.vy.to_bits(),
            self.vz.to_bits(),
            self.wx.to_bits(),
            self.wy.to_bits(),
            self.wz.to_bits(),
            self.sent_ns,
            self.input_step,
            self.input_age_ns,
        ]
    }

    fn from_words(w: [u64; 19]) -> Self {
        let f = |i: usize| f64::from_bits(w[i]);
        StateMsg3 {
            layout: w[0],
            step: w[1],
            t: f(2),
            qw: f(3),
            qx: f(4),
            qy: f(5),
            qz: f(6),
            x: f(7),
            y: f(8),
            z: f(9),
            vx: f(10),
            vy: f(11),
            vz: f(12),
            wx: f(13),
            wy: f(14),
            wz: f(15),
            sent_ns: w[16],
            input_step: w[17],
            input_age_ns: w[18],
        }
    }
}
