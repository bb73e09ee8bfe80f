//! Sparse LDLᵀ of I + jY for a real symmetric Y supported on a graph, in an elimination
//! order with little fill: what makes a graph-connected network's Θ(Y) cost O(n·q²) to
//! factor and O(n·q·r) per r right-hand sides (q the largest set of later neighbours)
//! instead of a dense LU's O(n³).
//!
//! No pivoting is needed: A = I + jY has Hermitian part I, and so has every Schur
//! complement up to a positive semidefinite term (S = A₂₂ + Y₂₁ A₁₁⁻¹ Y₁₂, and the
//! Hermitian part of A₁₁⁻¹ is A₁₁⁻¹ A₁₁⁻ᴴ ⪰ 0), so every pivot has real part ≥ 1.

use crate::{C64, CMat};

/// The elimination order of a graph and the filled pattern it leaves: for each position
/// k (the k-th port eliminated), the positions after k joined to it once the ports before
/// it are eliminated. On a chordal graph (a path, a forest, a band, a stem, groups) the
/// minimum-degree order used here leaves no fill.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Elimination {
    /// order[k]: the port eliminated k-th.
    order: Vec<usize>,
    /// later[start[k]..start[k + 1]]: the positions after k in column k of the factor,
    /// increasing.
    start: Vec<usize>,
    later: Vec<usize>,
}

impl Elimination {
    /// The minimum-degree order of the graph given by `has(i, j)` on n ports (ties to the
    /// lowest port), with its fill.
    pub(crate) fn new(n: usize, has: impl Fn(usize, usize) -> bool) -> Self {
        let mut adj = vec![false; n * n];
        for j in 0..n {
            for i in 0..n {
                adj[i + j * n] = i != j && has(i, j);
            }
        }
        let mut degree: Vec<usize> = (0..n)
            .map(|j| (0..n).filter(|&i| adj[i + j * n]).count())
            .collect();
        let mut done = vec![false; n];
        let mut order = Vec::with_capacity(n);
        let mut neighbours_of = Vec::with_capacity(n);
        for _ in 0..n {
            let v = (0..n)
                .filter(|&v| !done[v])
                .min_by_key(|&v| (degree[v], v))
                .expect("a port is left");
            let nb: Vec<usize> = (0..n).filter(|&i| !done[i] && adj[i + v * n]).collect();
            // Eliminating v joins its remaining neighbours pairwise.
            for (a, &i) in nb.iter().enumerate() {
                for &j in &nb[a + 1..] {
                    if !adj[i + j * n] {
                        adj[i + j * n] = true;
                        adj[j + i * n] = true;
                        degree[i] += 1;
                        degree[j] += 1;
                    }
                }
                degree[i] -= 1;
            }
            done[v] = true;
            order.push(v);
            neighbours_of.push(nb);
        }
        let mut pos = vec![0; n];
        for (k, &v) in order.iter().enumerate() {
            pos[v] = k;
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut later = Vec::new();
        start.push(0);
        for nb in &neighbours_of {
            let mut p: Vec<usize> = nb.iter().map(|&i| pos[i]).collect();
            p.sort_unstable();
            later.extend(p);
            start.push(later.len());
        }
        Elimination {
            order,
            start,
            later,
        }
    }

    /// The number of ports.
    pub(crate) fn ports(&self) -> usize {
        self.order.len()
    }

    fn later(&self, k: usize) -> &[usize] {
        &self.later[self.start[k]..self.start[k + 1]]
    }

    /// Σ_k (|later(k)| + 1)³: the work of recovering the factor from an inverse
    /// ([`Elimination::factor_from_inverse`]), the largest of this module's costs.
    pub(crate) fn work(&self) -> usize {
        (0..self.ports())
            .map(|k| (self.later(k).len() + 1).pow(3))
            .sum()
    }

    /// Whether the sparse factor beats faer's dense LU here: its largest cost at most
    /// n³ (a line search with dense LUs costs a few n³; the dense kernels are several
    /// times faster per operation than these loops, which the margin covers).
    pub(crate) fn is_sparse_enough(&self) -> bool {
        let n = self.ports();
        self.work() <= n * n * n
    }

    /// The LDLᵀ factor of A = I + jY (Y real symmetric, read on the filled pattern only:
    /// it must vanish elsewhere). NaN entries in Y give a factor whose solves are NaN.
    pub(crate) fn factor(&self, y: &CMat) -> Ldl<'_> {
        let n = self.ports();
        // Dense work in positions; only the pattern is read or written.
        let mut w = vec![C64::new(0.0, 0.0); n * n];
        for k in 0..n {
            let pk = self.order[k];
            w[k + k * n] = C64::new(1.0, y[(pk, pk)].re);
            for &i in self.later(k) {
                w[i + k * n] = C64::new(0.0, y[(self.order[i], pk)].re);
            }
        }
        let mut d = vec![C64::new(0.0, 0.0); n];
        let mut l = vec![C64::new(0.0, 0.0); self.later.len()];
        for k in 0..n {
            d[k] = w[k + k * n];
            let s = self.start[k];
            for (e, &i) in self.later(k).iter().enumerate() {
                l[s + e] = w[i + k * n] / d[k];
            }
            // The Schur complement on k's later neighbours (lower triangle).
            for (a, &j) in self.later(k).iter().enumerate() {
                let ljd = l[s + a] * d[k];
                for (b, &i) in self.later(k).iter().enumerate().skip(a) {
                    w[i + j * n] -= l[s + b] * ljd;
                }
            }
        }
        Ldl { el: self, d, l }
    }

