//! The surface's architecture and the manifold its scattering matrix lives on: U(L) for a
//! fully-connected BD-RIS, the torus of unit-modulus diagonals for a single-connected RIS,
//! block-diagonal unitaries for a group-connected one (paper Section II).

use crate::error::SystemError;
use bdris_manifold::{BlockDiagonalUnitary, ComplexCircle, Manifold, Retraction, UnitaryLie};
use serde::Serialize;

/// The surface's architecture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
pub enum Architecture {
    /// Fully-connected BD-RIS: Θ ∈ U(L) (the paper's proposal).
    #[default]
    FullyConnected,
    /// Single-connected (conventional) RIS: Θ diagonal with unit-modulus entries.
    SingleConnected,
    /// Group-connected BD-RIS: block-diagonal with unitary g×g blocks (g divides L).
    GroupConnected(usize),
}

impl Architecture {
    /// The same set of scattering matrices in its canonical name: groups of 1 are the
    /// single-connected RIS and one group of L the fully-connected BD-RIS, so `group:1`
    /// solves exactly as Benchmark-1 and `group:L` exactly as the proposal (a figure that
    /// sweeps the group size must meet both ends).
    pub fn canonical(self, l: usize) -> Architecture {
        match self {
            Architecture::GroupConnected(1) => Architecture::SingleConnected,
            Architecture::GroupConnected(g) if g == l => Architecture::FullyConnected,
            a => a,
        }
    }

    /// Group size on a surface of `l` elements: 1 single-connected, L fully connected.
    pub fn group_size(self, l: usize) -> usize {
        match self {
            Architecture::FullyConnected => l,
            Architecture::SingleConnected => 1,
            Architecture::GroupConnected(g) => g,
        }
    }

    /// Whether every scattering matrix of `other` is one of `self` on a surface of `l`
    /// elements: groups of G' are blocks of groups of G exactly when G' divides G (the
    /// single-connected RIS has G' = 1, the fully-connected BD-RIS G = L). The nesting
    /// that makes a design of `other` a start for `self` (`AoSettings::nest_design`).
    ///
    /// ```
    /// use bdris_system::Architecture;
    ///
    /// let full = Architecture::FullyConnected;
    /// assert!(full.contains(Architecture::GroupConnected(5), 30));
    /// assert!(Architecture::GroupConnected(6).contains(Architecture::GroupConnected(3), 30));
    /// assert!(!Architecture::GroupConnected(6).contains(Architecture::GroupConnected(5), 30));
    /// assert!(Architecture::GroupConnected(5).contains(Architecture::SingleConnected, 30));
    /// ```
    pub fn contains(self, other: Architecture, l: usize) -> bool {
        let (g, g2) = (self.group_size(l), other.group_size(l));
        g2 >= 1 && g % g2 == 0
    }

    /// The manifold of Θ for a surface of `l` elements; an error names the group size
    /// that does not divide L.
    pub fn manifold(self, l: usize) -> Result<Box<dyn Manifold>, SystemError> {
        Ok(match self {
            Architecture::FullyConnected => Box::new(UnitaryLie::new(l)),
            Architecture::SingleConnected => Box::new(ComplexCircle::new(l)),
            Architecture::GroupConnected(g) if g == 0 || l % g != 0 => {
                let valid: Vec<String> = (1..=l)
                    .filter(|d| l % d == 0)
                    .map(|d| d.to_string())
                    .collect();
                return Err(SystemError::invalid(
                    "architecture",
                    format!(
                        "group size {g} does not divide L = {l} (valid: {})",
                        valid.join(", ")
                    ),
                ));
            }
            Architecture::GroupConnected(g) => {
                Box::new(BlockDiagonalUnitary::try_uniform(l, g, Retraction::Polar)?)
            }
        })
    }
}
