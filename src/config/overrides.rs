//! `--set section.key=VALUE` overrides, parsed as TOML values and validated like the file.

use super::check::finite_number;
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
        if let Some(c) = text.chars().find(|c| c.is_control()) {
            // A newline would start a second `key = value` line in the patch: one --set, one field.
            return Err(bad(&format!(
                "contains the control character U+{:04X} (accepted: one section.key=VALUE on one line; \
                 give each field its own --set)",
                c as u32
            )));
        }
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

    /// Parse into a patch that sets exactly this one field.
    pub fn to_patch(&self) -> Result<RawProfile, ConfigError> {
        let header = if self.section.is_empty() { String::new() } else { format!("[{}]\n", self.section) };
        let text = format!("{header}{} = {}\n", self.key, self.value_text()?);
        toml::from_str::<RawProfile>(&text).map_err(|e| self.bad(e.message().trim().to_string()))
    }

    /// The value as the TOML text of exactly one value: itself when it is one, quoted as a
    /// string when it is not TOML (`--set motor.interface=can1`). A number beyond the `f64`
    /// range (`1e309`) is refused as such, and so is text that parses as more than one value.
    pub fn value_text(&self) -> Result<String, ConfigError> {
        match toml::from_str::<toml::Table>(&format!("v = {}\n", self.value)) {
            Ok(t) if t.len() == 1 && t.contains_key("v") => Ok(self.value.clone()),
            Ok(_) => Err(self.bad(format!(
                "the value '{}' is not one TOML value for '{}' (accepted: one value per --set)",
                self.value,
                self.field()
            ))),
            Err(_) => match finite_number(&self.value) {
                Err(why @ "is out of the f64 range (|x| ≤ 1.8e308)") => {
                    Err(self.bad(format!("'{}' = {} {why} (accepted: finite numbers)", self.field(), self.value)))
                }
                _ => Ok(toml::Value::String(self.value.clone()).to_string()),
            },
        }
    }

    fn bad(&self, reason: String) -> ConfigError {
        ConfigError::BadOverride { text: self.text.clone(), reason }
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

    #[test]
    fn one_set_sets_one_field() {
        for arg in
            ["pendulum.mass_kg=1\nmotor.kp=500", "pendulum.mass_kg=1\r\n[motor]\nkp = 500", "motor.interface=a\u{7}"]
        {
            let e = arg.parse::<Override>().unwrap_err().to_string();
            assert!(e.contains("control character") && e.contains("its own --set"), "{arg:?}: {e}");
        }
        let o: Override = "pendulum.mass_kg=1 # a comment".parse().unwrap();
        assert_eq!(*o.to_patch().unwrap().pendulum.mass_kg.unwrap().get_ref(), 1.0);
    }

    #[test]
    fn a_number_beyond_f64_is_named_as_such() {
        let e = "pendulum.mass_kg=1e309".parse::<Override>().unwrap().to_patch().unwrap_err().to_string();
        assert_eq!(
            e,
            "--set pendulum.mass_kg=1e309: 'pendulum.mass_kg' = 1e309 is out of the f64 range (|x| ≤ 1.8e308) (accepted: finite numbers)"
        );
    }
}
