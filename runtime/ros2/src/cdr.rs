//! Plain CDR (OMG XCDR version 1, little endian) with the 4-byte
//! encapsulation header, as rmw_zenoh_cpp produces it through Fast-CDR in
//! `DDS_CDR` mode (`rmw_zenoh_cpp/src/detail/cdr.cpp`, `Cdr::Cdr`, and
//! `TypeSupport::serialize_ros_message` in `type_support.cpp`, which calls
//! `serialize_encapsulation()` first).
//!
//! Layout rules implemented here:
//! * the payload starts with `00 01 00 00` (representation `CDR_LE`, options 0);
//! * every primitive is aligned to its own size (1, 4 or 8 bytes; XCDR1 aligns
//!   8-byte values to 8), counted from the first byte *after* the header;
//! * a string is a `uint32` length that counts the terminating NUL, the bytes,
//!   then the NUL;
//! * fixed arrays (`float64[36]`) are their elements back to back, no length;
//! * nothing is appended after the last field.

use std::fmt;

/// Encapsulation header for little-endian plain CDR (`CDR_LE`).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why a CDR payload could not be decoded.
///
/// `field` is the dotted path of the field being read when decoding failed,
/// e.g. `pose.covariance[5]`; `offset` is a byte offset into the whole
/// payload, header included.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CdrError {
    /// The payload is shorter than the 4-byte encapsulation header.
    MissingHeader {
        /// Length of the payload.
        len: usize,
    },
    /// The representation identifier is not `CDR_LE` (`00 01`).
    UnsupportedEncapsulation {
        /// The first two bytes found.
        id: [u8; 2],
    },
    /// The payload ended while reading `field`.
    Truncated {
        /// Field being read.
        field: String,
        /// Offset where the read (including alignment padding) started.
        offset: usize,
        /// Bytes needed (padding + value).
        needed: usize,
        /// Bytes that were left.
        available: usize,
    },
    /// A string's last byte (per its length prefix) is not NUL.
    UnterminatedString {
        /// Field being read.
        field: String,
        /// Offset of the string's length prefix.
        offset: usize,
    },
    /// A string is not valid UTF-8.
    InvalidUtf8 {
        /// Field being read.
        field: String,
        /// Offset of the string's length prefix.
        offset: usize,
    },
    /// More than 3 bytes were left after the message (up to 3 are accepted
    /// as padding to a 4-byte boundary).
    TrailingBytes {
        /// Number of bytes left over.
        count: usize,
    },
}

impl CdrError {
    /// Prefix the field path of this error with `name` (used while the error
    /// propagates out of nested structures).
    #[must_use]
    pub fn at(mut self, name: &str) -> Self {
        if let Self::Truncated { field, .. }
        | Self::UnterminatedString { field, .. }
        | Self::InvalidUtf8 { field, .. } = &mut self
        {
            *field = match field.as_str() {
                "" => name.to_owned(),
                f if f.starts_with('[') => format!("{name}{f}"),
                f => format!("{name}.{f}"),
            };
        }
        self
    }
}

impl fmt::Display for CdrError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MissingHeader { len } => {
                write!(
                    f,
                    "payload of {len} bytes has no 4-byte encapsulation header"
                )
            }
            Self::UnsupportedEncapsulation { id } => write!(
                f,
                "unsupported encapsulation {:02x} {:02x} (only CDR_LE 00 01)",
                id[0], id[1]
            ),
            Self::Truncated {
                field,
                offset,
                needed,
                available,
            } => write!(
                f,
                "truncated at byte {offset} reading `{field}`: need {needed} bytes, {available} left"
            ),
            Self::UnterminatedString { field, offset } => {
                write!(f, "string `{field}` at byte {offset} is not NUL-terminated")
            }
            Self::InvalidUtf8 { field, offset } => {
                write!(f, "string `{field}` at byte {offset} is not valid UTF-8")
            }
            Self::TrailingBytes { count } => {
                write!(f, "{count} unexpected bytes after the end of the message")
            }
        }
    }
}

impl std::error::Error for CdrError {}

