//! Positions in metres, `[x, y, z]`. The paper's layout is planar; heights default to 0
//! but any 3-D layout is accepted.

use crate::rng::StreamRng;
use serde::{Deserialize, Serialize};

/// A point or direction in 3-D, metres.
pub type Point3 = [f64; 3];

/// Where the BS and the RIS stand and where users are dropped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryConfig {
    /// BS position (array reference element), m.
    pub bs: Point3,
    /// RIS position (array reference element), m.
    pub ris: Point3,
    /// Centre of the disc in which users are dropped uniformly in area, m; its `z` is the
    /// users' height.
    pub user_center: Point3,
    /// Radius of that disc (horizontal), m.
    pub user_radius: f64,
}

impl Default for GeometryConfig {
    fn default() -> Self {
        GeometryConfig {
            bs: [0.0, 0.0, 0.0],
            ris: [50.0, 10.0, 0.0],
            user_center: [50.0, 0.0, 0.0],
            user_radius: 10.0,
        }
    }
}

impl GeometryConfig {
    /// Draws one user position uniformly in area in the horizontal disc.
    pub fn draw_user(&self, rng: &mut StreamRng) -> Point3 {
        // √u makes the density uniform in area rather than in radius.
        let r = self.user_radius * rng.uniform().sqrt();
        let phi = std::f64::consts::TAU * rng.uniform();
        [
            self.user_center[0] + r * phi.cos(),
            self.user_center[1] + r * phi.sin(),
            self.user_center[2],
        ]
    }
}

/// `b − a`.
pub fn sub(b: &Point3, a: &Point3) -> Point3 {
    [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
}

/// Euclidean dot product.
pub fn dot(a: &Point3, b: &Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Euclidean norm.
pub fn norm(a: &Point3) -> f64 {
    dot(a, a).sqrt()
}

/// Distance between two points.
pub fn distance(a: &Point3, b: &Point3) -> f64 {
    norm(&sub(b, a))
}

/// Unit vector from `from` towards `to` (zero vector if they coincide).
pub fn direction(from: &Point3, to: &Point3) -> Point3 {
    let d = sub(to, from);
    let n = norm(&d);
    if n == 0.0 {
        [0.0; 3]
    } else {
        [d[0] / n, d[1] / n, d[2] / n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn users_fill_the_disc_uniformly_in_area() {
        let g = GeometryConfig::default();
        let mut rng = StreamRng::new(3, 0);
        let n = 40_000;
        let mut inner = 0usize;
        for _ in 0..n {
            let p = g.draw_user(&mut rng);
            let r = distance(&p, &g.user_center);
            assert!(r <= g.user_radius + 1e-12);
            if r <= g.user_radius / 2.0 {
                inner += 1;
            }
        }
        // Uniform in area: P(r ≤ R/2) = 1/4; the standard error is 0.0022.
        let frac = inner as f64 / n as f64;
        assert!((frac - 0.25).abs() < 0.01, "inner fraction {frac}");
    }
}
