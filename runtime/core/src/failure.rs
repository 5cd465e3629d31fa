//! Whose fault a failure is: the kind every error of a run's inputs or of the machine
//! says of itself, from which `formation` takes its exit code (2 for bad input, 3 for
//! a runtime failure).

/// Whether the user's input is at fault or the run failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// A scenario, an argument, an output folder or a record that cannot be used as
    /// given, or a run refused up front (exit code 2).
    BadInput,
    /// Anything else: the machine, the system, a process (exit code 3).
    Runtime,
}

/// An error that knows its [`FailureKind`], variant by variant (an error that wraps
/// another one of its variants says the kind of that one).
pub trait Failure: std::error::Error {
    /// Whose fault this error is.
    fn kind(&self) -> FailureKind;
}

/// The kind of `cause` if it is an `E`: one entry of a list of the [`Failure`] types
/// an error chain (`anyhow::Error::chain`) may hold.
pub fn kind_if<E: Failure + 'static>(
    cause: &(dyn std::error::Error + 'static),
) -> Option<FailureKind> {
    cause.downcast_ref::<E>().map(Failure::kind)
}
