//! The scalars of a JSON text exactly as written: every number, boolean and null with
//! its path (`vehicles[0].desired.x`) and its literal text, read by this small lexer
//! and not by serde_json, so that a number that a JSON parser rounds wrongly cannot
//! hide a difference between two files (issue #8).

/// `(path, literal)` for every scalar of `text`, in file order; strings are left out
/// (keys and ids are not numbers). Panics on text that is not JSON.
pub fn scalars(text: &str) -> Vec<(String, String)> {
    let mut lexer = Lexer {
        bytes: text.as_bytes(),
        at: 0,
        out: Vec::new(),
    };
    lexer.value(String::new());
    lexer.skip_space();
    assert_eq!(
        lexer.at,
        lexer.bytes.len(),
        "trailing text after the JSON value"
    );
    lexer.out
}

struct Lexer<'t> {
    bytes: &'t [u8],
    at: usize,
    out: Vec<(String, String)>,
}

impl Lexer<'_> {
    fn peek(&self) -> u8 {
        *self
            .bytes
            .get(self.at)
            .unwrap_or_else(|| panic!("JSON ends early"))
    }

    fn skip_space(&mut self) {
        while self.bytes.get(self.at).is_some_and(u8::is_ascii_whitespace) {
            self.at += 1;
        }
    }

    fn expect(&mut self, byte: u8) {
        self.skip_space();
        assert_eq!(
            self.peek(),
            byte,
            "expected {:?} at byte {}",
            byte as char,
            self.at
        );
        self.at += 1;
    }

    fn value(&mut self, path: String) {
        self.skip_space();
        match self.peek() {
            b'{' => self.object(&path),
            b'[' => self.array(&path),
            b'"' => {
                self.string();
            }
            _ => {
                let start = self.at;
                while self
                    .bytes
                    .get(self.at)
                    .is_some_and(|b| !b",]} \t\r\n".contains(b))
                {
                    self.at += 1;
                }
                let literal = String::from_utf8_lossy(&self.bytes[start..self.at]).into_owned();
                assert!(!literal.is_empty(), "empty value at byte {start}");
                self.out.push((path, literal));
            }
        }
    }

    fn object(&mut self, path: &str) {
        self.expect(b'{');
        self.skip_space();
        if self.peek() == b'}' {
            self.at += 1;
            return;
        }
        loop {
            self.skip_space();
            let key = self.string();
            self.expect(b':');
            let child = if path.is_empty() {
                key
            } else {
                format!("{path}.{key}")
            };
            self.value(child);
            self.skip_space();
            let sep = self.peek();
            self.at += 1;
            match sep {
                b',' => continue,
                b'}' => return,
                other => panic!("expected , or }} in an object, got {:?}", other as char),
            }
        }
    }

    fn array(&mut self, path: &str) {
        self.expect(b'[');
        self.skip_space();
        if self.peek() == b']' {
            self.at += 1;
            return;
        }
        for i in 0.. {
            self.value(format!("{path}[{i}]"));
            self.skip_space();
            let sep = self.peek();
            self.at += 1;
            match sep {
                b',' => continue,
                b']' => return,
                other => panic!("expected , or ] in an array, got {:?}", other as char),
            }
        }
    }

    /// A string's raw text between its quotes (escapes kept as written).
    fn string(&mut self) -> String {
        self.expect(b'"');
        let start = self.at;
        while self.peek() != b'"' {
            self.at += if self.peek() == b'\\' { 2 } else { 1 };
        }
        let s = String::from_utf8_lossy(&self.bytes[start..self.at]).into_owned();
        self.at += 1;
        s
    }
}
