//! Python bindings of bdris: a thin layer over `bdris-channel`, `bdris-system` and
//! `bdris-study` (no model logic here). The Python module is `bdris`; its API, docstrings and layout
//! conventions are in crates/bdris-py/README.md.

mod convert;
mod record;
mod sweep;
mod wait;

use bdris_channel::{
    ErrorModel, Instance as RsInstance, Preset, Scenario as RsScenario, ScenarioConfig,
};
use bdris_system::design::DesignJson;
use bdris_system::robustness::verify as rs_verify;
use bdris_system::schemes::{Scheme, SchemeOutcome, solve_scheme};
use bdris_system::solution_file::{InstanceSource, SolutionFile, SolveReport, SolveRun};
use bdris_system::stage1::Stage1Engine;
use bdris_system::stage3::BetaMode;
use bdris_system::{
    AoSettings, CMat, Design, Effort, Evaluation, Outcome, Solved, evaluate as rs_evaluate,
};
use convert::{json_to_py, matrix, overrides, reals, rows, value_error, vector};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

create_exception!(
    bdris,
    Infeasible,
    PyException,
    "The instance is infeasible (a normal outcome, not an error). Attributes: \
     constraint ('eh', 'qos', 'random' or 'numerics'), user (0-based; the message counts \
     users from 1, as the CLI does), required, \
     reachable (W for EH, bit/s/Hz for QoS), proven (a necessary condition fails), \
     message."
);

/// What `__reduce__` returns: the constructor to call and its arguments.
type Reduced<'py, A> = (Bound<'py, PyAny>, A);

/// A scenario: how channels are drawn (geometry, arrays, links) and the system
/// parameters.
///
/// Scenario.preset(name="default", overrides=None, **kwargs) takes any scenario field by
/// its dotted path, with `__` for the dots in keyword names:
/// `Scenario.preset("default", p_max_dbm=40, eh__threshold_dbm=-150)` or
/// `Scenario.preset(overrides={"links.bs_ris.exponent": 2.2})`.
#[pyclass(module = "bdris", frozen)]
struct Scenario {
    inner: RsScenario,
}

#[pymethods]
impl Scenario {
    /// A preset (`default`, feasible; `paper`, the paper's EH target) with overrides.
    #[staticmethod]
    #[pyo3(signature = (name = "default", overrides = None, **kwargs))]
    fn preset(
        name: &str,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let preset: Preset = name.parse().map_err(value_error)?;
        let mut cfg = ScenarioConfig::preset(preset);
        for (k, v) in convert::overrides(overrides, kwargs)? {
            cfg.set(&k, &v).map_err(value_error)?;
        }
        Ok(Scenario {
            inner: cfg.validate().map_err(value_error)?,
        })
    }

    /// A scenario file (TOML or JSON, as `bdris solve --config`), with overrides.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None, **kwargs))]
    fn from_file(
        path: &str,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut cfg = ScenarioConfig::load(path).map_err(value_error)?;
        for (k, v) in convert::overrides(overrides, kwargs)? {
            cfg.set(&k, &v).map_err(value_error)?;
        }
        Ok(Scenario {
            inner: cfg.validate().map_err(value_error)?,
        })
    }

    /// Realization `index` of seed `seed`: the same channel as `bdris solve --seed S
    /// --index I`.
    /// Its `seed` is also the default solver seed of `solve` (as the CLI's `--seed`
    /// seeds both the channel and the solver).
    #[pyo3(signature = (seed, index = 0))]
    fn realize(&self, seed: i128, index: u64) -> PyResult<Instance> {
        let seed = seed_of(seed)?;
        Ok(Instance {
            inner: self.inner.realize(seed, index).instance,
            seed: Some(seed),
        })
    }

    /// The scenario as TOML (every field), as `--config` reads it.
    fn to_toml(&self) -> String {
        self.inner.config().to_toml_string()
    }

