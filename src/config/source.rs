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

    /// Parse into a serde type; errors carry `name:line:column`.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        toml::from_str(&self.text).map_err(|e| {
            let location = e.span().map_or_else(|| self.name.clone(), |s| self.locate(&s));
            ConfigError::Parse { location, message: e.message().trim().to_string() }
        })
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
}
