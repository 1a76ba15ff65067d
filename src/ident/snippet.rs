//! The identified parameters as a `[pendulum]` profile section (`docs/profiles.md` keys).
//!
//! ```text
//! length_m     = J / (m·cₓ)        mass_kg = (m·cₓ)² / J      so m·l = m·cₓ and m·l² = J
//! inertia_kgm2 = J                 damping_nms = F_v          coulomb_nm = F_c·π/2
//! ```
//! The profile's plant is a point mass (gravity torque m·g·l·sin θ, inertia m·l² unless given),
//! so the one mass and length that reproduce both identified quantities are those above;
//! `inertia_kgm2` is written too, so the inertia stays J even if one of them is edited. The
//! plant's friction is `coulomb_nm·sign(θ̇)`; the model's `F_c·atan(100·θ̇)` tends to `±F_c·π/2`.
//! The torque offset has no profile key (it is a sensor bias): it is stated in a comment.
//! Gravity and the torque limit are not identified; they are copied from the profile given.

use super::error::IdentError;
use super::model::ModelParams;
use std::fmt::Write as _;

/// `(key, lowest, highest)` accepted by the profile (docs/profiles.md).
const RANGES: [(&str, f64, f64); 5] = [
    ("mass_kg", 0.001, 100.0),
    ("length_m", 0.001, 10.0),
    ("damping_nms", 0.0, 100.0),
    ("coulomb_nm", 0.0, 100.0),
    ("inertia_kgm2", 1e-6, 100.0),
];

/// The `[pendulum]` section for `p`, with comments on where each value comes from.
///
/// `source` names the recording, `profile` the profile that gave `gravity_m_s2` and
/// `torque_limit_nm`.
///
/// # Errors
/// [`IdentError::Profile`] when `m·cₓ ≤ 0` or `J = 0` (no pendulum has them: a sign convention
/// or a recording problem) or a derived value is outside the profile's accepted range.
pub fn profile_snippet(
    p: &ModelParams,
    gravity_m_s2: f64,
    torque_limit_nm: f64,
    source: &str,
    profile: &str,
) -> Result<String, IdentError> {
    let (j, mc) = (p.inertia_kgm2, p.mass_com_kgm);
    if mc.is_nan() || j.is_nan() || mc <= 0.0 || j <= 0.0 {
        return Err(IdentError::Profile(format!(
            "m·cₓ = {mc:.4e} kg·m and J = {j:.4e} kg·m² must both be positive (accepted: m·cₓ > 0, J > 0; a negative \
             m·cₓ means the position's zero is not hanging down or its sign is reversed)"
        )));
    }
    let values = [mc * mc / j, j / mc, p.damping_nms, p.coulomb_sign_nm(), j];
    for ((key, lo, hi), v) in RANGES.iter().zip(values) {
        if !(v >= *lo && v <= *hi) {
            return Err(IdentError::Profile(format!(
                "pendulum.{key} would be {v:.4e}, outside the profile's range (accepted: {lo} ≤ {key} ≤ {hi})"
            )));
        }
    }
    let [mass, length, damping, coulomb, inertia] = values;
    let mut s = String::new();
    let _ = writeln!(s, "# Identified by `pendulum sysid {source}`:");
    let _ = writeln!(s, "#   τ = J·q̈ + m·cₓ·g·sin q + F_v·q̇ + F_c·atan(100·q̇) + offset");
    let _ = writeln!(
        s,
        "#   J = {} kg·m², m·cₓ = {} kg·m, F_v = {} N·m·s/rad, F_c = {} N·m, offset = {} N·m",
        sci(j, 6, false),
        sci(mc, 6, false),
        sci(p.damping_nms, 6, false),
        sci(p.coulomb_nm, 6, false),
        sci(p.torque_offset_nm, 6, false)
    );
    let _ = writeln!(
        s,
        "# mass_kg and length_m: the point mass with m·l = m·cₓ and m·l² = J (l = J/(m·cₓ), m = (m·cₓ)²/J)."
    );
    let _ =
        writeln!(s, "# coulomb_nm = F_c·π/2: the plant's sign(θ̇) friction with the force of F_c·atan(100·θ̇) at speed.");
    let _ = writeln!(s, "# The offset is not a profile key (a torque-sensor bias); gravity_m_s2 and torque_limit_nm");
    let _ = writeln!(s, "# are copied from profile '{profile}', not identified.");
    let _ = writeln!(s, "[pendulum]");
    let _ = writeln!(s, "mass_kg = {}", sig(mass));
    let _ = writeln!(s, "length_m = {}", sig(length));
    let _ = writeln!(s, "damping_nms = {}", sig(damping));
    let _ = writeln!(s, "coulomb_nm = {}", sig(coulomb));
    let _ = writeln!(s, "gravity_m_s2 = {}", sig(gravity_m_s2));
    let _ = writeln!(s, "torque_limit_nm = {}", sig(torque_limit_nm));
    let _ = writeln!(s, "inertia_kgm2 = {}", sig(inertia));
    Ok(s)
}

/// `v` in scientific notation like Python's `{:+.3e}` (the reference's print-out): `digits`
/// after the point, a two-digit exponent, `+` on positive numbers when `sign`.
pub fn sci(v: f64, digits: usize, sign: bool) -> String {
    let text = if sign { format!("{v:+.digits$e}") } else { format!("{v:.digits$e}") };
    match text.split_once('e') {
        Some((mantissa, exp)) => {
            let (es, digits) = exp.strip_prefix('-').map_or(("+", exp), |d| ("-", d));
            format!("{mantissa}e{es}{digits:0>2}")
        }
        None => text,
    }
}

/// Six significant digits, as a TOML float.
fn sig(v: f64) -> String {
    let text = format!("{:.5e}", v);
    let parsed: f64 = text.parse().unwrap_or(v);
    let plain = format!("{parsed}");
    if plain.contains('.') || plain.contains('e') { plain } else { format!("{plain}.0") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_and_length_reproduce_the_identified_products() {
        let p = ModelParams::from_array([0.06259, 0.1022, 0.04707, 0.1839, -0.07586]);
        let s = profile_snippet(&p, 9.81, 2.5, "x.csv", "sim").unwrap();
        let get =
            |k: &str| -> f64 { s.lines().find_map(|l| l.strip_prefix(&format!("{k} = "))).unwrap().parse().unwrap() };
        let (m, l) = (get("mass_kg"), get("length_m"));
        assert!((m * l - 0.1022).abs() < 1e-5 && (m * l * l - 0.06259).abs() < 1e-5, "{s}");
        assert!((get("coulomb_nm") - 0.1839 * std::f64::consts::FRAC_PI_2).abs() < 1e-5);
        assert_eq!(get("torque_limit_nm"), 2.5);
    }

    #[test]
    fn numbers_print_like_the_reference() {
        assert_eq!(sci(0.06259381749665827, 3, true), "+6.259e-02");
        assert_eq!(sci(-0.07585560859596638, 3, true), "-7.586e-02");
        assert_eq!(sci(19.49, 3, false), "1.949e+01");
        assert_eq!(sci(0.0, 1, false), "0.0e+00");
    }

    #[test]
    fn a_negative_mass_moment_is_refused() {
        let p = ModelParams::from_array([0.06, -0.1, 0.0, 0.0, 0.0]);
        let e = profile_snippet(&p, 9.81, 2.5, "x.csv", "sim").unwrap_err().to_string();
        assert!(e.contains("must both be positive"), "{e}");
    }
}
