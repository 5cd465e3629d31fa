//! The one reader of every file the project reads back: a scenario (given on the
//! command line, or a run folder's `scenario.toml`), the agents' run plan, a run
//! folder's `run.json`, `report.json`, `trajectory.csv` and `inputs.csv`, the
//! supervisor's records, a gateway's counts, CPU records and the tail of an agent's
//! log. (No MCAP file is read back: `export` writes `run.mcap` from the CSV and the
//! report.)
//!
//! Whatever the path names, a read
//! - never blocks on a FIFO and never opens a device: the path is looked up first
//!   (ordinary symbolic links followed; a loop of them is [`ReadError::SymlinkLoop`])
//!   and anything but a regular file is refused before it is opened; the open itself
//!   is `O_NONBLOCK`, and the type is checked again on the open descriptor, so a
//!   file swapped for a FIFO in between is refused too ([`ReadError::NotAFile`]);
//! - takes at most the [`Bound`] of its kind of file: the size `fstat` gives is
//!   checked first ([`ReadError::TooLarge`]), and the read itself stops one byte
//!   past the bound, so a file that grows, or lies about its size, is refused
//!   ([`ReadError::Grew`]) and never read further;
//! - reads line by line where the file is a CSV, each line bounded
//!   ([`ReadError::LineTooLong`]): a single huge line is never held whole;
//! - allocates fallibly (`try_reserve`): memory that runs out is a runtime failure
//!   ([`ReadError::OutOfMemory`], exit code 3), never an abort.
//!
//! Every other problem is the file's: bad input (exit code 2), naming the file and
//! the problem. The bounds of each kind of file are in [`bounds`] (and in the
//! README, "Files read back").

pub mod bounds;
mod error;
mod lines;
mod open;
mod whole;

pub use bounds::Bound;
pub use error::ReadError;
pub use lines::BoundedLines;
pub use whole::{read_bytes, read_string, read_tail};
