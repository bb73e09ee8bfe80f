//! Graph-connected reciprocal networks: Θ(X) = (I + jX)⁻¹(I − jX) for a real symmetric X
//! supported on a graph (the normalized susceptances Z₀·B of the tunable admittances that
//! connect the ports: a self-loop per port, an edge per inter-port admittance).

use crate::error::ManifoldError;
use crate::linalg::{Elimination, fmut, fref, gaussian_matrix, lu_solve, min_norm_lstsq, product3};
use crate::manifold::{Manifold, RetractionCurve};
use crate::symmetric::symmetrize;
use crate::{C64, CMat};
use rand::Rng;

/// The support of X: the pairs (i, j), i ≤ j, of ports joined by a tunable admittance,
/// every port's own (i, i) included. Graph-theoretic BD-RIS families (Nerini, Shen, Li,
/// Clerckx, arXiv 2305.05013; arXiv 2502.16509) are graphs of this kind.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Graph {
    n: usize,
    /// mask[i + j n]: (i, j) is an edge or a self-loop (symmetric).
    mask: Vec<bool>,
}

impl Graph {
    /// The graph on n ports with the given inter-port edges (and every self-loop); an
    /// error names an edge outside 0…n−1.
    pub fn new(n: usize, edges: &[(usize, usize)]) -> Result<Self, ManifoldError> {
        if n == 0 {
            return Err(ManifoldError::Invalid {
                field: "n",
                reason: "a graph needs n ≥ 1 ports".into(),
            });
        }
        let mut mask = vec![false; n * n];
        for i in 0..n {
            mask[i + i * n] = true;
        }
        for &(i, j) in edges {
            if i >= n || j >= n {
                return Err(ManifoldError::Invalid {
                    field: "edges",
                    reason: format!("edge ({i}, {j}) outside the {n} ports"),
                });
            }
            mask[i + j * n] = true;
            mask[j + i * n] = true;
        }
        Ok(Graph { n, mask })
    }

    /// No inter-port edge: the single-connected RIS.
    pub fn single(n: usize) -> Result<Self, ManifoldError> {
        Graph::new(n, &[])
    }

    /// The path 0 – 1 – … – n−1: a tree (tridiagonal X), 2n − 1 admittances, the fewest
    /// that connect every port.
    pub fn path(n: usize) -> Result<Self, ManifoldError> {
        let edges: Vec<_> = (1..n).map(|i| (i - 1, i)).collect();
        Graph::new(n, &edges)
    }

    /// A forest: a path within each group of g consecutive ports (g divides n).
    pub fn forest(n: usize, g: usize) -> Result<Self, ManifoldError> {
        group_size_divides(n, g)?;
        let edges: Vec<_> = (1..n).filter(|i| i % g != 0).map(|i| (i - 1, i)).collect();
        Graph::new(n, &edges)
    }

    /// A band: every pair of ports at most q apart (q = 1: the path; q = n − 1: the
    /// complete graph).
    pub fn band(n: usize, q: usize) -> Result<Self, ManifoldError> {
        let edges: Vec<_> = (0..n)
            .flat_map(|i| (i + 1..n.min(i + q + 1)).map(move |j| (i, j)))
            .collect();
        Graph::new(n, &edges)
    }

    /// A stem: the first q ports joined to every port, the others only to those (q = 1:
    /// the star, a tree; q = n − 1: the complete graph).
    pub fn stem(n: usize, q: usize) -> Result<Self, ManifoldError> {
        let edges: Vec<_> = (0..q.min(n))
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect();
        Graph::new(n, &edges)
    }

    /// Every pair within each group of g consecutive ports joined (g divides n): the
    /// reciprocal group-connected network.
    pub fn groups(n: usize, g: usize) -> Result<Self, ManifoldError> {
        group_size_divides(n, g)?;
        let edges: Vec<_> = (0..n)
            .flat_map(|i| (i + 1..(i / g + 1) * g).map(move |j| (i, j)))
            .collect();
        Graph::new(n, &edges)
    }

    /// Every pair joined: the reciprocal fully-connected network.
    pub fn complete(n: usize) -> Result<Self, ManifoldError> {
        Graph::band(n, n.saturating_sub(1))
    }

    /// The number of ports.
    pub fn ports(&self) -> usize {
        self.n
    }

    /// Whether (i, j) is an edge or a self-loop.
    pub fn has(&self, i: usize, j: usize) -> bool {
        self.mask[i + j * self.n]
    }

    /// The number of tunable admittances: self-loops plus edges.
    pub fn admittances(&self) -> usize {
        let n = self.n;
        (0..n)
            .map(|j| (0..=j).filter(|&i| self.has(i, j)).count())
            .sum()
    }

    /// The edges and self-loops (i, j), i ≤ j, column by column.
    pub fn edges(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        (0..n)
            .flat_map(|j| (0..=j).map(move |i| (i, j)))
            .filter(|&(i, j)| self.has(i, j))
            .collect()
    }

    /// Whether every edge of `other` is one of this graph's.
    pub fn contains(&self, other: &Graph) -> bool {
        self.n == other.n && self.mask.iter().zip(&other.mask).all(|(a, b)| *a || !*b)
    }

