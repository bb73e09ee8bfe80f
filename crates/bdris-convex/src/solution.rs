//! A solved model: its status, variable values and statistics.

use crate::affine::{Affine, Herm, Scalar};
use crate::vector::CVar;
use crate::{C64, CMat, CVec};
use std::time::Duration;

/// How well a returned solution was solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Clarabel's `Solved`.
    Solved,
    /// Clarabel's `AlmostSolved`: reduced accuracy.
    AlmostSolved,
}

/// A solved model: variable values, objective and solver statistics.
#[derive(Clone, Debug)]
pub struct Solution {
    x: Vec<f64>,
    /// Objective value in the model's sense (maximized or minimized), constant included.
    pub objective: f64,
    /// Accuracy of the solution.
    pub status: Status,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the interior-point solve (setup excluded).
    pub solve_time: Duration,
}

impl Solution {
    /// Value of a scalar variable.
    pub fn value(&self, v: Scalar) -> f64 {
        self.x[v.0]
    }

    /// Value of an affine expression.
    pub fn eval(&self, e: &Affine) -> f64 {
        e.eval(&self.x)
    }

    /// Value of a complex vector variable.
    pub fn cvec(&self, x: &CVar) -> CVec {
        CVec::from_fn(x.n, |i, _| {
            C64::new(self.x[x.offset + i], self.x[x.offset + x.n + i])
        })
    }

    /// Value of a Hermitian variable, as an exactly Hermitian matrix.
    pub fn herm(&self, h: &Herm) -> CMat {
        let n = h.n;
        let mut m = CMat::zeros(n, n);
        for j in 0..n {
            m[(j, j)] = C64::new(self.x[h.a(j, j)], 0.0);
            for i in 0..j {
                let z = C64::new(self.x[h.a(i, j)], self.x[h.b(i, j)]);
                m[(i, j)] = z;
                m[(j, i)] = z.conj();
            }
        }
        m
    }
}

impl Solution {
    pub(crate) fn new(
        x: Vec<f64>,
        objective: f64,
        status: Status,
        iterations: u32,
        solve_time: Duration,
    ) -> Self {
        Solution {
            x,
            objective,
            status,
            iterations,
            solve_time,
        }
    }
}
