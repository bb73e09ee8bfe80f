//! How close the graph-connected networks come to the reciprocal fully-connected design
//! (docs/schemes.md): per seed, the reciprocal design's sum-rate, then for each graph
//! family the sum-rate of the reciprocal design copied onto it
//! (`starts::mapped_start`: the same precoders and ratios, `!` when the copy violates a
//! constraint), the copy's relative residual, the family's own solve (which starts from
//! the copy among others), the start that won and its time.
//! `cargo run --release -p bdris-system --example graph_starts -- LAST L FIRST` (seeds
//! FIRST..=LAST of the default preset with L elements; defaults 4, 32, 1).

mod common;

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::starts::mapped_start;
use bdris_system::{AoSettings, Outcome, evaluate};

fn main() {
    let last: u64 = common::arg(1, 4);
    let l: usize = common::arg(2, 32);
    let first: u64 = common::arg(3, 1);
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.set("ris_elements", &l.to_string())
        .expect("ris_elements is a field");
    let sc = cfg.validate().expect("the default preset at any L");
    let schemes = [
        Scheme::Forest(4),
        Scheme::Tree,
        Scheme::Band(2),
        Scheme::Stem(3),
        Scheme::Band(5),
        Scheme::Stem(5),
    ];
    for seed in first..=last {
        let inst = sc.realize(seed, 0).instance;
        let mut st = AoSettings::default();
        st.seed = seed;
        let Outcome::Solved(rec) = solve_scheme(&inst, Scheme::Reciprocal, &st)
            .expect("a valid instance")
            .outcome
        else {
            println!("seed {seed}: reciprocal infeasible");
            continue;
        };
        print!(
            "seed {seed} reciprocal {:.3}",
            rec.evaluation.sum_rate_bps_hz
        );
        for scheme in schemes {
            let arch = scheme.architecture().expect("a surface scheme");
            let Some((copy, residual)) =
                mapped_start(&inst, arch, &rec.design).expect("a valid architecture")
            else {
                continue;
            };
            let ev = evaluate(&inst, &copy).expect("a valid design");
            let t0 = std::time::Instant::now();
            let own = solve_scheme(&inst, scheme, &st)
                .expect("a valid instance")
                .outcome;
            let (rate, won) = match &own {
                Outcome::Solved(s) => (s.evaluation.sum_rate_bps_hz, s.start.to_string()),
                Outcome::Infeasible(_) => (f64::NAN, "-".into()),
            };
            print!(
                " | {} copy {:.3}{} ({residual:.0e}) solve {rate:.3} [{won}, {:.2} s]",
                scheme.name(),
                ev.sum_rate_bps_hz,
                if ev.feasible { "" } else { "!" },
                t0.elapsed().as_secs_f64()
            );
        }
        println!();
    }
}
