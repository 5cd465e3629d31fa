#!/usr/bin/env bash
# What mutual TLS adds to a cold release build: zenoh as this workspace takes it (1.10,
# TCP and TLS) with rcgen and x509-parser (the certificates of `formation certs` and
# their checks), against benches/zenoh-cold-build.sh (zenoh with TCP alone); both
# through benches/cold_build.sh (a throwaway crate that depends on them alone).
exec "$(dirname "$0")/cold_build.sh" tls-cold-build \
    'fn main() { let _ = zenoh::Config::default(); let _ = rcgen::KeyPair::generate(); let _ = x509_parser::pem::parse_x509_pem(b""); }' \
    'zenoh = { version = "1.10", default-features = false, features = ["transport_tcp", "transport_tls"] }' \
    'rcgen = { version = "0.14", default-features = false, features = ["crypto", "pem", "ring"] }' \
    'x509-parser = { version = "0.18", features = ["verify"] }'