    /// Z ↦ the real symmetric part of Z on the graph: the orthogonal projection (in the
    /// Frobenius metric) onto the real symmetric matrices supported on it.
    fn restrict_into(&self, z: &CMat, out: &mut CMat) {
        let n = self.n;
        for j in 0..n {
            for i in 0..n {
                out[(i, j)] = if self.has(i, j) {
                    C64::new(0.5 * (z[(i, j)].re + z[(j, i)].re), 0.0)
                } else {
                    C64::new(0.0, 0.0)
                };
            }
        }
    }
}

/// An error unless the group size g divides n (g ≥ 1).
fn group_size_divides(n: usize, g: usize) -> Result<(), ManifoldError> {
    if g == 0 || n % g != 0 {
        return Err(ManifoldError::Invalid {
            field: "group size",
            reason: format!("{g} does not divide {n}"),
        });
    }
    Ok(())
}

/// The scattering matrices Θ(X) = (I + jX)⁻¹(I − jX) of a lossless reciprocal network
/// whose normalized susceptance matrix X = Z₀·B (Z₀ = 50 Ω the reference impedance, B in
/// siemens) is real symmetric and supported on a [`Graph`]: symmetric unitary matrices,
/// a manifold of dimension [`Graph::admittances`] (the Cayley map is a diffeomorphism
/// onto its image). On the complete graph it is the reciprocal fully-connected BD-RIS up
/// to the measure-zero set where I + Θ is singular; on the empty graph the
/// single-connected RIS without θ = −1.
///
/// Points are Θ (so a cost is written once for every architecture), tangent vectors are
/// their coordinates dX (real symmetric on the graph, stored as complex matrices with
/// zero imaginary parts) with the metric pulled back from X's Frobenius metric: the
/// Riemannian gradient of f is the Euclidean gradient of X ↦ f(Θ(X)), which with
/// W = (I + jX)⁻¹ = (I + Θ)/2 and dΘ = −2j W dX W is the graph part of ½ Im(P Ḡ P),
/// P = I + Θ, for the Euclidean gradient G in Θ. The retraction is Θ(X + t dX) with X
/// recovered from Θ (X = −j (I + Θ)⁻¹(I − Θ)); the transport is the identity on
/// coordinates.
///
/// Where the graph's cliques stay small once its ports are eliminated in minimum-degree
/// order (paths, forests, bands and stems of small width q; chosen when it costs at most
/// n³), I + jX is factored as a sparse LDLᵀ: Θ costs O(n² q), a product Θ·B O(n q r),
/// and X is read from Θ's entries on the cliques in O(n q³); other graphs (the complete
/// one) use a dense LU. Both give the same points to rounding.
///
/// ```
/// use bdris_manifold::{Graph, GraphConnected, Manifold};
/// use rand::SeedableRng;
///
/// let m = GraphConnected::new(Graph::path(6).unwrap());
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let theta = m.random_point(&mut rng);
/// assert_eq!(theta, theta.transpose());
/// assert!(m.offmanifold(&theta) < 1e-12 && m.dim() == 11);
/// let y = m.retract(&theta, &m.random_tangent(&theta, &mut rng), 0.5);
/// assert!(m.offmanifold(&y) < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GraphConnected {
    graph: Graph,
    /// The sparse LDLᵀ's elimination order of I + jX, where it beats a dense LU (graphs
    /// with small cliques once eliminated: paths, forests, narrow bands and stems).
    sparse: Option<Elimination>,
}

impl GraphConnected {
    /// The network of `graph`.
    pub fn new(graph: Graph) -> Self {
        let el = Elimination::new(graph.n, |i, j| graph.has(i, j));
        let sparse = el.is_sparse_enough().then_some(el);
        GraphConnected { graph, sparse }
    }

    /// Its graph.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// Θ(X) = (I + jX)⁻¹(I − jX) = 2(I + jX)⁻¹ − I, exactly symmetric (X is read on
    /// the graph only).
    pub fn theta_of(&self, x: &CMat) -> CMat {
        let n = self.graph.n;
        let mut t = match &self.sparse {
            Some(el) => {
                let mut t = el.factor(x).inverse() * C64::new(2.0, 0.0);
                for i in 0..n {
                    t[(i, i)] -= C64::new(1.0, 0.0);
                }
                t
            }
            None => {
                let jx = x * C64::new(0.0, 1.0);
                let plus = CMat::identity(n, n) + &jx;
                let minus = CMat::identity(n, n) - &jx;
                lu_solve(&plus, minus)
            }
        };
        symmetrize(&mut t);
        t
    }

    /// Θ(X)·B = 2(I + jX)⁻¹B − B, without forming Θ.
    fn theta_times(&self, x: &CMat, b: &CMat) -> CMat {
        match &self.sparse {
            Some(el) => el.factor(x).solve(b) * C64::new(2.0, 0.0) - b,
            None => {
                let n = self.graph.n;
                let jx = x * C64::new(0.0, 1.0);
                let rhs = b - &jx * b;
                lu_solve(&(CMat::identity(n, n) + jx), rhs)
            }
        }
    }

