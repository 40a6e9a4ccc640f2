//! A one-line text input (the edit form's fields and the open / save-as prompts).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Text and a cursor (a char index).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TextInput {
    pub text: String,
    pub cursor: usize,
}

impl TextInput {
    /// `text` with the cursor at its end.
    pub fn new(text: impl Into<String>) -> TextInput {
        let text = text.into();
        let cursor = text.chars().count();
        TextInput { text, cursor }
    }

    fn byte_at(&self, char_index: usize) -> usize {
        self.text
            .char_indices()
            .nth(char_index)
            .map_or(self.text.len(), |(b, _)| b)
    }

    /// Inserts `s` at the cursor (newlines become spaces: one line only).
    pub fn insert_str(&mut self, s: &str) {
        for c in s.chars() {
            let c = if c == '\n' || c == '\r' { ' ' } else { c };
            let b = self.byte_at(self.cursor);
            self.text.insert(b, c);
            self.cursor += 1;
        }
    }

    /// Handles an editing key; returns false for keys it does not use.
    pub fn handle(&mut self, key: &KeyEvent) -> bool {
        let n = self.text.chars().count();
        match key.code {
            KeyCode::Char('u') if key.modifiers.contains(KeyModifiers::CONTROL) => {
                let b = self.byte_at(self.cursor);
                self.text.replace_range(..b, "");
                self.cursor = 0;
            }
            KeyCode::Char('a') if key.modifiers.contains(KeyModifiers::CONTROL) => self.cursor = 0,
            KeyCode::Char('e') if key.modifiers.contains(KeyModifiers::CONTROL) => self.cursor = n,
            KeyCode::Char(c) if !key.modifiers.contains(KeyModifiers::CONTROL) => {
                self.insert_str(&c.to_string())
            }
            KeyCode::Backspace if self.cursor > 0 => {
                let b = self.byte_at(self.cursor - 1);
                self.text.remove(b);
                self.cursor -= 1;
            }
            KeyCode::Delete if self.cursor < n => {
                let b = self.byte_at(self.cursor);
                self.text.remove(b);
            }
            KeyCode::Left => self.cursor = self.cursor.saturating_sub(1),
            KeyCode::Right => self.cursor = (self.cursor + 1).min(n),
            KeyCode::Home => self.cursor = 0,
            KeyCode::End => self.cursor = n,
            KeyCode::Backspace | KeyCode::Delete => {}
            _ => return false,
        }
        true
    }

    /// The text before the cursor, the char under it (a space at the end) and the rest, for
    /// drawing the cursor as a reversed cell.
    pub fn split(&self) -> (String, String, String) {
        let chars: Vec<char> = self.text.chars().collect();
        let before: String = chars[..self.cursor].iter().collect();
        let at = chars
            .get(self.cursor)
            .map_or(" ".to_string(), |c| c.to_string());
        let after: String = chars
            .get(self.cursor + 1..)
            .map_or(String::new(), |s| s.iter().collect());
        (before, at, after)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn edits_in_the_middle_with_unicode() {
        let mut t = TextInput::new("3.5 d");
        t.handle(&k(KeyCode::Home));
        t.handle(&k(KeyCode::Delete));
        t.handle(&k(KeyCode::Char('Δ')));
        assert_eq!(t.text, "Δ.5 d");
        t.handle(&k(KeyCode::End));
        t.handle(&k(KeyCode::Backspace));
        t.handle(&k(KeyCode::Char('h')));
        assert_eq!(t.text, "Δ.5 h");
        assert_eq!(t.split(), ("Δ.5 h".into(), " ".into(), "".into()));
        t.handle(&k(KeyCode::Left));
        assert_eq!(t.split(), ("Δ.5 ".into(), "h".into(), "".into()));
        t.insert_str("a\nb");
        assert_eq!(t.text, "Δ.5 a bh");
        assert!(!t.handle(&k(KeyCode::Enter)));
    }
}