    /// The factor of A from its inverse W = A⁻¹ (dense, ports order), for an A whose
    /// filled pattern is this one: A = L D Lᵀ gives W L = L⁻ᵀ D⁻¹, upper triangular, so
    /// column k of L solves W_{N,N} l = −W_{N,k} on k's later neighbours N, and
    /// 1/d_k = W_kk + W_{k,N} l. Then A on the pattern, as (i, j, A_ij) in ports order.
    /// Each small system is solved by a partial-pivoting LU; for W = (I + Θ)/2 its
    /// principal blocks are invertible (W + Wᴴ = 2WWᴴ ≻ 0).
    pub(crate) fn factor_from_inverse(&self, w: &CMat) -> Vec<(usize, usize, C64)> {
        let n = self.ports();
        let mut d = vec![C64::new(0.0, 0.0); n];
        let mut l = vec![C64::new(0.0, 0.0); self.later.len()];
        let mut block = Vec::new();
        for (k, dk) in d.iter_mut().enumerate() {
            let nb = self.later(k);
            let pk = self.order[k];
            let m = nb.len();
            let s = self.start[k];
            // (Nothing to solve for the last ports, m = 0.)
            block.clear();
            block.extend((0..m * m).map(|e| w[(self.order[nb[e % m]], self.order[nb[e / m]])]));
            let x = &mut l[s..s + m];
            for (a, xa) in x.iter_mut().enumerate() {
                *xa = -w[(self.order[nb[a]], pk)];
            }
            small_solve(&mut block, m, x);
            let mut inv_d = w[(pk, pk)];
            for (a, xa) in x.iter().enumerate() {
                inv_d += w[(pk, self.order[nb[a]])] * xa;
            }
            *dk = C64::new(1.0, 0.0) / inv_d;
        }
        // A = L D Lᵀ on the pattern: A_kk = d_k + Σ_{c<k} l_kc² d_c and
        // A_ik = l_ik d_k + Σ_{c<k} l_ic d_c l_kc, accumulated column by column.
        let mut a = vec![C64::new(0.0, 0.0); n * n];
        for k in 0..n {
            a[k + k * n] += d[k];
            let s = self.start[k];
            let nb = self.later(k);
            for (e, &i) in nb.iter().enumerate() {
                a[i + k * n] += l[s + e] * d[k];
            }
            for (x, &j) in nb.iter().enumerate() {
                let ljd = l[s + x] * d[k];
                for (y, &i) in nb.iter().enumerate().skip(x) {
                    a[i + j * n] += l[s + y] * ljd;
                }
            }
        }
        let mut out = Vec::with_capacity(n + self.later.len());
        for k in 0..n {
            out.push((self.order[k], self.order[k], a[k + k * n]));
            for &i in self.later(k) {
                out.push((self.order[i], self.order[k], a[i + k * n]));
            }
        }
        out
    }
}

/// Solves M x = b in place for the m × m column-major `a` (overwritten) by Gaussian
/// elimination with partial pivoting; a singular M leaves non-finite entries.
fn small_solve(a: &mut [C64], m: usize, x: &mut [C64]) {
    for c in 0..m {
        let p = (c..m)
            .max_by(|&i, &j| a[i + c * m].norm_sqr().total_cmp(&a[j + c * m].norm_sqr()))
            .unwrap_or(c);
        if p != c {
            for j in c..m {
                a.swap(c + j * m, p + j * m);
            }
            x.swap(c, p);
        }
        let piv = a[c + c * m];
        for i in c + 1..m {
            let f = a[i + c * m] / piv;
            for j in c + 1..m {
                let acj = a[c + j * m];
                a[i + j * m] -= f * acj;
            }
            let xc = x[c];
            x[i] -= f * xc;
        }
    }
    for c in (0..m).rev() {
        let mut v = x[c];
        for j in c + 1..m {
            v -= a[c + j * m] * x[j];
        }
        x[c] = v / a[c + c * m];
    }
}

