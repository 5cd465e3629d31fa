//! The keys of the interactive screen, read from the terminal with poll(2) and
//! read(2) directly: a terminal that hangs up (its tmux server killed, its ssh
//! connection dropped) reads as end of file or fails, and is then seen as gone at
//! once. (crossterm's event reader reads a hung-up terminal again and again, at a
//! core's full speed, without returning: the screen never uses it.)

use super::snapshot::SortBy;
use rustix::event::{PollFd, PollFlags, poll};
use rustix::fd::{AsFd, BorrowedFd, OwnedFd};
use std::io::IsTerminal;
use std::time::Duration;

/// What a key asks of the screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// `q`, Esc or Ctrl-C.
    Quit,
    /// `e`, `a`, `t`: sort by error, by age, in tree order.
    Sort(SortBy),
}

/// What waiting on the terminal found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Input {
    /// The keys typed (in order; others are left out).
    Keys(Vec<Key>),
    /// The terminal hung up or can no longer be read.
    Gone,
}

/// Where the keys come from: standard input if it is a terminal, else the
/// controlling terminal (`/dev/tty`), as the screen's raw mode is set on.
pub struct KeyReader {
    tty: Option<OwnedFd>,
}

impl KeyReader {
    pub fn open() -> std::io::Result<KeyReader> {
        let tty = if std::io::stdin().is_terminal() {
            None
        } else {
            Some(
                std::fs::OpenOptions::new()
                    .read(true)
                    .open("/dev/tty")?
                    .into(),
            )
        };
        Ok(KeyReader { tty })
    }

    fn fd(&self) -> BorrowedFd<'_> {
        match &self.tty {
            Some(fd) => fd.as_fd(),
            None => rustix::stdio::stdin(),
        }
    }

    /// Waits up to `timeout` for keys (a signal ends the wait early, with none).
    pub fn wait(&self, timeout: Duration) -> Input {
        let fd = self.fd();
        let mut fds = [PollFd::new(&fd, PollFlags::IN)];
        let timeout = rustix::event::Timespec::try_from(timeout).ok();
        match poll(&mut fds, timeout.as_ref()) {
            Ok(0) | Err(rustix::io::Errno::INTR) => return Input::Keys(Vec::new()),
            Ok(_) => {}
            Err(_) => return Input::Gone,
        }
        let ready = fds[0].revents();
        if ready.intersects(PollFlags::HUP | PollFlags::ERR | PollFlags::NVAL) {
            return Input::Gone;
        }
        let mut buf = [0u8; 256];
        match rustix::io::read(fd, &mut buf) {
            // End of file: nobody can type here any more.
            Ok(0) => Input::Gone,
            Ok(n) => Input::Keys(parse(&buf[..n])),
            Err(rustix::io::Errno::INTR | rustix::io::Errno::AGAIN) => Input::Keys(Vec::new()),
            Err(_) => Input::Gone,
        }
    }
}

/// The keys in the bytes a raw-mode terminal sent: an escape sequence (an arrow or
/// function key, `ESC [ ...` or `ESC O x`) is skipped whole; a lone Esc quits.
pub fn parse(bytes: &[u8]) -> Vec<Key> {
    let mut keys = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'q' | 0x03 => keys.push(Key::Quit),
            b'e' => keys.push(Key::Sort(SortBy::Error)),
            b'a' => keys.push(Key::Sort(SortBy::Age)),
            b't' => keys.push(Key::Sort(SortBy::Tree)),
            0x1b => match bytes.get(i + 1) {
                None => keys.push(Key::Quit),
                Some(b'[') => {
                    // CSI: parameters and intermediates up to a final byte 0x40..=0x7e.
                    i += 2;
                    while i < bytes.len() && !(0x40..=0x7e).contains(&bytes[i]) {
                        i += 1;
                    }
                }
                Some(b'O') => i += 2,
                Some(_) => keys.push(Key::Quit),
            },
            _ => {}
        }
        i += 1;
    }
    keys
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_read_from_raw_bytes_and_escape_sequences_skipped() {
        assert_eq!(parse(b"q"), [Key::Quit]);
        assert_eq!(parse(&[0x03]), [Key::Quit]);
        assert_eq!(parse(&[0x1b]), [Key::Quit]);
        assert_eq!(
            parse(b"eat"),
            [
                Key::Sort(SortBy::Error),
                Key::Sort(SortBy::Age),
                Key::Sort(SortBy::Tree)
            ]
        );
        // Up arrow, then F5 (ESC [ 1 5 ~), then F1 (ESC O P): no key of the screen.
        assert_eq!(parse(b"\x1b[A\x1b[15~\x1bOP"), []);
        assert_eq!(parse(b"\x1b[Ae"), [Key::Sort(SortBy::Error)]);
        assert_eq!(parse(b"xyz"), []);
    }
}
