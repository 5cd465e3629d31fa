//! A host's TLS files read back before a launch opens anything, so that a wrong file
//! is a clear error (exit 2) instead of a handshake that fails later on every link:
//! the CA file holds a CA certificate; the host's certificate is signed by it, valid
//! now, and names the host as its common name (the name the other hosts' access
//! rules know it by); the key is the certificate's. Each file is a regular file of
//! at most [`MAX_PEM_BYTES`].

use super::TlsError;
use formation_agents::gateway::security::TlsFiles;
use std::path::Path;
use x509_parser::certificate::X509Certificate;
use x509_parser::pem::Pem;

/// The largest PEM file read (a certificate or key is a few kilobytes).
pub const MAX_PEM_BYTES: u64 = 64 * 1024;

/// Checks `files` for host `host`; returns them with absolute paths (the gateway
/// process opens them too, and again on a restart).
pub fn check_host_files(files: &TlsFiles, host: &str) -> Result<TlsFiles, TlsError> {
    let ca_pem = read_pem(&files.ca, "a CA certificate")?;
    let ca = parse(&files.ca, &ca_pem)?;
    if !ca.is_ca() {
        return Err(bad(
            &files.ca,
            "not a CA certificate (no CA basic constraint)",
        ));
    }
    let cert_pem = read_pem(&files.cert, "a certificate")?;
    let cert = parse(&files.cert, &cert_pem)?;
    let name = cert
        .subject()
        .iter_common_name()
        .next()
        .and_then(|cn| cn.as_str().ok())
        .unwrap_or("");
    if name != host {
        return Err(bad(
            &files.cert,
            &format!(
                "the certificate of {name:?}, not of host {host:?} (its common name must be \
                 the host's name)"
            ),
        ));
    }
    if cert.verify_signature(Some(ca.public_key())).is_err() {
        return Err(bad(
            &files.cert,
            &format!("not signed by the CA of {}", files.ca.display()),
        ));
    }
    for (path, c) in [(&files.ca, &ca), (&files.cert, &cert)] {
        if !c.validity().is_valid() {
            let v = c.validity();
            return Err(bad(
                path,
                &format!(
                    "not valid now (valid from {} to {})",
                    v.not_before, v.not_after
                ),
            ));
        }
    }
    let key_text = read_text(&files.key, "a private key")?;
    let key = rcgen::KeyPair::from_pem(&key_text)
        .map_err(|e| bad(&files.key, &format!("not a private key in PEM: {e}")))?;
    if rcgen::PublicKeyData::subject_public_key_info(&key) != cert.public_key().raw {
        return Err(bad(
            &files.key,
            &format!("not the key of the certificate {}", files.cert.display()),
        ));
    }
    let absolute = |p: &Path| {
        std::path::absolute(p).map_err(|source| TlsError::Io {
            what: format!("resolving {}", p.display()),
            source,
        })
    };
    Ok(TlsFiles {
        ca: absolute(&files.ca)?,
        cert: absolute(&files.cert)?,
        key: absolute(&files.key)?,
    })
}

fn bad(path: &Path, why: &str) -> TlsError {
    TlsError::BadFile {
        path: path.to_path_buf(),
        why: why.to_string(),
    }
}

/// A regular file of at most [`MAX_PEM_BYTES`], as text.
fn read_text(path: &Path, what: &str) -> Result<String, TlsError> {
    let meta =
        std::fs::metadata(path).map_err(|e| bad(path, &format!("cannot read {what}: {e}")))?;
    if !meta.is_file() {
        return Err(bad(path, &format!("not a regular file (expected {what})")));
    }
    if meta.len() > MAX_PEM_BYTES {
        return Err(bad(
            path,
            &format!(
                "{} bytes, more than the {MAX_PEM_BYTES} of {what}",
                meta.len()
            ),
        ));
    }
    let mut text = String::new();
    use std::io::Read as _;
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_PEM_BYTES).read_to_string(&mut text))
        .map_err(|e| bad(path, &format!("cannot read {what}: {e}")))?;
    Ok(text)
}

