//! The Zenoh attachment that rmw_zenoh_cpp puts on every published sample
//! (and on service requests and replies).
//!
//! rmw_zenoh writes it with zenoh-ext's serializer
//! (`AttachmentData::serialize_to_zbytes` in
//! `rmw_zenoh_cpp/src/detail/attachment_helpers.cpp`): `int64` as 8 bytes
//! little endian; strings and sequences as an unsigned LEB128 length then
//! the elements (zenoh-ext `serialization.rs`: `VarInt<usize>`,
//! `serialize_slice`; zenoh-cpp `serialization.hxx`: `std::array<T, N>` goes
//! through `__serialize_sequence_with_serializer`, so it *does* carry a length).
//!
//! Two layouts exist on Jazzy:
//! * positional, rmw_zenoh >= 0.2.4 (rolling #601): `seq`, `timestamp`,
//!   `gid` as `std::array<uint8_t, 16>`: 8 + 8 + 1 (`0x10`) + 16 = 33 bytes;
//! * keyed, rmw_zenoh 0.2.0 to 0.2.3: each value preceded by its name as a
//!   string (`"sequence_number"`, `"source_timestamp"`, `"source_gid"`).

use std::fmt;

/// `RMW_GID_STORAGE_SIZE` on Jazzy.
pub const GID_SIZE: usize = 16;

const KEYS: [&str; 3] = ["sequence_number", "source_timestamp", "source_gid"];

/// Why an attachment could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AttachmentError {
    /// The bytes ended while reading `field`.
    Truncated {
        /// Field being read.
        field: &'static str,
    },
    /// A LEB128 length does not fit in 64 bits (or runs past 10 bytes).
    BadVarint {
        /// Field whose length was being read.
        field: &'static str,
    },
    /// The GID's sequence length is not 16.
    GidLength {
        /// Length found.
        len: u64,
    },
    /// A key of the keyed layout was not the expected one.
    WrongKey {
        /// Key expected.
        expected: &'static str,
        /// Bytes found (lossy UTF-8).
        found: String,
    },
}

impl fmt::Display for AttachmentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Truncated { field } => write!(f, "attachment truncated reading `{field}`"),
            Self::BadVarint { field } => write!(f, "bad LEB128 length for `{field}`"),
            Self::GidLength { len } => write!(f, "source_gid has length {len}, expected 16"),
            Self::WrongKey { expected, found } => {
                write!(f, "expected key `{expected}`, found `{found}`")
            }
        }
    }
}

impl std::error::Error for AttachmentError {}

/// Append `v` as unsigned LEB128.
fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    put_varint(out, s.len() as u64);
    out.extend_from_slice(s.as_bytes());
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn bytes(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], AttachmentError> {
        if n > self.0.len() {
            return Err(AttachmentError::Truncated { field });
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }

    fn i64(&mut self, field: &'static str) -> Result<i64, AttachmentError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.bytes(8, field)?);
        Ok(i64::from_le_bytes(b))
    }

    fn varint(&mut self, field: &'static str) -> Result<u64, AttachmentError> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = self.bytes(1, field)?[0];
            let bits = u64::from(byte & 0x7f);
            if shift == 63 && bits > 1 {
                return Err(AttachmentError::BadVarint { field });
            }
            v |= bits << shift;
            if byte & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(AttachmentError::BadVarint { field })
    }

    fn gid(&mut self) -> Result<[u8; GID_SIZE], AttachmentError> {
        let len = self.varint("source_gid")?;
        if len != GID_SIZE as u64 {
            return Err(AttachmentError::GidLength { len });
        }
        let mut gid = [0u8; GID_SIZE];
        gid.copy_from_slice(self.bytes(GID_SIZE, "source_gid")?);
        Ok(gid)
    }

    fn key(&mut self, expected: &'static str) -> Result<(), AttachmentError> {
        let len = self.varint(expected)?;
        let len =
            usize::try_from(len).map_err(|_| AttachmentError::BadVarint { field: expected })?;
        let found = self.bytes(len, expected)?;
        if found == expected.as_bytes() {
            Ok(())
        } else {
            let found = String::from_utf8_lossy(found).into_owned();
            Err(AttachmentError::WrongKey { expected, found })
        }
    }
}

/// The metadata of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Attachment {
    /// Per-publisher counter, starting at 1.
    pub sequence_number: i64,
    /// Publication time, ns since the Unix epoch.
    pub source_timestamp: i64,
    /// Publisher GID (rmw_zenoh uses the XXH3-128 of the publisher's
    /// liveliness key expression; any 16 bytes are accepted by receivers).
    pub source_gid: [u8; GID_SIZE],
}

impl Attachment {
    /// The attachment of a sample that came without one (zenoh-bridge-ros2dds sends
    /// none): sequence number and timestamp 0, GID all zeros.
    pub fn unstamped() -> Self {
        Attachment {
            sequence_number: 0,
            source_timestamp: 0,
            source_gid: [0; GID_SIZE],
        }
    }

    /// Positional layout (Jazzy rmw_zenoh >= 0.2.4), 33 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(33);
        out.extend_from_slice(&self.sequence_number.to_le_bytes());
        out.extend_from_slice(&self.source_timestamp.to_le_bytes());
        put_varint(&mut out, GID_SIZE as u64);
        out.extend_from_slice(&self.source_gid);
        out
    }

    /// Decode the positional layout. Trailing bytes are ignored, as the
    /// `AttachmentData(const zenoh::Bytes &)` constructor ignores them.
    pub fn decode(bytes: &[u8]) -> Result<Self, AttachmentError> {
        let mut r = Reader(bytes);
        Ok(Self {
            sequence_number: r.i64("sequence_number")?,
            source_timestamp: r.i64("source_timestamp")?,
            source_gid: r.gid()?,
        })
    }

    /// Keyed layout (Jazzy rmw_zenoh 0.2.0 to 0.2.3).
    pub fn encode_keyed(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(80);
        put_str(&mut out, KEYS[0]);
        out.extend_from_slice(&self.sequence_number.to_le_bytes());
        put_str(&mut out, KEYS[1]);
        out.extend_from_slice(&self.source_timestamp.to_le_bytes());
        put_str(&mut out, KEYS[2]);
        put_varint(&mut out, GID_SIZE as u64);
        out.extend_from_slice(&self.source_gid);
        out
    }

    /// Decode the keyed layout (keys checked in order, as the old
    /// `attachement_data_t` constructor did).
    pub fn decode_keyed(bytes: &[u8]) -> Result<Self, AttachmentError> {
        let mut r = Reader(bytes);
        r.key(KEYS[0])?;
        let sequence_number = r.i64(KEYS[0])?;
        r.key(KEYS[1])?;
        let source_timestamp = r.i64(KEYS[1])?;
        r.key(KEYS[2])?;
        Ok(Self {
            sequence_number,
            source_timestamp,
            source_gid: r.gid()?,
        })
    }
}
