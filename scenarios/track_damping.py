"""The switch's chatter against the contact damping, the track model and the normal contact (docs/validation.md).

Runs the turnout-braking scenario (mu = 0.4, Scharfenberg, 40 km/h) for
each cell of :data:`CELLS`: a normal contact (Hertz ellipses or the
strip-wise Kik-Piotrowski law), a ``simulation.track_model`` (rigid, the
one-layer or the two-layer co-running sections, docs/track_data.md) and a
``simulation.contact_damping`` (Hunt-Crossley, s/m; steel's own is
0.08-0.32 s/m). Each cell gives the worst wheel's chatter and all wheels'
(:func:`railmodel.evaluation.chatter_time`), max Y/Q after the 50 ms rule,
the largest per-bogie H/Q and the peak raw wheel forces Q and Y (the
turnout's impacts), and prints the table:

    python scenarios/track_damping.py [--out out/track_damping] [--json]

Finished runs are kept in ``--out`` (one JSON per cell): a rerun computes
only the missing ones.
"""

import argparse
import json
import sys
from pathlib import Path

from railmodel.config import load_scenario
from railmodel.simulation import simulate

SCENARIO = Path(__file__).resolve().parent / "turnout_braking.yaml"
#: the table's columns: (label, normal contact, track model)
COLUMNS = (
    ("Hertz ellipses, rigid", "hertz", "rigid"),
    ("Hertz ellipses, one layer", "hertz", "co_running"),
    ("Hertz ellipses, two layers", "hertz", "co_running_two_layer"),
    ("strips, rigid", "kik_piotrowski", "rigid"),
    ("strips, one layer", "kik_piotrowski", "co_running"),
    ("strips, two layers (shipped)", "kik_piotrowski", "co_running_two_layer"),
)
#: the table's rows: (label, contact damping in s/m)
ROWS = (("10 s/m (in place of the track's damping)", 10.0), ("3 s/m", 3.0), ("1 s/m", 1.0),
        ("0.32 s/m (steel, upper)", 0.32), ("0.2 s/m (steel; shipped)", 0.2), ("0.08 s/m (steel, lower)", 0.08))
#: the cells that are run: (normal contact, track model, contact damping)
CELLS = (
    ("hertz", "rigid", 10.0), ("hertz", "co_running", 1.0), ("hertz", "co_running_two_layer", 0.2),
    *(("kik_piotrowski", track, damping) for track in ("rigid", "co_running") for damping in (10.0, 3.0, 1.0)),
    *(("kik_piotrowski", "co_running_two_layer", damping) for damping in (10.0, 1.0, 0.32, 0.2, 0.08)),
)


def run_cell(out, normal_contact, track_model, contact_damping):
    """One cell's figures (computed, or read back from ``out``)."""
    path = out / f"{normal_contact}_{track_model}_cd{contact_damping:g}.json"
    if path.exists():
        return json.loads(path.read_text())
    setup = load_scenario(SCENARIO).with_simulation(normal_contact=normal_contact, track_model=track_model,
                                                   contact_damping=contact_damping)
    summary = simulate(setup, progress=True).summary
    figures = {k: summary[k] for k in ("derailed", "derailment", "sim_time_s", "max_chatter_s", "total_chatter_s",
                                       "max_Y_Q", "max_bogie_H_Q")}
    figures.update(peak_Q_N=max(w["max_Q_N"] for w in summary["wheels"]),
                   peak_Y_N=max(w["max_Y_N"] for w in summary["wheels"]))
    path.write_text(json.dumps(figures, indent=1) + "\n")
    return figures


def cell_text(figures):
    """``worst / all wheels' chatter, max Y/Q, per-bogie H/Q, the raw peak Q / Y of any wheel (kN)``; a
    derailment with its cause and time."""
    text = f"{figures['max_chatter_s']:.3g} / {figures['total_chatter_s']:.3g} s"
    if figures["derailed"]:
        d = figures["derailment"]
        return f"{text}, then {d['cause']} at {d['time_s']:.2f} s"
    return (f"{text}, {figures['max_Y_Q']:.3f}, {figures['max_bogie_H_Q']:.3f}, "
            f"{figures['peak_Q_N'] / 1e3:.0f} / {figures['peak_Y_N'] / 1e3:.0f} kN")


def markdown(results):
    """The table: a row per contact damping, a column per normal contact and track model."""
    lines = ["| contact damping | " + " | ".join(label for label, _, _ in COLUMNS) + " |",
             "|---" * (len(COLUMNS) + 1) + "|"]
    for label, damping in ROWS:
        cells = [cell_text(results[(nc, track, damping)]) if (nc, track, damping) in results else ""
                 for _, nc, track in COLUMNS]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out/track_damping"),
                        help="run store (default out/track_damping)")
    parser.add_argument("--json", action="store_true", help="print the cells as JSON instead of Markdown")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = {cell: run_cell(args.out, *cell) for cell in CELLS}
    print(json.dumps([{"normal_contact": nc, "track_model": t, "contact_damping": d, **f}
                      for (nc, t, d), f in results.items()], indent=1) if args.json else markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
