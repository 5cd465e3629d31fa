//! Each group's impls of the plots' group traits, one file per group: the views of
//! plane.svg ([`PlaneViews`](crate::PlaneViews)) and the panels of states.svg
//! ([`StateComponents`](crate::StateComponents)).

mod se2;
mod se3;
