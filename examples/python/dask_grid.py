"""A parameter grid over Dask's local cluster: the onset of the boost against the acceleration
and the burn rate. Scenarios pickle self-contained (vehicle and tables inline), so the workers
need no files.

    pip install ./python "dask[distributed]"
    python examples/python/dask_grid.py
"""

from itertools import product
from pathlib import Path

from distributed import Client, LocalCluster

import hyperbeam_sim as hb

ROOT = Path(__file__).resolve().parents[2]


def onset(scenario: hb.Scenario):
    s = hb.run(scenario).summary
    return None if s["onset"] is None else s["onset"]["time_s"]


if __name__ == "__main__":
    base = hb.Scenario.load(ROOT / "scenarios" / "x51a-boost-ma6.toml")
    grid = list(product([100.0, 200.0, 400.0], [4.2, 8.4]))
    scenarios = [base.with_values({"flight.accel_m_s2": a, "flight.burn[0].rate_kg_m_s": r}) for a, r in grid]
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        onsets = client.gather(client.map(onset, scenarios))
    for (accel, rate), t in zip(grid, onsets):
        print(f"accel {accel:5.0f} m/s2, burn {rate:4.1f} kg/m/s: onset t = {t:.4f} s")
