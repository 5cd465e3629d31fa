//! The iceoryx2 shared-memory transport: messages, services and per-run namespaces.
