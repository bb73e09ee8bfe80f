"""Tests of the Python bindings (run by `cargo xtask python`, and by `cargo xtask ci`).

BDRIS_BIN names the `bdris` binary for the CLI comparisons (set by xtask).
"""

import json
import os
import subprocess
import tempfile
import threading
import time

import numpy as np
import pytest

import bdris


def realize(seed=3, **overrides):
    return bdris.Scenario.preset("default", **overrides).realize(seed)


def cplx(obj):
    """A {"re", "im"} pair of the interchange files as a complex array."""
    return np.asarray(obj["re"]) + 1j * np.asarray(obj["im"])


def test_solve_equals_the_cli_bit_for_bit():
    inst = realize(3)
    sol = bdris.solve(inst, seed=3)
    with tempfile.TemporaryDirectory() as d:
        ip = os.path.join(d, "inst.json")
        op = os.path.join(d, "sol.json")
        inst.save(ip)
        subprocess.run(
            [os.environ["BDRIS_BIN"], "solve", "--instance", ip, "--seed", "3", "--out", op],
            check=True,
            capture_output=True,
        )
        with open(op) as f:
            cli = json.load(f)
    assert np.array_equal(sol.theta, cplx(cli["theta"]))
    assert np.array_equal(sol.V, cplx(cli["v"]))
    assert np.array_equal(sol.v0, cplx(cli["v0"]))
    assert np.array_equal(sol.beta, np.asarray(cli["beta"]))
    assert sol.sum_rate == cli["sum_rate_bps_hz"]
    assert sol.feasible
    # The CLI's solution file reads back as a Solution with the same design.
    back = bdris.Solution.from_json(json.dumps(cli), inst)
    assert np.array_equal(back.theta, sol.theta) and back.sum_rate == sol.sum_rate


def test_the_stage1_engine_option_matches_the_cli():
    inst = realize(4)
    with tempfile.TemporaryDirectory() as d:
        ip = os.path.join(d, "inst.json")
        inst.save(ip)
        for engine in ["sdr", "socp"]:
            sol = bdris.solve(inst, seed=4, effort="fast", stage1=engine)
            op = os.path.join(d, f"sol-{engine}.json")
            subprocess.run(
                [os.environ["BDRIS_BIN"], "solve", "--instance", ip, "--seed", "4",
                 "--effort", "fast", "--stage1", engine, "--out", op],
                check=True,
                capture_output=True,
            )
            with open(op) as f:
                cli = json.load(f)
            assert cli["provenance"]["solver"]["stage1"] == engine
            assert np.array_equal(sol.V, cplx(cli["v"])), engine
            assert sol.sum_rate == cli["sum_rate_bps_hz"], engine
    with pytest.raises(ValueError, match="stage1"):
        bdris.solve(inst, stage1="cvx")


def test_instance_from_arrays_round_trips():
    inst = realize(5, p_max_dbm=35)
    again = bdris.Instance(inst.G, inst.h_r, inst.f, p_max_dbm=35)
    for name in ["G", "h_r", "f"]:
        assert np.array_equal(getattr(inst, name), getattr(again, name)), name
    assert again.params == inst.params
    assert (again.K, again.L, again.M) == (3, 30, 4)
    assert bdris.Instance.from_json(inst.to_json()).to_json() == inst.to_json()
    # Same channel, same parameters: the same design.
    assert bdris.solve(again, effort="fast").sum_rate == bdris.solve(inst, effort="fast").sum_rate