/// Appends CDR data to a buffer that starts with [`CDR_LE_HEADER`].
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// A writer holding only the encapsulation header.
    pub fn new() -> Self {
        Self {
            buf: CDR_LE_HEADER.to_vec(),
        }
    }

    fn put<const N: usize>(&mut self, bytes: [u8; N]) {
        while (self.buf.len() - CDR_LE_HEADER.len()) % N != 0 {
            self.buf.push(0);
        }
        self.buf.extend_from_slice(&bytes);
    }

    /// Write an `int32`.
    pub fn i32(&mut self, v: i32) {
        self.put(v.to_le_bytes());
    }

    /// Write a `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.put(v.to_le_bytes());
    }

    /// Write a `float64`.
    pub fn f64(&mut self, v: f64) {
        self.put(v.to_le_bytes());
    }

    /// Write a `string`.
    ///
    /// # Panics
    /// If `s` is 4 GiB or longer, which CDR cannot represent.
    pub fn string(&mut self, s: &str) {
        let len = u32::try_from(s.len() + 1).expect("CDR string longer than u32::MAX");
        self.u32(len);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The finished payload, header included.
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads CDR data from a payload that starts with the encapsulation header.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    /// Check the encapsulation header and position the reader after it.
    pub fn new(buf: &'a [u8]) -> Result<Self, CdrError> {
        match buf {
            [0x00, 0x01, _, _, ..] => Ok(Self {
                buf,
                pos: CDR_LE_HEADER.len(),
            }),
            [a, b, _, _, ..] => Err(CdrError::UnsupportedEncapsulation { id: [*a, *b] }),
            _ => Err(CdrError::MissingHeader { len: buf.len() }),
        }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], CdrError> {
        let pad = (N - (self.pos - CDR_LE_HEADER.len()) % N) % N;
        let available = self.buf.len() - self.pos;
        if pad + N > available {
            return Err(CdrError::Truncated {
                field: String::new(),
                offset: self.pos,
                needed: pad + N,
                available,
            });
        }
        let start = self.pos + pad;
        self.pos = start + N;
        let mut out = [0u8; N];
        out.copy_from_slice(&self.buf[start..self.pos]);
        Ok(out)
    }

    /// Read an `int32`.
    pub fn i32(&mut self) -> Result<i32, CdrError> {
        self.take().map(i32::from_le_bytes)
    }

    /// Read a `uint32`.
    pub fn u32(&mut self) -> Result<u32, CdrError> {
        self.take().map(u32::from_le_bytes)
    }

    /// Read a `float64`.
    pub fn f64(&mut self) -> Result<f64, CdrError> {
        self.take().map(f64::from_le_bytes)
    }

    /// Read a `string`. A zero length (no NUL at all), which some writers
    /// emit for empty strings, is read as `""`.
    pub fn string(&mut self) -> Result<String, CdrError> {
        let offset = self.pos;
        let len = self.u32()? as usize;
        let available = self.buf.len() - self.pos;
        if len > available {
            return Err(CdrError::Truncated {
                field: String::new(),
                offset,
                needed: len,
                available,
            });
        }
        let bytes = &self.buf[self.pos..self.pos + len];
        self.pos += len;
        match bytes.split_last() {
            None => Ok(String::new()),
            Some((0, text)) => {
                String::from_utf8(text.to_vec()).map_err(|_| CdrError::InvalidUtf8 {
                    field: String::new(),
                    offset,
                })
            }
            Some(_) => Err(CdrError::UnterminatedString {
                field: String::new(),
                offset,
            }),
        }
    }

    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }
}

/// A type with a CDR representation (primitives, strings, arrays, messages).
pub trait CdrType: Sized {
    /// Append `self` to `w`.
    fn write(&self, w: &mut CdrWriter);
    /// Read a value; errors carry the path of the failing field.
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError>;
}

macro_rules! primitive {
    ($($t:ty => $m:ident),*) => {$(
        impl CdrType for $t {
            fn write(&self, w: &mut CdrWriter) {
                w.$m(*self);
            }
            fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
                r.$m()
            }
        }
    )*};
}
primitive!(i32 => i32, u32 => u32, f64 => f64);

impl CdrType for String {
    fn write(&self, w: &mut CdrWriter) {
        w.string(self);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        r.string()
    }
}

impl<T: CdrType + Copy + Default, const N: usize> CdrType for [T; N] {
    fn write(&self, w: &mut CdrWriter) {
        self.iter().for_each(|v| v.write(w));
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        let mut out = [T::default(); N];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = T::read(r).map_err(|e| e.at(&format!("[{i}]")))?;
        }
        Ok(out)
    }
}

/// A complete ROS 2 message: CDR encoding plus its type identity.
pub trait Message: CdrType {
    /// ROS type name, e.g. `geometry_msgs/msg/Twist`.
    const ROS_NAME: &'static str;
    /// DDS type name, e.g. `geometry_msgs::msg::dds_::Twist_`, as built by
    /// `_create_type_name` in `rmw_zenoh_cpp/src/detail/type_support_common.cpp`.
    const DDS_NAME: &'static str;
    /// RIHS01 type hash string for ROS 2 Jazzy.
    const TYPE_HASH: &'static str;

    /// Serialize to a complete payload (header included).
    fn to_cdr(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.write(&mut w);
        w.finish()
    }

    /// Deserialize a complete payload (header included). Never panics.
    fn from_cdr(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(bytes)?;
        let msg = Self::read(&mut r)?;
        match r.remaining() {
            0..=3 => Ok(msg),
            count => Err(CdrError::TrailingBytes { count }),
        }
    }
}
