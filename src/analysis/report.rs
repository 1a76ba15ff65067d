//! Benchmark files: writing our TOML/JSON and reading them (and the reference's YAML) back.
//!
//! Layout (TOML; JSON has the same structure):
//!
//! ```toml
//! [settings]                 # how the numbers were made
//! seed = 0
//! dt_s = 0.01
//! ...
//! [results.energy-shaping-lqr]
//! consistency = 100          # the reference's benchmark.yml keys ...
//! energy = 6.350063
//! ...
//! consistency_stay = 100     # ... plus the strict variants and two counters
//! ```
//!
//! Keys are sorted alphabetically like the reference's `yaml.dump`. Infinite values are `inf` in
//! TOML and the string `"inf"` in JSON (JSON has no infinity); the reader accepts numbers,
//! `inf`/`.inf`/`"inf"` and `null` (as ∞). A reference `benchmark.yml` is read line by line
//! (`key: value`) and named after its directory.

use super::benchmark::{BenchConfig, BenchResult};
use std::collections::BTreeMap;
use std::path::Path;

/// One value of a result table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Metric {
    /// A count.
    Int(u32),
    /// A real number (may be infinite).
    Float(f64),
}

impl Metric {
    /// As a float.
    pub fn as_f64(self) -> f64 {
        match self {
            Metric::Int(i) => f64::from(i),
            Metric::Float(f) => f,
        }
    }
}

/// The key/value pairs of one result, reference keys first.
pub fn result_metrics(r: &BenchResult) -> Vec<(&'static str, Metric)> {
    use Metric::{Float, Int};
    let mut v = vec![
        ("frequency", Float(r.frequency)),
        ("swingup_time", Float(r.swingup_time)),
        ("energy", Float(r.energy)),
        ("smoothness", Float(r.smoothness)),
        ("consistency", Int(r.consistency)),
        ("robustness", Int(r.robustness)),
        ("sensitivity", Int(r.sensitivity)),
        ("reduced_torque_limit", Int(r.reduced_torque_limit)),
        ("min_successful_torque", Float(r.min_successful_torque)),
        ("iterations", Int(r.iterations)),
        ("swingup_successes", Int(r.swingup_successes)),
        ("controller_errors", Int(r.controller_errors)),
    ];
    if let Some(s) = &r.stay {
        v.extend([
            ("swingup_time_stay", Float(s.swingup_time_stay)),
            ("consistency_stay", Int(s.consistency_stay)),
            ("robustness_stay", Int(s.robustness_stay)),
            ("sensitivity_stay", Int(s.sensitivity_stay)),
            ("reduced_torque_limit_stay", Int(s.reduced_torque_limit_stay)),
            ("min_successful_torque_stay", Float(s.min_successful_torque_stay)),
        ]);
    }
    v
}

/// Everything a benchmark file holds.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// Profile name.
    pub profile: String,
    /// Profile hash (identifies the exact parameters).
    pub profile_hash: String,
    /// The settings used.
    pub config: BenchConfig,
    /// Per preset, in the order given.
    pub results: Vec<(String, BenchResult)>,
}

fn settings_pairs(r: &BenchReport) -> Vec<(&'static str, toml::Value)> {
    let c = &r.config;
    let p = &c.plant.params;
    let f = toml::Value::Float;
    vec![
        ("profile", toml::Value::String(r.profile.clone())),
        ("profile_hash", toml::Value::String(r.profile_hash.clone())),
        ("seed", toml::Value::Integer(i64::from(c.seed))),
        ("dt_s", f(c.dt_s)),
        ("max_time_s", f(c.max_time_s)),
        ("iterations", toml::Value::Integer(c.iterations as i64)),
        ("stay_variants", toml::Value::Boolean(c.stay)),
        ("integrator", toml::Value::String("rk4".into())),
        ("mass_kg", f(p.mass_kg)),
        ("length_m", f(p.length_m)),
        ("damping_nms", f(p.damping_nms)),
        ("coulomb_nm", f(p.coulomb_nm)),
        ("gravity_m_s2", f(p.gravity_m_s2)),
        ("inertia_kgm2", f(p.inertia_kgm2)),
        ("torque_limit_nm", f(c.plant.torque_limit_nm)),
    ]
}

