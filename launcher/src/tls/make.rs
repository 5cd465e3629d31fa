//! Making a run's CA and its hosts' certificates (ECDSA P-256, with rcgen): the CA
//! may sign certificates only; a host's certificate names the host as its common
//! name (the subject of the run's access rules), is valid for `localhost`,
//! `127.0.0.1`, `::1` and the addresses given for it, and serves both ends of a
//! link (server and client authentication). Keys are written 0600, certificates
//! 0644 (under the process's umask), each file created new (never over another).

use super::TlsError;
use super::files::{CA_CERT, CA_KEY, host_cert, host_key};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose, SanType,
};
use std::io::Write;
use std::net::IpAddr;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

/// What to make.
#[derive(Debug, Clone)]
pub struct CertRequest {
    pub hosts: Vec<String>,
    /// Addresses to add to a host's names (beyond loopback).
    pub ips: Vec<(String, IpAddr)>,
    /// How long the certificates are valid, from now.
    pub days: u32,
}

/// The longest validity `formation certs` makes (about ten years).
pub const MAX_DAYS: u32 = 3650;

/// A host name must be one chunk of a key expression and a file name.
pub fn check_host_name(host: &str) -> Result<(), TlsError> {
    formation_runtime::transport::check_run_name(host)
        .map_err(|e| TlsError::BadRequest(format!("host name {host:?}: {e}")))?;
    if host == "ca" {
        return Err(TlsError::BadRequest(
            "host name \"ca\": it would be the CA's file".into(),
        ));
    }
    Ok(())
}

/// Makes the CA and every host's certificate in `dir` (created if missing; no file
/// of the request may exist yet). Returns the files written.
pub fn make(dir: &Path, request: &CertRequest) -> Result<Vec<PathBuf>, TlsError> {
    check(request)?;
    let mut targets = vec![dir.join(CA_CERT), dir.join(CA_KEY)];
    for h in &request.hosts {
        targets.push(host_cert(dir, h));
        targets.push(host_key(dir, h));
    }
    if let Some(there) = targets.iter().find(|p| p.exists()) {
        return Err(TlsError::BadRequest(format!(
            "{} exists already: certificates are made into a new folder, or one without \
             these files (nothing was written)",
            there.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|source| TlsError::Io {
        what: format!("creating {}", dir.display()),
        source,
    })?;
    let (not_before, not_after) = validity(request.days);
    let ca_key = KeyPair::generate()?;
    let mut ca = CertificateParams::new(Vec::<String>::new())?;
    ca.distinguished_name
        .push(DnType::CommonName, "formation run CA");
    ca.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    ca.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    ca.not_before = not_before;
    ca.not_after = not_after;
    let ca_cert = ca.self_signed(&ca_key)?;
    let mut written = Vec::new();
    write_new(
        &dir.join(CA_CERT),
        ca_cert.pem().as_bytes(),
        0o644,
        &mut written,
    )?;
    write_new(
        &dir.join(CA_KEY),
        ca_key.serialize_pem().as_bytes(),
        0o600,
        &mut written,
    )?;
    let issuer = Issuer::new(ca, ca_key);
    for host in &request.hosts {
        let key = KeyPair::generate()?;
        let mut p = CertificateParams::new(vec!["localhost".to_string()])?;
        p.distinguished_name.push(DnType::CommonName, host.as_str());
        let loopback: [IpAddr; 2] = [[127, 0, 0, 1].into(), std::net::Ipv6Addr::LOCALHOST.into()];
        let own = request
            .ips
            .iter()
            .filter(|(h, _)| h == host)
            .map(|(_, ip)| *ip);
        for ip in loopback.into_iter().chain(own) {
            p.subject_alt_names.push(SanType::IpAddress(ip));
        }
        p.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        p.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        p.not_before = not_before;
        p.not_after = not_after;
        let cert = p.signed_by(&key, &issuer)?;
        write_new(
            &host_cert(dir, host),
            cert.pem().as_bytes(),
            0o644,
            &mut written,
        )?;
        write_new(
            &host_key(dir, host),
            key.serialize_pem().as_bytes(),
            0o600,
            &mut written,
        )?;
    }
    Ok(written)
}

fn check(request: &CertRequest) -> Result<(), TlsError> {
    if request.hosts.is_empty() {
        return Err(TlsError::BadRequest(
            "no host to make a certificate for".into(),
        ));
    }
    for (i, h) in request.hosts.iter().enumerate() {
        check_host_name(h)?;
        if request.hosts[..i].contains(h) {
            return Err(TlsError::BadRequest(format!("host {h} is named twice")));
        }
    }
    if let Some((h, _)) = request.ips.iter().find(|(h, _)| !request.hosts.contains(h)) {
        return Err(TlsError::BadRequest(format!(
            "an address is given for {h}, which is not one of the hosts ({})",
            request.hosts.join(", ")
        )));
    }
    if !(1..=MAX_DAYS).contains(&request.days) {
        return Err(TlsError::BadRequest(format!(
            "--days must be 1 ..= {MAX_DAYS}, got {}",
            request.days
        )));
    }
    Ok(())
}

/// From an hour ago (clocks of hosts differ a little) to `days` from now.
fn validity(days: u32) -> (time::OffsetDateTime, time::OffsetDateTime) {
    let now = time::OffsetDateTime::now_utc();
    (
        now - time::Duration::hours(1),
        now + time::Duration::days(i64::from(days)),
    )
}

/// Writes `bytes` to a new file `path` with mode `mode` (never over a file).
fn write_new(
    path: &Path,
    bytes: &[u8],
    mode: u32,
    written: &mut Vec<PathBuf>,
) -> Result<(), TlsError> {
    let io = |source| TlsError::Io {
        what: format!("writing {}", path.display()),
        source,
    };
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(mode)
        .open(path)
        .map_err(io)?;
    f.write_all(bytes).and_then(|()| f.sync_all()).map_err(io)?;
    written.push(path.to_path_buf());
    Ok(())
}
