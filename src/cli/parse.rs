//! Parsers for command-line values: vectors as `x,y,z` and bodies by name.

use crate::Vector3;
use crate::body::Body;
use crate::kepler::Branch;
use crate::solve::Method;

/// Parses `x,y,z` (three finite numbers, commas, optional spaces) into a vector.
pub fn vec3(s: &str) -> Result<Vector3<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers x,y,z, got {} in '{s}'",
            parts.len()
        ));
    }
    let mut out = [0.0; 3];
    for (k, (p, o)) in parts.iter().zip(out.iter_mut()).enumerate() {
        let axis = ["x", "y", "z"][k];
        *o = p
            .parse::<f64>()
            .map_err(|_| format!("component {axis} = '{p}' is not a number"))?;
        if !o.is_finite() {
            return Err(format!("component {axis} = {p} is not finite"));
        }
    }
    Ok(Vector3::new(out[0], out[1], out[2]))
}

/// Parses a built-in body name (case-insensitive).
pub fn body(s: &str) -> Result<Body, String> {
    Body::builtin(s).map_err(|e| e.to_string())
}

/// Parses a body to draw samples for: a built-in name, or `any` for the universal sample set
/// (every sample its own J2, in Jupiter's units; see `learn::ranges::universal_body`).
pub fn sample_body(s: &str) -> Result<Body, String> {
    use crate::learn::ranges::{UNIVERSAL, universal_body};
    if s.trim().eq_ignore_ascii_case(UNIVERSAL) {
        return Ok(universal_body(0.0));
    }
    body(s).map_err(|e| format!("{e}, or {UNIVERSAL} (one network for every body)"))
}

/// Parses a finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{s} is not finite"))
    }
}

/// Parses a finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} is not > 0"))
    }
}

/// One branch, or both of an N-revolution problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BranchChoice {
    One(Branch),
    Both,
}

/// Parses `left`, `right`, `single` (one branch) or `both` (Left and Right).
pub fn branches(s: &str) -> Result<BranchChoice, String> {
    if s.trim().eq_ignore_ascii_case("both") {
        return Ok(BranchChoice::Both);
    }
    s.parse::<Branch>()
        .map(BranchChoice::One)
        .map_err(|_| format!("expected left, right, both or single, got '{s}'"))
}

/// One method, or all of them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Methods(pub Vec<Method>);

/// Parses a method name, or `all` for every method.
pub fn methods(s: &str) -> Result<Methods, String> {
    if s.trim().eq_ignore_ascii_case("all") {
        return Ok(Methods(Method::ALL.to_vec()));
    }
    s.parse::<Method>()
        .map(|m| Methods(vec![m]))
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_and_reject_with_reasons() {
        assert_eq!(vec3("1, 2,3e3").unwrap(), Vector3::new(1.0, 2.0, 3000.0));
        assert!(vec3("1,2").unwrap_err().contains("three"));
        assert!(vec3("1,b,3").unwrap_err().contains("component y"));
        assert!(vec3("1,2,inf").unwrap_err().contains("not finite"));
        assert!(finite("nan").is_err());
        assert!(body("Mars").is_ok());
        assert!(body("vulcan").unwrap_err().contains("known bodies"));
        assert_eq!(branches("Both").unwrap(), BranchChoice::Both);
        assert_eq!(branches("right").unwrap(), BranchChoice::One(Branch::Right));
        assert!(branches("up").unwrap_err().contains("up"));
        assert_eq!(methods("all").unwrap().0, Method::ALL.to_vec());
        assert_eq!(methods("hl").unwrap().0, vec![Method::Hl]);
        assert!(methods("x").unwrap_err().contains("sn"));
        assert!(positive("0").is_err() && positive("1e-3").is_ok());
    }
}
