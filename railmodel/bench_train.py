"""``railmodel bench train``: the full train with wheel-rail contact against its linear-spring floor.

Both runs integrate the same 8-vehicle, 336-DOF train of a scenario (by
default the turnout-braking case, docs/method.md section 7) with the same
generalized-alpha settings (:func:`railmodel.model.runner.solver_settings`) and
the same braking effort:

- *contact*: :func:`railmodel.simulation.simulate`, all 64 wheels in the one
  contact object (contact tables, multi-Hertzian normal contact, FASTSIM),
  outputs sampled at the scenario's rate, derailment watched;
- *floor*: wheel-rail contact replaced by 64 linear spring-dampers
  (``build_train(..., wheel_rail="springs")``, Exudyn's built-in connectors,
  no user function, no outputs): the cost of the rest of the model. With
  the scenario's co-running ``track_model`` the floor carries the same
  track sections (:mod:`railmodel.model.track_section`) on their ground
  springs, not coupled to the wheelsets (the coupling is the contact
  model's cost).

``wall_s`` and ``floor_wall_s`` are the wall times of the time integration
(Exudyn's generalized-alpha solve with its user functions, for the contact
run also its output sampling). One-off
set-up (contact table from the disk cache, numba compilation, model
assembly) is timed separately as ``setup_s``: a warm-up run of 10 ms
compiles the kernels first.

A shared machine's speed drifts by tens of per cent over a minute, so the
pair (contact run, floor run) is repeated and the figures are the medians
over the pairs; ``ratios`` lists each pair's ratio. The contact kernels
share the wheelsets among numba's threads (``threads``).
"""

import time
from pathlib import Path

import numba
import numpy as np

#: the default benchmark scenario (shipped)
DEFAULT_SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "turnout_braking.yaml"