/// The report as TOML text.
pub fn to_toml(r: &BenchReport) -> String {
    let mut settings = toml::Table::new();
    for (k, v) in settings_pairs(r) {
        settings.insert(k.into(), v);
    }
    let mut results = toml::Table::new();
    for (name, res) in &r.results {
        let mut t = toml::Table::new();
        for (k, m) in result_metrics(res) {
            let v = match m {
                Metric::Int(i) => toml::Value::Integer(i64::from(i)),
                Metric::Float(x) => toml::Value::Float(x),
            };
            t.insert(k.into(), v);
        }
        results.insert(name.clone(), toml::Value::Table(t));
    }
    let mut doc = toml::Table::new();
    doc.insert("settings".into(), toml::Value::Table(settings));
    doc.insert("results".into(), toml::Value::Table(results));
    doc.to_string()
}

fn json_float(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else if x.is_nan() {
        serde_json::Value::String("nan".into())
    } else {
        serde_json::Value::String(if x > 0.0 { "inf" } else { "-inf" }.into())
    }
}

/// The report as JSON.
pub fn to_json(r: &BenchReport) -> serde_json::Value {
    let mut settings = serde_json::Map::new();
    for (k, v) in settings_pairs(r) {
        let j = match v {
            toml::Value::Float(x) => json_float(x),
            toml::Value::Integer(i) => serde_json::json!(i),
            toml::Value::Boolean(b) => serde_json::json!(b),
            other => serde_json::Value::String(other.as_str().unwrap_or_default().to_string()),
        };
        settings.insert(k.into(), j);
    }
    let mut results = serde_json::Map::new();
    for (name, res) in &r.results {
        let mut t = serde_json::Map::new();
        for (k, m) in result_metrics(res) {
            let v = match m {
                Metric::Int(i) => serde_json::json!(i),
                Metric::Float(x) => json_float(x),
            };
            t.insert(k.into(), v);
        }
        results.insert(name.clone(), serde_json::Value::Object(t));
    }
    serde_json::json!({ "settings": settings, "results": results })
}

/// One named result read from a file: key → value.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedMetrics {
    /// Preset or controller name.
    pub name: String,
    /// Values by key.
    pub metrics: BTreeMap<String, f64>,
}

impl NamedMetrics {
    /// A value, if present.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.metrics.get(key).copied()
    }
}

fn parse_number(text: &str) -> Option<f64> {
    match text.trim().trim_matches('"').trim_matches('\'') {
        ".inf" | "inf" | "+inf" | ".Inf" | "null" => Some(f64::INFINITY),
        "-.inf" | "-inf" => Some(f64::NEG_INFINITY),
        ".nan" | "nan" => Some(f64::NAN),
        t => t.parse().ok(),
    }
}

/// Read results from our `.toml`/`.json` or a reference `benchmark.yml`.
pub fn read_results(path: &Path) -> Result<Vec<NamedMetrics>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or_default();
    let err = |e: String| format!("{}: {e}", path.display());
    match ext {
        "toml" => {
            let doc: toml::Table = toml::from_str(&text).map_err(|e| err(e.message().to_string()))?;
            let results =
                doc.get("results").and_then(toml::Value::as_table).ok_or_else(|| err("no [results]".into()))?;
            results.iter().map(|(name, v)| named(name, v.as_table().map(|t| t.iter()), toml_f64)).collect()
        }
        "json" => {
            let doc: serde_json::Value = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
            let results = doc.get("results").and_then(|r| r.as_object()).ok_or_else(|| err("no \"results\"".into()))?;
            results.iter().map(|(name, v)| named(name, v.as_object().map(|t| t.iter()), json_f64)).collect()
        }
        "yml" | "yaml" => Ok(vec![read_yaml(path, &text)?]),
        _ => Err(format!("{}: unknown extension (accepted: .toml, .json, .yml)", path.display())),
    }
}

fn named<'a, V: 'a>(
    name: &str,
    entries: Option<impl Iterator<Item = (&'a String, &'a V)>>,
    value: impl Fn(&V) -> Option<f64>,
) -> Result<NamedMetrics, String> {
    let entries = entries.ok_or_else(|| format!("result '{name}' is not a table"))?;
    let metrics = entries.filter_map(|(k, v)| value(v).map(|x| (k.clone(), x))).collect();
    Ok(NamedMetrics { name: name.to_string(), metrics })
}

fn toml_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::String(s) => parse_number(s),
        _ => None,
    }
}

fn json_f64(v: &serde_json::Value) -> Option<f64> {
    match v {
        serde_json::Value::Number(n) => n.as_f64(),
        serde_json::Value::String(s) => parse_number(s),
        serde_json::Value::Null => Some(f64::INFINITY),
        _ => None,
    }
}

