//! The surface's architecture and the manifold its scattering matrix lives on: U(L) for a
//! fully-connected BD-RIS, the torus of unit-modulus diagonals for a single-connected RIS,
//! block-diagonal unitaries for a group-connected one (paper Section II), the symmetric
//! unitaries for a reciprocal fully-connected one, the Cayley chart of the susceptances
//! for the graph-connected families (tree, forest, band, stem).

use crate::error::SystemError;
use bdris_manifold::{
    BlockDiagonalUnitary, ComplexCircle, Graph, GraphConnected, Manifold, Retraction,
    SymmetricUnitary, SymmetricUnitaryLie, UnitaryLie,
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
    /// Tree-connected BD-RIS: the tunable admittances on a path (each element to ground
    /// and to the next), 2L − 1 of them ([`bdris_manifold::Graph::path`]).
    Tree,
    /// Forest-connected BD-RIS: a path within each group of g elements.
    Forest(usize),
    /// Band-connected BD-RIS: admittances between elements at most q apart.
    Band(usize),
    /// Stem-connected BD-RIS: the first q elements joined to every element.
    Stem(usize),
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
            Architecture::Forest(1) | Architecture::Band(0) | Architecture::Stem(0) => {
                Architecture::SingleConnected
            }
            Architecture::Forest(g) if g == l => Architecture::Tree,
            Architecture::Band(1) => Architecture::Tree,
            Architecture::Band(q) | Architecture::Stem(q) if q + 1 >= l => Architecture::Reciprocal,
            a => a,
        }
    }

    /// Group size on a surface of `l` elements: 1 single-connected, L fully connected (and
    /// every connected graph family), g for groups and forests.
    pub fn group_size(self, l: usize) -> usize {
        match self {
            Architecture::SingleConnected => 1,
            Architecture::GroupConnected(g)
            | Architecture::GroupReciprocal(g)
            | Architecture::Forest(g) => g,
            _ => l,
        }
    }

    /// Whether Θ must be symmetric (a reciprocal network's); the single-connected RIS is
    /// reciprocal too.
    pub fn reciprocal(self) -> bool {
        !matches!(
            self,
            Architecture::FullyConnected | Architecture::GroupConnected(_)
        )
    }

    /// Whether a design of the reciprocal fully-connected surface can be copied onto this
    /// one as a start ([`crate::starts::mapped_start`]): a reciprocal surface strictly
    /// inside it whose network is a graph of admittances (reciprocal groups, tree,
    /// forest, band, stem), in its canonical name on `l` elements.
    pub fn copies_reciprocal(self, l: usize) -> bool {
        matches!(
            self.canonical(l),
            Architecture::GroupReciprocal(_)
                | Architecture::Tree
                | Architecture::Forest(_)
                | Architecture::Band(_)
                | Architecture::Stem(_)
        )
    }

    /// The support of the network on `l` elements: which pairs of elements a tunable
    /// impedance joins (a self-loop: one to ground). For a reciprocal architecture it is
    /// the graph of its susceptance matrix B; for a non-reciprocal group-connected one the
    /// groups, inside which Θ is free. An error names a group size that does not divide L.
    pub fn support(self, l: usize) -> Result<Graph, SystemError> {
        let g = match self.canonical(l) {
            Architecture::SingleConnected => Graph::single(l),
            Architecture::GroupConnected(g) | Architecture::GroupReciprocal(g) => {
                Graph::groups(l, g)
            }
            Architecture::FullyConnected | Architecture::Reciprocal => Graph::complete(l),
            Architecture::Tree => Graph::path(l),
            Architecture::Forest(g) => Graph::forest(l, g),
            Architecture::Band(q) => Graph::band(l, q),
            Architecture::Stem(q) => Graph::stem(l, q),
        };
        g.map_err(|e| SystemError::invalid("architecture", e.to_string()))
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
    /// assert!(Band(2).contains(Tree, 16) && GroupReciprocal(4).contains(Forest(4), 16));
    /// assert!(!GroupConnected(8).contains(Tree, 16) && !Stem(1).contains(Tree, 16));
    /// ```
    ///
    /// For the graph families: a network contains another when its graph holds every
    /// edge of the other's (a tree is a band of width 1; a forest of groups of g lies in
    /// groups of g, reciprocal or not); Θ(B) of a graph is dense where the graph is
    /// connected, so a tree is in no group-connected surface but the fully-connected one.
    pub fn contains(self, other: Architecture, l: usize) -> bool {
        let (a, b) = (self.canonical(l), other.canonical(l));
        let symmetric_enough = !a.reciprocal() || b.reciprocal();
        match (a.support(l), b.support(l)) {
            (Ok(sa), Ok(sb)) => symmetric_enough && sa.contains(&sb),
            _ => false,
        }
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
    /// let graphs = [Forest(4), Tree, Band(2), Stem(1)].map(|a| a.tunable_impedances(16));
    /// assert_eq!(graphs, [28, 31, 45, 31]);
    /// ```
    ///
    /// For a reciprocal architecture it is the number of edges and self-loops of its
    /// [`Architecture::support`] (a tree 2L − 1); 0 for an invalid one.
    pub fn tunable_impedances(self, l: usize) -> usize {
        let a = self.canonical(l);
        if a.reciprocal() {
            a.support(l).map_or(0, |g| g.admittances())
        } else {
            l * a.group_size(l)
        }
    }

    /// The manifold of Θ for a surface of `l` elements; an error names the group size
    /// that does not divide L.
    pub fn manifold(self, l: usize) -> Result<Box<dyn Manifold>, SystemError> {
        Ok(match self {
            Architecture::FullyConnected => Box::new(UnitaryLie::new(l)),
            Architecture::Reciprocal => Box::new(SymmetricUnitaryLie::try_new(l)?),
            Architecture::SingleConnected => Box::new(ComplexCircle::new(l)),
            Architecture::GroupConnected(g)
            | Architecture::GroupReciprocal(g)
            | Architecture::Forest(g)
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
            Architecture::Tree
            | Architecture::Forest(_)
            | Architecture::Band(_)
            | Architecture::Stem(_) => Box::new(GraphConnected::new(self.canonical(l).support(l)?)),
        })
    }
}
