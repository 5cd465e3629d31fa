//! The files of a folder of certificates (`formation certs --out DIR`): `ca.pem` and
//! `ca.key` (the CA, whose key signs the hosts' certificates and is needed for nothing
//! else), and per host `<host>.pem` and `<host>.key`.

use formation_agents::gateway::security::TlsFiles;
use std::path::{Path, PathBuf};

pub const CA_CERT: &str = "ca.pem";
pub const CA_KEY: &str = "ca.key";

pub fn host_cert(dir: &Path, host: &str) -> PathBuf {
    dir.join(format!("{host}.pem"))
}

pub fn host_key(dir: &Path, host: &str) -> PathBuf {
    dir.join(format!("{host}.key"))
}

/// What host `host` uses from folder `dir`.
pub fn of_host(dir: &Path, host: &str) -> TlsFiles {
    TlsFiles {
        ca: dir.join(CA_CERT),
        cert: host_cert(dir, host),
        key: host_key(dir, host),
    }
}
