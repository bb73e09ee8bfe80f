//! Second-order cones and complex vector variables: known answers.

use bdris_convex::{Affine, C64, CVec, ConvexError, Model, Resolver, SolverSettings};

fn g() -> CVec {
    CVec::from_vec(vec![
        C64::new(1.0, 2.0),
        C64::new(-0.5, 0.25),
        C64::new(0.0, -3.0),
    ])
}

/// max Re(gᴴx) and max Im(gᴴx) over ‖x‖ ≤ 1 are ‖g‖, at x = g/‖g‖ and x = j g/‖g‖
/// (Cauchy–Schwarz): checks the sign conventions of `inner` and `cvec`.
#[test]
fn cauchy_schwarz_fixes_the_conventions_of_inner_products() {
    let g = g();
    for imaginary in [false, true] {
        let mut m = Model::new();
        let x = m.complex_vector(3);
        let t = m.scalar();
        let mut coords = Vec::new();
        x.coordinates(1.0, &mut coords);
        m.constrain_soc(t, coords).unwrap();
        m.constrain_le(t, 1.0).unwrap();
        let (re, im) = x.inner(&g);
        m.maximize(if imaginary { im } else { re }).unwrap();
        let sol = m.solve(&SolverSettings::default()).unwrap();
        assert!((sol.objective - g.norm()).abs() < 1e-7, "{}", sol.objective);
        let phase = if imaginary {
            C64::new(0.0, 1.0)
        } else {
            C64::new(1.0, 0.0)
        };
        let want = &g * (phase / C64::new(g.norm(), 0.0));
        assert!((sol.cvec(&x) - want).norm() < 1e-6);
        // gᴴx at the solution, computed by nalgebra, agrees with the model's value.
        let z = g.dotc(&sol.cvec(&x));
        assert!((if imaginary { z.im } else { z.re } - sol.objective).abs() < 1e-9);
        assert!((re_only(&g, &sol.cvec(&x)) - z.re).abs() < 1e-12);
    }
}

fn re_only(g: &CVec, x: &CVec) -> f64 {
    let mut m = Model::new();
    let v = m.complex_vector(g.len());
    // Pin v = x and read Re(gᴴv) back through the model.
    for i in 0..g.len() {
        m.constrain_eq(v.re(i), x[i].re).unwrap();
        m.constrain_eq(v.im(i), x[i].im).unwrap();
    }
    m.minimize(v.re_inner(g)).unwrap();
    m.solve(&SolverSettings::default()).unwrap().objective
}

/// Complex least squares: min ‖a x − b‖² over a scalar x ∈ ℂ is attained at
/// x = aᴴb / ‖a‖² with value ‖b‖² − |aᴴb|²/‖a‖², through `constrain_sum_squares_le`.
#[test]
fn least_squares_through_the_rotated_cone() {
    let a = g();
    let b = CVec::from_vec(vec![
        C64::new(0.3, -1.0),
        C64::new(2.0, 0.0),
        C64::new(-1.0, 1.5),
    ]);
    let mut m = Model::new();
    let x = m.complex_vector(1);
    let u = m.scalar();
    let mut res = Vec::new();
    for i in 0..3 {
        // (a_i x − b_i) with a_i x = (ar xr − ai xi) + j(ar xi + ai xr).
        let (ar, ai) = (a[i].re, a[i].im);
        res.push(Affine::term(x.re(0), ar) + Affine::term(x.im(0), -ai) - b[i].re);
        res.push(Affine::term(x.im(0), ar) + Affine::term(x.re(0), ai) - b[i].im);
    }
    m.constrain_sum_squares_le(res, u).unwrap();
    m.minimize(u).unwrap();
    let sol = m.solve(&SolverSettings::default()).unwrap();
    let ab = a.dotc(&b);
    let want = b.norm_squared() - ab.norm_sqr() / a.norm_squared();
    assert!(
        (sol.objective - want).abs() < 1e-6,
        "{} vs {want}",
        sol.objective
    );
    let xs = sol.cvec(&x)[0];
    assert!((xs - ab / C64::new(a.norm_squared(), 0.0)).norm() < 1e-5);
}

/// A cone over an empty vector is t ≥ 0; sizes that do not match are errors naming the
/// cone, not panics.
#[test]
fn degenerate_and_malformed_cones() {
    let mut m = Model::new();
    let t = m.scalar();
    m.constrain_soc(t, Vec::new()).unwrap();
    m.minimize(t).unwrap();
    let sol = m.solve(&SolverSettings::default()).unwrap();
    assert!(sol.value(t).abs() < 1e-7);

    let mut m = Model::new();
    let x = m.complex_vector(2);
    let (re, _) = x.inner(&g());
    let err = m.constrain_soc(1.0, vec![re]).unwrap_err();
    assert!(
        matches!(&err, ConvexError::InvalidModel(msg) if msg.contains("second-order cone 0") && msg.contains("length 3")),
        "{err}"
    );
    let err = m
        .constrain_soc(Affine::constant(f64::NAN), Vec::new())
        .unwrap_err();
    assert!(err.to_string().contains("not finite"), "{err}");
}

/// SOC models of one structure share one Clarabel setup in a [`Resolver`], with the
/// answers of fresh solves: max Re(gᴴx) over ‖x‖ ≤ r for r = 1, 2, 3.
#[test]
fn a_resolver_keeps_the_setup_of_cone_models() {
    let g = g();
    let mut r = Resolver::new(SolverSettings::default());
    for radius in [1.0, 2.0, 3.0] {
        let mut m = Model::new();
        let x = m.complex_vector(3);
        let mut coords = Vec::new();
        x.coordinates(1.0 / radius, &mut coords);
        m.constrain_sum_squares_le(coords, 1.0).unwrap();
        m.maximize(x.re_inner(&g)).unwrap();
        let sol = r.solve(&m).unwrap();
        assert!((sol.objective - radius * g.norm()).abs() < 1e-6 * radius);
    }
    assert_eq!((r.setups(), r.solves()), (1, 3));
}
