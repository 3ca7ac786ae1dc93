"""A 16-variant Monte Carlo of the outer-race BPFO, notebook style.

The paper's Table-1 bearing at 15,000 r/min with a 1 × 0.1 mm outer-race
spall, the lubricant's limiting traction coefficient drawn uniformly over
0.02–0.08 per variant: how far do the dynamic and the envelope BPFO scatter
around the kinematic one? Run from the repository's top folder:

    python examples/python/monte_carlo.py [histogram.png]

(about a minute on two cores on the CPU reference). With matplotlib
installed, it draws the BPFO histogram; without it, it prints the table.
"""

import sys

import numpy as np

import ballpass

# %% The ensemble: 16 variants, mu_inf drawn per variant from seed 7.
e = ballpass.ensemble(
    variants=16,
    vary={"traction.mu_inf": (0.02, 0.08)},
    random=True,
    seed=7,
    set={
        "defect.race": "outer",
        "defect.angle_deg": 100,
        "simulation.settle_s": 0.03,
        "simulation.duration_s": 0.06,
    },
    progress=True,
)
print(e)

# %% The results: one dict per variant, the `simulate --json` keys.
ok = [r for r in e.results if "bpfo_hz_dynamic" in r]
mu = np.array([r["parameters"]["traction.mu_inf"] for r in ok])
dynamic = np.array([r["bpfo_hz_dynamic"] for r in ok])
env = np.array([r["bpfo_hz_envelope"] if r["bpfo_hz_envelope"] is not None else np.nan for r in ok])
kinematic = ok[0]["bpfo_hz_kinematic"]
print(f"kinematic BPFO {kinematic:.2f} Hz")
print(f"dynamic BPFO   {dynamic.mean():.2f} ± {dynamic.std(ddof=1):.2f} Hz ({100 * (dynamic.mean() / kinematic - 1):+.2f} %)")
print(f"envelope BPFO  {np.nanmean(env):.2f} ± {np.nanstd(env, ddof=1):.2f} Hz ({np.isfinite(env).sum()} of {len(env)} located)")
for m, d, v in zip(mu, dynamic, env):
    print(f"  mu_inf {m:.4f}: dynamic {d:8.2f} Hz, envelope {v:8.2f} Hz")

# %% The envelope of one variant's signal, from the float32 matrix.
first = ballpass.envelope(e.signals[0], e.fs, bearing="niu2015", shaft_hz=250.0)
print(f"variant 0: diagnosis {first['diagnosis']}, band {first['band_hz'][0]:.0f}-{first['band_hz'][1]:.0f} Hz")

# %% The histogram (matplotlib is optional).
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no histogram")
    sys.exit(0)

fig, ax = plt.subplots(figsize=(7, 4))
bins = np.linspace(min(dynamic.min(), np.nanmin(env), kinematic) - 2, max(dynamic.max(), np.nanmax(env), kinematic) + 2, 25)
ax.hist(dynamic, bins=bins, alpha=0.7, label="dynamic (orbit speed)")
ax.hist(env[np.isfinite(env)], bins=bins, alpha=0.7, label="envelope spectrum")
ax.axvline(kinematic, color="k", linestyle="--", label="kinematic (Eq. 1)")
ax.set_xlabel("BPFO [Hz]")
ax.set_ylabel("variants")
ax.set_title("16 variants, traction.mu_inf ~ U(0.02, 0.08), 15,000 r/min")
ax.legend()
out = sys.argv[1] if len(sys.argv) > 1 else "bpfo_histogram.png"
fig.savefig(out, dpi=120, bbox_inches="tight")
print(f"wrote {out}")
