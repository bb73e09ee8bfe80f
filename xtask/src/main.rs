//! `cargo xtask …`: the bootstrap of the bdris workspace.
//!
//! It uses only `std`, so it builds on a machine that has nothing but a Rust toolchain.
//! Before anything that links Clarabel it makes sure the system BLAS/LAPACK that
//! Clarabel's SDP cones need is present (installing Debian's `libopenblas-dev` when it
//! runs as root on a Debian-like system), then hands over to cargo:
//!
//! - `cargo xtask test [ARGS…]`: the whole test suite (release profile, shared with the
//!   `bdris` binary so the solver is built once);
//! - `cargo xtask ci`: `cargo fmt --check`, clippy with `-D warnings`, the docs with
//!   warnings as errors, the tests, the benches built, every example run once small (each
//!   step timed);
//! - `cargo xtask blas`: only the BLAS check / install;
//! - `cargo xtask python [--wheel]`: the Python module (`crates/bdris-py`) built and its
//!   pytest suite run in a throwaway venv (numpy and pytest from PyPI);
//! - anything else, e.g. `cargo xtask solve …`, `cargo xtask channel --seed 1`: the `bdris`
//!   binary of `crates/bdris-cli`, in release mode, with the same arguments.

use std::env;
use std::path::Path;
use std::process::{Command, ExitCode};

const BLAS_PACKAGE: &str = "libopenblas-dev";

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    let Some(first) = args.first().map(String::as_str) else {
        eprintln!("{}", usage());
        return ExitCode::from(1);
    };
    match first {
        "-h" | "--help" | "help" => {
            println!("{}", usage());
            ExitCode::SUCCESS
        }
        "blas" => to_exit(ensure_blas().map(|()| report_blas())),
        "test" => to_exit(ensure_blas().and_then(|()| run_tests(&args[1..]))),
        "ci" => to_exit(ensure_blas().and_then(|()| ci())),
        "python" => to_exit(ensure_blas().and_then(|()| python(&args[1..]))),
        "mutants" => to_exit(ensure_blas().and_then(|()| mutants(&args[1..]))),
        _ => to_exit(ensure_blas().and_then(|()| run_bdris(&args))),
    }
}

fn usage() -> String {
    "usage: cargo xtask <command> [args…]\n\n\
     commands:\n  \
       test [ARGS…]   run the whole test suite (extra ARGS go to `cargo test`)\n  \
       ci             fmt, clippy, docs, tests, benches built, examples run (timed)\n  \
       blas           check (and install if possible) the system BLAS only\n  \
       python [--wheel]  build the Python module and run its tests in a throwaway venv\n                 \
                      (--wheel: build the wheel with maturin and test the installed wheel)\n  \
       mutants [PATH…] [-- OPTIONS] mutation testing (cargo-mutants) of PATH, or of every\n                 \
                      file that computes results; judged by the tests of the file's package\n                 \
                      (OPTIONS go to cargo mutants: `--re NAME`, `-- --lib --test T`)\n  \
       <other>        run the `bdris` binary with these arguments, e.g.\n                 \
                      `cargo xtask channel --seed 1`, `cargo xtask solve --help`"
        .to_string()
}

/// An exit code from a step: `Err` carries the code to exit with (the message was printed).
type Step = Result<(), u8>;

fn to_exit(step: Step) -> ExitCode {
    match step {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => ExitCode::from(code),
    }
}