def test_bad_arrays_raise_value_error_naming_the_field():
    inst = realize(1)
    with pytest.raises(ValueError, match=r"^G: expected a 2-D numpy array of dtype complex128"):
        bdris.Instance(inst.G.real.astype(np.float32), inst.h_r, inst.f)
    with pytest.raises(ValueError, match=r"^h_r"):
        bdris.Instance(inst.G, inst.h_r[0], inst.f)  # 1-D
    bad = inst.G.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"G\[2\]\[1\]"):
        bdris.Instance(bad, inst.h_r, inst.f)
    with pytest.raises(ValueError, match=r"G must be L × K, h_r M × L and f M × K; got G \(30, 3\), h_r \(4, 29\), f \(4, 3\)"):
        bdris.Instance(inst.G, inst.h_r[:, :29], inst.f)  # L mismatch
    with pytest.raises(ValueError, match=r"^p_max_dbm"):
        bdris.Instance(inst.G, inst.h_r, inst.f, p_max_dbm="loud")
    with pytest.raises(ValueError, match=r"csi_error_ratio"):
        inst.with_params(csi_error_ratio=1.5)
    with pytest.raises(ValueError, match=r"effort"):
        bdris.solve(inst, effort="hard")
    with pytest.raises(ValueError, match=r"scheme"):
        bdris.solve(inst, scheme="b9")
    with pytest.raises(ValueError, match=r"unknown field"):
        bdris.Scenario.preset("default", no_such_field=1)


def test_infeasible_raises_with_the_numbers():
    inst = bdris.Scenario.preset("paper").realize(1)
    with pytest.raises(bdris.Infeasible) as e:
        bdris.solve(inst)
    assert e.value.constraint == "eh"
    assert e.value.user == 0
    assert e.value.proven is True
    assert e.value.required > e.value.reachable > 0
    assert "energy harvesting" in str(e.value)


def test_solve_many_equals_the_loop():
    insts = [realize(s) for s in range(1, 5)] + [bdris.Scenario.preset("paper").realize(1)]
    many = bdris.solve_many(insts, effort="fast", seed=2)
    assert len(many) == 5
    for inst, got in zip(insts[:4], many[:4]):
        one = bdris.solve(inst, effort="fast", seed=2)
        assert isinstance(got, bdris.Solution)
        assert np.array_equal(got.theta, one.theta) and got.sum_rate == one.sum_rate
    assert isinstance(many[4], bdris.Infeasible)


def test_the_gil_is_released_while_solving():
    inst = realize(2)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    t0 = time.perf_counter()
    # The thorough effort: several starts, long enough (> 50 ms) on any machine to see
    # the counter run beside it.
    bdris.solve(inst, seed=2, effort="thorough")
    t1 = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if t0 < x < t1]
    # The counter ticks about every millisecond when it can run; a solve holding the
    # GIL would leave it at 0–1 ticks for its whole duration.
    assert t1 - t0 > 0.05
    assert len(during) >= 20, (len(during), t1 - t0)


def test_evaluate_and_verify():
    inst = realize(4, csi_error_ratio=0.05)
    cov = bdris.solve(inst, effort="fast", seed=4)
    vec = bdris.solve(inst, effort="fast", seed=4, error_model="vector")
    ev = bdris.evaluate(inst, cov)
    assert ev["sum_rate_bps_hz"] == cov.sum_rate and ev["feasible"]
    # The same design given as a dict of arrays.
    d = {"theta": cov.theta, "v0": cov.v0, "V": cov.V, "beta": cov.beta}
    assert bdris.evaluate(inst, d)["sum_rate_bps_hz"] == cov.sum_rate
    r = bdris.verify(inst, cov, 300, "covariance")
    assert r["qos_outage"] == 0.0 and r["eh_outage"] == 0.0  # Lemma 1
    assert bdris.verify(inst, cov, 300, "vector")["eh_outage"] > 0.0
    assert (cov.error_model, vec.error_model) == ("covariance", "vector")
    # The Solution knows the model it was made for: no need to change the instance.
    rv = bdris.verify(inst, vec, 300, "vector")
    assert rv["qos_outage"] == 0.0 and rv["eh_outage"] == 0.0
    # The price of robustness to vector errors, design by design: a vector error of norm
    # δ lowers every useful power and raises every interference at least as much as
    # Lemma 1's covariance error, so each design's vector worst case is the lower one.
    # (Comparing the two solves' rates instead would compare two local optima.)
    vinst = realize(4, csi_error_ratio=0.05, design__error_model="vector")
    assert vinst.params["error_model"] == "vector"
    assert bdris.evaluate(vinst, cov)["sum_rate_bps_hz"] < cov.sum_rate
    assert bdris.evaluate(inst, vec)["sum_rate_bps_hz"] > vec.sum_rate
    assert bdris.evaluate(vinst, vec)["sum_rate_bps_hz"] == vec.sum_rate
    with pytest.raises(ValueError, match=r"missing `beta`"):
        bdris.evaluate(inst, {"theta": cov.theta, "v0": cov.v0, "V": cov.V})