fn read_yaml(path: &Path, text: &str) -> Result<NamedMetrics, String> {
    let mut metrics = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let (k, v) =
            line.split_once(':').ok_or_else(|| format!("{}:{}: expected 'key: value'", path.display(), i + 1))?;
        let x =
            parse_number(v).ok_or_else(|| format!("{}:{}: '{}' is not a number", path.display(), i + 1, v.trim()))?;
        metrics.insert(k.trim().to_string(), x);
    }
    let name = path
        .parent()
        .and_then(Path::file_name)
        .or_else(|| path.file_stem())
        .map_or_else(|| "benchmark".to_string(), |s| s.to_string_lossy().into_owned());
    Ok(NamedMetrics { name, metrics })
}

/// A stored result to show in [`to_markdown`]: beside a preset's row (`preset` given) or as a
/// row of its own (a reference entry without a preset here).
#[derive(Debug, Clone, PartialEq)]
pub struct Compared {
    /// The preset it is set beside, if any.
    pub preset: Option<String>,
    /// The stored values (e.g. a reference `benchmark.yml`, named after its directory).
    pub stored: NamedMetrics,
}

/// How a table cell shows a value.
#[derive(Debug, Clone, Copy)]
enum Cell {
    /// Fixed decimals (`inf` stays `inf`).
    Fixed(usize),
    /// A count.
    Count,
    /// Shortest form (1, 1.5, inf).
    Plain,
}

/// The deterministic reference criteria: key, column header, format. `frequency` is a
/// wall-clock measurement and is left out so that the tables are reproducible.
const MD_COLUMNS: [(&str, &str, Cell); 8] = [
    ("swingup_time", "swingup_time [s]", Cell::Fixed(2)),
    ("energy", "energy [J]", Cell::Fixed(2)),
    ("smoothness", "smoothness [N·m]", Cell::Fixed(3)),
    ("consistency", "consistency", Cell::Count),
    ("robustness", "robustness", Cell::Count),
    ("sensitivity", "sensitivity", Cell::Count),
    ("reduced_torque_limit", "reduced_torque_limit", Cell::Count),
    ("min_successful_torque", "min_successful_torque [N·m]", Cell::Plain),
];

/// The strict variants, same layout.
const MD_STAY_COLUMNS: [(&str, &str, Cell); 6] = [
    ("swingup_time_stay", "swingup_time_stay [s]", Cell::Fixed(2)),
    ("consistency_stay", "consistency_stay", Cell::Count),
    ("robustness_stay", "robustness_stay", Cell::Count),
    ("sensitivity_stay", "sensitivity_stay", Cell::Count),
    ("reduced_torque_limit_stay", "reduced_torque_limit_stay", Cell::Count),
    ("min_successful_torque_stay", "min_successful_torque_stay [N·m]", Cell::Plain),
];

fn cell(v: Option<f64>, c: Cell) -> String {
    match v {
        None => "—".into(),
        Some(x) if x.is_nan() => "nan".into(),
        Some(x) => match c {
            Cell::Fixed(d) => format!("{x:.d$}"),
            Cell::Count => format!("{x:.0}"),
            Cell::Plain => format!("{x}"),
        },
    }
}

fn md_table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for r in rows {
        s += &format!("| {} |\n", r.join(" | "));
    }
    s
}

