"""The boost from a notebook: g(t) and G(t), and the Campbell diagram of the tracked modes.

    pip install ./python matplotlib
    python examples/python/boost_campbell.py            # writes boost_campbell.png
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import hyperbeam_sim as hb  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
scenario = hb.Scenario.load(ROOT / "scenarios" / "x51a-boost-ma6.toml")
result = hb.run(scenario)
s = result.summary
print(f"{scenario.name}: g = {s['final_log_growth']:.3f}, onset t = {s['onset']['time_s']:.4f} s")

fig, (growth, campbell) = plt.subplots(1, 2, figsize=(13, 5))
growth.plot(result.t, result.g, label="g(t): the scenario's z(0)")
if result.G is not None:
    growth.plot(result.t, result.G, "--", label="G(t): the worst unit z(0)")
growth.set(xlabel="t (s)", ylabel="log-amplification", title="Transient growth")
growth.legend()

# Campbell diagram: each tracked mode's frequency against the Mach number at that instant.
import numpy as np  # noqa: E402

mach_at_modes = np.interp(result.modes_t, result.t, result.mach)
for j in range(result.frequency_hz.shape[1]):
    campbell.plot(mach_at_modes, result.frequency_hz[:, j], label=f"mode {j + 1}")
campbell.set(xlabel="Mach", ylabel="ω/2π (Hz)", title="Frozen-time modes along the boost")
campbell.legend()
fig.tight_layout()
fig.savefig("boost_campbell.png", dpi=120)
print("wrote boost_campbell.png")