    /// A scenario from its TOML text (`to_toml()`, or a file's contents), as `--config`
    /// reads it.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let cfg = ScenarioConfig::from_toml_str(text, "scenario TOML").map_err(value_error)?;
        Ok(Scenario {
            inner: cfg.validate().map_err(value_error)?,
        })
    }

    /// The same scenario with fields changed, as `Scenario.preset` takes them
    /// (`sc.with_params(p_max_dbm=40)`, `overrides={"links.bs_ris.exponent": 2.2}`).
    #[pyo3(signature = (overrides = None, **kwargs))]
    fn with_params(
        &self,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut cfg = self.inner.config().clone();
        for (k, v) in convert::overrides(overrides, kwargs)? {
            cfg.set(&k, &v).map_err(value_error)?;
        }
        Ok(Scenario {
            inner: cfg.validate().map_err(value_error)?,
        })
    }

    /// Every field as a dict (nested as in the TOML file).
    #[getter]
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(
            py,
            &serde_json::to_value(self.inner.config()).map_err(value_error)?,
        )
    }

    /// Equal when every field is.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Scenario>()
            .is_ok_and(|o| o.get().inner.config().to_toml_string() == self.to_toml())
    }

    /// Pickled as its TOML: `Scenario.from_toml(sc.to_toml())`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (String,)>> {
        let from_toml = slf.get_type().getattr("from_toml")?;
        Ok((from_toml, (slf.get().to_toml(),)))
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Scenario(K={}, L={}, M={}, p_max_dbm={}, csi_error_ratio={}, error_model='{}')",
            c.bs_antennas,
            c.ris_elements,
            c.users,
            c.p_max_dbm,
            c.csi_error_ratio,
            c.design.error_model
        )
    }
}

/// One channel realization with its parameters: G (L×K), h_r (M×L, row m is h_{r,m}),
/// f (M×K, row m is f_m) as complex128 arrays, and `params` (SI units) as a dict.
///
/// Instance(G, h_r, f, **params) builds one from your own arrays; params are set as
/// `bdris solve --set` sets them (`p_max_dbm=40`, `r_min_mbps=1`, `csi_error_ratio=0.05`,
/// `design__error_model="vector"`, `eh__threshold_dbm=-150`, or SI names such as
/// `p_max_w`), starting from the default preset's parameters.
#[pyclass(module = "bdris", frozen)]
#[derive(Clone)]
struct Instance {
    inner: RsInstance,
    /// The channel seed it was drawn with (`Scenario.realize`): `solve`'s default solver
    /// seed, as `bdris solve --seed` seeds both. `None` for your own arrays and files
    /// (solver seed 1, as `bdris solve --instance`).
    seed: Option<u64>,
}

#[pymethods]
impl Instance {
    #[new]
    #[pyo3(signature = (G, h_r, f, **params))]
    #[allow(non_snake_case)]
    fn new(
        G: &Bound<'_, PyAny>,
        h_r: &Bound<'_, PyAny>,
        f: &Bound<'_, PyAny>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let g = matrix("G", G)?;
        let hr = rows("h_r", h_r)?;
        let ff = rows("f", f)?;
        convert::check_shapes(&g, &hr, &ff)?;
        let mut p = *ScenarioConfig::preset(Preset::Default)
            .validate()
            .map_err(value_error)?
            .params();
        for (k, v) in overrides(None, params)? {
            p.set(&k, &v).map_err(value_error)?;
        }
        Ok(Instance {
            inner: RsInstance::new(g, hr, ff, p).map_err(value_error)?,
            seed: None,
        })
    }

    /// The same instance with parameters changed (`inst.with_params(p_max_dbm=40)`).
    #[pyo3(signature = (**params))]
    fn with_params(&self, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut p = *self.inner.params();
        for (k, v) in overrides(None, params)? {
            p.set(&k, &v).map_err(value_error)?;
        }
        Ok(Instance {
            inner: self.inner.with_params(p).map_err(value_error)?,
            seed: self.seed,
        })
    }