def test_results_read_as_attributes_and_as_dicts():
    import json
    import pickle

    inst = realize(4)
    sol = bdris.solve(inst, effort="fast")
    ev = bdris.evaluate(inst, sol)
    # Attributes, nested records and the dict they were, alike.
    assert ev.sum_rate_bps_hz == ev["sum_rate_bps_hz"] == sol.sum_rate
    assert ev.feasible and ev.checks.qos and "checks" in ev and len(ev.users) == len(sol.rates)
    assert ev.users[1].rate_bps_hz == ev["users"][1]["rate_bps_hz"] == sol.rates[1]
    assert type(ev.users[0]).__name__ == "Record" and repr(ev.users[0]).startswith("User(")
    assert repr(ev).startswith("Evaluation(") and "feasible=True" in repr(ev)
    assert set(ev.keys()) == set(json.loads(json.dumps(ev.to_dict())))
    assert ev == ev.to_dict() and ev == sol.evaluation
    assert pickle.loads(pickle.dumps(ev)) == ev
    with pytest.raises(AttributeError, match=r"no field `sumrate`; fields: .*sum_rate_bps_hz"):
        ev.sumrate
    r = bdris.verify(inst, sol, n=50)
    assert repr(r).startswith("Verification(") and r.qos_outage == r["qos_outage"]


def test_solution_json_round_trip():
    inst = realize(6)
    sol = bdris.solve(inst, effort="fast", seed=6)
    back = bdris.Solution.from_json(sol.to_json(), inst)
    for name in ["theta", "v0", "V", "beta", "common_rates"]:
        assert np.array_equal(getattr(back, name), getattr(sol, name)), name
    assert back.sum_rate == sol.sum_rate
    assert isinstance(sol.trace, list) and sol.trace[-1]["sum_rate_bps_hz"] == sol.sum_rate
    assert sol.stats["ao_iterations"] == len(sol.trace) - 1


def test_python_and_cli_write_one_solution_file():
    """`Solution.to_json()` has the layout of `bdris solve --out` (the same keys, the same
    provenance fields) and `bdris solve --from` re-solves it to the same design; reading
    a file takes its scheme, and a conflicting one is refused."""
    inst = realize(5, ris_elements=8)
    sol = bdris.solve(inst, scheme="b1", effort="fast", seed=5)
    with tempfile.TemporaryDirectory() as d:
        ip, op, pp = (os.path.join(d, n) for n in ["inst.json", "cli.json", "py.json"])
        inst.save(ip)
        subprocess.run(
            [os.environ["BDRIS_BIN"], "solve", "--instance", ip, "--seed", "5",
             "--scheme", "b1", "--effort", "fast", "--out", op],
            check=True,
            capture_output=True,
        )
        with open(op) as f:
            cli = json.load(f)
        py = json.loads(sol.to_json())
        assert set(py) == set(cli)
        assert set(py["provenance"]) == set(cli["provenance"])
        assert py["provenance"]["solver"] == cli["provenance"]["solver"]
        assert py["provenance"]["instance"] == {"api": "Python bdris.solve"}
        assert py["theta"] == cli["theta"] and py["evaluation"] == cli["evaluation"]
        with open(pp, "w") as f:
            f.write(sol.to_json())
        out = subprocess.run(
            [os.environ["BDRIS_BIN"], "solve", "--json", "--from", pp],
            check=True,
            capture_output=True,
            text=True,
        )
        assert json.loads(out.stdout)["reproduces"]["same_design"] is True
    back = bdris.Solution.from_json(json.dumps(cli), inst)
    assert back.scheme == "b1" and back == sol
    rates = [[r["sum_rate_bps_hz"] for r in x.trace] for x in (back, sol)]
    assert rates[0] == rates[1]
    with pytest.raises(ValueError, match="scheme"):
        bdris.Solution.from_json(json.dumps(cli), inst, scheme="proposed")
    # A design alone reads too, with the scheme given (default proposed) and no solve.
    bare = {k: cli[k] for k in ["theta", "v0", "v", "beta"]}
    alone = bdris.Solution.from_json(json.dumps(bare), inst, scheme="b1")
    assert alone == sol and alone.trace is None and alone.stats is None
    assert "provenance" not in json.loads(alone.to_json())


