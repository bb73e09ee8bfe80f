//! One convexified Stage-1 problem (the paper's P4 shape): M + 1 Hermitian K×K PSD
//! precoder matrices, 2M exponential cones (common and private rates as log2 of a sum
//! minus a linearized log2), the power budget and M QoS rows. Sizes K = 3, M = 4 (the
//! default scenario) and K = 8, M = 8. Data are O(1), as after the solver's scaling.

use bdris_convex::{Affine, C64, CMat, CVec, Log2Taylor, Model, Resolver, SolverSettings};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

fn cn(r: &mut rand_chacha::ChaCha8Rng) -> C64 {
    let u1 = ((r.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
    let u2 = (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    C64::from_polar((-u1.ln()).sqrt(), std::f64::consts::TAU * u2)
}

fn build(k: usize, m: usize, hh: &[CMat]) -> Model {
    let mut model = Model::new();
    let v: Vec<_> = (0..=m).map(|_| model.hermitian_psd(k)).collect();
    let t_common = model.scalar();
    let shares: Vec<_> = (0..m).map(|_| model.nonneg()).collect();
    let mut objective = Affine::from(t_common);
    let mut power = Affine::zero();
    for vi in &v {
        power += &vi.trace_identity();
    }
    model.constrain_le(power, 1.0).unwrap();
    // Expansion point: equal power on every stream.
    let p0 = 1.0 / (m as f64 + 1.0);
    for u in 0..m {
        // Common rate: log2(all streams + noise) − log2(private streams + noise).
        let mut all = Affine::constant(1.0);
        let mut private = Affine::constant(1.0);
        for (i, vi) in v.iter().enumerate() {
            vi.add_trace_to(&mut all, &hh[u], 1.0);
            if i > 0 {
                vi.add_trace_to(&mut private, &hh[u], 1.0);
            }
        }
        let lin = Log2Taylor::at(1.0 + m as f64 * p0 * hh[u].trace().re / k as f64).unwrap();
        let tc = model.scalar();
        model.constrain_log2(tc, all).unwrap();
        model
            .constrain_le(
                Affine::from(t_common),
                Affine::from(tc) - lin.bound(&private),
            )
            .unwrap();
        // Private rate of user u.
        let mut own = Affine::constant(1.0);
        let mut others = Affine::constant(1.0);
        for (i, vi) in v.iter().enumerate().skip(1) {
            vi.add_trace_to(&mut own, &hh[u], 1.0);
            if i != u + 1 {
                vi.add_trace_to(&mut others, &hh[u], 1.0);
            }
        }
        let lin =
            Log2Taylor::at(1.0 + (m as f64 - 1.0) * p0 * hh[u].trace().re / k as f64).unwrap();
        let tp = model.scalar();
        model.constrain_log2(tp, own).unwrap();
        let rate = Affine::from(tp) - lin.bound(&others);
        model.constrain_ge(rate.clone() + shares[u], 0.1).unwrap();
        objective = objective + rate;
    }
    let mut total_shares = Affine::zero();
    for s in &shares {
        total_shares = total_shares + *s;
    }
    model.constrain_le(total_shares, t_common).unwrap();
    model.maximize(objective).unwrap();
    model
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("stage1_sdp");
    g.sample_size(20);
    for (k, m) in [(3usize, 4usize), (8, 8)] {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let hh: Vec<CMat> = (0..m)
            .map(|_| {
                let h = CVec::from_fn(k, |_, _| cn(&mut r) * 3.0);
                &h * h.adjoint()
            })
            .collect();
        let settings = SolverSettings::default();
        let sol = build(k, m, &hh)
            .solve(&settings)
            .expect("benchmark problem solves");
        eprintln!(
            "K = {k}, M = {m}: objective {:.4}, {} iterations",
            sol.objective, sol.iterations
        );
        g.bench_with_input(
            BenchmarkId::new("build_and_solve", format!("K{k}_M{m}")),
            &hh,
            |b, hh| b.iter(|| black_box(build(k, m, hh).solve(&settings).unwrap().objective)),
        );
        // An SCA iteration after the first: same structure, so the Resolver skips setup.
        let mut resolver = Resolver::new(settings.clone());
        g.bench_with_input(
            BenchmarkId::new("build_and_resolve", format!("K{k}_M{m}")),
            &hh,
            |b, hh| b.iter(|| black_box(resolver.solve(&build(k, m, hh)).unwrap().objective)),
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