    /// BS–RIS channel G, L×K.
    #[getter(G)]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<bdris_system::C64>> {
        convert::to_array2(py, self.inner.g())
    }

    /// RIS–user channels, M×L (row m is h_{r,m}).
    #[getter]
    fn h_r<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<bdris_system::C64>> {
        convert::rows_to_array2(py, self.inner.h_r(), self.inner.l())
    }

    /// BS–user channels, M×K (row m is f_m).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<bdris_system::C64>> {
        convert::rows_to_array2(py, self.inner.f(), self.inner.k())
    }

    /// The parameters (SI units), as in instance files.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = serde_json::to_value(self.inner.params()).map_err(value_error)?;
        v["error_model"] = serde_json::json!(self.inner.params().error_model);
        json_to_py(py, &v)
    }

    /// BS antennas K.
    #[getter(K)]
    fn k(&self) -> usize {
        self.inner.k()
    }

    /// RIS elements L.
    #[getter(L)]
    fn l(&self) -> usize {
        self.inner.l()
    }

    /// Users M.
    #[getter(M)]
    fn m(&self) -> usize {
        self.inner.m()
    }

    /// The instance file (JSON), interchangeable with `bdris solve --instance`.
    fn to_json(&self) -> String {
        self.inner.to_json_string()
    }

    /// An instance from its JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Instance {
            inner: RsInstance::from_json_str(text, "instance").map_err(value_error)?,
            seed: None,
        })
    }

    /// An instance file.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        Ok(Instance {
            inner: RsInstance::load(path).map_err(value_error)?,
            seed: None,
        })
    }

    /// Writes the instance file.
    fn save(&self, path: &str) -> PyResult<()> {
        self.inner.save(path).map_err(value_error)
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "Instance(K={}, L={}, M={}, p_max_dbm={}, csi_error_ratio={}, error_model='{}')",
            self.inner.k(),
            self.inner.l(),
            self.inner.m(),
            bdris_channel::units::w_to_dbm(p.p_max_w),
            p.csi_error_ratio,
            p.error_model
        )
    }

    /// Equal when the instance files are (the same channels and parameters, bit for bit;
    /// the default solver seed is not compared).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Instance>()
            .is_ok_and(|o| o.get().inner.to_json_string() == self.inner.to_json_string())
    }

    /// The channel seed it was drawn with (`solve`'s default solver seed), or None.
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.seed
    }

    /// Pickled as its instance file and seed (multiprocessing, joblib): the copy solves
    /// to the same bits.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (String, Option<u64>)>> {
        let restore = slf.get_type().getattr("_restore")?;
        Ok((restore, (slf.get().inner.to_json_string(), slf.get().seed)))
    }

    /// The unpickler's constructor.
    #[staticmethod]
    fn _restore(text: &str, seed: Option<u64>) -> PyResult<Self> {
        Ok(Instance {
            inner: RsInstance::from_json_str(text, "instance").map_err(value_error)?,
            seed,
        })
    }
}

/// A solved design: Θ (`theta`, L×L), the precoders (`v0`, K; `V`, M×K with row m the
/// private precoder v_m), the power-splitting ratios `beta`, the common-rate split
/// `common_rates`, the worst-case `sum_rate` (bit/s/Hz) and per-user `rates`, the AO
/// `trace` (a list of dicts), `stats` (times and counts) and the full `evaluation`.
#[pyclass(module = "bdris", frozen)]
#[derive(Clone)]
struct Solution {
    /// The design, parsed and checked.
    design: Design,
    /// Its solution file (the layout of `bdris solve --out`).
    file: SolutionFile,
}

impl Solution {
    /// The solution of solve `s` of `inst` (the instance it is evaluated on) by `scheme`
    /// with settings `st` of `effort`, with its provenance sealed: `bdris solve --from`
    /// re-solves its file.
    fn from_solved(
        s: &Solved,
        inst: &RsInstance,
        scheme: Scheme,
        (st, effort): (&AoSettings, Effort),
        api: &str,
    ) -> Self {
        let report = SolveReport::of_solve(inst, scheme, st, effort, s, Vec::new());
        let source = InstanceSource::Api {
            api: format!("Python {api}"),
        };
        Solution {
            design: s.design.clone(),
            file: SolutionFile::sealed(
                &s.design,
                report,
                inst,
                source,
                st,
                (env!("CARGO_PKG_VERSION"), "unknown"),
            ),
        }
    }

