//! Dense helpers shared by the manifolds, by subject: dense algebra, Gaussian samples,
//! the polar factor, the polar retraction curve on U(n), the algebra of factored
//! tangent vectors and the sparse LDLᵀ of graph-supported networks.

mod chordal;
mod curve;
mod dense;
mod factors;
mod polar;
mod sampling;

pub(crate) use crate::faer_bridge::{view as fref, view_mut as fmut};
pub(crate) use chordal::Elimination;
pub(crate) use curve::UnitaryPolarCurve;
pub(crate) use dense::{
    hermitian_part_in_place, inner, lu_solve, min_norm_lstsq, orthonormality_error, product3, qf,
    stiefel_project,
};
pub(crate) use factors::{
    adjoint_times, factored_projection, factored_skew, skew_factor_inner, skew_of_factors,
};
pub(crate) use polar::polar;
pub use sampling::{complex_normal, gaussian_matrix};
