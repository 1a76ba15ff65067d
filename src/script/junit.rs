//! JUnit XML for a scenario: one `<testcase>` per check.

use super::checks::Check;

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // XML 1.0 allows only #x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] | [#x10000-#x10FFFF]:
            // anything else (C0 controls, U+FFFE, U+FFFF) becomes U+FFFD, the replacement character.
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// The XML document for scenario `name` with its checks, `wall_s` seconds long.
pub fn junit_xml(name: &str, checks: &[Check], wall_s: f64) -> String {
    let failures = checks.iter().filter(|c| !c.passed).count();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<testsuites tests=\"{n}\" failures=\"{failures}\" time=\"{wall_s:.3}\">\n  <testsuite name=\"{}\" tests=\"{n}\" failures=\"{failures}\" errors=\"0\" time=\"{wall_s:.3}\">\n",
        escape(name),
        n = checks.len()
    ));
    for c in checks {
        let head =
            format!("    <testcase classname=\"scenario.{}\" name=\"{}\" time=\"0\"", escape(name), escape(&c.name));
        if c.passed {
            x.push_str(&format!("{head}>\n      <system-out>{}</system-out>\n    </testcase>\n", escape(&c.message)));
        } else {
            x.push_str(&format!(
                "{head}>\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                escape(&c.message),
                escape(&c.message)
            ));
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_testcase_per_check() {
        let x = junit_xml("a<b", &[Check::new("ok", true, "fine"), Check::new("bad", false, "x & y")], 1.5);
        assert_eq!(x.matches("<testcase ").count(), 2);
        assert!(x.contains("failures=\"1\"") && x.contains("x &amp; y") && x.contains("a&lt;b"), "{x}");
    }

    #[test]
    fn characters_xml_forbids_never_reach_the_file() {
        let x = junit_xml("bad\u{FFFE}name\u{1b}[31m", &[Check::new("c\u{0}\u{FFFF}", false, "m\u{7}")], 0.0);
        for c in x.chars() {
            let u = c as u32;
            let ok = matches!(c, '\t' | '\n' | '\r')
                || (0x20..=0xD7FF).contains(&u)
                || (0xE000..=0xFFFD).contains(&u)
                || u >= 0x10000;
            assert!(ok, "U+{u:04X} in {x:?}");
        }
        assert!(x.contains("bad\u{FFFD}name\u{FFFD}[31m"), "{x}");
    }
}