    fn ev(&self) -> &Evaluation {
        &self.file.report.evaluation
    }

    fn made_by(&self) -> Scheme {
        self.file.report.scheme
    }

    fn robust_to(&self) -> ErrorModel {
        self.file.report.error_model
    }

    /// A record of the solve's part of the report (`None` for a design read without it).
    fn run_field<'py>(
        &self,
        py: Python<'py>,
        f: impl FnOnce(&SolveRun) -> serde_json::Value,
    ) -> PyResult<Bound<'py, PyAny>> {
        match &self.file.report.run {
            Some(run) => json_to_py(py, &f(run)),
            None => Ok(py.None().into_bound(py)),
        }
    }
}

#[pymethods]
impl Solution {
    /// Θ, L×L.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<bdris_system::C64>> {
        convert::to_array2(py, &self.design.theta)
    }

    /// Common-stream precoder v₀, K.
    #[getter]
    fn v0<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<bdris_system::C64>> {
        convert::to_array1(py, &self.design.v0)
    }

    /// Private precoders, M×K (row m is v_m).
    #[getter(V)]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<bdris_system::C64>> {
        convert::rows_to_array2(py, &self.design.v, self.design.v0.len())
    }

    /// Power-splitting ratios β_m.
    #[getter]
    fn beta<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::reals_to_array(py, &self.design.beta)
    }

    /// The common-rate split r^c_m, bit/s/Hz.
    #[getter]
    fn common_rates<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let c: Vec<f64> = self.ev().users.iter().map(|u| u.common_rate).collect();
        convert::reals_to_array(py, &c)
    }

    /// Per-user rates r^c_m + R^p_m, bit/s/Hz.
    #[getter]
    fn rates<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let c: Vec<f64> = self.ev().users.iter().map(|u| u.rate).collect();
        convert::reals_to_array(py, &c)
    }

    /// Worst-case sum-rate, bit/s/Hz.
    #[getter]
    fn sum_rate(&self) -> f64 {
        self.ev().sum_rate_bps_hz
    }

    /// Worst-case sum-rate, Mbit/s at the instance's bandwidth.
    #[getter]
    fn sum_rate_mbps(&self) -> f64 {
        self.ev().sum_rate_mbps
    }

    /// All constraints hold.
    #[getter]
    fn feasible(&self) -> bool {
        self.ev().feasible
    }

    /// The scheme that made it.
    #[getter]
    fn scheme(&self) -> String {
        self.made_by().name()
    }

    /// The circuit complexity of its surface: the number of tunable impedances (L for a
    /// single-connected RIS, L·G for group:G, L(G+1)/2 reciprocal, L² fully connected, 0
    /// without a RIS), as `bdris solve --json` reports it.
    #[getter]
    fn tunable_impedances(&self) -> usize {
        self.file.report.tunable_impedances
    }

    /// The AO trace: one dict per iteration (None for a design read without its solve).
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.run_field(py, |r| serde_json::to_value(&r.trace).unwrap_or_default())
    }

    /// Where the time went: AO iterations, SDPs, CG iterations, stage times (None for a
    /// design read without its solve).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.run_field(py, |r| serde_json::to_value(&r.stats).unwrap_or_default())
    }

    /// The full evaluation (per-user rates, slacks, checks), as in `bdris solve --json`:
    /// a record read by attribute (`sol.evaluation.users[0].rate`) or key, `to_dict()`
    /// for a plain dict.
    #[getter]
    fn evaluation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        record::record(py, "Evaluation", self.ev())
    }

    /// The solution file (JSON) in the layout of `bdris solve --out`: the design, the
    /// report (scheme, sum-rate, evaluation, and for a solve its options, trace and stats)
    /// and, for a solve, the provenance that `bdris solve --from FILE` re-solves.
    fn to_json(&self) -> String {
        self.file.to_json_string()
    }

    /// A solution from JSON (a file of `bdris solve --out`, `to_json()`, or a design
    /// `{"theta", "v0", "v", "beta"}` alone), checked against `inst` and evaluated on it.
    /// `scheme` says how it was made (for verify: `non-robust` designs were made for
    /// ϱ = 0); default: the file's, else `proposed`. A file evaluated on `inst` to other
    /// numbers than it holds keeps its solve's report (options, trace, stats) but not its
    /// provenance, which describes another instance.
    #[staticmethod]
    #[pyo3(signature = (text, inst, scheme = None))]
    fn from_json(text: &str, inst: &Instance, scheme: Option<&str>) -> PyResult<Self> {
        let design = Design::from_json_str(text, &inst.inner, "solution").map_err(value_error)?;
        let evaluation = rs_evaluate(&inst.inner, &design).map_err(value_error)?;
        let given: Option<Scheme> = scheme.map(str::parse).transpose().map_err(value_error)?;
        let model = inst.inner.params().error_model;
        let l = inst.inner.l();
        let file = match SolutionFile::from_json_str(text, "solution") {
            Ok(mut f) => {
                if let Some(g) = given.filter(|g| *g != f.report.scheme) {
                    return Err(value_error(format!(
                        "scheme: `{}` given, the file says `{}`",
                        g.name(),
                        f.report.scheme.name()
                    )));
                }
                if f.report.evaluation != evaluation {
                    let mut r = SolveReport::of_evaluation(f.report.scheme, l, model, &evaluation);
                    r.run = f.report.run.take();
                    f.report = r;
                    f.provenance = None;
                    let common = evaluation.users.iter().map(|u| u.common_rate);
                    f.design = DesignJson::of(&design, Some(common.collect()));
                }
                f
            }
            Err(_) => SolutionFile {
                design: DesignJson::of(
                    &design,
                    Some(evaluation.users.iter().map(|u| u.common_rate).collect()),
                ),
                report: SolveReport::of_evaluation(
                    given.unwrap_or(Scheme::Proposed),
                    l,
                    model,
                    &evaluation,
                ),
                provenance: None,
            },
        };
        Ok(Solution { design, file })
    }

    /// The error model the design is robust to (`covariance` or `vector`).
    #[getter]
    fn error_model(&self) -> String {
        self.robust_to().name().into()
    }

    /// Equal when the designs, their evaluations, schemes and error models are, bit for
    /// bit (the trace and stats, which hold timings, are not compared).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Solution>().is_ok_and(|o| {
            let o = o.get();
            o.design == self.design
                && o.ev() == self.ev()
                && o.made_by() == self.made_by()
                && o.robust_to() == self.robust_to()
        })
    }

    /// Pickled as its JSON (`to_json()`: the design, evaluation, scheme, error model,
    /// trace and stats), so a copy sent to a multiprocessing pool or cached by joblib is
    /// the same solution, bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (String,)>> {
        let restore = slf.get_type().getattr("_restore")?;
        Ok((restore, (slf.get().to_json(),)))
    }

    /// The unpickler's constructor.
    #[staticmethod]
    fn _restore(text: &str) -> PyResult<Self> {
        let file = SolutionFile::from_json_str(text, "solution").map_err(value_error)?;
        Ok(Solution {
            design: file.design.to_design_alone().map_err(value_error)?,
            file,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution(scheme='{}', sum_rate={:.6} bit/s/Hz, feasible={})",
            self.made_by().name(),
            self.ev().sum_rate_bps_hz,
            if self.ev().feasible { "True" } else { "False" }
        )
    }
}

