//! Each group's impls of the record's group traits, one file per group: what
//! `trajectory.csv`, `report.json` and the figures hold of it ([`RecordGroup`](crate::RecordGroup)),
//! its rows read back ([`PoseRow`](crate::PoseRow)) and its part of an MCAP state
//! message ([`StateRow`](crate::mcap::StateRow)).

mod se2;
mod se3;
