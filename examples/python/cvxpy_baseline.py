"""How much faster is bdris than the same algorithm written in CVXPY?

Stage 1 of Algorithm 1 (the SCA on the semidefinite relaxation, eqs. 24-33 with the
covariance error model of Lemma 1) written in CVXPY and solved by Clarabel, the same
interior-point solver (and version) that bdris calls, in two forms: `Stage1`, the problem
built anew at every SCA step (the usual script), and `Stage1Dpp`, the Taylor coefficients
as parameters so that CVXPY compiles once per Stage 1 (its fastest form). For every seed
it runs bdris (`bdris solve --json`, one thread, its own solve time) at the fast and the
default effort, then that SCA from bdris's starting design (Theta = I: the first Stage 1
of a solve) for a few steps, timing each SDP as a script pays it (build + solve; the DPP
form's re-solves, its one-off compilation left out).

A whole CVXPY implementation of Algorithm 1 pays at least that per SDP times the SDPs the
algorithm needs, and more besides (Stages 2 and 3 in numpy, the Gaussian randomization,
the evaluation). So

    lower bound of the speed-up = (bdris's SDPs on that seed) x (CVXPY's median time per
                                  SDP on that seed) / (bdris's whole solve time)

is a floor of the ratio a CVXPY port of the same algorithm would show, per effort; the
same with Clarabel's own time inside CVXPY is the floor no CVXPY overhead can explain.
The first SCA objective of both forms is printed: bdris's first SCA step reaches the same
value (to 1e-6 on the seeds checked), so they solve the same SDP.

Needs numpy and cvxpy (`pip install numpy cvxpy`; CVXPY ships Clarabel) and a release
build of the bdris binary (`cargo build --release -p bdris-cli`). One thread, quiet
machine:

    python examples/python/cvxpy_baseline.py --seeds 20 --bdris target/release/bdris

docs/benchmarks.md ("Against CVXPY") has the table this prints.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import cvxpy as cp
import numpy as np

LN2 = math.log(2.0)


def cmat(d):
    return np.array(d["re"]) + 1j * np.array(d["im"])


def psi_of(eh):
    """EH threshold on the incoming RF power (model.md, eqs. 12-13)."""
    c, d, cmax, thr = eh["c"], eh["d"], eh["c_max_w"], eh["threshold_w"]
    dd = 1.0 / (1.0 + math.exp(c * d))
    return d - math.log(cmax / (cmax * dd + (1.0 - dd) * thr) - 1.0) / c


def channels(inst, theta):
    g, hr, f = cmat(inst["G"]), cmat(inst["h_r"]), cmat(inst["f"])
    return [f[m] + g.conj().T @ theta @ hr[m] for m in range(inst["M"])]


def initial_design(inst, h):
    """bdris's start (`bdris_system::initial_design`): the common precoder along the sum
    of the normalized channels, each private one along its user's, half the power on the
    common stream."""
    p, m = inst["params"]["p_max_w"], inst["M"]
    unit = [x / np.linalg.norm(x) for x in h]
    v0 = sum(unit)
    v0 = v0 / np.linalg.norm(v0) * math.sqrt(p / 2.0)
    return [v0] + [u * math.sqrt(p / (2.0 * m)) for u in unit]


def optimal_beta(inst, h, streams):
    """Stage 2 (model.md): the largest power-splitting ratio the worst-case EH
    constraint allows, beta_m = min(1, 1 - Psi / (sum_i s_m(v_i) + sigma^2))."""
    p = inst["params"]
    psi = psi_of(p["eh"])
    beta = []
    for hu in h:
        d2 = p["csi_error_ratio"] * np.vdot(hu, hu).real
        rf = sum(abs(np.vdot(hu, v)) ** 2 - d2 * np.vdot(v, v).real for v in streams)
        beta.append(min(1.0, 1.0 - psi / (rf + p["noise_w"])))
    return beta


class Stage1:
    """The SDR of Stage 1 in bdris's scaling (docs/model.md, numerical notes): precoder
    matrices in units of P_max, channels in units of sqrt(P_max / sigma_d^2)."""

    def __init__(self, inst, h, beta):
        p = inst["params"]
        kappa = p["p_max_w"] / p["noise_dec_w"]
        k = inst["K"]
        self.k, self.m = k, inst["M"]
        self.beta = beta
        self.r_min = p["r_min_bps_hz"]
        self.noise = p["noise_w"] / p["noise_dec_w"]
        self.noise_bar = [b * self.noise + 1.0 for b in beta]
        self.psi = psi_of(p["eh"]) / p["noise_dec_w"]
        self.plus, self.minus = [], []
        for hu in h:
            hs = hu * math.sqrt(kappa)
            hh = np.outer(hs, hs.conj())
            d2 = p["csi_error_ratio"] * np.vdot(hs, hs).real
            self.plus.append(hh + d2 * np.eye(k))
            self.minus.append(hh - d2 * np.eye(k))

    def w0(self, vr, u, interferers):
        """User u's interference plus noise at the expansion point `vr`."""
        b = self.beta[u]
        return self.noise_bar[u] + sum(
            b * np.trace(self.plus[u] @ vr[i]).real for i in interferers
        )

    def build(self, taylor):
        """The convexified problem with the Taylor bound of log2(w) given by
        `taylor(u, interferers, w)` (an affine expression in w): its variables and
        the cvxpy.Problem."""
        n = self.m + 1
        v = [cp.Variable((self.k, self.k), hermitian=True) for _ in range(n)]
        shares = cp.Variable(self.m, nonneg=True)
        cons = [x >> 0 for x in v]
        cons.append(sum(cp.real(cp.trace(x)) for x in v) <= 1.0)

        def tr(a, x):
            return cp.real(cp.trace(a @ x))

        def rate_bound(u, useful, interferers):
            b = self.beta[u]
            w = self.noise_bar[u] + sum(b * tr(self.plus[u], v[i]) for i in interferers)
            total = w + b * tr(self.minus[u], v[useful])
            return cp.log(total) / LN2 - taylor(u, interferers, w)

        objective = 0
        for u in range(self.m):
            b = self.beta[u]
            phi = rate_bound(u, u + 1, [i for i in range(1, n) if i != u + 1])
            ro = rate_bound(u, 0, list(range(1, n)))
            cons.append(cp.sum(shares) <= ro)
            cons.append(shares[u] + phi >= self.r_min)
            rf = self.noise + sum(tr(self.minus[u], x) for x in v)
            cons.append((1.0 - b) * rf >= self.psi)
            objective = objective + shares[u] + phi
        return v, cp.Problem(cp.Maximize(objective), cons)

    @staticmethod
    def run(v, prob):
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-6, tol_gap_rel=1e-6, tol_feas=1e-6)
        if prob.status not in ("optimal", "optimal_inaccurate"):
            raise RuntimeError(f"CVXPY: {prob.status}")
        return [x.value for x in v], prob.value, prob.solver_stats.solve_time

    def solve(self, vr):
        """Builds and solves the convexification at the expansion point `vr` (one K x K
        matrix per stream); returns the new matrices, the optimum and Clarabel's time."""

        def taylor(u, interferers, w):
            w0 = self.w0(vr, u, interferers)
            return math.log2(w0) + (w - w0) / (w0 * LN2)

        return self.run(*self.build(taylor))