    /// The susceptances of a point Θ of this network ([`GraphConnected::susceptances_of`]
    /// to rounding). With the sparse factor, from the entries of W = (I + Θ)/2 = (I + jX)⁻¹
    /// on the graph's cliques: W⁻¹ = I + jX has the graph's pattern, and the factor of a
    /// matrix with a chordal pattern follows from those entries of its inverse alone. For a
    /// Θ off the network the two differ: [`Manifold::nearest_point`] keeps the formula.
    fn chart(&self, theta: &CMat) -> CMat {
        let Some(el) = &self.sparse else {
            return self.susceptances_of(theta);
        };
        let n = self.graph.n;
        let w = (CMat::identity(n, n) + theta) * C64::new(0.5, 0.0);
        let mut x = CMat::zeros(n, n);
        for (i, j, a) in el.factor_from_inverse(&w) {
            if self.graph.has(i, j) {
                x[(i, j)] = C64::new(a.im, 0.0);
                x[(j, i)] = C64::new(a.im, 0.0);
            }
        }
        x
    }

    /// X(Θ) = −j (I + Θ)⁻¹(I − Θ) on the graph (the real symmetric graph part of what
    /// the formula gives: Θ's rounding leaves the rest at that level); NaN where I + Θ is
    /// singular.
    pub fn susceptances_of(&self, theta: &CMat) -> CMat {
        let mut x = self.unrestricted_susceptances(theta);
        let z = x.clone();
        self.graph.restrict_into(&z, &mut x);
        x
    }

    fn unrestricted_susceptances(&self, theta: &CMat) -> CMat {
        let n = self.graph.n;
        let plus = CMat::identity(n, n) + theta;
        let minus = CMat::identity(n, n) - theta;
        lu_solve(&plus, minus) * C64::new(0.0, -1.0)
    }
}

/// What [`GraphConnected::mapping`] finds: the network and how far it is from the map
/// asked for.
#[derive(Clone, Debug)]
pub struct Mapping {
    /// The scattering matrix Θ(X), on the manifold.
    pub theta: CMat,
    /// Its normalized susceptances X, real symmetric on the graph.
    pub susceptances: CMat,
    /// ‖Θ H − T‖_F / ‖T‖_F: 0 (to rounding) when the graph can map H to T.
    pub residual: f64,
}

impl GraphConnected {
    /// The network on this graph closest to mapping the columns of `h` to those of `t`
    /// (both n × D): Θ(X) H = T is X U = V with U = H + T, V = −j(H − T), linear in the
    /// graph's real susceptances, solved in least squares (the minimum-norm X when the
    /// graph has more admittances than the 2nD real equations fix; a full-rank system by
    /// Householder QR, within the system's envelope where that is much cheaper (the
    /// equations of a port and the admittances in order of their larger port make a
    /// band's or forest's system banded), any other by the SVD, where directions whose singular value is
    /// below 10⁻¹² of the largest count as null, so rounding never makes X blow up). Since Θ H − T =
    /// −j(I + jX)⁻¹(X U − V) and ‖(I + jX)⁻¹‖₂ ≤ 1 for real symmetric X, an exact X is
    /// an exact map and a small residual in X a small one in Θ. A lossless reciprocal map
    /// needs Tᴴ T = Hᴴ H and Hᵀ T symmetric (true when T = Θ₀ H for a symmetric unitary
    /// Θ₀): these 2D² − D real equations then hold for every X, so a graph with
    /// 2nD − 2D² + D well-placed admittances maps H to T exactly (the path for D = 1, as
    /// [`path_mapping`]; the band of half-width 2D − 1 or 2D − 1 stems, arXiv
    /// 2502.16509), and a sparser one gives the least-squares network. An error names a
    /// shape that does not match or a non-finite entry.
    ///
    /// ```
    /// use bdris_manifold::{C64, CMat, Graph, GraphConnected, Manifold};
    /// use rand::SeedableRng;
    ///
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    /// let n = 8;
    /// // Where a band of half-width 3 sends two vectors, the band maps them.
    /// let band = GraphConnected::new(Graph::band(n, 3).unwrap());
    /// let h = CMat::from_fn(n, 2, |i, k| C64::new((i + k) as f64, 1.0 - i as f64));
    /// let t = band.random_point(&mut rng) * &h;
    /// let found = band.mapping(&h, &t).unwrap();
    /// assert!(found.residual < 1e-10);
    /// // A path cannot in general: the least-squares path network misses.
    /// let path = GraphConnected::new(Graph::path(n).unwrap());
    /// assert!(path.mapping(&h, &t).unwrap().residual > 1e-3);
    /// ```
    pub fn mapping(&self, h: &CMat, t: &CMat) -> Result<Mapping, ManifoldError> {
        let n = self.graph.n;
        for (field, m) in [("h", h), ("t", t)] {
            if m.nrows() != n || m.ncols() != h.ncols() || m.ncols() == 0 {
                return Err(ManifoldError::Invalid {
                    field,
                    reason: format!(
                        "expected {n} × {} (h's columns, at least one), got {} × {}",
                        h.ncols(),
                        m.nrows(),
                        m.ncols()
                    ),
                });
            }
            if m.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
                return Err(ManifoldError::Invalid {
                    field,
                    reason: "has a non-finite entry".into(),
                });
            }
        }
        let d = h.ncols();
        let u = h + t;
        let v = (h - t) * C64::new(0.0, -1.0);
        let edges = self.graph.edges();
        // Row (i, k) of X U = V, real part at 2(k + i d), imaginary part next (the rows
        // of port i together, and the edges in order of their larger port, so that a
        // band's or forest's system is banded: min_norm_lstsq then skips its zeros); A
        // column by column, one column per edge.
        let rows = 2 * n * d;
        let mut a = vec![0.0; rows * edges.len()];
        let mut b = vec![0.0; rows];
        for k in 0..d {
            for i in 0..n {
                let r = 2 * (k + i * d);
                b[r] = v[(i, k)].re;
                b[r + 1] = v[(i, k)].im;
            }
        }
        for (e, &(i, j)) in edges.iter().enumerate() {
            let col = &mut a[e * rows..(e + 1) * rows];
            for k in 0..d {
                let ri = 2 * (k + i * d);
                col[ri] += u[(j, k)].re;
                col[ri + 1] += u[(j, k)].im;
                if i != j {
                    let rj = 2 * (k + j * d);
                    col[rj] += u[(i, k)].re;
                    col[rj + 1] += u[(i, k)].im;
                }
            }
        }
        let coef = min_norm_lstsq(&a, rows, edges.len(), &b, 1e-12).ok_or_else(|| {
            ManifoldError::Invalid {
                field: "h",
                reason: "the least-squares system's SVD did not converge".into(),
            }
        })?;
        let mut x = CMat::zeros(n, n);
        for (e, &(i, j)) in edges.iter().enumerate() {
            x[(i, j)] = C64::new(coef[e], 0.0);
            x[(j, i)] = C64::new(coef[e], 0.0);
        }
        let theta = self.theta_of(&x);
        let miss = (&theta * h - t).norm();
        let scale = t.norm();
        let residual = if scale > 0.0 { miss / scale } else { miss };
        Ok(Mapping {
            theta,
            susceptances: x,
            residual,
        })
    }
}

