//! What can be wrong with a scenario file: one diagnostic per problem, each with its place.

use super::location::{LineIndex, Position};
use crate::bounded_read::ReadError;
use crate::failure::{Failure, FailureKind};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// One problem found in a scenario file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// Where in the file, when the parser knows.
    pub position: Option<Position>,
    /// What is wrong, naming the offending key or vehicle id; always a single line.
    pub message: String,
}

impl Diagnostic {
    pub fn new(position: Option<Position>, message: impl Into<String>) -> Self {
        let message: String = message.into();
        // One line per problem, whatever the TOML parser or the file put in the message.
        let message = message.trim_end().replace(['\n', '\r'], " ");
        Diagnostic { position, message }
    }
}

/// Why a scenario could not be loaded.
///
/// Display gives one line per problem, `<path>:<line>:<col>: <problem>` where the
/// place is known and `<path>: <problem>` otherwise.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read: missing, not a regular file (a directory, FIFO,
    /// socket or device, refused before anything is read from it), or larger than
    /// [`MAX_SCENARIO_BYTES`](super::MAX_SCENARIO_BYTES).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The file was read but is not a valid scenario: every problem found.
    #[error("{}", Lines { path, diagnostics })]
    Invalid {
        path: PathBuf,
        diagnostics: Vec<Diagnostic>,
    },
}

/// Every scenario error is the file's (or its path's) fault, but memory that runs out
/// while it is read.
impl Failure for ScenarioError {
    fn kind(&self) -> FailureKind {
        match self {
            ScenarioError::Read(e) => e.kind(),
            ScenarioError::Invalid { .. } => FailureKind::BadInput,
        }
    }
}
crate::register_failure!(ScenarioError);

impl ScenarioError {
    /// The scenario file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            ScenarioError::Read(e) => e.path(),
            ScenarioError::Invalid { path, .. } => path,
        }
    }

    /// The problems found (empty when the file could not be read).
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            ScenarioError::Invalid { diagnostics, .. } => diagnostics,
            _ => &[],
        }
    }
}

/// Renders diagnostics one per line, prefixed by the path and the position.
struct Lines<'a> {
    path: &'a Path,
    diagnostics: &'a [Diagnostic],
}

impl fmt::Display for Lines<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            match d.position {
                Some(p) => write!(f, "{}:{}: {}", self.path.display(), p, d.message)?,
                None => write!(f, "{}: {}", self.path.display(), d.message)?,
            }
        }
        Ok(())
    }
}

/// Collects diagnostics against the text they refer to.
pub(crate) struct Diagnostics<'t> {
    index: LineIndex<'t>,
    list: Vec<Diagnostic>,
}

impl<'t> Diagnostics<'t> {
    pub(crate) fn new(text: &'t str) -> Self {
        Diagnostics {
            index: LineIndex::new(text),
            list: Vec::new(),
        }
    }

    /// The line and column of byte `offset` of the text.
    pub(crate) fn position(&self, offset: usize) -> Position {
        self.index.position(offset)
    }

    /// A problem at the start of byte range `span`.
    pub(crate) fn at(&mut self, span: Range<usize>, message: impl Into<String>) {
        let position = self.index.position(span.start);
        self.list.push(Diagnostic::new(Some(position), message));
    }

    /// A problem with no particular place in the file.
    pub(crate) fn general(&mut self, message: impl Into<String>) {
        self.list.push(Diagnostic::new(None, message));
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The diagnostics in file order (those without a place last), as an error.
    pub(crate) fn into_error(mut self, path: &Path) -> ScenarioError {
        self.list
            .sort_by_key(|d| (d.position.is_none(), d.position));
        ScenarioError::Invalid {
            path: path.to_path_buf(),
            diagnostics: self.list,
        }
    }
}
