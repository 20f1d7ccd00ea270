"""``railmodel bench <what>``: benchmarks (not tests): ``contact``; more register beside it."""

import json


def _contact(args):
    from railmodel.bench import contact_benchmark

    res = contact_benchmark(wheelsets=args.wheelsets, repeats=args.repeats)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['wheels']} wheels ({res['patches_in_contact']} patches in contact, "
              f"{res['two_point_wheels']} wheels in two-point contact), FASTSIM grid "
              f"{res['grid'][0]} x {res['grid'][1]}")
        print(f"compiled: {res['us_per_eval']:.1f} us per evaluation (median); numpy "
              f"{res['numpy_us_per_eval']:.0f} us; speed-up {res['speedup']:.0f}x")
        print(f"Kik-Piotrowski normal contact: {res['kik_piotrowski_us_per_eval']:.1f} us per evaluation, "
              f"{res['kik_piotrowski_ratio']:.1f}x the multi-Hertzian law")
    return 0


def _add_contact(sub):
    p = sub.add_parser(
        "contact",
        help="wheel-rail forces of all 64 wheels of the train in one compiled call",
        description=(
            "Times the run-time contact kernel (table interpolation, multi-Hertzian normal "
            "contact, creepages, FASTSIM) for the 32 wheelsets of the 8-vehicle train, "
            "lateral shifts spread over tread and flange contact; prints the median "
            "microseconds per evaluation and the speed-up over the plain numpy version."
        ),
    )
    p.add_argument("--wheelsets", type=int, default=32, help="number of wheelsets (default 32)")
    p.add_argument("--repeats", type=int, default=31, help="timed batches (median taken)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_contact)


def _train(args):
    from railmodel.bench_train import DEFAULT_SCENARIO, train_benchmark
    from railmodel.errors import RailmodelError

    if args.repeat < 1:
        raise RailmodelError(f"--repeat = {args.repeat}: expected a whole number of 1 or more")

    res = train_benchmark(scenario=args.scenario or DEFAULT_SCENARIO, duration=args.duration,
                          progress=not args.json, normal_contact=args.normal_contact, repeats=args.repeat)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['dof']} DOF, {res['normal_contact']} contact, {res['threads']} threads, "
              f"{res['sim_time_s']:.2f} s simulated in {res['steps']} steps: contact "
              f"{res['wall_s']:.1f} s wall, linear-spring floor {res['floor_wall_s']:.1f} s, ratio "
              f"{res['ratio_vs_floor']:.2f} (median of {len(res['ratios'])}: "
              f"{', '.join(f'{r:.2f}' for r in res['ratios'])}; set-up {res['setup_s']:.1f} s not included)")
    return 0


def _add_train(sub):
    p = sub.add_parser(
        "train",
        help="full train with wheel-rail contact against the same train on linear springs",
        description=(
            "Simulates the full train (8 vehicles, 336 DOF, 64 wheels with two-point contact and "
            "FASTSIM) through the turnout-braking case, then the same model with the wheel-rail "
            "contact replaced by linear springs (the floor), and prints sim_time_s, wall_s, "
            "floor_wall_s, ratio_vs_floor, dof and steps."
        ),
    )
    p.add_argument("--duration", type=float, default=10.0, help="simulated time, s (default 10)")
    p.add_argument("--scenario", help="scenario YAML (default: the shipped turnout_braking.yaml)")
    p.add_argument("--normal-contact", choices=("hertz", "kik_piotrowski"),
                   help="normal contact model instead of the scenario's simulation.normal_contact")
    p.add_argument("--repeat", type=int, default=3,
                   help="pairs of runs (contact, floor) in turn; the medians are reported (default 3)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_train)


def _curving(args):
    from railmodel.bench_train import CURVING_SCENARIO, curving_benchmark

    res = curving_benchmark(scenario=args.scenario or CURVING_SCENARIO, braking=args.braking)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['vehicles']} vehicles, braking {res['braking']}: steady curving {res['wall_s']:.1f} s wall "
              f"(relaxation {res['relaxation_wall_s']:.1f} s, solve {res['solve_wall_s']:.1f} s, "
              f"{res['residual_evaluations']} residual evaluations); first solve in the process "
              f"{res['first_wall_s']:.1f} s; the dynamic run of {res['dynamic_sim_time_s']:.0f} s "
              f"{res['dynamic_wall_s']:.1f} s wall, ratio {res['ratio_vs_dynamic']:.2f}")
    return 0


def _add_curving(sub):
    p = sub.add_parser(
        "curving",
        help="steady-curving solve of the full train against its dynamic run",
        description=(
            "Solves the steady curving of the scenario's train (railmodel quasistatic --curving) twice in one "
            "process (the first with compilation), then runs the scenario's dynamic simulation, and prints "
            "the walls and their ratio."
        ),
    )
    p.add_argument("--scenario", help="scenario YAML (default: the shipped curve_braking.yaml)")
    p.add_argument("--braking", type=float, default=0.0, help="braking coefficient (default 0: coasting)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_curving)


def _tables(args):
    from railmodel.bench import table_benchmark
    from railmodel.bench_train import DEFAULT_SCENARIO

    res = table_benchmark(args.scenario or DEFAULT_SCENARIO)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['stations']} stations x {res['shifts']} shifts = {res['poses']} poses")
        print(f"{res['workers']} processes: {res['wall_s']:.1f} s ({res['ms_per_pose']:.2f} ms per pose), "
              f"{res['fresh_wall_s']:.1f} s with numba's cache empty too (fresh machine); one process "
              f"{res['serial_wall_s']:.1f} s; speed-up {res['speedup']:.2f}")
    return 0


def _add_tables(sub):
    p = sub.add_parser(
        "tables",
        help="build a scenario's contact table from an empty cache",
        description=(
            "Builds the scenario's contact table (the turnout's 27 stations by default) with an empty "
            "table cache three times: on every processor with numba's cache empty too (a fresh "
            "machine), on every processor, and in one process; prints the walls and the speed-up."
        ),
    )
    p.add_argument("--scenario", help="scenario YAML (default: the shipped turnout_braking.yaml)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_tables)


#: benchmark sub-subcommands: name -> function adding its parser
BENCHMARKS = {"contact": _add_contact, "train": _add_train, "curving": _add_curving, "tables": _add_tables}


def register(subparsers):
    p = subparsers.add_parser("bench", help="benchmarks: " + ", ".join(BENCHMARKS),
                              description="Benchmarks of railmodel's compiled kernels.")
    sub = p.add_subparsers(dest="benchmark", metavar="BENCHMARK", required=True)
    for add in BENCHMARKS.values():
        add(sub)