def test_cli_exports_read_in_numpy_and_matlab_format():
    """`bdris solve --export x.npz --export x.mat`: numpy.load and scipy.io.loadmat read
    the same design as the JSON solution file, in the documented layout."""
    with tempfile.TemporaryDirectory() as d:
        paths = {e: os.path.join(d, "sol." + e) for e in ["json", "npz", "mat"]}
        subprocess.run(
            [os.environ["BDRIS_BIN"], "solve", "--seed", "2", "--effort", "fast",
             "--out", paths["json"], "--export", paths["npz"], "--export", paths["mat"]],
            check=True,
            capture_output=True,
        )
        with open(paths["json"]) as f:
            j = json.load(f)
        z = np.load(paths["npz"])
        assert z["theta"].dtype == np.complex128 and z["theta"].shape == (30, 30)
        assert np.array_equal(z["theta"], cplx(j["theta"]))
        assert np.array_equal(z["V"], cplx(j["v"])) and z["V"].shape == (4, 3)
        assert np.array_equal(z["v0"], cplx(j["v0"])) and z["v0"].shape == (3,)
        assert np.array_equal(z["beta"], np.asarray(j["beta"]))
        assert float(z["sum_rate_bps_hz"]) == j["sum_rate_bps_hz"]
        inst = bdris.Instance.from_json(json.dumps(j["provenance"]["solved_instance"]))
        assert np.array_equal(z["G"], inst.G) and np.array_equal(z["h_r"], inst.h_r)
        sio = pytest.importorskip("scipy.io")
        m = sio.loadmat(paths["mat"])
        assert np.array_equal(m["theta"], z["theta"])
        assert np.array_equal(m["V"], z["V"])
        assert m["v0"].shape == (3, 1) and np.array_equal(m["v0"][:, 0], z["v0"])
        assert np.array_equal(m["beta"][:, 0], z["beta"])
        assert m["sum_rate_bps_hz"][0, 0] == j["sum_rate_bps_hz"]


SWEEP = """
title = "BD-RIS vs single-connected"
kind = "sum-rate"
[x]
key = "p_max_dbm"
values = [20, 30]
[[series]]
label = "BD-RIS"
scheme = "proposed"
[[series]]
label = "single-connected"
scheme = "b1"
"""


def records_of(path):
    """A results file's records without their solve times, sorted."""
    out = []
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            r.pop("time_s")
            out.append(json.dumps(r, sort_keys=True))
    return sorted(out)


