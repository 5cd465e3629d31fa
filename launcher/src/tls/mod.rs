//! The certificates of a mutually authenticated multi-host run: made by
//! `formation certs` (and by the one-command local run, for itself), checked by
//! `formation launch --host NAME --tls DIR` before anything is opened.
//!
//! - [`make`]: a CA and one certificate per host (common name = the host's name).
//! - [`check`]: a host's files, read back: the host's certificate, of the CA, valid
//!   now, with the key that goes with it.
//! - [`files`]: where a folder of certificates keeps each file.

pub mod check;
pub mod files;
pub mod make;

/// Why certificates cannot be made or used.
#[derive(Debug, thiserror::Error)]
pub enum TlsError {
    /// A file that cannot be used as given (a wrong, unreadable or mismatched file).
    #[error("{}: {why}", path.display())]
    BadFile {
        path: std::path::PathBuf,
        why: String,
    },
    /// A request that makes no sense (a host name, an address, a folder in use).
    #[error("{0}")]
    BadRequest(String),
    /// The machine failed (writing, or the crypto library).
    #[error("{what}: {source}")]
    Io {
        what: String,
        #[source]
        source: std::io::Error,
    },
    #[error("making a certificate: {0}")]
    Make(#[from] rcgen::Error),
}

impl formation_runtime::failure::Failure for TlsError {
    fn kind(&self) -> formation_runtime::failure::FailureKind {
        use formation_runtime::failure::FailureKind;
        match self {
            TlsError::BadFile { .. } | TlsError::BadRequest(_) => FailureKind::BadInput,
            TlsError::Io { .. } | TlsError::Make(_) => FailureKind::Runtime,
        }
    }
}
formation_runtime::register_failure!(TlsError);