/// A = L D Lᵀ on an [`Elimination`]'s pattern (L unit lower triangular in positions).
pub(crate) struct Ldl<'e> {
    el: &'e Elimination,
    d: Vec<C64>,
    /// L's entries below the diagonal, column by column as the pattern's `later`.
    l: Vec<C64>,
}

impl Ldl<'_> {
    /// A⁻¹ (symmetric) in ports order: column c of the positions' inverse has its forward
    /// substitution start at c, and only its entries at and below c are solved for (the
    /// rest by symmetry).
    pub(crate) fn inverse(&self) -> CMat {
        let el = self.el;
        let n = el.ports();
        let mut out = CMat::zeros(n, n);
        let mut z = vec![C64::new(0.0, 0.0); n];
        for c in 0..n {
            z[c..].fill(C64::new(0.0, 0.0));
            z[c] = C64::new(1.0, 0.0);
            for k in c..n {
                let zk = z[k];
                let s = el.start[k];
                for (e, &i) in el.later(k).iter().enumerate() {
                    z[i] -= self.l[s + e] * zk;
                }
            }
            for (zk, dk) in z[c..].iter_mut().zip(&self.d[c..]) {
                *zk /= dk;
            }
            for k in (c..n).rev() {
                let s = el.start[k];
                let mut zk = z[k];
                for (e, &i) in el.later(k).iter().enumerate() {
                    zk -= self.l[s + e] * z[i];
                }
                z[k] = zk;
            }
            let pc = el.order[c];
            for (&zk, &pk) in z[c..].iter().zip(&el.order[c..]) {
                out[(pk, pc)] = zk;
                out[(pc, pk)] = zk;
            }
        }
        out
    }

    /// A⁻¹·B for B n × r in ports order.
    pub(crate) fn solve(&self, b: &CMat) -> CMat {
        let el = self.el;
        let n = el.ports();
        let mut x = CMat::zeros(n, b.ncols());
        for c in 0..b.ncols() {
            let mut z: Vec<C64> = (0..n).map(|k| b[(el.order[k], c)]).collect();
            for k in 0..n {
                let zk = z[k];
                let s = el.start[k];
                for (e, &i) in el.later(k).iter().enumerate() {
                    z[i] -= self.l[s + e] * zk;
                }
            }
            for (zk, dk) in z.iter_mut().zip(&self.d) {
                *zk /= dk;
            }
            for k in (0..n).rev() {
                let s = el.start[k];
                let mut zk = z[k];
                for (e, &i) in el.later(k).iter().enumerate() {
                    zk -= self.l[s + e] * z[i];
                }
                z[k] = zk;
            }
            for k in 0..n {
                x[(el.order[k], c)] = z[k];
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::gaussian_matrix;
    use rand::SeedableRng;

    fn band(q: usize) -> impl Fn(usize, usize) -> bool {
        move |i, j| i.abs_diff(j) <= q
    }

    fn random_on(n: usize, has: &dyn Fn(usize, usize) -> bool, seed: u64) -> CMat {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let z = gaussian_matrix(&mut rng, n, n);
        CMat::from_fn(n, n, |i, j| {
            if has(i, j) {
                C64::new(z[(i, j)].re + z[(j, i)].re, 0.0)
            } else {
                C64::new(0.0, 0.0)
            }
        })
    }

    #[test]
    fn chordal_graphs_are_eliminated_without_fill() {
        let n = 12;
        let stem = |i: usize, j: usize| i == j || i.min(j) < 2;
        for (has, edges) in [
            (&band(1) as &dyn Fn(usize, usize) -> bool, n - 1),
            (&band(3), 3 * n - 6),
            (&stem, 2 * n - 3),
        ] {
            let el = Elimination::new(n, has);
            assert_eq!(el.later.len(), edges);
            assert!(el.is_sparse_enough());
            let mut seen = el.order.clone();
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>());
        }
        // The path's work: n − 1 columns with one later neighbour, the last with none.
        assert_eq!(Elimination::new(n, band(1)).work(), (n - 1) * 8 + 1);
        // A cycle is not chordal: eliminating any port joins its two neighbours.
        let cycle = |i: usize, j: usize| i.abs_diff(j) <= 1 || i.abs_diff(j) == n - 1;
        let el = Elimination::new(n, cycle);
        assert_eq!(el.later.len(), n + n - 3);
        // The complete graph is dense: faer's LU does it better.
        assert!(!Elimination::new(n, |_, _| true).is_sparse_enough());
    }

    #[test]
    fn small_systems_are_solved_with_row_exchanges() {
        // A zero leading entry and, after it, a tiny pivot: both need the exchange.
        let (z, o) = (C64::new(0.0, 0.0), C64::new(1.0, 0.0));
        let t = C64::new(1e-18, 0.0);
        let want = [
            C64::new(1.0, 2.0),
            C64::new(-3.0, 0.5),
            C64::new(0.25, -1.0),
        ];
        // Column-major: [[0 1 1], [1 1 t], [t 0 1]], then a tiny pivot at the second step
        // under a first column with nothing to eliminate, [[1 0 0], [0 t 1], [0 1 1]].
        for m in [[z, o, t, o, o, z, o, t, o], [o, z, z, z, t, o, z, o, o]] {
            let mut b = [z; 3];
            for i in 0..3 {
                for j in 0..3 {
                    b[i] += m[i + 3 * j] * want[j];
                }
            }
            let mut a = m;
            small_solve(&mut a, 3, &mut b);
            for (got, w) in b.iter().zip(want) {
                assert!((got - w).norm() <= 1e-14, "{got} against {w}");
            }
        }
        // Every 4 × 4 permutation matrix (scaled): each column has one nonzero, so a pivot
        // chosen by any other rule is 0.
        let mut perm = [0usize, 1, 2, 3];
        let mut count = 0;
        loop {
            let mut a = [z; 16];
            for (i, &col) in perm.iter().enumerate() {
                a[i + 4 * col] = C64::new(1.0 + i as f64, 0.5);
            }
            let mut x: Vec<C64> = (0..4).map(|i| a[i + 4 * perm[i]] * want[i % 3]).collect();
            small_solve(&mut a, 4, &mut x);
            for (i, &col) in perm.iter().enumerate() {
                assert!((x[col] - want[i % 3]).norm() <= 1e-15, "{perm:?}");
            }
            count += 1;
            // The next permutation in lexicographic order.
            let Some(i) = (0..3).rev().find(|&i| perm[i] < perm[i + 1]) else {
                break;
            };
            let j = (i + 1..4).rev().find(|&j| perm[j] > perm[i]).unwrap();
            perm.swap(i, j);
            perm[i + 1..].reverse();
        }
        assert_eq!(count, 24);
        // A singular system gives non-finite entries.
        let mut a = [o, o, o, o];
        let mut x = [o, z];
        small_solve(&mut a, 2, &mut x);
        assert!(x.iter().any(|v| !v.re.is_finite()));
    }

    #[test]
    fn the_factor_solves_and_is_recovered_from_the_inverse() {
        let n = 10;
        let stem = |i: usize, j: usize| i == j || i.min(j) < 3;
        let cycle = |i: usize, j: usize| i.abs_diff(j) <= 1 || i.abs_diff(j) == n - 1;
        for (seed, has) in [
            &band(1) as &dyn Fn(usize, usize) -> bool,
            &band(4),
            &stem,
            &cycle,
        ]
        .into_iter()
        .enumerate()
        {
            let y = random_on(n, has, seed as u64) * C64::new(3.0, 0.0);
            let el = Elimination::new(n, has);
            let a = CMat::identity(n, n) + &y * C64::new(0.0, 1.0);
            let b = gaussian_matrix(&mut rand_chacha::ChaCha8Rng::seed_from_u64(9), n, 3);
            let x = el.factor(&y).solve(&b);
            // Backward error of a stable solve: ‖A x − b‖ at the rounding level.
            assert!((&a * &x - &b).norm() <= 1e-13 * (a.norm() * x.norm()));
            let w = crate::linalg::lu_solve(&a, CMat::identity(n, n));
            assert!((el.factor(&y).inverse() - &w).norm() <= 1e-13 * w.norm() * a.norm());
            for (i, j, aij) in el.factor_from_inverse(&w) {
                assert!((aij - a[(i, j)]).norm() <= 1e-12 * a.norm(), "({i}, {j})");
            }
        }
    }
}
