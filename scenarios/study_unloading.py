"""The quasi-static wheel unloading and its DMC for every run of a stored sweep (docs/method.md section 4).

A sweep made before the quasi-static unloading holds no ``quasi_static_unloading``
and ``dmc_unloading``; today's ``railmodel sweep`` writes them with every run.
This script computes the estimate of each run's case, coupler, speed and
braking coefficient over the train positions the run covered (as ``railmodel
simulate`` does: from the scenario's start position over ``speed x sim_time_s``),
and writes both columns into the sweep's summary.csv, ``dmc_unloading`` being
the run's ``max_unloading`` over the estimate. Quasi-static only: seconds.

    python scenarios/study_unloading.py [--sweep docs/study]
"""

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    import numpy as np
    import pandas as pd

    from railmodel.files import write_text
    from railmodel.scenario import assess_scenario
    from railmodel.sweep import COLUMNS, load_run_scenario

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sweep", type=Path, default=ROOT / "docs" / "study", help="sweep directory (its summary.csv)")
    args = parser.parse_args(argv)
    table = pd.read_csv(args.sweep / "summary.csv")
    estimates = []
    for row in table.itertuples():
        setup = load_run_scenario(str((ROOT / row.scenario).resolve()), row.speed_kmh, row.braking, row.coupler)
        sim = setup.scenario.simulation
        s_front = sim.start_position + np.linspace(0.0, setup.scenario.speed * max(row.sim_time_s, 1e-3), 201)
        estimates.append(assess_scenario(setup, s_front=s_front).unloading)
    table["quasi_static_unloading"] = estimates
    table["dmc_unloading"] = table["max_unloading"] / table["quasi_static_unloading"].where(
        table["quasi_static_unloading"] > 0)
    write_text(args.sweep / "summary.csv", table[[c for c in COLUMNS if c in table]].to_csv(index=False))
    print(f"wrote quasi_static_unloading and dmc_unloading of {len(table)} runs into {args.sweep / 'summary.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
