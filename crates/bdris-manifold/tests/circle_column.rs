//! The complex circle stored as columns ([`ComplexCircle::column`]) against its matrix
//! form: the same operations on the same entries, so the same CG iterates to the bit.

mod common;
use bdris_manifold::*;
use common::*;

/// −|f + Σ_l c_l θ_l|² in either layout (θ_l at `at(l)` of the column-major storage),
/// Euclidean gradient −2 s conj(c_l) at the same positions.
fn alignment(f: C64, c: Vec<C64>, column: bool) -> impl Problem {
    let n = c.len();
    let at = move |l: usize| if column { l } else { l * (n + 1) };
    FnProblem::new(move |x: &CMat, grad: Option<&mut CMat>| {
        let s = f + (0..n).map(|l| c[l] * x.as_slice()[at(l)]).sum::<C64>();
        if let Some(g) = grad {
            g.fill(C64::new(0.0, 0.0));
            for (l, cl) in c.iter().enumerate() {
                g.as_mut_slice()[at(l)] = -2.0 * s * cl.conj();
            }
        }
        -s.norm_sqr()
    })
}

#[test]
fn the_column_form_takes_the_matrix_forms_cg_steps() {
    for n in [1, 7, 40] {
        let mut r = rng(31 + n as u64);
        let f = complex_normal(&mut r);
        let c: Vec<C64> = (0..n)
            .map(|_| complex_normal(&mut r) * complex_normal(&mut r))
            .collect();
        let (dm, cm) = (ComplexCircle::new(n), ComplexCircle::column(n));
        // Both draw n phases from the stream in the same order.
        let x_col = cm.random_point(&mut rng(5));
        let x_diag = dm.random_point(&mut rng(5));
        assert_eq!(x_col.column(0), x_diag.diagonal());
        let cg = ConjugateGradient::default().settings(Settings::default().max_iters(60));
        let a = cg
            .solve(&cm, &mut alignment(f, c.clone(), true), x_col)
            .unwrap();
        let b = cg
            .solve(&dm, &mut alignment(f, c.clone(), false), x_diag)
            .unwrap();
        assert_eq!(a.iterations, b.iterations, "n = {n}");
        assert_eq!(a.cost.to_bits(), b.cost.to_bits(), "n = {n}");
        assert_eq!(a.x.column(0), b.x.diagonal(), "n = {n}");
        // And it solved the problem: the aligned optimum (|f| + Σ|c_l|)².
        let optimum = (f.norm() + c.iter().map(|z| z.norm()).sum::<f64>()).powi(2);
        assert!((optimum + a.cost) / optimum < 1e-8, "n = {n}: {}", a.cost);
    }
}

#[test]
fn column_points_tangents_and_retractions() {
    let n = 9;
    let m = ComplexCircle::column(n);
    assert_eq!((m.shape(), m.dim()), ((n, 1), n));
    let mut r = rng(77);
    let x = m.random_point(&mut r);
    assert!(m.offmanifold(&x) < 1e-15);
    let xi = m.random_tangent(&x, &mut r);
    // Tangent: Re(conj(θ_l) ξ_l) = 0 for every l, unit norm.
    for l in 0..n {
        assert!((x[l].conj() * xi[l]).re.abs() < 1e-15);
    }
    assert!((m.norm(&x, &xi) - 1.0).abs() < 1e-14);
    // The projection is idempotent.
    let z = CMat::from_fn(n, 1, |_, _| complex_normal(&mut r));
    let p = m.project(&x, &z);
    assert!((m.project(&x, &p) - &p).norm() < 1e-14);
    for t in [0.0, 0.3, 10.0] {
        let y = m.retract(&x, &xi, t);
        assert!(m.offmanifold(&y) < 1e-14, "t = {t}");
        assert_eq!(m.curve(&x, &xi).at(t), y);
    }
    // A column has no product θ·B for a cost through it.
    let mut curve = m.curve(&x, &xi);
    assert!(!curve.prepare_product(&CMat::zeros(n, 2)));
    // A non-unit entry, and a matrix-form point, are rejected.
    let mut bad = x.clone();
    bad[3] *= C64::new(1.5, 0.0);
    assert!(m.check_point(&bad, 1e-8).is_err());
    let square = CMat::from_diagonal(&x.column(0));
    assert!(matches!(
        m.check_point(&square, 1e-8),
        Err(ManifoldError::Shape { .. })
    ));
    assert!(ComplexCircle::try_column(0).is_err());
    // The nearest point rescales each entry; a zero entry becomes 1.
    let mut a = z.clone();
    a[0] = C64::new(0.0, 0.0);
    let near = m.nearest_point(&a);
    assert_eq!(near[0], C64::new(1.0, 0.0));
    assert!((near[1] - z[1] / z[1].norm()).norm() < 1e-15);
}