def floor_run(setup, duration, effort_start_time=None):
    """Integrate the scenario's train on linear wheel-rail springs; returns ``(wall_s, steps, dof, counts)``.

    ``counts``: :func:`railmodel.model.runner.newton_counts` of the run.

    ``effort_start_time`` (s): the braking/traction effort of the contact run,
    ramped in over the scenario's ramp time from that instant (None: no
    effort).
    """
    import exudyn as exu

    from railmodel.config.schema import EffortStart
    from railmodel.model import exudyn_silent
    from railmodel.model.braking import EffortController
    from railmodel.model.track_section import add_track_sections
    from railmodel.model.train import GRAVITY, build_train
    from railmodel.model.runner import newton_counts, solver_settings

    sc = setup.scenario
    sim = sc.simulation
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    model = build_train(mbs, setup.train, setup.track.alignment, s_front=sim.start_position, speed=sc.speed,
                        wheel_rail="springs")
    support = setup.track.config.support_for(sim.track_model)
    if support is not None:  # the same track sections, on their own springs only
        add_track_sections(mbs, [setup.train.vehicles[v].mass * GRAVITY / 4.0 for v in model.wheelset_index[:, 0]],
                           support)
    mbs.Assemble()
    state = {"steps": 0}
    if effort_start_time is not None:
        start = EffortStart(trigger="time", time=effort_start_time, ramp_time=sim.effort_start.ramp_time)
        EffortController(model, setup.track.alignment, sc.braking_coefficient, sc.traction_coefficient,
                         start).install(mbs)

    def post_step(mbs_, t):
        state["steps"] += 1
        return True

    mbs.SetPostStepUserFunction(post_step)
    wall0 = time.perf_counter()
    try:
        with exudyn_silent():
            mbs.SolveDynamic(solver_settings(sim.time_step, duration), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except exu.SolverError as err:  # Exudyn 1.13.6 raises on every failure
        raise RuntimeError(f"the floor run (linear wheel-rail springs) failed: {err}") from None
    wall = time.perf_counter() - wall0
    return wall, state["steps"], int(model.dof), newton_counts(mbs)


def train_benchmark(scenario=DEFAULT_SCENARIO, duration=10.0, progress=False, normal_contact=None, repeats=1):
    """Time the contact run and the floor run of a scenario's train, ``repeats`` times each, in turn.

    ``normal_contact`` replaces the scenario's ``simulation.normal_contact``
    (``hertz`` or ``kik_piotrowski``).

    Returns
    -------
    dict
        ``sim_time_s``, ``wall_s``, ``floor_wall_s``, ``ratio_vs_floor``,
        ``dof``, ``steps``, ``floor_steps``, ``setup_s``, ``force_calls``,
        ``jacobian_calls``, ``newton_iterations``, ``jacobian_updates``,
        ``structural_jacobian_updates`` (updates that recomputed the
        suspension's part of the Newton matrix) and
        the floor's ``floor_newton_iterations``, ``floor_jacobian_updates``
        (Exudyn's counts: the iterations per step and the Jacobian updates
        that make the ratio), ``derailed``, ``max_Y_Q``, ``scenario``,
        ``normal_contact``; the times and the ratio are medians over the
        repeats, ``ratios`` each repeat's, ``threads`` numba's threads.
    """
    from railmodel.config import load_scenario
    from railmodel.simulation import simulate

    t0 = time.perf_counter()
    setup = load_scenario(scenario)
    if normal_contact is not None:
        setup = setup.with_simulation(normal_contact=normal_contact)
    simulate(setup, duration=0.01, curving=False)  # warm-up: contact table from cache, numba compilation
    setup_s = time.perf_counter() - t0
    walls, floors = [], []
    for _ in range(repeats):
        result = simulate(setup, duration=duration, progress=progress, curving=False)
        st = result.stats
        t_start = result.dataset.attrs.get("effort_start_s", -1.0)
        floor_wall, floor_steps, dof, floor_counts = floor_run(setup, st["sim_time_s"],
                                                               t_start if t_start >= 0 else None)
        walls.append(st["solve_wall_s"])
        floors.append(floor_wall)
    ratios = [w / f for w, f in zip(walls, floors)]
    return {
        "scenario": str(scenario),
        "normal_contact": setup.scenario.simulation.normal_contact,
        "sim_time_s": st["sim_time_s"],
        "wall_s": float(np.median(walls)),
        "floor_wall_s": float(np.median(floors)),
        "ratio_vs_floor": float(np.median(ratios)),
        "ratios": ratios,
        "threads": numba.get_num_threads(),
        "dof": dof,
        "steps": st["steps"],
        "floor_steps": floor_steps,
        "time_step_s": setup.scenario.simulation.time_step,
        "setup_s": setup_s,
        "force_calls": st["force_calls"],
        "jacobian_calls": st["jacobian_calls"],
        "newton_iterations": st["newton_iterations"],
        "jacobian_updates": st["jacobian_updates"],
        "structural_jacobian_updates": st["structural_jacobian_updates"],
        "floor_newton_iterations": floor_counts["newton_iterations"],
        "floor_jacobian_updates": floor_counts["jacobian_updates"],
        "derailed": result.summary["derailed"],
        "max_Y_Q": result.summary["max_Y_Q"],
    }


#: the default scenario of ``railmodel bench curving`` (shipped): the study's curve
CURVING_SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "curve_braking.yaml"


def curving_benchmark(scenario=CURVING_SCENARIO, braking=0.0):
    """``railmodel bench curving``: the steady-curving solve of the full train against its dynamic run.

    In one process: the first solve (``first_wall_s``: contact table and
    compiled kernels from the disk caches, or their compilation where the
    caches are empty; what a fresh ``railmodel quasistatic --curving`` costs
    beyond the imports), the same solve again (``wall_s``, split into
    ``relaxation_wall_s`` and ``solve_wall_s``, and the residual evaluations),
    and the baseline: the dynamic run of the scenario's duration that the
    estimate spares (``dynamic_wall_s``, :func:`railmodel.simulation.simulate`
    without its own curving estimate). ``ratio_vs_dynamic`` = ``wall_s`` /
    ``dynamic_wall_s``.
    """
    from railmodel.config import load_scenario
    from railmodel.curving import steady_curving
    from railmodel.simulation import simulate

    setup = load_scenario(scenario, braking_coefficient=braking)
    t0 = time.perf_counter()
    steady_curving(setup)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = steady_curving(setup)
    wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulate(setup, curving=False)
    dynamic = time.perf_counter() - t0
    return {
        "scenario": str(scenario), "braking": braking, "vehicles": len(setup.train.vehicles),
        "first_wall_s": first, "wall_s": wall, "relaxation_wall_s": result.relaxation_wall_s,
        "solve_wall_s": result.solve_wall_s, "residual_evaluations": result.evaluations, "newton_iterations": result.newton_iterations,
        "dynamic_wall_s": dynamic, "dynamic_sim_time_s": setup.scenario.simulation.duration,
        "ratio_vs_dynamic": wall / dynamic,
    }
