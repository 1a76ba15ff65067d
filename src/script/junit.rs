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
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => out.push(' '),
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
}
