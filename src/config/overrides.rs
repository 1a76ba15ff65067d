//! `--set section.key=VALUE` overrides, parsed as TOML values and validated like the file.

use super::error::ConfigError;
use super::raw::RawProfile;
use std::str::FromStr;

/// One `--set` argument.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The argument as given (for messages).
    pub text: String,
    /// Section (empty for top-level keys).
    pub section: String,
    /// Key within the section.
    pub key: String,
    /// Value as TOML text.
    pub value: String,
}

impl FromStr for Override {
    type Err = ConfigError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = |reason: &str| ConfigError::BadOverride { text: text.to_string(), reason: reason.to_string() };
        let (path, value) = text.split_once('=').ok_or_else(|| bad("expected section.key=VALUE"))?;
        let path = path.trim();
        let (section, key) = match path.split_once('.') {
            Some((s, k)) => (s.trim(), k.trim()),
            None => ("", path),
        };
        let ident = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ident(key) || !(section.is_empty() || ident(section)) || key.contains('.') {
            return Err(bad("the key must look like section.key (letters, digits, '_')"));
        }
        if value.trim().is_empty() {
            return Err(bad("the value is empty"));
        }
        Ok(Self { text: text.to_string(), section: section.into(), key: key.into(), value: value.trim().into() })
    }
}

impl Override {
    /// The dotted field name.
    pub fn field(&self) -> String {
        if self.section.is_empty() { self.key.clone() } else { format!("{}.{}", self.section, self.key) }
    }

    /// Parse into a patch. A value that is not valid TOML is taken as a string
    /// (`--set motor.interface=can1`).
    pub fn to_patch(&self) -> Result<RawProfile, ConfigError> {
        let header = if self.section.is_empty() { String::new() } else { format!("[{}]\n", self.section) };
        let doc = |v: &str| format!("{header}{} = {v}\n", self.key);
        let parsed = toml::from_str::<toml::Table>(&doc(&self.value));
        let text =
            if parsed.is_ok() { doc(&self.value) } else { doc(&toml::Value::String(self.value.clone()).to_string()) };
        toml::from_str::<RawProfile>(&text)
            .map_err(|e| ConfigError::BadOverride { text: self.text.clone(), reason: e.message().trim().to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_patches() {
        let o: Override = "pendulum.mass_kg=0.6755".parse().unwrap();
        assert_eq!(o.field(), "pendulum.mass_kg");
        let p = o.to_patch().unwrap();
        assert_eq!(*p.pendulum.mass_kg.unwrap().get_ref(), 0.6755);
        let o: Override = "motor.interface=can1".parse().unwrap();
        assert_eq!(o.to_patch().unwrap().motor.interface.unwrap().get_ref(), "can1");
    }

    #[test]
    fn rejects_malformed() {
        for (arg, needle) in [
            ("pendulum.mass_kg", "expected section.key=VALUE"),
            ("=1", "section.key"),
            ("pendulum.mass_kg=", "empty"),
            ("pendulum.a.b=1", "section.key"),
        ] {
            let e = arg.parse::<Override>().unwrap_err().to_string();
            assert!(e.contains(needle), "{arg}: {e}");
        }
        let e = "pendulum.mass=1".parse::<Override>().unwrap().to_patch().unwrap_err().to_string();
        assert!(e.contains("--set pendulum.mass=1") && e.contains("unknown field"), "{e}");
        let e = "pendulum.mass_kg=heavy".parse::<Override>().unwrap().to_patch().unwrap_err().to_string();
        assert!(e.contains("invalid type"), "{e}");
    }
}