#[test]
fn the_gradient_check_passes_on_the_column_form_and_fails_on_a_wrong_gradient() {
    let n = 12;
    let mut r = rng(12);
    let f = complex_normal(&mut r);
    let c: Vec<C64> = (0..n).map(|_| complex_normal(&mut r)).collect();
    let m = ComplexCircle::column(n);
    let x = m.random_point(&mut r);
    let ok = check_gradient(&m, &mut alignment(f, c.clone(), true), &x, &mut r);
    assert!(ok.passed, "slope {}", ok.slope);
    // The gradient at the matrix form's positions is wrong for a column.
    let c2 = c.clone();
    let mut wrong = FnProblem::new(move |x: &CMat, grad: Option<&mut CMat>| {
        let s = f + (0..n).map(|l| c2[l] * x[l]).sum::<C64>();
        if let Some(g) = grad {
            for (l, cl) in c2.iter().enumerate() {
                g[l] = -2.0 * s * cl;
            }
        }
        -s.norm_sqr()
    });
    assert!(!check_gradient(&m, &mut wrong, &x, &mut r).passed);
}

/// The factored gradient overwrites its output in both layouts: in the matrix form the
/// off-diagonal entries of a reused buffer are zeroed, as `project` leaves them.
#[test]
fn the_factored_gradient_overwrites_a_used_buffer() {
    let (n, k) = (5, 2);
    let mut r = rng(19);
    let a = CMat::from_fn(n, k, |_, _| complex_normal(&mut r));
    let b = CMat::from_fn(n, k, |_, _| complex_normal(&mut r));
    for m in [ComplexCircle::new(n), ComplexCircle::column(n)] {
        let x = m.random_point(&mut r);
        let (rows, cols) = m.shape();
        let mut out = CMat::from_element(rows, cols, C64::new(3.0, -1.0));
        m.factored_rgrad_into(&x, &a, &b, &mut out);
        // Only the entries the layout stores enter: the diagonal of A·Bᴴ (its column in
        // the column form).
        let mut z = CMat::zeros(rows, cols);
        let ab = &a * b.adjoint();
        for l in 0..n {
            z[if cols == 1 { (l, 0) } else { (l, l) }] = ab[(l, l)];
        }
        let expected = m.project(&x, &z);
        assert!((&out - &expected).norm() <= 1e-14, "shape {:?}", m.shape());
    }
}

/// In the column form, entries beyond the n that a point holds count as entries that
/// must be zero: a 3 × 2 matrix with a unit first column is off by its second column's
/// norm.
#[test]
fn a_column_points_extra_entries_count_as_off_the_manifold() {
    let m = ComplexCircle::column(3);
    let mut x = CMat::from_element(3, 2, C64::new(0.0, 0.0));
    for l in 0..3 {
        x[(l, 0)] = C64::from_polar(1.0, l as f64);
    }
    assert!(m.offmanifold(&x) <= 1e-15);
    x[(0, 1)] = C64::new(2.0, 0.0);
    let off = m.offmanifold(&x);
    assert!((off - 2.0).abs() <= 1e-15, "{off}");
}

/// An entry that the step takes exactly to 0 has no phase: it keeps the old one (not
/// 0/0), in both layouts and on the curve.
#[test]
fn an_entry_stepped_to_zero_keeps_its_phase() {
    let x = CMat::from_column_slice(2, 1, &[C64::new(0.6, 0.8), C64::new(0.0, 1.0)]);
    let xi = CMat::from_column_slice(2, 1, &[C64::new(-1.2, -1.6), C64::new(0.5, 0.0)]);
    let m = ComplexCircle::column(2);
    let y = m.retract(&x, &xi, 0.5);
    assert_eq!(y[0], x[0]);
    assert!((y[1] - C64::new(0.25, 1.0) / C64::new(0.25, 1.0).norm()).norm() <= 1e-15);
    assert_eq!(m.curve(&x, &xi).at(0.5), y);
    let d = ComplexCircle::new(2);
    let (xd, xid) = (
        CMat::from_diagonal(&x.column(0)),
        CMat::from_diagonal(&xi.column(0)),
    );
    assert_eq!(d.retract(&xd, &xid, 0.5).diagonal(), y.column(0));
}
