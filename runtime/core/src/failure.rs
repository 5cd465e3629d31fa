//! Whose fault a failure is: the kind every error of a run's inputs or of the machine
//! says of itself, from which `formation` takes its exit code (2 for bad input, 3 for
//! a runtime failure).
//!
//! Errors reach the command's top as `anyhow::Error`s, their types erased, and a
//! `&dyn Error` can be asked for a concrete type but not for a trait. So each
//! [`Failure`] type registers itself where it is declared ([`register_failure!`],
//! which [`Failure`] requires): [`kind_of`] asks every registered type, and no list
//! of the error types is kept anywhere.

/// The linker-gathered slice that [`register_failure!`] adds to (re-exported so that
/// the crates using the macro need no dependency of their own).
#[doc(hidden)]
pub use linkme;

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
/// another one of its variants says the kind of that one). Implementing it needs
/// [`register_failure!`] for the type, so that its kind is found in any error chain.
pub trait Failure: std::error::Error + Registered {
    /// Whose fault this error is.
    fn kind(&self) -> FailureKind;
}

/// Implemented by [`register_failure!`] only: the proof that a [`Failure`] type is
/// among those [`kind_of`] asks.
#[doc(hidden)]
pub trait Registered {}

/// Asks a cause whether it is one registered [`Failure`] type, and if so its kind.
pub type KindOf = fn(&(dyn std::error::Error + 'static)) -> Option<FailureKind>;

/// One entry per [`register_failure!`], in every crate linked into the program.
#[doc(hidden)]
#[linkme::distributed_slice]
pub static FAILURE_TYPES: [KindOf];

/// The kind `cause` says of itself, if it is of a [`Failure`] type (registered, as
/// every one is); `None` for any other error (an I/O error, a message).
pub fn kind_of(cause: &(dyn std::error::Error + 'static)) -> Option<FailureKind> {
    FAILURE_TYPES.iter().find_map(|kind| kind(cause))
}

/// The kind of `cause` if it is an `E`: what [`register_failure!`] registers for `E`.
#[doc(hidden)]
pub fn kind_if<E: Failure + 'static>(
    cause: &(dyn std::error::Error + 'static),
) -> Option<FailureKind> {
    cause.downcast_ref::<E>().map(Failure::kind)
}

/// Registers the [`Failure`] type `$ty` (written beside its `impl Failure`), so that
/// [`kind_of`] finds its kind in any error chain, whichever crate declares it.
#[macro_export]
macro_rules! register_failure {
    ($ty:ty) => {
        impl $crate::failure::Registered for $ty {}
        const _: () = {
            #[$crate::failure::linkme::distributed_slice($crate::failure::FAILURE_TYPES)]
            #[linkme(crate = $crate::failure::linkme)]
            static KIND_OF: $crate::failure::KindOf = $crate::failure::kind_if::<$ty>;
        };
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failure type of this test only: found because it registered itself.
    #[derive(Debug, thiserror::Error)]
    enum Probe {
        #[error("wrong input")]
        Wrong,
        #[error("broken machine")]
        Broken,
    }
    impl Failure for Probe {
        fn kind(&self) -> FailureKind {
            match self {
                Probe::Wrong => FailureKind::BadInput,
                Probe::Broken => FailureKind::Runtime,
            }
        }
    }
    crate::register_failure!(Probe);

    #[test]
    fn a_registered_type_says_its_kind_per_variant_and_other_errors_none() {
        assert_eq!(kind_of(&Probe::Wrong), Some(FailureKind::BadInput));
        assert_eq!(kind_of(&Probe::Broken), Some(FailureKind::Runtime));
        assert_eq!(kind_of(&std::io::Error::other("disk")), None);
        // The crate's own types are there too, registered in their own files.
        let read = crate::bounded_read::ReadError::NotAFile {
            path: "x".into(),
            what: "scenario",
            kind: "a folder",
        };
        assert_eq!(kind_of(&read), Some(FailureKind::BadInput));
    }
}
