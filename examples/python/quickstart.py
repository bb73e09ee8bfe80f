"""bdris from Python: draw channels, solve, compare the fully-connected BD-RIS with the
single-connected RIS (Benchmark 1) over 20 realizations, check robustness, and plot
with matplotlib if it is installed.

    pip install ./crates/bdris-py      # or: cargo xtask python --wheel
    python examples/python/quickstart.py
"""

import time

import numpy as np

import bdris

scenario = bdris.Scenario.preset("default", p_max_dbm=30)
print(scenario)

# One realization: the channels are numpy arrays (G is L×K, row m of h_r is h_{r,m}).
inst = scenario.realize(seed=1)
print(inst, inst.G.shape, inst.h_r.shape, inst.f.shape)

sol = bdris.solve(inst, scheme="proposed", seed=1)
print(sol)
print("  beta", np.round(sol.beta, 4), "common rates", np.round(sol.common_rates, 4))
print("  Θ unitary:", np.allclose(sol.theta @ sol.theta.conj().T, np.eye(inst.L)))
print("  time", round(sol.stats["elapsed_s"] * 1e3), "ms,", sol.stats["sdp_solves"], "SDPs")

# Proposed vs Benchmark-1 over 20 realizations (the same channels for both: paired).
insts = [scenario.realize(seed=s) for s in range(1, 21)]
t0 = time.perf_counter()
proposed = bdris.solve_many(insts, scheme="proposed", seed=1)
b1 = bdris.solve_many(insts, scheme="b1", seed=1)
elapsed = time.perf_counter() - t0


def rate(x):
    return x.sum_rate if isinstance(x, bdris.Solution) else 0.0  # infeasible counts as 0


rp = np.array([rate(x) for x in proposed])
rb = np.array([rate(x) for x in b1])
print(f"40 solves in {elapsed:.1f} s")
print(f"mean worst-case sum-rate: proposed {rp.mean():.3f}, b1 {rb.mean():.3f} bit/s/Hz")
print("proposed ≥ b1 on every realization:", bool(np.all(rp >= rb)))

# Robustness: the paper's design under the vector error it states, and the design made
# robust to it (`error_model="vector"`, ~10× slower).
noisy = inst.with_params(csi_error_ratio=0.05)
cov = bdris.solve(noisy, seed=1, effort="fast")
vec = bdris.solve(noisy, seed=1, effort="fast", error_model="vector")
for name, s in [("covariance-robust", cov), ("vector-robust", vec)]:
    r = bdris.verify(noisy, s, n=1000, model="vector")
    print(f"{name}: worst case {s.sum_rate:.3f}, vector-error EH outage {r['eh_outage']:.1%}, QoS outage {r['qos_outage']:.1%}")

try:
    bdris.solve(bdris.Scenario.preset("paper").realize(1))
except bdris.Infeasible as e:
    print("paper preset:", e.constraint, "user", e.user, "proven" if e.proven else "", "-", e)

try:
    import matplotlib.pyplot as plt
except ImportError:
    print("(matplotlib not installed: no plot)")
else:
    order = np.argsort(rb)
    plt.figure(figsize=(3.5, 2.6))
    plt.plot(rb[order], "s-", label="single-connected (B1)")
    plt.plot(rp[order], "o-", label="fully connected (proposed)")
    plt.xlabel("realization (sorted by B1)")
    plt.ylabel("sum-rate (bit/s/Hz)")
    plt.legend(fontsize=7)
    plt.tight_layout()
    plt.savefig("quickstart.png", dpi=200)
    print("wrote quickstart.png")
