//! A configuration text with its name, for turning byte spans into `file:line:column`.

use super::error::ConfigError;
use std::ops::Range;
use std::path::Path;

/// The text of a configuration file and the name to show in messages.
#[derive(Debug, Clone)]
pub struct SourceText {
    /// Path or label (e.g. `<built-in sim profile>`).
    pub name: String,
    /// File contents.
    pub text: String,
}

impl SourceText {
    /// Read a file.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let name = path.display().to_string();
        if let Some(text) = crate::bundle::read(path) {
            return Ok(Self { name, text: text.to_string() });
        }
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io { path: name.clone(), source })?;
        Ok(Self { name, text })
    }

    /// A text that is not a file.
    pub fn inline(name: &str, text: &str) -> Self {
        Self { name: name.to_string(), text: text.to_string() }
    }

    /// 1-based (line, column) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let upto = &self.text[..offset.min(self.text.len())];
        let line = upto.matches('\n').count() + 1;
        let col = upto.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
        (line, col)
    }

    /// `name:line:column` of a span.
    pub fn locate(&self, span: &Range<usize>) -> String {
        let (line, col) = self.line_col(span.start);
        format!("{}:{line}:{col}", self.name)
    }

    /// Parse into a serde type; errors carry `name:line:column`, and the two TOML errors
    /// that do not say which key they mean (a duplicate key, a number beyond the `f64`
    /// range) name it.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        toml::from_str(&self.text).map_err(|e| {
            let location = e.span().map_or_else(|| self.name.clone(), |s| self.locate(&s));
            let message = e.message().trim().to_string();
            let message = e.span().and_then(|s| self.explain(&message, &s)).unwrap_or(message);
            ConfigError::Parse { location, message }
        })
    }

    /// A clearer message for the TOML errors that leave out the key.
    fn explain(&self, message: &str, span: &Range<usize>) -> Option<String> {
        let token = self.text.get(span.clone())?.trim();
        if message.starts_with("duplicate key") {
            let (key, header) = self.key_path_at(span.start)?;
            return Some(if header {
                format!("duplicate table [{key}] (a table may be defined only once)")
            } else {
                format!("duplicate key '{key}' (a key may be set only once)")
            });
        }
        if message.contains("number overflowed") {
            let (key, _) = self.key_path_at(span.start)?;
            return Some(format!(
                "'{key}' = {token} is out of the f64 range (accepted: finite numbers, |x| ≤ 1.8e308)"
            ));
        }
        None
    }

    /// The dotted key of the line holding `offset` (with its table header), and whether the
    /// line is a table header itself.
    fn key_path_at(&self, offset: usize) -> Option<(String, bool)> {
        let start = self.text[..offset.min(self.text.len())].rfind('\n').map_or(0, |i| i + 1);
        let line = self.text[start..].lines().next()?.trim();
        let clean = |k: &str| k.split('.').map(|p| p.trim().trim_matches(['"', '\''])).collect::<Vec<_>>().join(".");
        if let Some(h) = line.strip_prefix('[') {
            let name = h.trim_start_matches('[').split(']').next()?;
            return Some((clean(name), true));
        }
        let key = clean(line.split('=').next()?);
        let header = self.text[..start].lines().rev().map(str::trim).find(|l| l.starts_with('['));
        Some(match header.and_then(|h| h.trim_start_matches('[').split(']').next()) {
            Some(section) => (format!("{}.{key}", clean(section)), false),
            None => (key, false),
        })
    }
}

/// A file's own text locates its fields by their spans (`name:line:column`).
impl super::check::Locator for SourceText {
    fn locate(&self, _field: &str, span: &Range<usize>) -> String {
        SourceText::locate(self, span)
    }
    fn file(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        let s = SourceText::inline("f.toml", "a = 1\nbb = 2\n");
        assert_eq!(s.line_col(0), (1, 1));
        assert_eq!(s.line_col(6), (2, 1));
        assert_eq!(s.line_col(11), (2, 6));
        assert_eq!(s.locate(&(11..12)), "f.toml:2:6");
    }

    #[test]
    fn duplicate_keys_and_overflowing_numbers_are_named() {
        let err = |text: &str| SourceText::inline("f.toml", text).parse::<toml::Table>().unwrap_err().to_string();
        assert_eq!(
            err("[pendulum]\nmass_kg = 1\nmass_kg = 2\n"),
            "f.toml:3:1: duplicate key 'pendulum.mass_kg' (a key may be set only once)"
        );
        assert_eq!(
            err("[a]\nx = 1\n[a]\ny = 2\n"),
            "f.toml:3:2: duplicate table [a] (a table may be defined only once)"
        );
        assert_eq!(err("a.x = 1\na.x = 2\n"), "f.toml:2:3: duplicate key 'a.x' (a key may be set only once)");
        assert_eq!(
            err("[pendulum]\nmass_kg = -1e400\n"),
            "f.toml:2:11: 'pendulum.mass_kg' = -1e400 is out of the f64 range (accepted: finite numbers, |x| ≤ 1.8e308)"
        );
    }
}