/// The report's deterministic criteria as Markdown (what `pendulum bench --markdown` writes):
/// a table of the reference criteria, one row per preset in the order run, and, when the strict
/// variants were run, a second table of those. With `compared` results the first table gets a
/// "reference entry" column, our values in bold and the stored value after a slash
/// (`**1.89** / 2.91`); stored results without a preset follow as rows of their own. Only
/// deterministic values appear (no `frequency`), so the same command gives the same text.
pub fn to_markdown(r: &BenchReport, compared: &[Compared]) -> String {
    let ours: Vec<NamedMetrics> = r
        .results
        .iter()
        .map(|(name, res)| NamedMetrics {
            name: name.clone(),
            metrics: result_metrics(res).into_iter().map(|(k, m)| (k.to_string(), m.as_f64())).collect(),
        })
        .collect();
    let with_ref = !compared.is_empty();
    let mut header = vec!["preset".to_string()];
    if with_ref {
        header.push("reference entry".into());
    }
    header.extend(MD_COLUMNS.iter().map(|c| c.1.to_string()));
    let mut rows = Vec::new();
    for o in &ours {
        let refs: Vec<&NamedMetrics> =
            compared.iter().filter(|c| c.preset.as_deref() == Some(o.name.as_str())).map(|c| &c.stored).collect();
        let mut row = vec![o.name.clone()];
        if with_ref {
            row.push(if refs.is_empty() {
                "—".into()
            } else {
                refs.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
            });
        }
        for (key, _, fmt) in MD_COLUMNS {
            let mine = cell(o.get(key), fmt);
            row.push(if !with_ref {
                mine
            } else if refs.is_empty() {
                format!("**{mine}**")
            } else {
                let theirs: Vec<String> = refs.iter().map(|m| cell(m.get(key), fmt)).collect();
                format!("**{mine}** / {}", theirs.join(", "))
            });
        }
        rows.push(row);
    }
    for c in compared.iter().filter(|c| c.preset.is_none()) {
        let mut row = vec!["—".to_string(), c.stored.name.clone()];
        row.extend(MD_COLUMNS.iter().map(|(key, _, fmt)| cell(c.stored.get(key), *fmt)));
        rows.push(row);
    }
    let mut s = md_table(&header, &rows);
    if r.config.stay {
        let mut header = vec!["preset".to_string()];
        header.extend(MD_STAY_COLUMNS.iter().map(|c| c.1.to_string()));
        let rows: Vec<Vec<String>> = ours
            .iter()
            .map(|o| {
                let mut row = vec![o.name.clone()];
                row.extend(MD_STAY_COLUMNS.iter().map(|(key, _, fmt)| cell(o.get(key), *fmt)));
                row
            })
            .collect();
        s += "\nStrict variants (same run):\n\n";
        s += &md_table(&header, &rows);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_sets_stored_results_beside_ours_without_frequency() {
        use super::super::benchmark::BenchResult;
        use crate::plant::ReferencePlant;
        let result = BenchResult {
            frequency: 123456.0,
            swingup_time: 1.8899999,
            energy: 6.350063,
            smoothness: 0.0651227,
            consistency: 100,
            robustness: 99,
            sensitivity: 82,
            reduced_torque_limit: 6,
            min_successful_torque: 1.0,
            iterations: 100,
            swingup_successes: 100,
            controller_errors: 0,
            stay: None,
        };
        let mut config = BenchConfig::reference(ReferencePlant::reference_benchmark());
        config.stay = false;
        let report = BenchReport {
            profile: "sim".into(),
            profile_hash: String::new(),
            config,
            results: vec![("a".into(), result)],
        };
        let stored = |name: &str, pairs: &[(&str, f64)]| NamedMetrics {
            name: name.into(),
            metrics: pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        };
        let compared = [
            Compared {
                preset: Some("a".into()),
                stored: stored("ref_a", &[("swingup_time", 2.91), ("consistency", 100.0)]),
            },
            Compared { preset: None, stored: stored("sac", &[("min_successful_torque", f64::INFINITY)]) },
        ];
        let md = to_markdown(&report, &compared);
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4, "{md}");
        assert_eq!(lines[0].matches(" | ").count() + 1, lines[1].matches("---|").count(), "{md}");
        assert!(!md.contains("frequency") && !md.contains("123456"), "{md}");
        assert!(lines[2].starts_with("| a | ref_a | **1.89** / 2.91 | **6.35** / — |"), "{}", lines[2]);
        assert!(
            lines[2].contains("| **100** / 100 | **99** / — |") && lines[2].ends_with("| **1** / — |"),
            "{}",
            lines[2]
        );
        assert!(lines[3].starts_with("| — | sac | — |") && lines[3].ends_with("| inf |"), "{}", lines[3]);
        let plain = to_markdown(&report, &[]);
        assert!(plain.lines().nth(2).unwrap().starts_with("| a | 1.89 | 6.35 | 0.065 | 100 |"), "{plain}");
    }

    #[test]
    fn reads_reference_yaml() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("energy_shaping");
        std::fs::create_dir(&sub).unwrap();
        let p = sub.join("benchmark.yml");
        std::fs::write(&p, "consistency: 100\nmin_successful_torque: .inf\nswingup_time: 2.91\n").unwrap();
        let r = read_results(&p).unwrap();
        assert_eq!(r[0].name, "energy_shaping");
        assert_eq!(r[0].get("consistency"), Some(100.0));
        assert_eq!(r[0].get("min_successful_torque"), Some(f64::INFINITY));
        std::fs::write(&p, "consistency 100\n").unwrap();
        assert!(read_results(&p).unwrap_err().contains(":1:"));
    }
}
