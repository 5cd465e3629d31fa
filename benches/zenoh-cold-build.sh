#!/usr/bin/env bash
# What zenoh (as this workspace takes it: 1.10, TCP only) adds to a cold release build
# (benches/cold_build.sh: a throwaway crate that depends on it alone).
exec "$(dirname "$0")/cold_build.sh" zenoh-cold-build \
    'fn main() { let _ = zenoh::Config::default(); }' \
    'zenoh = { version = "1.10", default-features = false, features = ["transport_tcp"] }'
