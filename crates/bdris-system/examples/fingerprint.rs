//! A fingerprint of every scheme's result: the sum-rate and a hash of the design's bits,
//! on the cross-check instances (`tests/data/instance-20N.json`, seed 1) and on seeds
//! 1..=N of the default preset. Two builds that print the same lines give bit-identical
//! designs, which is how a refactor shows that it changed nothing:
//! `cargo run --release -p bdris-system --example fingerprint -- 20 > before.txt`;
//! `-- 20 sdr` fingerprints the SDR Stage-1 engine (the only engine before the SOCP one).

mod common;

use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::stage1::Stage1Engine;
use bdris_system::{AoSettings, Effort, Outcome};
use bdris_system::{Design, Instance};
use std::path::PathBuf;

/// FNV-1a over the bits of every number of the design.
fn design_hash(d: &Design) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for z in d.v0.iter().chain(d.v.iter().flat_map(|v| v.iter())) {
        eat(z.re);
        eat(z.im);
    }
    d.beta.iter().for_each(|&b| eat(b));
    for z in d.theta.iter() {
        eat(z.re);
        eat(z.im);
    }
    h
}

fn line(label: &str, inst: &Instance, scheme: Scheme, seed: u64, engine: Option<Stage1Engine>) {
    // `fast` is the solver before the effort levels: its results must not change.
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.seed = seed;
    if let Some(e) = engine {
        st.stage1.engine = e;
    }
    match solve_scheme(inst, scheme, &st)
        .expect("a valid instance")
        .outcome
    {
        Outcome::Solved(s) => println!(
            "{label} {} {:016x} {:.12} {:016x}",
            scheme.name(),
            s.evaluation.sum_rate_bps_hz.to_bits(),
            s.evaluation.sum_rate_bps_hz,
            design_hash(&s.design)
        ),
        Outcome::Infeasible(why) => {
            println!("{label} {} infeasible {}", scheme.name(), why.message)
        }
    }
}

fn main() {
    let n: u64 = common::arg(1, 20);
    let engine = std::env::args()
        .nth(2)
        .map(|e| e.parse::<Stage1Engine>().expect("socp or sdr"));
    let schemes = common::SCHEMES;
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    for k in [201, 202, 203] {
        let inst = Instance::load(data.join(format!("instance-{k}.json"))).expect("test data");
        for scheme in schemes {
            line(&format!("instance-{k}"), &inst, scheme, 1, engine);
        }
    }
    let s = common::default_scenario();
    for seed in 1..=n {
        let inst = s.realize(seed, 0).instance;
        for scheme in schemes {
            line(&format!("seed-{seed}"), &inst, scheme, seed, engine);
        }
    }
}
