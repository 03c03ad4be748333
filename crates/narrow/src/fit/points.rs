use glam::Vec3;
use std::fmt;

/// Why a point list did not parse.
#[derive(Clone, Debug, PartialEq)]
pub struct ParsePointsError {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong with it.
    pub reason: String,
}

impl fmt::Display for ParsePointsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.reason)
    }
}

impl std::error::Error for ParsePointsError {}

/// Reads the point-list text format of `fixtures/shapes/`: one point `x y z` per line
/// (whitespace separated), blank lines and lines starting with `#` ignored. Non-finite
/// coordinates are rejected here so that fitting never sees them.
///
/// ```
/// use impact_narrow::fit::parse_points;
/// use glam::Vec3;
/// let pts = parse_points("# a comment\n1 2 3\n\n-0.5 0 1e3\n").unwrap();
/// assert_eq!(pts, vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(-0.5, 0.0, 1000.0)]);
/// assert_eq!(parse_points("1 2\n").unwrap_err().line, 1);
/// assert!(parse_points("1 2 NaN\n").is_err());
/// ```
pub fn parse_points(text: &str) -> Result<Vec<Vec3>, ParsePointsError> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let error = |reason: String| ParsePointsError {
            line: i + 1,
            reason,
        };
        let mut xyz = [0.0f32; 3];
        let mut fields = line.split_whitespace();
        for c in &mut xyz {
            let field = fields
                .next()
                .ok_or_else(|| error(format!("expected 3 numbers, got {line:?}")))?;
            *c = field
                .parse()
                .map_err(|e| error(format!("{field:?} is not a number ({e})")))?;
            if !c.is_finite() {
                return Err(error(format!("{field:?} is not finite")));
            }
        }
        if fields.next().is_some() {
            return Err(error(format!("expected 3 numbers, got {line:?}")));
        }
        out.push(Vec3::from(xyz));
    }
    Ok(out)
}