def test_run_sweep_equals_bdris_sweep():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "mine.toml")
        with open(path, "w") as f:
            f.write(SWEEP)
        seen = []
        res = bdris.run_sweep(
            path,
            out=os.path.join(d, "py"),
            quick=True,
            realizations=1,
            threads=2,
            verbose=False,
            progress=lambda done, total: seen.append((done, total)),
        )
        subprocess.run(
            [os.environ["BDRIS_BIN"], "sweep", path, "--quick", "--realizations", "1",
             "--threads", "2", "--out", os.path.join(d, "cli")],
            check=True,
            capture_output=True,
        )
        assert res["dir"] == os.path.join(d, "py", "mine")
        assert records_of(os.path.join(res["dir"], "results.jsonl")) == records_of(
            os.path.join(d, "cli", "mine", "results.jsonl")
        )
        rows = res["rows"]
        assert len(rows) == 4 and {r["label"] for r in rows} == {"BD-RIS", "single-connected"}
        for x in (20.0, 30.0):
            at = {r["label"]: r["mean"] for r in rows if r["x"] == x}
            assert at["BD-RIS"] >= at["single-connected"]
        # The surfaces' tunable impedances at L = 30: L² for the BD-RIS, L for the RIS.
        assert {r["label"]: r["impedances"] for r in rows} == {
            "BD-RIS": 900, "single-connected": 30}
        assert seen and seen[-1] == (4, 4), seen
        # A bad file names itself; a figure that does not exist is refused.
        with pytest.raises(ValueError, match="nope.toml"):
            bdris.run_sweep(os.path.join(d, "nope.toml"), out=d, verbose=False)
        with pytest.raises(ValueError, match="no figure 2"):
            bdris.run_sweep(2, out=d, verbose=False)


def test_run_sweep_stops_on_interrupt_and_resumes():
    with tempfile.TemporaryDirectory() as d:
        calls = []

        def stop_after_first(done, total):
            calls.append(done)
            if done >= 1:
                raise KeyboardInterrupt

        kw = dict(out=d, quick=True, realizations=6, threads=1, verbose=False)
        with pytest.raises(KeyboardInterrupt):
            bdris.run_sweep(6, progress=stop_after_first, **kw)
        results = os.path.join(d, "fig6", "results.jsonl")
        kept = len(records_of(results))
        assert 1 <= kept < 2 * 3 * 6, kept
        res = bdris.run_sweep(6, resume=True, **kw)
        assert len(records_of(results)) == 2 * 3 * 6
        assert len(res["rows"]) == 2 * 3


def test_shapes_are_checked_together_and_float64_is_taken():
    inst = realize(1)
    with pytest.raises(ValueError, match=r"got G \(3, 30\), h_r \(4, 30\), f \(4, 3\) \(G looks transposed"):
        bdris.Instance(inst.G.T.copy(), inst.h_r, inst.f)
    with pytest.raises(ValueError, match=r"h_r looks transposed"):
        bdris.Instance(inst.G, inst.h_r.T.copy(), inst.f)
    # A real float64 channel is upcast exactly.
    real = bdris.Instance(inst.G.real.copy(), inst.h_r.real.copy(), inst.f.real.copy())
    assert np.array_equal(real.G, inst.G.real.astype(complex))


def test_objects_pickle_compare_and_print_as_python():
    import pickle

    sc = bdris.Scenario.preset("default", p_max_dbm=35)
    assert pickle.loads(pickle.dumps(sc)) == sc
    assert bdris.Scenario.from_toml(sc.to_toml()) == sc
    assert sc.with_params(p_max_dbm=40).fields["p_max_dbm"] == 40
    assert sc != bdris.Scenario.preset()
    inst = sc.realize(7)
    back = pickle.loads(pickle.dumps(inst))
    assert back == inst and back.seed == 7
    assert bdris.Instance.from_json(inst.to_json()) == inst
    assert "p_max_dbm=35" in repr(inst) and "error_model='covariance'" in repr(inst)
    sol = bdris.solve(inst, effort="fast")
    assert "feasible=True" in repr(sol)
    # The copy solves to the same bits (its default solver seed came along).
    assert bdris.solve(back, effort="fast").sum_rate == sol.sum_rate
    # A solution pickles to the same design and evaluation, bit for bit (a pool or a
    # joblib cache hands back what it was given), trace and stats included.
    again = pickle.loads(pickle.dumps(sol))
    assert again == sol and again.sum_rate == sol.sum_rate and again.scheme == sol.scheme
    assert (again.theta == sol.theta).all() and (again.V == sol.V).all()
    assert again.stats == sol.stats and again.trace == sol.trace
    assert again.evaluation == sol.evaluation and again.error_model == sol.error_model
    assert bdris.solve(inst, scheme="b1", effort="fast") != sol


