//! # bdris-convex
//!
//! A thin, typed modelling layer over [Clarabel](https://clarabel.org) for the convex
//! problems of RIS precoder design: real scalars, complex Hermitian PSD matrices, affine
//! expressions with `Re tr(A X)` terms, linear constraints, `t ≤ log(affine)` through the
//! exponential cone, complex vector variables ([`CVar`]) with second-order cones
//! ([`Model::constrain_soc`], [`Model::constrain_sum_squares_le`]) for rank-one
//! precoder models, linear matrix inequalities ([`HermExpr`]) and the S-procedure worst
//! cases of a quadratic form over a ball of channel errors ([`worst_case_quadratic_ge`],
//! [`worst_case_quadratic_le`]); plus the tools around it: first-order Taylor bounds of `log2` for SCA,
//! a generic SCA loop, rank-one extraction and Gaussian randomization for SDR.
//!
//! It knows nothing of RSMA or SWIPT and can be used by any project.
//!
//! ## Complex PSD variables
//! A Hermitian X = A + jB (A symmetric, B skew-symmetric) is held by its n² real degrees
//! of freedom: `a_ij` for i ≤ j and `b_ij` for i < j (X_ij = a_ij + j b_ij for i < j).
//! X ⪰ 0 is imposed as the real embedding `R = [A, −B; B, A] ⪰ 0` in Clarabel's
//! `PSDTriangleConeT(2n)`, whose vectorization is the upper triangle of R column by column
//! with off-diagonal entries scaled by √2 (so that the vector inner product equals the
//! trace inner product). No equality constraints tie redundant copies together: R is
//! written directly from the n² parameters.
//!
//! ## Example: the smallest eigenvalue as an SDP
//! ```
//! use bdris_convex::{Affine, Model, SolverSettings, C64, CMat};
//!
//! let c = CMat::from_row_slice(2, 2, &[
//!     C64::new(2.0, 0.0), C64::new(0.0, 1.0),
//!     C64::new(0.0, -1.0), C64::new(2.0, 0.0),
//! ]); // eigenvalues 1 and 3
//! let mut m = Model::new();
//! let x = m.hermitian_psd(2);
//! m.constrain_eq(x.trace(&CMat::identity(2, 2)), Affine::constant(1.0)).unwrap();
//! m.minimize(x.trace(&c)).unwrap();
//! let sol = m.solve(&SolverSettings::default()).unwrap();
//! assert!((sol.objective - 1.0).abs() < 1e-7);
//! ```

#![warn(missing_docs)]

mod affine;
mod error;
mod model;
mod rank_one;
mod robust;
mod sca;
mod settings;
mod solution;
mod solver;
mod vector;

pub use affine::{Affine, Herm, HermExpr, Scalar};
pub use error::ConvexError;
pub use model::Model;
pub use rank_one::{RankOne, gaussian_randomization, principal_rank_one, sample_complex_gaussian};
pub use robust::{rank_one_worst_cases, worst_case_quadratic_ge, worst_case_quadratic_le};
pub use sca::{Log2Taylor, ScaReport, ScaSettings, sca_loop, sca_loop_from};
pub use settings::SolverSettings;
pub use solution::{Solution, Status};
pub use solver::{Resolver, single_threaded_blas};
pub use vector::CVar;

/// Complex scalar.
pub type C64 = num_complex::Complex<f64>;
/// Dense complex matrix.
pub type CMat = nalgebra::DMatrix<C64>;
/// Dense complex vector.
pub type CVec = nalgebra::DVector<C64>;
