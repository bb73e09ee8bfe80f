//! # bdris-manifold
//!
//! Riemannian optimization on complex matrix manifolds, for RIS and BD-RIS design and
//! anything else that lives on them. It knows nothing of channels or rates: a problem is a
//! cost and its Euclidean gradient; the crate turns that into a Riemannian gradient and
//! runs steepest descent or nonlinear conjugate gradient with Armijo backtracking.
//!
//! ## Manifolds
//! - [`Unitary`]: Θ Θᴴ = I (fully-connected BD-RIS);
//! - [`UnitaryLie`]: the same group with tangent vectors in Lie-algebra coordinates
//!   (ξ = XΩ kept as Ω; transport is free), the faster one for large n;
//! - [`Stiefel`]: Xᴴ X = I_p;
//! - [`ComplexCircle`]: diagonal with unit-modulus entries (single-connected RIS), or
//!   the same entries as an n × 1 column ([`ComplexCircle::column`], O(n) per operation);
//! - [`BlockDiagonalUnitary`]: block-diagonal with unitary blocks (group-connected BD-RIS);
//! - [`SymmetricUnitary`]: Θ Θᴴ = I and Θ = Θᵀ (reciprocal fully-connected BD-RIS: the
//!   scattering matrix of a lossless reciprocal network);
//! - [`SymmetricUnitaryLie`]: the same set with tangent vectors in Lie-algebra
//!   coordinates (transport is free), the faster one for large n;
//! - [`GraphConnected`]: Θ(X) = (I + jX)⁻¹(I − jX) with X real symmetric on a [`Graph`]
//!   (tree-, forest-, band-, stem-connected reciprocal BD-RIS), optimized in X; on
//!   sparse graphs through a sparse LDLᵀ of I + jX, so a step costs O(n²) rather than
//!   O(n³).
//!
//! All points are `n × p` (square for the RIS manifolds) `DMatrix<Complex<f64>>`; the
//! circle (by default) and block manifolds keep their points as full matrices with zeros
//! off the (block) diagonal, so a cost can be written once for every architecture.
//!
//! ## Gradient convention
//! The inner product is ⟨A, B⟩ = Re tr(Aᴴ B). The **Euclidean gradient** of a real
//! function f of a complex matrix X is the matrix G with
//! `Df(X)[Ξ] = Re tr(Gᴴ Ξ)` for every direction Ξ, i.e. G = 2 ∂f/∂X̄ (twice the Wirtinger
//! derivative with respect to the conjugate). Example: f(X) = |a + bᴴ X c|² has
//! G = 2 (a + bᴴ X c) b cᴴ. The Riemannian gradient is the tangent projection of G.
//! [`check_gradient`] verifies a hand-written gradient by finite differences.
//!
//! ## Minimization only
//! Solvers minimize. To maximize g, minimize −g (and negate the gradient).
//!
//! ## Example: maximize |f + gᴴ Θ h|² over the unitary group
//! ```
//! use bdris_manifold::{ConjugateGradient, FnProblem, Manifold, Unitary, C64, CMat};
//! use nalgebra::DVector;
//! use rand::SeedableRng;
//!
//! let n = 8;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let g = DVector::from_fn(n, |i, _| C64::new(1.0 + i as f64, 0.5));
//! let h = DVector::from_fn(n, |i, _| C64::new(0.3, -(i as f64)));
//! let f = C64::new(0.2, 0.1);
//! // Cost −|s|² with s = f + gᴴ Θ h; Euclidean gradient −2 s g hᴴ (see the convention).
//! let mut problem = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
//!     let s = f + (g.adjoint() * x * &h)[(0, 0)];
//!     if let Some(grad) = grad {
//!         grad.copy_from(&(&g * h.adjoint() * (s * -2.0)));
//!     }
//!     -s.norm_sqr()
//! });
//! let manifold = Unitary::new(n);
//! let x0 = manifold.random_point(&mut rng);
//! let report = ConjugateGradient::default().solve(&manifold, &mut problem, x0).unwrap();
//! let bound = (f.norm() + g.norm() * h.norm()).powi(2);
//! assert!((-report.cost - bound).abs() <= 1e-6 * bound);
//! assert!(manifold.offmanifold(&report.x) < 1e-10);
//! ```

#![warn(missing_docs)]

mod blocks;
mod check;
mod circle;
mod error;
pub mod faer_bridge;
mod graph;
mod linalg;
mod linesearch;
mod manifold;
mod problem;
mod solver;
mod stiefel;
mod symmetric;
mod symmetric_lie;
mod tangent;
mod unitary;
mod unitary_lie;

pub use blocks::BlockDiagonalUnitary;
pub use check::{GradientCheck, check_gradient};
pub use circle::ComplexCircle;
pub use error::ManifoldError;
pub use graph::{Graph, GraphConnected, Mapping, path_mapping};
pub use linalg::{complex_normal, gaussian_matrix};
pub use linesearch::{Armijo, LineSearchOutcome, SearchStart};
pub use manifold::{FactoredInner, FactoredTangents, Manifold, Retraction, RetractionCurve};
pub use problem::{FnProblem, Problem, ProductForm};
pub use solver::{BetaRule, ConjugateGradient, Report, Settings, SteepestDescent, StopReason};
pub use stiefel::Stiefel;
pub use symmetric::SymmetricUnitary;
pub use symmetric_lie::SymmetricUnitaryLie;
pub use unitary::Unitary;
pub use unitary_lie::UnitaryLie;

// The versions this crate is built with, so a user's types match without guessing.
pub use faer;
pub use nalgebra;
pub use num_complex;
pub use rand;

/// Complex scalar.
pub type C64 = num_complex::Complex<f64>;
/// Dense complex matrix: points and tangent vectors.
pub type CMat = nalgebra::DMatrix<C64>;