/// The tree-connected (path-graph) network that maps `h` to `t`: the scattering matrix
/// Θ(X), X tridiagonal, with Θ h = t, for ‖h‖ = ‖t‖ (a lossless network keeps the
/// norm). Θ h = t is X u = v with u = h + t, v = −j(h − t), which the path solves row by
/// row: row i fixes X_ii and X_{i,i+1} from two real equations, and the last row's
/// single unknown is consistent because uᴴXu is real (Nerini, Shen, Li, Clerckx,
/// arXiv 2305.05013: a tree reaches the fully-connected single-user optimum). An error
/// when the norms differ (relative 1e-9) or two consecutive entries of u are parallel in
/// the complex plane (a degenerate channel; any perturbation removes it).
///
/// ```
/// use bdris_manifold::{C64, path_mapping};
///
/// let h = [C64::new(1.0, 0.5), C64::new(-0.3, 0.8), C64::new(0.2, -1.1)];
/// // Any t of the same norm: here h's entries rotated.
/// let t = [h[2] * C64::new(0.0, 1.0), h[0], -h[1]];
/// let theta = path_mapping(&h, &t).unwrap();
/// for i in 0..3 {
///     let row: C64 = (0..3).map(|j| theta[(i, j)] * h[j]).sum();
///     assert!((row - t[i]).norm() < 1e-12);
/// }
/// assert_eq!(theta[(0, 2)], theta[(2, 0)]);
/// ```
pub fn path_mapping(h: &[C64], t: &[C64]) -> Result<CMat, ManifoldError> {
    let n = h.len();
    let norm = |v: &[C64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>();
    let (nh, nt) = (norm(h), norm(t));
    let positive = nh > 0.0 && nh.is_finite();
    if n == 0 || t.len() != n || (nh - nt).abs() > 1e-9 * nh.max(nt) || !positive {
        return Err(ManifoldError::Invalid {
            field: "t",
            reason: format!(
                "needs as many entries as h ({n}) and the same norm (‖h‖² = {nh:e}, ‖t‖² = {nt:e})"
            ),
        });
    }
    let u: Vec<C64> = h.iter().zip(t).map(|(a, b)| a + b).collect();
    let v: Vec<C64> = h
        .iter()
        .zip(t)
        .map(|(a, b)| (a - b) * C64::new(0.0, -1.0))
        .collect();
    let mut x = CMat::zeros(n, n);
    let mut carry = C64::new(0.0, 0.0); // X_{i,i−1} u_{i−1}
    for i in 0..n {
        let r = v[i] - carry;
        if i + 1 == n {
            if u[i].norm() == 0.0 {
                // u = h + t vanishes only where t = −h: X_ii is then free (θ_ii = −1 needs
                // an infinite susceptance; any finite one leaves the other rows exact).
                return Err(ManifoldError::Invalid {
                    field: "t",
                    reason: format!("t_{i} = −h_{i}: an infinite susceptance"),
                });
            }
            x[(i, i)] = C64::new((r / u[i]).re, 0.0);
            break;
        }
        // d u_i + e u_{i+1} = r in real unknowns (d, e).
        let (a, b) = (u[i], u[i + 1]);
        let det = a.re * b.im - b.re * a.im;
        if det.abs() <= 1e-14 * a.norm() * b.norm() || !det.is_finite() {
            return Err(ManifoldError::Invalid {
                field: "h",
                reason: format!("entries {i} and {} of h + t are parallel", i + 1),
            });
        }
        let d = (r.re * b.im - b.re * r.im) / det;
        let e = (a.re * r.im - r.re * a.im) / det;
        x[(i, i)] = C64::new(d, 0.0);
        x[(i, i + 1)] = C64::new(e, 0.0);
        x[(i + 1, i)] = C64::new(e, 0.0);
        carry = u[i] * e;
    }
    let m = GraphConnected::new(Graph::path(n)?);
    Ok(m.theta_of(&x))
}

impl Manifold for GraphConnected {
    fn shape(&self) -> (usize, usize) {
        (self.graph.n, self.graph.n)
    }

    fn dim(&self) -> usize {
        self.graph.admittances()
    }

    /// The coordinates dX of an ambient Z read as a direction in X: its real symmetric
    /// part on the graph (what [`Manifold::random_tangent`] draws from).
    fn project_into(&self, _x: &CMat, z: &CMat, out: &mut CMat) {
        self.graph.restrict_into(z, out);
    }

    fn tangency_error(&self, _x: &CMat, xi: &CMat) -> f64 {
        let mut p = xi.clone();
        self.graph.restrict_into(xi, &mut p);
        (xi - p).norm()
    }

    fn ambient_tangent(&self, x: &CMat, xi: &CMat) -> CMat {
        // dΘ = −(j/2) P dX P.
        let n = self.graph.n;
        let p = CMat::identity(n, n) + x;
        product3(&p, xi, &p) * C64::new(0.0, -0.5)
    }

    fn egrad_to_rgrad_into(&self, x: &CMat, egrad: &CMat, out: &mut CMat) {
        // The graph part of ½ Im(P Ḡ P) (as the real part of −(j/2) P Ḡ P).
        let n = self.graph.n;
        let p = CMat::identity(n, n) + x;
        let m = product3(&p, &egrad.map(|z| z.conj()), &p) * C64::new(0.0, -0.5);
        self.graph.restrict_into(&m, out);
    }

    /// For G = A·Bᴴ: P Ḡ P = F Eᵀ with F = P Ā and E = P B (P = I + Θ symmetric), so
    /// the graph part costs two n × n × r products and O(r) per admittance instead of
    /// two n × n × n ones.
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        let n = self.graph.n;
        let plus_times = |m: &CMat| {
            let mut pm = m.clone();
            faer::linalg::matmul::matmul(
                fmut(&mut pm),
                faer::Accum::Add,
                fref(x),
                fref(m),
                C64::new(1.0, 0.0),
                crate::faer_bridge::SEQ,
            );
            pm
        };
        let f = plus_times(&a.map(|z| z.conj()));
        let e = plus_times(b);
        let r = a.ncols();
        for j in 0..n {
            for i in 0..n {
                out[(i, j)] = if self.graph.has(i, j) {
                    // ¼ (Im M_ij + Im M_ji), M = F Eᵀ.
                    let mut s = 0.0;
                    for k in 0..r {
                        s += (f[(i, k)] * e[(j, k)] + f[(j, k)] * e[(i, k)]).im;
                    }
                    C64::new(0.25 * s, 0.0)
                } else {
                    C64::new(0.0, 0.0)
                };
            }
        }
    }

    fn inner_transported(&self, _x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the identity on coordinates.
        crate::linalg::inner(xi, old)
    }

    fn transport_into(&self, _x_new: &CMat, xi: &CMat, out: &mut CMat) {
        out.copy_from(xi);
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let s = self.chart(x) + xi * C64::new(t, 0.0);
        self.theta_of(&s)
    }

    /// The susceptances of `x` recovered once for every step, and the product Θ(X + t ξ)·B
    /// = 2(I + jY)⁻¹B − B from one factorization of I + jY and r right-hand sides, not
    /// the n of the point: a line search's trials cost O(n³/3 + n² r) each with the dense
    /// LU, O(n q² + n q r) with the sparse factor.
    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        Box::new(GraphCurve {
            manifold: self,
            start: self.chart(x),
            xi,
            b: None,
        })
    }

    /// The graph part of the susceptances of the nearest symmetric unitary to `a`, mapped
    /// back: exact for a point of this network or of a network on a subgraph (a
    /// single-connected Θ, a tree's in a band), a start elsewhere. Where I + Θ is singular
    /// (an eigenvalue −1, infinite susceptance) Θ is moved by 1e-9 first.
    fn nearest_point(&self, a: &CMat) -> CMat {
        let n = self.graph.n;
        let sym = crate::symmetric::SymmetricUnitary::new(n).nearest_point(a);
        let mut x = self.susceptances_of(&sym);
        if x.iter().any(|z| !z.re.is_finite()) {
            let nudged = &sym * C64::from_polar(1.0, 1e-9);
            x = self.susceptances_of(&nudged);
        }
        if x.iter().any(|z| !z.re.is_finite()) {
            x = CMat::zeros(n, n);
        }
        self.theta_of(&x)
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        let n = self.graph.n;
        let z = gaussian_matrix(rng, n, n);
        let mut x = CMat::zeros(n, n);
        self.graph.restrict_into(&z, &mut x);
        self.theta_of(&x)
    }

    /// ‖ΘΘᴴ − I‖, ‖Θ − Θᵀ‖ and the size of X(Θ) off the graph, relative to ‖X(Θ)‖ + 1
    /// (X grows without bound as an eigenvalue of Θ nears −1), in quadrature.
    fn offmanifold(&self, x: &CMat) -> f64 {
        if x.nrows() != self.graph.n || x.ncols() != self.graph.n {
            return f64::INFINITY;
        }
        let unitary = crate::linalg::orthonormality_error(x);
        let asym = (x - x.transpose()).norm();
        let s = self.unrestricted_susceptances(x);
        let mut on = s.clone();
        self.graph.restrict_into(&s, &mut on);
        let off = (&s - &on).norm() / (1.0 + on.norm());
        let d = unitary.hypot(asym).hypot(off);
        if d.is_nan() { f64::INFINITY } else { d }
    }
}