/// The solver settings of `bdris solve` with the same options (`AoSettings::from_options`).
/// A seed from Python: a non-negative integer below 2⁶⁴, or a ValueError naming `seed`.
fn seed_of(seed: i128) -> PyResult<u64> {
    u64::try_from(seed).map_err(|_| {
        value_error(format!(
            "seed: expected an integer from 0 to 2**64 - 1, got {seed}"
        ))
    })
}

fn settings(
    scheme: &str,
    seed: i128,
    (effort, stage1): (&str, Option<&str>),
    beta_mode: Option<&str>,
    max_outer: usize,
    starts: Option<usize>,
) -> PyResult<(Scheme, AoSettings, Effort)> {
    let effort: Effort = effort.parse().map_err(value_error)?;
    let stage1 = stage1
        .map(str::parse::<Stage1Engine>)
        .transpose()
        .map_err(value_error)?;
    let scheme: Scheme = scheme.parse().map_err(value_error)?;
    let beta_mode = beta_mode
        .map(str::parse::<BetaMode>)
        .transpose()
        .map_err(value_error)?;
    let st = AoSettings::from_options(effort, stage1, beta_mode, max_outer, starts, seed_of(seed)?)
        .map_err(value_error)?;
    Ok((scheme, st, effort))
}

fn with_model(inst: &RsInstance, error_model: Option<ErrorModel>) -> PyResult<RsInstance> {
    let Some(m) = error_model else {
        return Ok(inst.clone());
    };
    let mut p = *inst.params();
    p.error_model = m;
    inst.with_params(p).map_err(value_error)
}

