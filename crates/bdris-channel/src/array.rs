//! Half-wavelength antenna arrays and their steering vectors.
//!
//! An element at position `p` (in units of half a wavelength, along the array axes) sees
//! a plane wave from unit direction `u` with phase `π (p · u)`. For a ULA along axis `a`
//! that is `exp(jπ k (a · u))`, k = 0…K−1; for a URA with axes `a_y`, `a_z` it is
//! `exp(jπ (i_y (a_y · u) + i_z (a_z · u)))`, with element index `l = i_z L_y + i_y`
//! (the y index runs fastest). The geometric angles of departure and arrival enter only
//! through the direction cosines `a · u`.

use crate::geometry::{Point3, dot, norm};
use crate::{C64, CVec};
use serde::{Deserialize, Serialize};

/// Uniform linear array, half-wavelength spacing.
#[derive(Clone, Debug, PartialEq)]
pub struct Ula {
    /// Number of elements.
    pub n: usize,
    /// Unit vector along the array.
    pub axis: Point3,
}

/// Uniform rectangular array, half-wavelength spacing, `n_y × n_z` elements.
#[derive(Clone, Debug, PartialEq)]
pub struct Ura {
    /// Elements along the first axis.
    pub n_y: usize,
    /// Elements along the second axis.
    pub n_z: usize,
    /// Unit vector of the first axis.
    pub axis_y: Point3,
    /// Unit vector of the second axis.
    pub axis_z: Point3,
}

/// Array orientations (unit vectors are normalized when the scenario is validated).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArrayConfig {
    /// Axis of the BS's ULA.
    pub bs_axis: Point3,
    /// First axis of the RIS's URA (`L_y` elements along it).
    pub ris_axis_y: Point3,
    /// Second axis of the RIS's URA (`L_z` elements along it).
    pub ris_axis_z: Point3,
}

impl Default for ArrayConfig {
    fn default() -> Self {
        // The BS array lies across its boresight (x), the RIS in the y–z plane: the usual
        // convention of the RIS literature the paper cites.
        ArrayConfig {
            bs_axis: [0.0, 1.0, 0.0],
            ris_axis_y: [0.0, 1.0, 0.0],
            ris_axis_z: [0.0, 0.0, 1.0],
        }
    }
}

fn phase(x: f64) -> C64 {
    C64::from_polar(1.0, std::f64::consts::PI * x)
}

impl Ula {
    /// Steering vector towards unit direction `u`.
    pub fn steering(&self, u: &Point3) -> CVec {
        let c = dot(&self.axis, u);
        CVec::from_fn(self.n, |k, _| phase(k as f64 * c))
    }
}

impl Ura {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.n_y * self.n_z
    }

    /// Always false: a validated URA has at least one element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Steering vector towards unit direction `u`.
    pub fn steering(&self, u: &Point3) -> CVec {
        let cy = dot(&self.axis_y, u);
        let cz = dot(&self.axis_z, u);
        CVec::from_fn(self.len(), |l, _| {
            let (iy, iz) = (l % self.n_y, l / self.n_y);
            phase(iy as f64 * cy + iz as f64 * cz)
        })
    }
}

/// The most square factorization `L = L_y × L_z` with `L_y ≥ L_z` (30 → 6 × 5).
pub fn most_square(l: usize) -> (usize, usize) {
    let mut lz = (l as f64).sqrt().floor() as usize;
    while lz > 1 && l % lz != 0 {
        lz -= 1;
    }
    let lz = lz.max(1);
    (l / lz, lz)
}

/// Normalizes an axis; `None` for a zero or non-finite vector.
pub(crate) fn unit(a: &Point3) -> Option<Point3> {
    let n = norm(a);
    (n.is_finite() && n > 0.0).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn most_square_factorizations() {
        assert_eq!(most_square(30), (6, 5));
        assert_eq!(most_square(64), (8, 8));
        assert_eq!(most_square(7), (7, 1));
        assert_eq!(most_square(1), (1, 1));
        assert_eq!(most_square(256), (16, 16));
        assert_eq!(most_square(60), (10, 6));
    }

    /// A URA has n_y·n_z elements and is empty only without rows or columns.
    #[test]
    fn a_ura_counts_its_elements() {
        let ura = |n_y, n_z| Ura {
            n_y,
            n_z,
            axis_y: [0.0, 1.0, 0.0],
            axis_z: [0.0, 0.0, 1.0],
        };
        assert_eq!((ura(6, 5).len(), ura(6, 5).is_empty()), (30, false));
        assert!(ura(0, 5).is_empty() && ura(6, 0).is_empty());
        assert_eq!(ura(1, 1).steering(&[1.0, 0.0, 0.0]).len(), 1);
    }
}