/// [`GraphConnected`]'s retraction curve: X at the start point kept, the points and
/// their products with a fixed B formed from it.
struct GraphCurve<'a> {
    manifold: &'a GraphConnected,
    start: CMat,
    xi: &'a CMat,
    b: Option<CMat>,
}

impl RetractionCurve for GraphCurve<'_> {
    /// Θ(X + t ξ): the same operations, so the same bits, as [`Manifold::retract`].
    fn at(&self, t: f64) -> CMat {
        let s = &self.start + self.xi * C64::new(t, 0.0);
        self.manifold.theta_of(&s)
    }

    fn prepare_product(&mut self, b: &CMat) -> bool {
        if b.nrows() != self.manifold.graph.n {
            return false;
        }
        self.b = Some(b.clone());
        true
    }

    fn product_at(&self, t: f64) -> Option<CMat> {
        let b = self.b.as_ref()?;
        let y = &self.start + self.xi * C64::new(t, 0.0);
        Some(self.manifold.theta_times(&y, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn graphs_count_their_admittances() {
        assert_eq!(Graph::single(5).unwrap().admittances(), 5);
        assert_eq!(Graph::path(5).unwrap().admittances(), 9);
        assert_eq!(Graph::forest(6, 3).unwrap().admittances(), 10);
        assert_eq!(Graph::band(6, 2).unwrap().admittances(), 6 + 5 + 4);
        assert_eq!(Graph::stem(6, 1).unwrap().admittances(), 11);
        assert_eq!(Graph::stem(6, 2).unwrap().admittances(), 6 + 5 + 4);
        assert_eq!(Graph::complete(6).unwrap().admittances(), 21);
        assert_eq!(Graph::groups(6, 3).unwrap().admittances(), 12);
        assert!(
            Graph::groups(6, 3)
                .unwrap()
                .contains(&Graph::forest(6, 3).unwrap())
        );
        assert!(
            !Graph::groups(6, 3)
                .unwrap()
                .contains(&Graph::path(6).unwrap())
        );
        assert_eq!(Graph::groups(6, 6).unwrap(), Graph::complete(6).unwrap());
        assert!(
            Graph::band(6, 2)
                .unwrap()
                .contains(&Graph::path(6).unwrap())
        );
        assert!(
            Graph::path(6)
                .unwrap()
                .contains(&Graph::forest(6, 2).unwrap())
        );
        assert!(
            !Graph::stem(6, 1)
                .unwrap()
                .contains(&Graph::path(6).unwrap())
        );
        assert!(Graph::forest(6, 4).is_err() && Graph::new(3, &[(0, 3)]).is_err());
    }

    #[test]
    fn the_sparse_factor_agrees_with_the_dense_formulas() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = 24;
        for graph in [
            Graph::path(n).unwrap(),
            Graph::forest(n, 6).unwrap(),
            Graph::band(n, 3).unwrap(),
            Graph::stem(n, 2).unwrap(),
            Graph::complete(n).unwrap(),
        ] {
            let m = GraphConnected::new(graph.clone());
            // The dense graph keeps faer's LU; the others take the sparse factor.
            assert_eq!(m.sparse.is_some(), graph != Graph::complete(n).unwrap());
            let x = m.random_point(&mut rng);
            let s = m.chart(&x);
            assert!((&s - m.susceptances_of(&x)).norm() <= 1e-11 * (1.0 + s.norm()));
            let b = gaussian_matrix(&mut rng, n, 3);
            assert!((m.theta_times(&s, &b) - &x * &b).norm() <= 1e-12 * b.norm());
            // The gradient from factors equals the projection of the formed G = A Bᴴ.
            let a = gaussian_matrix(&mut rng, n, 3);
            let mut fast = CMat::zeros(n, n);
            let mut formed = CMat::zeros(n, n);
            m.factored_rgrad_into(&x, &a, &b, &mut fast);
            m.egrad_to_rgrad_into(&x, &(&a * b.adjoint()), &mut formed);
            assert!((&fast - &formed).norm() <= 1e-12 * formed.norm());
            // The curve's products are the products of its points.
            let xi = m.random_tangent(&x, &mut rng);
            let mut curve = m.curve(&x, &xi);
            assert!(curve.prepare_product(&b));
            let y = curve.at(0.3);
            assert!((curve.product_at(0.3).unwrap() - &y * &b).norm() <= 1e-12 * b.norm());
            assert!(m.offmanifold(&y) <= 1e-12);
            assert!((&y - m.retract(&x, &xi, 0.3)).norm() == 0.0);
        }
    }

    #[test]
    fn the_mapping_residual_is_relative_and_its_cut_scales_with_the_system() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let n = 6;
        // An inexact map (a path cannot send two columns where a band does), at scale 7:
        // the residual is ‖Θ h − t‖ / ‖t‖ of the network found.
        let band = GraphConnected::new(Graph::band(n, 3).unwrap());
        let path = GraphConnected::new(Graph::path(n).unwrap());
        let h = gaussian_matrix(&mut rng, n, 2) * C64::new(7.0, 0.0);
        let t = band.random_point(&mut rng) * &h;
        let found = path.mapping(&h, &t).unwrap();
        let miss = (&found.theta * &h - &t).norm() / t.norm();
        assert!(found.residual > 1e-3);
        assert!((found.residual - miss).abs() <= 1e-12 * miss);
        // At scale 10⁶, a port whose target is −h up to a phase of 10⁻¹⁵ has a column of
        // rounding-level norm (|u₀| ≈ 10⁻⁹ against 10⁶): the cut, relative to the largest
        // singular value, drops it (X₀₀ = 0); kept, X₀₀ ≈ 2|h₀|/|u₀| ≈ 10¹⁵.
        let single = GraphConnected::new(Graph::single(3).unwrap());
        let h = CMat::from_column_slice(
            3,
            1,
            &[C64::new(1e6, 0.0), C64::new(0.0, 2e6), C64::new(3e6, 1e6)],
        );
        let t = CMat::from_column_slice(
            3,
            1,
            &[
                -h[0] * C64::from_polar(1.0, 1e-15),
                h[1],
                -h[2] * C64::new(0.0, 1.0),
            ],
        );
        let found = single.mapping(&h, &t).unwrap();
        assert_eq!(found.susceptances[(0, 0)], C64::new(0.0, 0.0));
        assert!(
            found.susceptances.norm() <= 10.0,
            "{}",
            found.susceptances.norm()
        );
        // Ports 1 and 2 are mapped exactly; port 0 misses by 2|h₀| (θ₀₀ = 1, not −1).
        let miss = 2.0 * h[0].norm() / t.norm();
        assert!(
            (found.residual - miss).abs() <= 1e-9 * miss,
            "{} {miss}",
            found.residual
        );
        // With no target power the residual is the absolute miss ‖Θ h‖ = ‖h‖.
        let zero = CMat::zeros(3, 1);
        let found = single.mapping(&h, &zero).unwrap();
        assert!(
            (found.residual - h.norm()).abs() <= 1e-9 * h.norm(),
            "{}",
            found.residual
        );
    }

    #[test]
    fn directions_are_susceptance_changes_on_the_graph() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let n = 5;
        let m = GraphConnected::new(Graph::band(n, 2).unwrap());
        assert_eq!(m.dim(), 5 + 4 + 3);
        assert_eq!(
            GraphConnected::new(Graph::path(n).unwrap()).dim(),
            2 * n - 1
        );
        // A direction is a real symmetric dX on the graph: its tangency error is what
        // lies off that (an imaginary part, an edge the band lacks).
        let x = gaussian_matrix(&mut rng, n, n);
        let mut xs = CMat::zeros(n, n);
        m.graph.restrict_into(&x, &mut xs);
        let theta = m.theta_of(&xs);
        let xi = m.random_tangent(&theta, &mut rng);
        assert_eq!(m.tangency_error(&theta, &xi), 0.0);
        let mut off = xi.clone();
        off[(0, 4)] += C64::new(0.3, 0.0);
        off[(4, 0)] += C64::new(0.3, 0.0);
        off[(1, 1)] += C64::new(0.0, 0.4);
        let e = m.tangency_error(&theta, &off);
        assert!((e - 0.34f64.sqrt()).abs() <= 1e-12, "{e}");
        // Its ambient form is dΘ = d/ds Θ(X + s dX): central differences, error O(h²).
        let h = 1e-5;
        let plus = m.theta_of(&(&xs + &xi * C64::new(h, 0.0)));
        let minus = m.theta_of(&(&xs - &xi * C64::new(h, 0.0)));
        let fd = (plus - minus) / C64::new(2.0 * h, 0.0);
        let dtheta = m.ambient_tangent(&theta, &xi);
        assert!(
            (&dtheta - &fd).norm() <= 1e-8 * fd.norm(),
            "{}",
            (&dtheta - &fd).norm()
        );
    }

    #[test]
    fn the_distance_to_the_network_is_the_susceptance_off_the_graph() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let n = 5;
        let path = GraphConnected::new(Graph::path(n).unwrap());
        // A reciprocal network on the complete graph, read on the path: unitary and
        // symmetric to rounding, its distance is ‖X off the path‖ / (1 + ‖X on it‖).
        let mut x = CMat::zeros(n, n);
        Graph::complete(n)
            .unwrap()
            .restrict_into(&gaussian_matrix(&mut rng, n, n), &mut x);
        let theta = GraphConnected::new(Graph::complete(n).unwrap()).theta_of(&x);
        let mut on = CMat::zeros(n, n);
        path.graph.restrict_into(&x, &mut on);
        let expected = (&x - &on).norm() / (1.0 + on.norm());
        let d = path.offmanifold(&theta);
        assert!(
            (d - expected).abs() <= 1e-10 * expected,
            "{d} vs {expected}"
        );
        // A matrix of the wrong shape is infinitely far, whichever side is wrong.
        for (r, c) in [(n, n - 1), (n - 1, n), (n + 1, n + 1)] {
            assert_eq!(
                path.offmanifold(&CMat::identity(r, c)),
                f64::INFINITY,
                "{r} × {c}"
            );
        }
    }

    #[test]
    fn the_transport_is_the_identity_on_susceptance_coordinates() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        let m = GraphConnected::new(Graph::stem(6, 2).unwrap());
        let (x, y) = (m.random_point(&mut rng), m.random_point(&mut rng));
        let (xi, eta) = (
            m.random_tangent(&x, &mut rng),
            m.random_tangent(&x, &mut rng),
        );
        let mut out = CMat::from_element(6, 6, C64::new(9.0, 9.0));
        m.transport_into(&y, &xi, &mut out);
        assert_eq!(out, xi);
        let inner = crate::linalg::inner(&xi, &eta);
        assert!(inner.abs() > 1e-3);
        assert_eq!(m.inner_transported(&y, &xi, &eta), inner);
    }

    #[test]
    fn the_path_mapping_refuses_what_no_lossless_network_does() {
        let field = |r: Result<CMat, ManifoldError>| match r {
            Err(ManifoldError::Invalid { field, .. }) => field,
            Ok(_) => "none",
            Err(_) => "other",
        };
        let h = [C64::new(1.0, 0.5), C64::new(-0.3, 0.8), C64::new(0.2, -1.1)];
        let t = [h[2] * C64::new(0.0, 1.0), h[0], -h[1]];
        assert_eq!(field(path_mapping(&h, &t)), "none");
        assert_eq!(field(path_mapping(&[], &[])), "t");
        assert_eq!(field(path_mapping(&h, &t[..2])), "t");
        // A shorter t of the same norm is refused too (for its length, not its norm).
        let same_norm = [
            t[0],
            C64::new((t[1].norm_sqr() + t[2].norm_sqr()).sqrt(), 0.0),
        ];
        assert_eq!(field(path_mapping(&h, &same_norm)), "t");
        // Norms that differ by 1e-6 (relative) are refused, by 1e-12 at scale 10⁶ read.
        let longer: Vec<C64> = t.iter().map(|z| z * (1.0 + 1e-6)).collect();
        assert_eq!(field(path_mapping(&h, &longer)), "t");
        let big: Vec<C64> = h.iter().map(|z| z * 1e3).collect();
        let close: Vec<C64> = t.iter().map(|z| z * (1e3 * (1.0 + 1e-12))).collect();
        assert_eq!(field(path_mapping(&big, &close)), "none");
        // No power, or an infinite one, is refused as t (not as a degenerate h).
        let zero = [C64::new(0.0, 0.0); 3];
        assert_eq!(field(path_mapping(&zero, &zero)), "t");
        let inf = [C64::new(f64::INFINITY, 0.0), h[1], h[2]];
        assert_eq!(field(path_mapping(&inf, &inf)), "t");
        // Neighbouring entries of h + t that are parallel leave the path's two unknowns
        // undetermined: exactly (a factor 2), or to rounding at scale 10³ (an angle of
        // 10⁻¹⁵, a determinant 10⁻¹⁵ of |u₀||u₁|, below the 10⁻¹⁴ cut).
        let a = C64::new(1e3, 1e3);
        let parallel = [a, a * 2.0, C64::new(0.5, -2.0)];
        assert_eq!(field(path_mapping(&parallel, &parallel)), "h");
        let nearly = [a, a * C64::from_polar(1.0, 1e-15), C64::new(0.5, -2.0)];
        assert_eq!(field(path_mapping(&nearly, &nearly)), "h");
        let apart = [a, a * C64::from_polar(1.0, 1e-3), C64::new(0.5, -2.0)];
        assert_eq!(field(path_mapping(&apart, &apart)), "none");
    }

    #[test]
    fn the_cayley_map_and_its_inverse_agree() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        for graph in [Graph::path(7).unwrap(), Graph::stem(7, 2).unwrap()] {
            let m = GraphConnected::new(graph);
            let theta = m.random_point(&mut rng);
            let x = m.susceptances_of(&theta);
            assert!((m.theta_of(&x) - &theta).norm() <= 1e-13);
            assert!(m.offmanifold(&theta) <= 1e-13);
            // The nearest point of a point is itself.
            assert!((m.nearest_point(&theta) - &theta).norm() <= 1e-12);
            // A full symmetric unitary is off a sparse graph's network.
            let full = crate::SymmetricUnitary::new(7).random_point(&mut rng);
            assert!(m.offmanifold(&full) > 1e-3);
            assert!(m.offmanifold(&m.nearest_point(&full)) <= 1e-12);
        }
    }
}