class Stage1Dpp(Stage1):
    """The same SDP written for CVXPY's parameter reuse (DPP): the Taylor coefficients
    are `cp.Parameter`s, so the problem is compiled once per Stage 1 and each SCA step
    only updates them: the fastest CVXPY form of this SCA."""

    def __init__(self, inst, h, beta):
        super().__init__(inst, h, beta)
        self.taylor = []  # (user, interferers, slope, constant)

        def taylor(u, interferers, w):
            slope, const = cp.Parameter(nonneg=True), cp.Parameter()
            self.taylor.append((u, interferers, slope, const))
            return const + slope * w

        self.v, self.prob = self.build(taylor)
        assert self.prob.is_dcp(dpp=True)

    def solve(self, vr):
        for u, interferers, slope, const in self.taylor:
            w0 = self.w0(vr, u, interferers)
            slope.value = 1.0 / (w0 * LN2)
            const.value = math.log2(w0) - 1.0 / LN2
        return self.run(self.v, self.prob)


def cvxpy_first_stage1(inst, max_iters, rel_tol, dpp=False):
    """bdris's first Stage 1 in CVXPY: the SCA from the starting design at Theta = I;
    returns the time of each SDP (build + solve), Clarabel's part of it and the
    objectives."""
    h = channels(inst, np.eye(inst["L"]))
    streams = initial_design(inst, h)
    p = inst["params"]["p_max_w"]
    vr = [np.outer(s, s.conj()) / p for s in streams]
    t0 = time.perf_counter()
    st = (Stage1Dpp if dpp else Stage1)(inst, h, optimal_beta(inst, h, streams))
    build = time.perf_counter() - t0
    times, solver_times, objs = [], [], []
    for _ in range(max_iters):
        t0 = time.perf_counter()
        vr, obj, solver_time = st.solve(vr)
        times.append(time.perf_counter() - t0)
        solver_times.append(solver_time)
        done = len(objs) > 0 and abs(obj - objs[-1]) <= rel_tol * max(1.0, abs(obj))
        objs.append(obj)
        if done:
            break
    if dpp:
        # The construction and the first solve's compilation are paid once per Stage 1;
        # the re-solves alone are the floor of a DPP script's cost per SDP.
        times[0] += build
    return times, solver_times, objs