/// An `error_model` option (`covariance` or `vector`).
fn model_option(error_model: Option<&str>) -> PyResult<Option<ErrorModel>> {
    error_model
        .map(str::parse::<ErrorModel>)
        .transpose()
        .map_err(value_error)
}

fn infeasible(py: Python<'_>, i: &bdris_system::Infeasibility) -> PyErr {
    let err = Infeasible::new_err(i.message.clone());
    let v = err.value(py);
    let set = |k: &str, x: Bound<'_, PyAny>| {
        let _ = v.setattr(k, x);
    };
    set(
        "constraint",
        i.constraint.name().into_pyobject(py).unwrap().into_any(),
    );
    set("user", i.user.into_pyobject(py).unwrap().into_any());
    set("required", i.required.into_pyobject(py).unwrap().into_any());
    set(
        "reachable",
        i.reachable.into_pyobject(py).unwrap().into_any(),
    );
    set(
        "proven",
        pyo3::types::PyBool::new(py, i.proven).to_owned().into_any(),
    );
    set(
        "message",
        i.message.clone().into_pyobject(py).unwrap().into_any(),
    );
    err
}

/// Solves `inst` by `scheme` (proposed, b1, b2, b3, b4, no-ris, sdma, non-robust,
/// group:G, reciprocal) with the solver's `seed`, `effort` (fast, default, thorough) and optional
/// `error_model` (covariance, vector: overrides the instance's), `stage1` (the Stage-1
/// engine: socp, the default, or sdr, the paper's), `beta_mode`, `max_outer`, `starts`;
/// the same design, bit for bit, as `bdris solve --instance …
/// --seed SEED` with the same options. The GIL is released while solving. Raises
/// `bdris.Infeasible` (with the constraint, user and numbers) if the instance is
/// infeasible, `ValueError` for bad options.
#[pyfunction]
#[pyo3(signature = (inst, scheme = "proposed", seed = None, effort = "default", error_model = None, beta_mode = None, max_outer = 20, starts = None, stage1 = None))]
#[allow(clippy::too_many_arguments)]
fn solve(
    py: Python<'_>,
    inst: &Instance,
    scheme: &str,
    seed: Option<i128>,
    effort: &str,
    error_model: Option<&str>,
    beta_mode: Option<&str>,
    max_outer: usize,
    starts: Option<usize>,
    stage1: Option<&str>,
) -> PyResult<Solution> {
    let seed = seed.unwrap_or(inst.seed.unwrap_or(1).into());
    let (scheme, st, effort) =
        settings(scheme, seed, (effort, stage1), beta_mode, max_outer, starts)?;
    let inst = with_model(&inst.inner, model_option(error_model)?)?;
    let res = py.detach(|| solve_scheme(&inst, scheme, &st));
    let res = res.map_err(value_error)?;
    match res.outcome {
        Outcome::Solved(s) => Ok(Solution::from_solved(
            &s,
            &res.evaluated_on,
            scheme,
            (&st, effort),
            "bdris.solve",
        )),
        Outcome::Infeasible(i) => Err(infeasible(py, &i)),
    }
}

