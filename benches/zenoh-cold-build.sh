#!/usr/bin/env bash
# What zenoh with its TCP transport alone (the workspace before TLS: 1.10) adds to a cold release build
# (benches/cold_build.sh: a throwaway crate that depends on it alone).
exec "$(dirname "$0")/cold_build.sh" zenoh-cold-build \
    'fn main() { let _ = zenoh::Config::default(); }' \
    'zenoh = { version = "1.10", default-features = false, features = ["transport_tcp"] }'