def bdris_solve(binary, seed, effort, inst_out=None):
    """One `bdris solve` on one thread (the default effort's starts would otherwise run
    on two cores) on the SDR Stage-1 engine, the algorithm written here in CVXPY; its own
    solve time, process start-up not counted."""
    cmd = [binary, "solve", "--seed", str(seed), "--effort", effort, "--stage1", "sdr",
           "--json"]
    if inst_out:
        cmd += ["--instance-out", inst_out]
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    run = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env)
    return json.loads(run.stdout)["stats"]


def quantiles(xs):
    xs = sorted(xs)
    p90 = xs[min(len(xs), math.ceil(0.9 * len(xs))) - 1]
    return xs[0], statistics.median(xs), p90, xs[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 1..N of the default preset")
    ap.add_argument("--bdris", default="target/release/bdris", help="the bdris binary")
    ap.add_argument("--sca-iters", type=int, default=5,
                    help="SCA steps timed per seed in CVXPY (default 5)")
    args = ap.parse_args()
    efforts = ("fast", "default")
    rows = []
    print("seed | CVXPY ms per SDP: rebuilt/DPP/Clarabel alone | first SCA objective: "
          "rebuilt, DPP | per effort: bdris ms, SDPs, speed-up lower bounds (same order)")
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, args.seeds + 1):
            path = str(Path(tmp) / f"inst{seed}.json")
            stats = {e: bdris_solve(args.bdris, seed, e, path if e == "fast" else None)
                     for e in efforts}
            inst = json.loads(Path(path).read_text())
            times, solver_times, objs = cvxpy_first_stage1(inst, args.sca_iters, 1e-4)
            dpp_times, _, dpp_objs = cvxpy_first_stage1(inst, args.sca_iters, 1e-4, dpp=True)
            per_sdp = {
                "rebuilt": statistics.median(times),
                "dpp": statistics.median(dpp_times[1:] or dpp_times),
                "clarabel": statistics.median(solver_times),
            }
            row = {}
            cells = []
            for e, st in stats.items():
                n, t = st["sdp_solves_all_starts"], st["elapsed_s"]
                row[e] = {k: n * x / t for k, x in per_sdp.items()}
                cells.append(f"{e}: {t * 1e3:.0f} ms, {n} SDPs, "
                             + "/".join(f"{row[e][k]:.1f}x" for k in per_sdp))
            rows.append(row)
            print(f"{seed} | " + "/".join(f"{x * 1e3:.1f}" for x in per_sdp.values())
                  + f" | {objs[0]:.6f} {dpp_objs[0]:.6f} | " + " | ".join(cells), flush=True)
    print("\nspeed-up lower bound over the seeds: min / median / p90 / max")
    labels = {"rebuilt": "CVXPY, rebuilt per step", "dpp": "CVXPY, DPP re-solves",
              "clarabel": "Clarabel's time alone"}
    for e in efforts:
        for k, what in labels.items():
            q = quantiles(r[e][k] for r in rows)
            print(f"{e:8} {what:24}: " + " / ".join(f"{x:.1f}x" for x in q))


if __name__ == "__main__":
    main()