fn cargo() -> Command {
    Command::new(env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// Runs a command, echoing it; maps failure to the command's exit code (1 if unknown).
fn run(label: &str, cmd: &mut Command) -> Step {
    eprintln!("xtask: {label}");
    succeeded(label, cmd.status())
}

/// [`run`] keeping the command's stdout (stderr still goes to the terminal).
fn run_capturing(label: &str, cmd: &mut Command) -> Result<Vec<u8>, u8> {
    eprintln!("xtask: {label}");
    match cmd.stderr(std::process::Stdio::inherit()).output() {
        Ok(o) => succeeded(label, Ok(o.status)).map(|()| o.stdout),
        Err(e) => succeeded(label, Err(e)).map(|()| Vec::new()),
    }
}

/// A command's exit status as a step's result: its exit code (1 if unknown) on failure,
/// with a message naming `label`.
fn succeeded(label: &str, status: std::io::Result<std::process::ExitStatus>) -> Result<(), u8> {
    match status {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => {
            let code = s.code().unwrap_or(1).clamp(1, 255) as u8;
            eprintln!("xtask: `{label}` failed (exit status {code})");
            Err(code)
        }
        Err(e) => {
            eprintln!("xtask: could not start `{label}`: {e}");
            Err(1)
        }
    }
}

fn run_tests(extra: &[String]) -> Step {
    run(
        "cargo test --workspace --release",
        seeded(
            cargo()
                .args(["test", "--workspace", "--release"])
                .args(extra),
        ),
    )
}

/// The property tests draw the same cases on every run (proptest's `PROPTEST_RNG_SEED`,
/// unless the caller set one): a test run is repeatable, and a failure is a regression,
/// not a new draw. Set `PROPTEST_RNG_SEED` yourself to explore other cases.
fn seeded(cmd: &mut Command) -> &mut Command {
    if env::var_os("PROPTEST_RNG_SEED").is_none() {
        cmd.env("PROPTEST_RNG_SEED", "1");
    }
    cmd
}

/// Every example once with small arguments, so the commands in the docs' tables keep
/// working: (example, arguments); bdris-manifold's first, then bdris-system's.
const EXAMPLES: &[(&str, &[&str])] = &[
    ("single_user", &["8"]),
    ("procrustes", &["4"]),
    ("top_eigenspace", &["8", "2"]),
    ("phase_alignment", &["8"]),
    ("block_procrustes", &[]),
    ("solve_one", &["2"]),
    ("schemes_table", &["1"]),
    ("beta_modes", &["1"]),
    ("sca_tolerance", &["1"]),
    ("robustness_table", &["1", "0.05"]),
    ("fingerprint", &["1"]),
    ("quality", &["1"]),
    ("speed_study", &["1"]),
    ("trace_study", &["1"]),
    ("effort_study", &["1"]),
    ("engines", &["2", "30", "cov", "20"]),
    ("graph_starts", &["1", "16"]),
];

/// A CI step, timed: its label and time are printed when it ends.
fn timed(label: &str, cmd: &mut Command, times: &mut Vec<(String, f64)>) -> Step {
    let t0 = std::time::Instant::now();
    let r = run(label, cmd);
    let secs = t0.elapsed().as_secs_f64();
    eprintln!("xtask: `{label}` took {secs:.0} s");
    times.push((label.to_string(), secs));
    r
}

fn ci() -> Step {
    let mut times = Vec::new();
    let t = &mut times;
    timed(
        "cargo fmt --all --check",
        cargo().args(["fmt", "--all", "--check"]),
        t,
    )?;
    timed(
        "cargo clippy --workspace --all-targets --locked -- -D warnings",
        cargo().args([
            "clippy",
            "--workspace",
            "--all-targets",
            "--locked",
            "--",
            "-D",
            "warnings",
        ]),
        t,
    )?;
    timed(
        "cargo clippy -p bdris-cli --no-default-features --locked -- -D warnings (the build of `cargo xtask solve`)",
        cargo().args([
            "clippy",
            "-p",
            "bdris-cli",
            "--no-default-features",
            "--locked",
            "--",
            "-D",
            "warnings",
        ]),
        t,
    )?;
    timed(
        "cargo doc --no-deps --workspace --locked (warnings are errors)",
        cargo()
            .args(["doc", "--no-deps", "--workspace", "--locked"])
            .env("RUSTDOCFLAGS", "-D warnings"),
        t,
    )?;
    timed(
        "cargo test --workspace --release --locked",
        seeded(cargo().args(["test", "--workspace", "--release", "--locked"])),
        t,
    )?;
    timed(
        "cargo bench --workspace --no-run --locked",
        cargo().args(["bench", "--workspace", "--no-run", "--locked"]),
        t,
    )?;
    // Every example built with the workspace's features (the test build's artifacts: a
    // `cargo run -p PKG --example` resolves PKG's features alone and recompiles the
    // numeric stack for each package), then each run from its binary.
    timed(
        "cargo build --release --workspace --examples --locked",
        cargo().args([
            "build",
            "--release",
            "--workspace",
            "--examples",
            "--locked",
        ]),
        t,
    )?;
    let examples = target_dir().join("release").join("examples");
    for (example, args) in EXAMPLES {
        timed(
            &format!("example {example} {}", args.join(" ")),
            Command::new(examples.join(format!("{example}{}", env::consts::EXE_SUFFIX)))
                .args(*args)
                .stdout(std::process::Stdio::null()),
            t,
        )?;
    }
    let t0 = std::time::Instant::now();
    main_job_without_plots()?;
    times.push((
        "the main job's binary without plots: solve runs, figures refused".into(),
        t0.elapsed().as_secs_f64(),
    ));
    let t0 = std::time::Instant::now();
    python(&[])?;
    times.push((
        "python bindings (cargo xtask python)".into(),
        t0.elapsed().as_secs_f64(),
    ));
    eprintln!("xtask: CI step times:");
    let mut total = 0.0;
    for (label, secs) in &times {
        eprintln!("  {secs:6.0} s  {label}");
        total += secs;
    }
    eprintln!("  {total:6.0} s  total");
    Ok(())
}

/// The packages the lean build (no `plots`) compiles itself: the two whose features it
/// changes.
const LEAN_BUILD_OWN: &[&str] = &["bdris-study", "bdris-cli"];

/// The packages a `cargo build --message-format=json` compiled (its `compiler-artifact`
/// messages that are not fresh), each named once, in order.
fn compiled_packages(messages: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in messages.lines() {
        if !(line.contains("\"reason\":\"compiler-artifact\"") && line.contains("\"fresh\":false"))
        {
            continue;
        }
        if let Some(name) = package_name(line)
            && !out.contains(&name)
        {
            out.push(name);
        }
    }
    out
}

/// The package name in a cargo message's `package_id`: `registry+…#name@1.0` or
/// `path+file:///…/name#1.0` (a local package named as its directory).
fn package_name(message: &str) -> Option<String> {
    const KEY: &str = "\"package_id\":\"";
    let start = message.find(KEY)? + KEY.len();
    let id = &message[start..start + message[start..].find('"')?];
    let (path, fragment) = id.rsplit_once('#')?;
    match fragment.split_once('@') {
        Some((name, _)) => Some(name.to_string()),
        None => path.rsplit('/').next().map(str::to_string),
    }
}

/// The binary `cargo xtask solve` builds (without the `plots` feature): `solve` runs, and
/// a drawing command is refused up front with what to build instead.
///
/// Run after the test build, it also checks that the lean build compiles nothing but
/// the packages whose features it changes ([`LEAN_BUILD_OWN`]): the rest must come from
/// the test build's artifacts (feature unification, crates/bdris-cli/Cargo.toml), or a
/// clean CI compiles the numeric stack twice.
fn main_job_without_plots() -> Step {
    let stdout = run_capturing(
        "cargo build --release -p bdris-cli --no-default-features --locked",
        cargo().args([
            "build",
            "--release",
            "--quiet",
            "-p",
            "bdris-cli",
            "--bin",
            "bdris",
            "--no-default-features",
            "--locked",
            "--message-format=json",
        ]),
    )?;
    let extra: Vec<String> = compiled_packages(&String::from_utf8_lossy(&stdout))
        .into_iter()
        .filter(|p| !LEAN_BUILD_OWN.contains(&p.as_str()))
        .collect();
    if !extra.is_empty() {
        eprintln!(
            "xtask: the lean build recompiled {} after the test build: their features \
             (or a dependency's) differ between the two builds. List the differing \
             crates with the test build's features in crates/bdris-cli/Cargo.toml \
             (feature unification; `cargo +nightly build --unit-graph -Z \
             unstable-options` shows each build's features).",
            extra.join(", ")
        );
        return Err(1);
    }
    let bin = target_dir().join("release").join("bdris");
    run(
        "bdris solve --effort fast (without plots)",
        Command::new(&bin)
            .args(["solve", "--effort", "fast"])
            .stdout(std::process::Stdio::null()),
    )?;
    let out = target_dir().join("ci-no-plots");
    let refused = Command::new(&bin)
        .args(["figures", "--quick", "--fig", "6", "--out"])
        .arg(&out)
        .output();
    match refused {
        Ok(o)
            if o.status.code() == Some(1)
                && String::from_utf8_lossy(&o.stderr).contains("built without them")
                && !out.join("results.jsonl").exists() =>
        {
            Ok(())
        }
        Ok(o) => {
            eprintln!(
                "xtask: `bdris figures` without plots was not refused up front (exit {:?}): {}",
                o.status.code(),
                String::from_utf8_lossy(&o.stderr)
            );
            Err(1)
        }
        Err(e) => {
            eprintln!("xtask: could not start {}: {e}", bin.display());
            Err(1)
        }
    }
}

/// Builds the Python extension and runs crates/bdris-py/tests with pytest in a new venv
/// under target/ (removed first, so nothing of an earlier run is reused). With `--wheel`
/// the wheel is built by maturin (the path of `pip install ./crates/bdris-py`) and
/// installed; otherwise the built library is imported from a scratch directory. If the
/// venv cannot get numpy and pytest from PyPI (no network), the step says so loudly and
/// is skipped rather than failed: the Rust suite does not depend on it.
fn python(args: &[String]) -> Step {
    let wheel = match args {
        [] => false,
        [w] if w == "--wheel" => true,
        other => {
            eprintln!("xtask python: unknown arguments {other:?} (expected nothing or --wheel)");
            return Err(1);
        }
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf();
    let target = target_dir();
    let venv = target.join("py-venv");
    let _ = std::fs::remove_dir_all(&venv);
    let python = env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    run(
        "python3 -m venv target/py-venv",
        Command::new(&python).arg("-m").arg("venv").arg(&venv),
    )?;
    let vpy = venv.join("bin").join("python");
    // scipy reads the .mat exports (tests/test_bdris.py).
    let mut pkgs = vec!["numpy", "pytest", "scipy"];
    if wheel {
        pkgs.push("maturin>=1.7,<2");
    }
    if run(
        "pip install numpy pytest scipy",
        Command::new(&vpy)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .args(&pkgs),
    )
    .is_err()
    {
        eprintln!(
            "xtask: *** SKIPPED the Python tests: pip could not install {pkgs:?} (is PyPI reachable?) ***"
        );
        return Ok(());
    }
    run(
        "cargo build --release --locked -p bdris-py -p bdris-cli",
        cargo().args([
            "build",
            "--release",
            "--locked",
            "-p",
            "bdris-py",
            "-p",
            "bdris-cli",
        ]),
    )?;
    let mut pytest = Command::new(&vpy);
    pytest
        .args(["-m", "pytest", "-q"])
        .arg(root.join("crates/bdris-py/tests"))
        .env("BDRIS_BIN", target.join("release").join("bdris"));
    if wheel {
        let wheels = target.join("wheels");
        let _ = std::fs::remove_dir_all(&wheels);
        run(
            "maturin build --release",
            Command::new(venv.join("bin").join("maturin"))
                .args(["build", "--release", "--locked", "--manifest-path"])
                .arg(root.join("crates/bdris-py/Cargo.toml"))
                .arg("--out")
                .arg(&wheels),
        )?;
        let built: Vec<_> = std::fs::read_dir(&wheels)
            .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
            .unwrap_or_default();
        run(
            "pip install the wheel",
            Command::new(&vpy)
                .args(["-m", "pip", "install", "--quiet", "--no-deps"])
                .args(&built),
        )?;
    } else {
        let module_dir = venv.join("module");
        std::fs::create_dir_all(&module_dir).map_err(|e| {
            eprintln!("xtask: {e}");
            1u8
        })?;
        std::fs::copy(
            target.join("release").join("libbdris_py.so"),
            module_dir.join("bdris.abi3.so"),
        )
        .map_err(|e| {
            eprintln!("xtask: copying the built module: {e}");
            1u8
        })?;
        pytest.env("PYTHONPATH", &module_dir);
    }
    // Run from outside the source tree so that nothing there shadows the module.
    pytest.current_dir(&venv);
    run("pytest crates/bdris-py/tests", &mut pytest)
}

/// Says where the BLAS/LAPACK libraries were found (`cargo xtask blas`).
fn report_blas() {
    if cfg!(target_os = "macos") {
        eprintln!("xtask: BLAS/LAPACK: Apple's Accelerate framework (always there)");
        return;
    }
    for lib in ["libopenblas.so", "libgfortran.so"] {
        match found_at(lib) {
            Some(p) => eprintln!("xtask: {lib}: found at {p}"),
            None => eprintln!("xtask: {lib}: on the linker's path (BDRIS_SKIP_BLAS_CHECK)"),
        }
    }
}

/// The target directory cargo builds into (CARGO_TARGET_DIR or the workspace's target/).
fn target_dir() -> std::path::PathBuf {
    env::var("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .parent()
                .expect("xtask lives in the workspace")
                .join("target")
        })
}

/// The files that compute results, for `cargo xtask mutants` without a path.
const MUTANTS_FILES: [&str; 42] = [
    "crates/bdris-system/src/eval/channels.rs",
    "crates/bdris-system/src/eval/terms.rs",
    "crates/bdris-system/src/eval/evaluation.rs",
    "crates/bdris-system/src/eval/judge.rs",
    "crates/bdris-system/src/eval/accept.rs",
    "crates/bdris-system/src/eh.rs",
    "crates/bdris-system/src/stage1.rs",
    "crates/bdris-system/src/stage1_sdr.rs",
    "crates/bdris-system/src/stage1_socp.rs",
    "crates/bdris-system/src/stage2.rs",
    "crates/bdris-system/src/stage3.rs",
    "crates/bdris-system/src/reduction.rs",
    "crates/bdris-system/src/ao.rs",
    "crates/bdris-system/src/starts.rs",
    "crates/bdris-system/src/schemes.rs",
    "crates/bdris-convex/src/model.rs",
    "crates/bdris-convex/src/sca.rs",
    "crates/bdris-convex/src/rank_one.rs",
    "crates/bdris-convex/src/robust.rs",
    "crates/bdris-manifold/src/solver.rs",
    "crates/bdris-manifold/src/linesearch.rs",
    "crates/bdris-manifold/src/unitary.rs",
    "crates/bdris-manifold/src/unitary_lie.rs",
    "crates/bdris-manifold/src/stiefel.rs",
    "crates/bdris-manifold/src/circle.rs",
    "crates/bdris-manifold/src/blocks.rs",
    "crates/bdris-manifold/src/symmetric.rs",
    "crates/bdris-manifold/src/symmetric_lie.rs",
    "crates/bdris-manifold/src/graph.rs",
    "crates/bdris-manifold/src/tangent.rs",
    "crates/bdris-manifold/src/linalg/dense.rs",
    "crates/bdris-manifold/src/linalg/polar.rs",
    "crates/bdris-manifold/src/linalg/curve.rs",
    "crates/bdris-manifold/src/linalg/factors.rs",
    "crates/bdris-manifold/src/linalg/chordal.rs",
    "crates/bdris-channel/src/link.rs",
    "crates/bdris-channel/src/array.rs",
    "crates/bdris-channel/src/csi.rs",
    "crates/bdris-study/src/aggregate.rs",
    "crates/bdris-study/src/gain.rs",
    "crates/bdris-study/src/figure_csv.rs",
    "crates/bdris-study/src/trends.rs",
];

/// `cargo xtask mutants [PATH…]`: cargo-mutants on the given files (default:
/// [`MUTANTS_FILES`]; settings in `.cargo/mutants.toml`), each judged by its own package's tests (a mutant of
/// bdris-system is caught by bdris-system's tests, as a user's change would be). Results
/// in `target/mutants/FILE/mutants.out/` (caught.txt, missed.txt, timeout.txt, unviable.txt).
fn mutants(paths: &[String]) -> Step {
    let have = cargo()
        .args(["mutants", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        eprintln!(
            "xtask: cargo-mutants is not installed; install it once with\n\n    cargo install cargo-mutants --locked\n"
        );
        return Err(1);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf();
    // After `--`: options for cargo mutants itself (e.g. `--re NAME`, or `-- --lib --test
    // stage2` to judge by those test targets only).
    let (paths, extra) = match paths.iter().position(|a| a == "--") {
        Some(i) => (&paths[..i], &paths[i + 1..]),
        None => (paths, &paths[paths.len()..]),
    };
    let files: Vec<String> = if paths.is_empty() {
        MUTANTS_FILES.iter().map(|f| f.to_string()).collect()
    } else {
        paths.to_vec()
    };
    for file in files {
        let Some(package) = file
            .strip_prefix("crates/")
            .and_then(|r| r.split('/').next())
            .filter(|p| p.starts_with("bdris-"))
        else {
            eprintln!("xtask mutants: {file}: expected a path crates/bdris-…/src/….rs");
            return Err(1);
        };
        let stem = file.trim_end_matches(".rs").replace('/', "_");
        let out = target_dir().join("mutants").join(&stem);
        if let Err(e) = std::fs::create_dir_all(&out) {
            eprintln!("xtask mutants: {}: {e}", out.display());
            return Err(1);
        }
        let label = format!(
            "cargo mutants --file {file} --test-package {package} --output {} {}",
            out.display(),
            extra.join(" ")
        );
        eprintln!("xtask: {label}");
        let status = seeded(
            cargo()
                .current_dir(&root)
                .args([
                    "mutants",
                    "--workspace",
                    "--file",
                    &file,
                    "--test-package",
                    package,
                ])
                .arg("--output")
                .arg(&out)
                .args(extra),
        )
        .status();
        // cargo-mutants exits 2 when mutants were missed and 3 on timeouts: a result to
        // read (OUT/mutants.out/missed.txt), not a failure of the run.
        match status.map(|s| s.code()) {
            Ok(Some(0 | 2 | 3)) => {}
            Ok(code) => {
                eprintln!("xtask: `{label}` failed (exit status {code:?})");
                return Err(1);
            }
            Err(e) => {
                eprintln!("xtask: could not start cargo mutants: {e}");
                return Err(1);
            }
        }
    }
    Ok(())
}

fn run_bdris(args: &[String]) -> Step {
    // The binary is built first, then run: a first build takes minutes, and cargo's
    // progress (shown then) tells the user it is working. Later builds are quiet, so the
    // binary's report is all the terminal shows; build errors show either way.
    // Only the commands that draw PNG/SVG/PDF get the plotting stack (the `plots`
    // feature, some 40 % of the build): the main job, `solve`, starts sooner without it.
    // Cargo keeps both builds, so switching between them only copies the binary.
    let draws = matches!(
        args.first().map(String::as_str),
        Some("figures" | "sweep" | "plot" | "merge")
    );
    let variant = if draws { "with plots" } else { "without plots" };
    let bin = target_dir().join("release").join("bdris");
    let stamp = target_dir().join("release").join(".bdris-xtask-variant");
    let first = !bin.exists() || std::fs::read_to_string(&stamp).ok().as_deref() != Some(variant);
    if first {
        eprintln!(
            "xtask: building the bdris binary (release, {variant}; a first build takes {} on 2 cores, later runs start at once)",
            if draws {
                "about 4 minutes (1½ more after a build without plots)"
            } else {
                "about 2½ minutes"
            }
        );
    }
    let mut build = cargo();
    build.args(["build", "--release", "-p", "bdris-cli", "--bin", "bdris"]);
    if !draws {
        build.arg("--no-default-features");
    }
    if !first {
        build.arg("--quiet");
    }
    match build.status() {
        Ok(s) if s.success() => {}
        Ok(s) => return Err(s.code().unwrap_or(1).clamp(1, 255) as u8),
        Err(e) => {
            eprintln!("xtask: could not start cargo: {e}");
            return Err(1);
        }
    }
    // Which build the binary is, so a switch shows cargo's progress again.
    let _ = std::fs::write(&stamp, variant);
    let status = Command::new(&bin).args(args).status();
    match status {
        Ok(s) if s.success() => Ok(()),
        // The binary's own exit codes (2 = infeasible, 1 = error) pass through unchanged.
        Ok(s) => Err(s.code().unwrap_or(1).clamp(1, 255) as u8),
        Err(e) => {
            eprintln!("xtask: could not start {}: {e}", bin.display());
            Err(1)
        }
    }
}

/// Makes sure the BLAS/LAPACK that Clarabel's SDP cones link against is installed:
/// OpenBLAS and, because Debian's OpenBLAS links `-lgfortran`, the gfortran runtime's
/// development symlink.
fn ensure_blas() -> Step {
    if env::var_os("BDRIS_SKIP_BLAS_CHECK").is_some() || cfg!(target_os = "macos") {
        // macOS links Apple's Accelerate framework, which is always there.
        return Ok(());
    }
    let missing = missing_packages();
    if missing.is_empty() {
        return Ok(());
    }
    let list = missing.join(" ");
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false);
    let has_apt = Path::new("/usr/bin/apt-get").exists();
    if !(is_root && has_apt) {
        eprintln!(
            "xtask: the system OpenBLAS/LAPACK libraries are missing; Clarabel's SDP cones need them.\n\
             Install them, then run this command again:\n\n    \
             sudo apt-get install -y {list}\n\n\
             (other systems: install OpenBLAS and gfortran's runtime with their development\n\
             files through the package manager, or set BDRIS_SKIP_BLAS_CHECK=1 if they are\n\
             already on the linker's path)"
        );
        return Err(1);
    }
    eprintln!(
        "xtask: installing {list} with apt-get (running as root): Clarabel's SDP cones need OpenBLAS…"
    );
    let install = || {
        Command::new("apt-get")
            .args(["install", "-y", "--no-install-recommends"])
            .args(&missing)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
    };
    // On a fresh machine the package lists may be empty: update once and retry.
    let ok = install()
        || (Command::new("apt-get")
            .arg("update")
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
            && install());
    if ok && missing_packages().is_empty() {
        eprintln!("xtask: {list} installed.");
        Ok(())
    } else {
        eprintln!(
            "xtask: installing {list} failed. Run it by hand and try again:\n\n    \
             apt-get update && apt-get install -y {list}"
        );
        Err(1)
    }
}

/// The Debian packages whose libraries the linker cannot find yet.
fn missing_packages() -> Vec<String> {
    let mut missing = Vec::new();
    if !linker_finds("libopenblas.so") {
        missing.push(BLAS_PACKAGE.to_string());
    }
    if !linker_finds("libgfortran.so") {
        // The gfortran runtime's dev package is versioned with the C compiler.
        let major = Command::new("cc")
            .arg("-dumpversion")
            .output()
            .ok()
            .map(|o| {
                String::from_utf8_lossy(&o.stdout)
                    .trim()
                    .split('.')
                    .next()
                    .unwrap_or("")
                    .to_string()
            })
            .filter(|v| !v.is_empty() && v.chars().all(|c| c.is_ascii_digit()));
        missing.push(match major {
            Some(v) => format!("libgfortran-{v}-dev"),
            None => "gfortran".to_string(),
        });
    }
    missing
}

/// True if the C compiler driver (which the Rust linker goes through) resolves `lib` to a
/// file: `cc -print-file-name=X` prints a path only when it finds X in its search dirs.
fn linker_finds(lib: &str) -> bool {
    found_at(lib).is_some()
}

/// Where the C compiler driver (or a standard library directory) has `lib`.
fn found_at(lib: &str) -> Option<String> {
    let via_cc = Command::new("cc")
        .arg(format!("-print-file-name={lib}"))
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|p| p.contains('/') && Path::new(p).exists());
    via_cc.or_else(|| {
        [
            "/usr/lib/x86_64-linux-gnu",
            "/usr/lib/aarch64-linux-gnu",
            "/usr/lib",
            "/usr/lib64",
        ]
        .iter()
        .map(|d| Path::new(d).join(lib))
        .find(|p| p.exists())
        .map(|p| p.display().to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cargo's messages as `--message-format=json` writes them (one object a line):
    /// compiled artifacts are named once, fresh ones and other messages are skipped, and
    /// both forms of a package id give the package's name.
    #[test]
    fn compiled_packages_reads_cargo_messages() {
        let messages = [
            r#"{"reason":"compiler-artifact","package_id":"registry+https://github.com/rust-lang/crates.io-index#faer@0.22.6","target":{"name":"faer"},"fresh":false}"#,
            r#"{"reason":"compiler-artifact","package_id":"registry+https://github.com/rust-lang/crates.io-index#serde@1.0.230","fresh":true}"#,
            r#"{"reason":"build-script-executed","package_id":"path+file:///w/crates/bdris-study#0.1.0"}"#,
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/bdris-study#0.1.0","target":{"kind":["custom-build"]},"fresh":false}"#,
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/bdris-study#0.1.0","target":{"kind":["lib"]},"fresh":false}"#,
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w#bdris@0.1.0","fresh":false}"#,
            r#"{"reason":"build-finished","success":true}"#,
        ]
        .join("\n");
        assert_eq!(
            compiled_packages(&messages),
            vec!["faer", "bdris-study", "bdris"]
        );
        assert!(compiled_packages("").is_empty());
        assert_eq!(package_name(r#"{"package_id":"no-fragment"}"#), None);
        assert_eq!(package_name(r#"{"reason":"x"}"#), None);
    }
}
