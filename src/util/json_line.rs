//! Finds the line of a value inside JSON text by its path, so that errors found after parsing
//! (a value out of order, out of range) can still name the line they come from.

/// One step of a path into a JSON document.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step<'a> {
    /// A member of an object.
    Key(&'a str),
    /// An element of an array (0-based).
    Index(usize),
}

/// The 1-based line where the value at `path` starts, or `None` if the text has no such value.
pub fn line_of(text: &str, path: &[Step]) -> Option<usize> {
    let mut scanner = Scanner {
        bytes: text.as_bytes(),
        pos: 0,
        line: 1,
    };
    scanner.find(path)
}

struct Scanner<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Scanner<'a> {
    fn skip_ws(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            match b {
                b'\n' => self.line += 1,
                b' ' | b'\t' | b'\r' => {}
                _ => return,
            }
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.bytes.get(self.pos).copied()
    }

    /// Walks to the value at `path` from the value starting here.
    fn find(&mut self, path: &[Step]) -> Option<usize> {
        let first = self.peek()?;
        let Some((step, rest)) = path.split_first() else {
            return Some(self.line);
        };
        match (first, step) {
            (b'{', Step::Key(key)) => {
                self.pos += 1;
                loop {
                    if self.peek()? == b'}' {
                        return None;
                    }
                    let name = self.string()?;
                    if self.peek()? != b':' {
                        return None;
                    }
                    self.pos += 1;
                    if name == *key {
                        return self.find(rest);
                    }
                    self.skip_value()?;
                    if self.peek()? == b',' {
                        self.pos += 1;
                    }
                }
            }
            (b'[', Step::Index(index)) => {
                self.pos += 1;
                for _ in 0..*index {
                    if self.peek()? == b']' {
                        return None;
                    }
                    self.skip_value()?;
                    if self.peek()? != b',' {
                        return None;
                    }
                    self.pos += 1;
                }
                if self.peek()? == b']' {
                    return None;
                }
                self.find(rest)
            }
            _ => None,
        }
    }

    /// Reads a string (escapes kept as written) and returns its raw content.
    fn string(&mut self) -> Option<&'a str> {
        if self.peek()? != b'"' {
            return None;
        }
        let start = self.pos + 1;
        let mut i = start;
        while let Some(&b) = self.bytes.get(i) {
            match b {
                b'\\' => i += 2,
                b'"' => {
                    self.pos = i + 1;
                    let bytes: &'a [u8] = self.bytes;
                    return std::str::from_utf8(&bytes[start..i]).ok();
                }
                _ => i += 1,
            }
        }
        None
    }

    fn skip_value(&mut self) -> Option<()> {
        match self.peek()? {
            b'"' => self.string().map(|_| ()),
            open @ (b'{' | b'[') => {
                let close = if open == b'{' { b'}' } else { b']' };
                self.pos += 1;
                loop {
                    match self.peek()? {
                        b if b == close => {
                            self.pos += 1;
                            return Some(());
                        }
                        b',' | b':' => self.pos += 1,
                        _ => self.skip_value()?,
                    }
                }
            }
            _ => {
                while let Some(&b) = self.bytes.get(self.pos) {
                    if matches!(b, b',' | b']' | b'}' | b' ' | b'\n' | b'\r' | b'\t') {
                        break;
                    }
                    self.pos += 1;
                }
                Some(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_values_and_skips_strings_with_brackets() {
        let text = "{\n \"a\": \"x]}\\\"\",\n \"t\": [\n  {\"k\": 1},\n  {\"k\": [\n   [1, 2],\n   [3, 4]\n  ]}\n ]\n}";
        assert_eq!(line_of(text, &[]), Some(1));
        assert_eq!(line_of(text, &[Step::Key("t")]), Some(3));
        assert_eq!(line_of(text, &[Step::Key("t"), Step::Index(1)]), Some(5));
        let row = [
            Step::Key("t"),
            Step::Index(1),
            Step::Key("k"),
            Step::Index(1),
        ];
        assert_eq!(line_of(text, &row), Some(7));
        assert_eq!(line_of(text, &[Step::Key("t"), Step::Index(2)]), None);
        assert_eq!(line_of(text, &[Step::Key("missing")]), None);
    }
}
