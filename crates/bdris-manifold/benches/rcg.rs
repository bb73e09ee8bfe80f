//! One RCG iteration and a full single-user solve on U(n), n = 16 … 256 (the full solve
//! also with the problem's structure declared, on `UnitaryLie`).
//!
//! The single-user cost is −|f + gᴴ Θ h|² (its maximum (|f| + ‖g‖‖h‖)² is known), the
//! Stage-3 shape of the paper with one user.

use bdris_manifold::{
    C64, CMat, ConjugateGradient, Manifold, Problem, ProductForm, Retraction, Unitary, UnitaryLie,
    complex_normal,
};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Duration;

struct SingleUser {
    f: C64,
    g: DVector<C64>,
    h: DVector<C64>,
    th: DVector<C64>,
    /// h as an n × 1 matrix when the problem declares its structure (the cost depends on
    /// Θ only through Θh): `Problem::right_factor`.
    factor: Option<CMat>,
}

impl Problem for SingleUser {
    fn cost(&mut self, x: &CMat) -> f64 {
        self.th
            .gemv(C64::new(1.0, 0.0), x, &self.h, C64::new(0.0, 0.0));
        -(self.f + self.g.dotc(&self.th)).norm_sqr()
    }
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
        let c = self.cost(x);
        let s = self.f + self.g.dotc(&self.th);
        egrad.gerc(
            C64::new(-2.0, 0.0) * s,
            &self.g,
            &self.h,
            C64::new(0.0, 0.0),
        );
        c
    }
    fn product_form(&mut self) -> Option<&mut dyn ProductForm> {
        self.factor
            .is_some()
            .then_some(self as &mut dyn ProductForm)
    }
}

impl ProductForm for SingleUser {
    fn right_factor(&self) -> &CMat {
        self.factor.as_ref().expect("declared with a factor")
    }
    fn cost_of_product(&mut self, xb: &CMat) -> f64 {
        -(self.f + self.g.dotc(&xb.column(0))).norm_sqr()
    }
    fn cost_and_gradient_factor(&mut self, x: &CMat, a: &mut CMat) -> f64 {
        let c = self.cost(x);
        let s = self.f + self.g.dotc(&self.th);
        a.set_column(0, &(&self.g * (s * -2.0)));
        c
    }
}

fn problem(n: usize, seed: u64) -> (SingleUser, ChaCha8Rng) {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let f = complex_normal(&mut r);
    let g = DVector::from_fn(n, |_, _| complex_normal(&mut r));
    let h = DVector::from_fn(n, |_, _| complex_normal(&mut r));
    (
        SingleUser {
            f,
            g,
            h,
            th: DVector::zeros(n),
            factor: None,
        },
        r,
    )
}

fn bench(c: &mut Criterion) {
    let mut it = c.benchmark_group("rcg_iteration");
    it.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for n in [16usize, 32, 64, 128, 256] {
        for (name, retr) in [("polar", Retraction::Polar), ("qr", Retraction::Qr)] {
            let (mut p, mut r) = problem(n, 1);
            let m = Unitary::try_new(n, retr).unwrap();
            let x = m.random_point(&mut r);
            let (mut eg, mut rg) = (CMat::zeros(n, n), CMat::zeros(n, n));
            it.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    // cost + gradient, projection, one retraction and its cost: one CG
                    // iteration whose line search accepts the first trial.
                    let f = p.cost_and_gradient(&x, &mut eg);
                    m.egrad_to_rgrad_into(&x, &eg, &mut rg);
                    let y = m.retract(&x, &rg, -1e-3);
                    black_box((f, p.cost(&y)))
                })
            });
        }
    }
    it.finish();

    let mut solve = c.benchmark_group("single_user_solve");
    solve
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    for n in [16usize, 32, 64, 128, 256] {
        let (mut p, mut r) = problem(n, 2);
        let bound = (p.f.norm() + p.g.norm() * p.h.norm()).powi(2);
        let m = Unitary::new(n);
        let x0 = m.random_point(&mut r);
        let mut settings = bdris_manifold::Settings::default();
        settings.grad_tol = 1e-6 * bound;
        settings.record_history = false;
        let cg = ConjugateGradient::new(settings, Default::default());
        solve.bench_with_input(BenchmarkId::new("polar", n), &n, |b, _| {
            b.iter(|| black_box(cg.solve(&m, &mut p, x0.clone()).unwrap().cost))
        });
        // The same problem declaring its structure, on U(n) with Lie-algebra tangents:
        // trials and gradients without n × n products, transport for free.
        p.factor = Some(CMat::from_column_slice(n, 1, p.h.as_slice()));
        let lie = UnitaryLie::new(n);
        solve.bench_with_input(BenchmarkId::new("lie_factored", n), &n, |b, _| {
            b.iter(|| black_box(cg.solve(&lie, &mut p, x0.clone()).unwrap().cost))
        });
    }
    solve.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