/// Solves every instance of `instances` (a list, a generator, any iterable of Instance)
/// in parallel (rayon, one task per instance) with the options of `solve`; returns a
/// list with a Solution or the `bdris.Infeasible` exception (not raised) per instance, in
/// order: the same results as a loop of `solve`. `progress(done, total)` is called as
/// solves finish (tqdm: `progress=lambda d, t: bar.update(d - bar.n)`). Ctrl-C (or an
/// exception from `progress`) stops after the solves in progress and raises it with
/// `.results`: the list so far, None where an instance was not solved.
#[pyfunction]
#[pyo3(signature = (instances, scheme = "proposed", seed = None, effort = "default", error_model = None, beta_mode = None, max_outer = 20, starts = None, stage1 = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn solve_many<'py>(
    py: Python<'py>,
    instances: &Bound<'py, PyAny>,
    scheme: &str,
    seed: Option<i128>,
    effort: &str,
    error_model: Option<&str>,
    beta_mode: Option<&str>,
    max_outer: usize,
    starts: Option<usize>,
    stage1: Option<&str>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let (scheme, st, effort) = settings(
        scheme,
        seed.unwrap_or(1),
        (effort, stage1),
        beta_mode,
        max_outer,
        starts,
    )?;
    let model = model_option(error_model)?;
    let mut insts = Vec::new();
    for (i, item) in instances
        .try_iter()
        .map_err(|_| value_error("instances: expected an iterable of bdris.Instance"))?
        .enumerate()
    {
        let item = item?;
        let inst = item.cast::<Instance>().map_err(|_| {
            value_error(format!(
                "instances[{i}]: expected a bdris.Instance, got {}",
                item.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        // Each instance's solver seed as `solve` would take it.
        let s = match seed {
            Some(s) => seed_of(s)?,
            None => inst.get().seed.unwrap_or(1),
        };
        insts.push((with_model(&inst.get().inner, model)?, s));
    }
    let total = insts.len() as u64;
    let done = std::sync::atomic::AtomicU64::new(0);
    let cancel = std::sync::atomic::AtomicBool::new(false);
    use std::sync::atomic::Ordering;
    let (outs, interrupt) = wait::run_interruptible(
        py,
        progress.as_ref(),
        || (done.load(Ordering::SeqCst), total),
        &cancel,
        || {
            insts
                .par_iter()
                .map(|(i, s)| {
                    if cancel.load(Ordering::SeqCst) {
                        return None;
                    }
                    let mut st = st.clone();
                    st.seed = *s;
                    let out = solve_scheme(i, scheme, &st).map(|r| (r, st));
                    done.fetch_add(1, Ordering::SeqCst);
                    Some(out)
                })
                .collect::<Vec<_>>()
        },
    );
    let mut items = Vec::with_capacity(outs.len());
    for o in outs {
        items.push(match o {
            None => py.None().into_bound(py),
            Some(o) => match o.map_err(value_error)? {
                (
                    SchemeOutcome {
                        outcome: Outcome::Solved(s),
                        evaluated_on,
                        ..
                    },
                    st,
                ) => Bound::new(
                    py,
                    Solution::from_solved(
                        &s,
                        &evaluated_on,
                        scheme,
                        (&st, effort),
                        "bdris.solve_many",
                    ),
                )?
                .into_any(),
                (
                    SchemeOutcome {
                        outcome: Outcome::Infeasible(i),
                        ..
                    },
                    _,
                ) => infeasible(py, &i).value(py).clone().into_any(),
            },
        });
    }
    let list = PyList::new(py, items)?;
    if let Some(e) = interrupt {
        let _ = e.value(py).setattr("results", &list);
        return Err(e);
    }
    Ok(list)
}

/// A design from a Solution or a dict {"theta", "v0", "V", "beta"} of arrays, with the
/// scheme and error model it was made with (a dict: proposed, the instance's model).
fn design_of(
    inst: &RsInstance,
    design: &Bound<'_, PyAny>,
) -> PyResult<(Design, Scheme, ErrorModel)> {
    if let Ok(s) = design.cast::<Solution>() {
        let s = s.get();
        s.design.check(inst).map_err(value_error)?;
        return Ok((s.design.clone(), s.made_by(), s.robust_to()));
    }
    let d = design.cast::<PyDict>().map_err(|_| {
        value_error("design: expected a bdris.Solution or a dict with theta, v0, V and beta")
    })?;
    let get = |k: &str| {
        d.get_item(k)?
            .ok_or_else(|| value_error(format!("design: missing `{k}`")))
    };
    let theta: CMat = matrix("theta", &get("theta")?)?;
    let v0 = vector("v0", &get("v0")?)?;
    let v = rows("V", &get("V")?)?;
    let beta = reals("beta", &get("beta")?)?;
    let d = Design { v0, v, beta, theta };
    d.check(inst).map_err(value_error)?;
    Ok((d, Scheme::Proposed, inst.params().error_model))
}

/// The worst-case evaluation of a design (a Solution or a dict of arrays) on `inst`, as
/// a dict: sum-rate, per-user rates, slacks, checks, feasibility (the layout of
/// `bdris solve --json`'s `evaluation`).
#[pyfunction]
fn evaluate<'py>(
    py: Python<'py>,
    inst: &Instance,
    design: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (d, _, _) = design_of(&inst.inner, design)?;
    let ev = rs_evaluate(&inst.inner, &d).map_err(value_error)?;
    record::record(py, "Evaluation", &ev)
}

/// Checks a design against `n` sampled CSI errors of `model` (covariance: ‖ΔH_m‖₂ ≤ δ_m²;
/// vector: ‖Δh_m‖ ≤ δ_m; default: the model the design was made robust to) drawn with
/// `seed`, as `bdris solve --verify`: QoS and EH outage fractions and the true sum-rate. A Solution is checked with the common-rate split it
/// was made with (its error model; ϱ = 0 for a non-robust design).
#[pyfunction]
#[pyo3(signature = (inst, design, n = 1000, model = None, seed = 1))]
fn verify<'py>(
    py: Python<'py>,
    inst: &Instance,
    design: &Bound<'py, PyAny>,
    n: usize,
    model: Option<&str>,
    seed: i128,
) -> PyResult<Bound<'py, PyAny>> {
    let seed = seed_of(seed)?;
    let (d, scheme, made_for) = design_of(&inst.inner, design)?;
    // By default the errors the design was made robust to.
    let model: ErrorModel = model_option(model)?.unwrap_or(made_for);
    // The split the design was made with: on its scheme's design instance, under the
    // error model it was made robust to.
    let designed_for = scheme
        .design_instance(&with_model(&inst.inner, Some(made_for))?)
        .map_err(value_error)?;
    let inner = inst.inner.clone();
    let r = py
        .detach(|| rs_verify(&inner, &designed_for, &d, model, n, seed))
        .map_err(value_error)?;
    record::record(py, "Verification", &r)
}

/// bdris: BD-RIS assisted RSMA-SWIPT designs under imperfect CSI, compiled (Rust).
///
/// Draw a channel with `Scenario.preset(...).realize(seed)` or build an `Instance` from
/// your arrays, then `solve`, `evaluate`, `verify`; `solve_many` runs a list in parallel.
#[pymodule]
#[pyo3(name = "bdris")]
fn bdris_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Scenario>()?;
    m.add_class::<Instance>()?;
    m.add_class::<Solution>()?;
    m.add_class::<record::Record>()?;
    m.add("Infeasible", m.py().get_type::<Infeasible>())?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(solve_many, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::run_sweep, m)?)?;
    Ok(())
}
