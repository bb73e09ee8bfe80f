//! Each stage and full AO solves: default size (K = 3, M = 4, L = 30) and L = 64, 128,
//! 256 (about 2 s per solve at the two largest); per seed; the surfaces beyond the paper
//! at L = 64.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_manifold::{ConjugateGradient, Settings, Unitary};
use bdris_system::CVec;
use bdris_system::ao::initial_design;
use bdris_system::eval::effective_channels;
use bdris_system::stage1::{Stage1Engine, Stage1Goal, Stage1Input, Stage1Settings, stage1};
use bdris_system::stage2::optimal_beta;
use bdris_system::stage3::{BetaMode, ThetaCost};
use bdris_system::{AoSettings, Effort, solve};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use std::hint::black_box;
use std::time::Duration;

fn instance(l: usize) -> bdris_channel::Instance {
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.ris_elements = l;
    c.validate().unwrap().realize(1, 0).instance
}

fn stages(c: &mut Criterion) {
    let inst = instance(30);
    let cx = &bdris_system::Context::new(&inst).unwrap();
    let mut d = initial_design(&inst, nalgebra::DMatrix::identity(30, 30));
    let h = effective_channels(&inst, &d.theta);
    let streams: Vec<CVec> = std::iter::once(d.v0.clone())
        .chain(d.v.iter().cloned())
        .collect();
    d.beta = optimal_beta(cx, &h, &streams.iter().collect::<Vec<_>>()).unwrap();
    let mut g = c.benchmark_group("stages_default");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    // One Stage-1 call from the initial design, per engine at its default settings.
    for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
        let mut settings = Stage1Settings::default();
        settings.engine = engine;
        g.bench_function(format!("stage1_{engine}"), |b| {
            b.iter(|| {
                let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(1);
                let out = stage1(
                    &Stage1Input {
                        cx,
                        h: &h,
                        streams: &streams,
                        beta: &d.beta,
                        goal: Stage1Goal::SumRate,
                    },
                    &settings,
                    &mut rng,
                )
                .unwrap();
                black_box((out.sdp_solves, out.socp_solves))
            })
        });
    }
    g.bench_function("stage2", |b| {
        b.iter(|| black_box(optimal_beta(cx, &h, &streams.iter().collect::<Vec<_>>()).unwrap()))
    });
    g.bench_function("stage3_100_cg_iterations", |b| {
        b.iter(|| {
            let mut cost = ThetaCost::new(cx, &streams, &d.beta, BetaMode::Implicit);
            let mut s = Settings::default();
            s.max_iters = 100;
            s.grad_tol = 1e-8;
            s.record_history = false;
            let r = ConjugateGradient::new(s, Default::default()).solve(
                &Unitary::new(30),
                &mut cost,
                d.theta.clone(),
            );
            black_box(r.unwrap().cost)
        })
    });
    g.finish();

    let mut g = c.benchmark_group("full_solve");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let sizes: &[usize] = &[30, 64, 128, 256];
    for &l in sizes {
        let inst = instance(l);
        g.bench_with_input(BenchmarkId::from_parameter(l), &inst, |b, inst| {
            b.iter(|| {
                black_box(matches!(
                    // One start, implicit β: the solver docs/benchmarks.md times.
                    solve(inst, &AoSettings::with_effort(Effort::Fast)).unwrap(),
                    bdris_system::Outcome::Solved(_)
                ))
            })
        });
    }
    g.finish();
}

/// One benchmark per seed (1–20) of the default preset and per effort: criterion's
/// medians over the 20 ids are the distribution a figure run pays, not one instance.
/// `cargo bench -p bdris-system --bench solve -- seeds`
fn seeds(c: &mut Criterion) {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    for (name, effort) in [("fast", Effort::Fast), ("default", Effort::Default)] {
        let mut g = c.benchmark_group(format!("seeds_{name}"));
        g.sample_size(10).measurement_time(Duration::from_secs(3));
        for seed in 1..=20u64 {
            let inst = s.realize(seed, 0).instance;
            let mut st = AoSettings::with_effort(effort);
            st.seed = seed;
            g.bench_with_input(BenchmarkId::from_parameter(seed), &inst, |b, inst| {
                b.iter(|| {
                    black_box(matches!(
                        solve(inst, &st).unwrap(),
                        bdris_system::Outcome::Solved(_)
                    ))
                })
            });
        }
        g.finish();
    }
}

/// The channel seeds of the `surfaces_l64` group.
const SURFACE_SEEDS: std::ops::RangeInclusive<u64> = 1..=5;

/// The surfaces beyond the paper at L = 64 against the fully-connected one, one
/// benchmark per scheme and seed of [`SURFACE_SEEDS`], default effort (a graph solve
/// includes the reciprocal solve it copies from). Results: docs/benchmarks.md.
/// `cargo bench -p bdris-system --bench solve -- surfaces_l64`
fn surfaces(c: &mut Criterion) {
    use bdris_system::schemes::{Scheme, solve_scheme};
    let mut g = c.benchmark_group("surfaces_l64");
    // Whole solves: ten samples of one solve each (flat sampling), not criterion's
    // linear 1 + 2 + … + 10 solves per benchmark.
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .sampling_mode(criterion::SamplingMode::Flat);
    for scheme in [
        Scheme::Proposed,
        Scheme::Reciprocal,
        Scheme::Tree,
        Scheme::Band(2),
        Scheme::Band(5),
    ] {
        for seed in SURFACE_SEEDS {
            let mut cfg = ScenarioConfig::preset(Preset::Default);
            cfg.ris_elements = 64;
            let inst = cfg.validate().unwrap().realize(seed, 0).instance;
            let mut st = AoSettings::with_effort(Effort::Default);
            st.seed = seed;
            let id = BenchmarkId::new(scheme.name(), seed);
            g.bench_with_input(id, &inst, |b, inst| {
                b.iter(|| {
                    black_box(matches!(
                        solve_scheme(inst, scheme, &st).unwrap().outcome,
                        bdris_system::Outcome::Solved(_)
                    ))
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, stages, seeds, surfaces);
criterion_main!(benches);