def test_options_that_are_no_fields_or_numbers_are_refused():
    inst = realize(1)
    with pytest.raises(ValueError, match=r"^K: not a scenario field; K is `bs_antennas`"):
        bdris.Scenario.preset(K=4)
    with pytest.raises(ValueError, match=r"p_max_dbm.*not a number"):
        inst.with_params(p_max_dbm="30")
    assert inst.with_params(design__error_model="vector").params["error_model"] == "vector"
    with pytest.raises(ValueError, match=r"^seed: expected an integer from 0"):
        bdris.solve(inst, seed=-1)
    with pytest.raises(ValueError, match=r"^seed"):
        bdris.Scenario.preset().realize(-3)
    # A runaway key is echoed clipped, not whole.
    with pytest.raises(ValueError, match=r"characters left out") as e:
        bdris.Scenario.preset(**{"x" * 100_000: 1})
    assert len(str(e.value)) < 1000


def test_the_seed_rule_is_the_clis():
    # realize(seed=7) then solve: the channel and the solver seed of `bdris solve --seed 7`.
    inst = bdris.Scenario.preset().realize(7)
    sol = bdris.solve(inst, scheme="b2")
    out = subprocess.run(
        [os.environ["BDRIS_BIN"], "solve", "--seed", "7", "--scheme", "b2", "--json"],
        check=True,
        capture_output=True,
    )
    assert json.loads(out.stdout)["sum_rate_bps_hz"] == sol.sum_rate
    # An explicit seed wins, as --solver-seed does.
    assert bdris.solve(inst, scheme="b2", seed=1).sum_rate == bdris.solve(
        bdris.Instance.from_json(inst.to_json()), scheme="b2"
    ).sum_rate


def test_verify_defaults_to_the_designs_error_model():
    inst = realize(2)
    sol = bdris.solve(inst, effort="fast")
    assert sol.error_model == "covariance"
    assert bdris.verify(inst, sol, n=100) == bdris.verify(inst, sol, n=100, model="covariance")
    # A covariance-robust design has no QoS outage under the errors it was made for.
    assert bdris.verify(inst, sol, n=100)["qos_outage"] == 0.0


def test_solve_many_takes_any_iterable_reports_progress_and_stops():
    seen = []
    gen = (realize(s) for s in range(1, 4))
    many = bdris.solve_many(gen, effort="fast", progress=lambda d, t: seen.append((d, t)))
    assert len(many) == 3 and seen[-1] == (3, 3)
    # Each instance with its own seed, as a loop of solve.
    for s, got in zip(range(1, 4), many):
        assert got.sum_rate == bdris.solve(realize(s), effort="fast").sum_rate

    def stop(done, total):
        if done >= 1:
            raise KeyboardInterrupt

    insts = [realize(s) for s in range(1, 9)]
    with pytest.raises(KeyboardInterrupt) as e:
        bdris.solve_many(insts, effort="default", progress=stop)
    partial = e.value.results
    assert len(partial) == 8
    finished = [p for p in partial if p is not None]
    assert 1 <= len(finished) < 8
    with pytest.raises(ValueError, match=r"instances\[1\]: expected a bdris.Instance"):
        bdris.solve_many([insts[0], "nope"])


def test_reciprocal_surfaces_are_symmetric():
    inst = realize(2)
    for scheme in ["reciprocal", "group-reciprocal:5"]:
        sol = bdris.solve(inst, scheme=scheme, effort="fast")
        assert sol.feasible and sol.scheme == scheme
        assert (sol.theta == sol.theta.T).all()
        assert sol.tunable_impedances == {"reciprocal": 465, "group-reciprocal:5": 90}[scheme]
        assert json.loads(sol.to_json())["tunable_impedances"] == sol.tunable_impedances
    with pytest.raises(ValueError, match=r"group size 7 does not divide L = 30"):
        bdris.solve(inst, scheme="group-reciprocal:7")
    tree = bdris.solve(inst, scheme="tree", effort="fast")
    assert (tree.theta == tree.theta.T).all() and tree.tunable_impedances == 59