fn read_pem(path: &Path, what: &str) -> Result<Pem, TlsError> {
    let text = read_text(path, what)?;
    let (_, pem) = x509_parser::pem::parse_x509_pem(text.as_bytes())
        .map_err(|_| bad(path, &format!("not PEM (expected {what})")))?;
    if pem.label != "CERTIFICATE" {
        return Err(bad(path, &format!("a PEM {:?}, not {what}", pem.label)));
    }
    Ok(pem)
}

fn parse<'p>(path: &Path, pem: &'p Pem) -> Result<X509Certificate<'p>, TlsError> {
    pem.parse_x509()
        .map_err(|e| bad(path, &format!("not an X.509 certificate: {e}")))
}

#[cfg(test)]
mod tests {
    use super::super::files::of_host;
    use super::super::make::{CertRequest, make};
    use super::*;

    fn made(hosts: &[&str]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        let request = CertRequest {
            hosts: hosts.iter().map(|h| h.to_string()).collect(),
            ips: vec![("alpha".into(), "10.0.0.1".parse().unwrap())],
            days: 30,
        };
        make(dir.path(), &request).unwrap();
        dir
    }

    #[test]
    fn a_hosts_own_files_pass_and_its_key_is_private() {
        use std::os::unix::fs::PermissionsExt;
        let dir = made(&["alpha", "bravo"]);
        for host in ["alpha", "bravo"] {
            let files = check_host_files(&of_host(dir.path(), host), host).unwrap();
            assert!(files.cert.is_absolute());
            let mode = std::fs::metadata(&files.key).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o600, "{host}'s key");
        }
        let ca_key = dir.path().join(super::super::files::CA_KEY);
        let mode = std::fs::metadata(ca_key).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
    }

    #[test]
    fn another_hosts_or_another_cas_or_a_mismatched_key_is_refused() {
        let dir = made(&["alpha", "bravo"]);
        let other = made(&["alpha"]);
        let err =
            |files: TlsFiles, host: &str| check_host_files(&files, host).unwrap_err().to_string();
        // bravo's certificate for alpha.
        let mut f = of_host(dir.path(), "alpha");
        f.cert = super::super::files::host_cert(dir.path(), "bravo");
        assert!(err(f, "alpha").contains("not of host \"alpha\""));
        // alpha of another CA.
        let mut f = of_host(dir.path(), "alpha");
        f.cert = super::super::files::host_cert(other.path(), "alpha");
        assert!(err(f, "alpha").contains("not signed by the CA"));
        // alpha's certificate with bravo's key.
        let mut f = of_host(dir.path(), "alpha");
        f.key = super::super::files::host_key(dir.path(), "bravo");
        assert!(err(f, "alpha").contains("not the key of the certificate"));
        // A host's certificate as the CA.
        let mut f = of_host(dir.path(), "alpha");
        f.ca = super::super::files::host_cert(dir.path(), "bravo");
        assert!(err(f, "alpha").contains("not a CA certificate"));
        // A key as a certificate, a folder, a device.
        let mut f = of_host(dir.path(), "alpha");
        f.cert = f.key.clone();
        let e = err(f, "alpha");
        assert!(
            e.contains("PRIVATE KEY") && e.contains("not a certificate"),
            "{e}"
        );
        let mut f = of_host(dir.path(), "alpha");
        f.ca = dir.path().to_path_buf();
        assert!(err(f, "alpha").contains("not a regular file"));
        let mut f = of_host(dir.path(), "alpha");
        f.key = "/dev/zero".into();
        assert!(err(f, "alpha").contains("not a regular file"));
    }

    #[test]
    fn certificates_are_made_new_only() {
        let dir = made(&["alpha"]);
        let again = CertRequest {
            hosts: vec!["alpha".into()],
            ips: vec![],
            days: 30,
        };
        let e = make(dir.path(), &again).unwrap_err().to_string();
        assert!(e.contains("exists already"), "{e}");
        let bad_name = CertRequest {
            hosts: vec!["a/b".into()],
            ..again.clone()
        };
        assert!(make(dir.path(), &bad_name).is_err());
        let too_long = CertRequest {
            days: 100_000,
            ..again
        };
        assert!(make(tempfile::tempdir().unwrap().path(), &too_long).is_err());
    }
}
