//! Each group's impls of the scenario's group traits, one file per group: a new
//! group is one more file here (and one in each of the record, plot and transport
//! crates), one `GroupKind` variant and one arm of `on_group!`.

mod se2;
mod se3;
