//! The surface's architecture and the manifold its scattering matrix lives on: U(L) for a
//! fully-connected BD-RIS, the torus of unit-modulus diagonals for a single-connected RIS,
//! block-diagonal unitaries for a group-connected one (paper Section II), the symmetric
//! unitaries for a reciprocal fully-connected one.

use crate::error::SystemError;
use bdris_manifold::{
    BlockDiagonalUnitary, ComplexCircle, Manifold, Retraction, SymmetricUnitary, UnitaryLie,
};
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
    /// Reciprocal fully-connected BD-RIS: Θ ∈ U(L) with Θ = Θᵀ, the scattering matrix of a
    /// lossless reciprocal impedance network (the paper's Θ need not be symmetric).
    Reciprocal,
    /// Reciprocal group-connected BD-RIS: block-diagonal with symmetric unitary g×g blocks.
    GroupReciprocal(usize),
}

impl Architecture {
    /// The same set of scattering matrices in its canonical name: groups of 1 are the
    /// single-connected RIS and one group of L the fully-connected BD-RIS, so `group:1`
    /// solves exactly as Benchmark-1 and `group:L` exactly as the proposal (a figure that
    /// sweeps the group size must meet both ends).
    pub fn canonical(self, l: usize) -> Architecture {
        match self {
            Architecture::GroupConnected(1) | Architecture::GroupReciprocal(1) => {
                Architecture::SingleConnected
            }
            Architecture::GroupConnected(g) if g == l => Architecture::FullyConnected,
            Architecture::GroupReciprocal(g) if g == l => Architecture::Reciprocal,
            a => a,
        }
    }

    /// Group size on a surface of `l` elements: 1 single-connected, L fully connected.
    pub fn group_size(self, l: usize) -> usize {
        match self {
            Architecture::FullyConnected | Architecture::Reciprocal => l,
            Architecture::SingleConnected => 1,
            Architecture::GroupConnected(g) | Architecture::GroupReciprocal(g) => g,
        }
    }

    /// Whether Θ must be symmetric (a reciprocal network's).
    pub fn reciprocal(self) -> bool {
        matches!(
            self,
            Architecture::Reciprocal | Architecture::GroupReciprocal(_)
        )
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
    ///
    /// In general: blocks of G' inside blocks of G (G' divides G), and a reciprocal
    /// surface (its Θ symmetric) contains only reciprocal ones, the single-connected RIS
    /// being both; the fully-connected BD-RIS contains every surface.
    ///
    /// ```
    /// use bdris_system::Architecture::*;
    ///
    /// assert!(Reciprocal.contains(SingleConnected, 16) && FullyConnected.contains(Reciprocal, 16));
    /// assert!(!Reciprocal.contains(GroupConnected(4), 16) && !GroupConnected(4).contains(Reciprocal, 16));
    /// assert!(GroupConnected(4).contains(GroupReciprocal(2), 16) && Reciprocal.contains(GroupReciprocal(8), 16));
    /// assert!(!GroupReciprocal(4).contains(GroupConnected(2), 16));
    /// ```
    pub fn contains(self, other: Architecture, l: usize) -> bool {
        let (a, b) = (self.canonical(l), other.canonical(l));
        let (g, g2) = (a.group_size(l), b.group_size(l));
        let symmetric_enough = !a.reciprocal() || b.reciprocal() || g2 == 1;
        g2 >= 1 && g % g2 == 0 && symmetric_enough
    }

    /// The circuit complexity: the number of tunable impedances of a network realizing
    /// Θ on a surface of `l` elements. A single-connected RIS has one per element; a
    /// group of g elements connected by a general (non-reciprocal) network g², so
    /// group-connected L·g and fully connected L²; a reciprocal network's impedance
    /// matrix is symmetric, L(G + 1)/2 for groups of G and L(L + 1)/2 for the
    /// fully-connected one (Shen, Clerckx et al.,
    /// "Modeling and architecture design of reconfigurable intelligent surfaces using
    /// scattering parameter network analysis", IEEE TWC 2022). It grows strictly along
    /// [`Architecture::contains`], so it orders a chain of nested designs.
    ///
    /// ```
    /// use bdris_system::Architecture::*;
    ///
    /// let counts = [SingleConnected, GroupReciprocal(4), GroupConnected(4), Reciprocal, FullyConnected]
    ///     .map(|a| a.tunable_impedances(16));
    /// assert_eq!(counts, [16, 40, 64, 136, 256]);
    /// ```
    pub fn tunable_impedances(self, l: usize) -> usize {
        let a = self.canonical(l);
        let g = a.group_size(l);
        if a.reciprocal() {
            l * (g + 1) / 2
        } else {
            l * g
        }
    }

    /// The manifold of Θ for a surface of `l` elements; an error names the group size
    /// that does not divide L.
    pub fn manifold(self, l: usize) -> Result<Box<dyn Manifold>, SystemError> {
        Ok(match self {
            Architecture::FullyConnected => Box::new(UnitaryLie::new(l)),
            Architecture::Reciprocal => Box::new(SymmetricUnitary::try_new(l)?),
            Architecture::SingleConnected => Box::new(ComplexCircle::new(l)),
            Architecture::GroupConnected(g) | Architecture::GroupReciprocal(g)
                if g == 0 || l % g != 0 =>
            {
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
            Architecture::GroupReciprocal(g) => Box::new(SymmetricUnitary::block_diagonal(l, g)?),
        })
    }
}
