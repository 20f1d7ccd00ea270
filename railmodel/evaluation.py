"""Evaluation of simulated wheel forces: Y/Q on three bases, the 50 ms rule, EN 14363's 2 m mean, DMC, unloading.

Plain numpy, no Exudyn: the inputs are the sampled wheel forces of a run
(time x wheel arrays), the outputs the figures docs/method.md section 7 asks for.

Three bases of the derailment quotient
--------------------------------------
(a) *per wheel*: ``Y/Q`` of each wheel, the quotient Nadal's criterion is
    about (EN 14363's evaluated quantity).
(b) *per wheelset*: the track-shift force ``H = SigmaY``, the net lateral
    force of the wheelset on the track, and ``H / Q_f`` with ``Q_f`` the
    vertical force of the wheel on the side ``H`` points to (the flanging
    wheel). For a flanging leading wheelset ``Y_outer = H + Y_inner``: the
    outer wheel also carries the inner wheel's lateral creep force, so (a)
    exceeds (b) by ``Y_inner / Q_outer``.
(c) *per bogie*: the mean ``H`` of the bogie's two wheelsets over the mean
    ``Q_f`` of their flanging wheels, the quantity the quasi-static method,
    eqs. (4)-(5) of docs/method.md, estimates (the bogie's lateral force
    shared equally by its wheelsets, the inner wheel's lateral force
    neglected).

Sign conventions (those of :mod:`railmodel.model.contact_object`)
------------------------------------------------------------------
``Y`` (N)
    lateral force of the wheel on the rail in track axes, positive towards
    that wheel's field side (pushing its rail outwards, as a flanging wheel
    does), so a derailment quotient ``Y/Q`` is positive on the climbing side.
``Q`` (N)
    vertical force of the wheel on the rail, positive pressing down; 0 when
    the wheel has lifted off.

The 50 ms rule
--------------
A Y/Q peak counts for the derailment assessment only if Y/Q stays at or above
its level for at least ``window`` seconds (50 ms in the study, docs/method.md
section 7; the short impact at flange contact matters for wear and noise,
not for derailment). The assessed maximum is therefore the maximum over time
of the running minimum over a window of that duration (a morphological
erosion); the time history "after the rule" is the opening (erosion then
dilation), which keeps every plateau at least ``window`` long and cuts every
shorter peak down to the level it held for ``window``.

With samples ``dt`` apart a duration ``window`` spans ``k = window / dt + 1``
samples (rounded up): a rectangular pulse sampled at 1 ms counts when it lasts
50 ms (51 samples at or above the level), not when it lasts 49 ms.

References
----------
.. [1] docs/method.md sections 4 and 7 (Nadal's limit, the 50 ms rule, DMC, 60 %
   wheel unloading).
.. [2] EN 14363:2016, Railway applications - Testing and simulation for the
   acceptance of running characteristics of railway vehicles (wheel unloading
   Delta Q / Q0 <= 0.6 in twisted track; sliding-window evaluation of Y/Q).
.. [3] Soille, Morphological Image Analysis, 2nd ed., Springer 2003, ch. 4
   (erosion, opening with a flat structuring element).
.. [4] Prud'homme, A., La resistance de la voie aux efforts transversaux
   exerces par le materiel roulant, Revue Generale des Chemins de Fer, 1967
   (track-shift limit ``H_lim = 0.85 (10 + P/3)`` kN); EN 14363:2016
   ``(SigmaY_2m)_lim = alpha (10 + P0/3)`` kN, ``P0`` the static wheelset
   load in kN, ``alpha = 1`` for locomotives and passenger vehicles, 0.85
   for freight wagons; evaluated as the 2 m sliding mean.
"""

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from railmodel.quasistatic import nadal_limit

#: the study's minimum duration of a Y/Q peak for the derailment assessment, s (docs/method.md section 7)
DEFAULT_WINDOW = 0.05
#: wheel unloading criterion Delta Q / Q0 (docs/method.md section 8, EN 14363)
UNLOADING_LIMIT = 0.6
#: m, track length of EN 14363's sliding mean of SigmaY and Y/Q
SLIDING_MEAN_LENGTH = 2.0


def window_samples(dt, window=DEFAULT_WINDOW):
    """Number of samples spanned by a duration ``window`` (s) at sample spacing ``dt`` (s).

    ``k = ceil(window / dt) + 1`` (a tolerance of 1e-9 absorbs rounding of
    ``window / dt``), at least 1 (``window = 0``: every sample counts).
    """
    if not dt > 0:
        raise ValueError(f"sample spacing dt must be positive (s), got {dt}")
    if window < 0:
        raise ValueError(f"window must be >= 0 (s), got {window}")
    return int(np.ceil(window / dt - 1e-9)) + 1


def y_q_ratio(Y, Q, min_load=1.0):
    """Derailment quotient Y/Q per sample and wheel.

    Parameters
    ----------
    Y : array_like
        Lateral wheel force on the rail, N, positive towards the field side.
    Q : array_like
        Vertical wheel force on the rail, N, positive pressing down.
    min_load : float, default 1.0
        Vertical force (N) below which the wheel counts as lifted off: Y/Q is
        set to 0 there (no contact, no quotient). Lift-off itself is judged by
        the wheel unloading (:func:`wheel_unloading`) and by the run's
        lift-off derailment detection, not through Y/Q.

    Returns
    -------
    numpy.ndarray
        Y/Q, dimensionless, same shape as the inputs.
    """
    Y = np.asarray(Y, dtype=float)
    Q = np.asarray(Q, dtype=float)
    loaded = Q > min_load
    return np.where(loaded, Y / np.where(loaded, Q, 1.0), 0.0)


def running_minimum(series, k, axis=0):
    """Minimum over every window of ``k`` consecutive samples along ``axis``.

    Element ``i`` of the result is ``min(series[i : i + k])``; the result has
    ``n - k + 1`` entries along ``axis`` (none if the series is shorter than
    the window).
    """
    series = np.asarray(series, dtype=float)
    if series.shape[axis] < k:
        shape = list(series.shape)
        shape[axis] = 0
        return np.empty(shape)
    return sliding_window_view(series, k, axis=axis).min(axis=-1)


def sustained_series(series, dt, window=DEFAULT_WINDOW, axis=0):
    """The series after the 50 ms rule: the level held for at least ``window`` around each sample.

    The morphological opening of ``series`` with a flat window of ``window``
    seconds: at each sample, the highest level ``L`` such that the series
    stays ``>= L`` over some ``window``-long interval containing the sample.
    Plateaus at least ``window`` long are unchanged, shorter peaks are cut
    down. At the ends, only complete windows inside the record count. A
    record shorter than the window gives all NaN.

    Parameters
    ----------
    series : array_like
        Sampled values (e.g. Y/Q), time along ``axis``.
    dt : float
        Sample spacing, s.
    window : float, default 0.05
        Minimum duration, s.
    axis : int, default 0
        Time axis.

    Returns
    -------
    numpy.ndarray
        Same shape as ``series``.
    """
    series = np.moveaxis(np.asarray(series, dtype=float), axis, 0)
    k = window_samples(dt, window)
    n = series.shape[0]
    if n < k:
        return np.moveaxis(np.full(series.shape, np.nan), 0, axis)
    eroded = running_minimum(series, k, axis=0)  # eroded[j] = min over samples j .. j+k-1
    pad = np.full((k - 1,) + series.shape[1:], -np.inf)
    padded = np.concatenate([pad, eroded, pad], axis=0)
    opened = sliding_window_view(padded, k, axis=0).max(axis=-1)  # windows j = i-k+1 .. i
    return np.moveaxis(opened, 0, axis)


def sustained_maximum(series, dt, window=DEFAULT_WINDOW, axis=0):
    """Maximum level held for at least ``window`` seconds (the 50 ms rule).

    ``max_t min_{[t, t + window]} series``; NaN where the record is shorter
    than the window. Reduces ``axis``; see :func:`sustained_series`.
    """
    series = np.asarray(series, dtype=float)
    k = window_samples(dt, window)
    eroded = running_minimum(series, k, axis=axis)
    if eroded.shape[axis] == 0:
        return np.full(np.delete(np.array(series.shape), axis), np.nan)[()]
    return eroded.max(axis=axis)


def wheel_unloading(Q, Q0, dt=None, window=None, axis=0):
    """Wheel unloading ``Delta Q / Q0 = (Q0 - Q_min) / Q0`` per wheel.

    Parameters
    ----------
    Q : array_like
        Vertical wheel force, N, time along ``axis``.
    Q0 : array_like
        Static wheel load, N, one per wheel (broadcast against the other axes).
    dt, window : float, optional
        With both given, ``Q_min`` is the lowest load held for at least
        ``window`` s (the 50 ms rule applied to the unloading); otherwise the
        raw minimum.

    Returns
    -------
    numpy.ndarray
        Delta Q / Q0 per wheel, dimensionless; 1 means complete lift-off. Compare
        with :data:`UNLOADING_LIMIT` (0.6, EN 14363).
    """
    Q = np.asarray(Q, dtype=float)
    Q0 = np.asarray(Q0, dtype=float)
    if dt is not None and window is not None:
        q_min = -sustained_maximum(-Q, dt, window, axis=axis)
    else:
        q_min = Q.min(axis=axis)
    return (Q0 - np.clip(q_min, 0.0, None)) / Q0


def nadal_margin(y_q, flange_angle_deg=65.0, friction=0.6):
    """Nadal's limit for a flange angle and friction, and the margin of a Y/Q to it.

    The limit is :func:`railmodel.quasistatic.nadal_limit` (the study's worn
    wheel, 65 deg and mu_f = 0.6, gives 0.675).

    Parameters
    ----------
    y_q : array_like
        Derailment quotient(s) to assess (e.g. after the 50 ms rule).
    flange_angle_deg : float
        Flange angle delta, deg.
    friction : float
        Friction coefficient mu_f at the flange.

    Returns
    -------
    limit : float
        (Y/Q)_lim, dimensionless.
    margin : numpy.ndarray or float
        ``limit - y_q``: negative where Nadal's limit is exceeded.
    """
    limit = float(nadal_limit(np.radians(flange_angle_deg), friction))
    return limit, (limit - np.asarray(y_q, dtype=float))[()]


def dynamic_multiplication_coefficient(dynamic_y_q, quasi_static_y_q):
    """DMC = maximum dynamic Y/Q / quasi-static Y/Q (docs/method.md section 7).

    NaN when the quasi-static quotient is not positive.
    """
    dyn = np.asarray(dynamic_y_q, dtype=float)
    qs = np.asarray(quasi_static_y_q, dtype=float)
    ok = qs > 0
    out = np.where(ok, dyn / np.where(ok, qs, 1.0), np.nan)
    return out[()]


@dataclass(frozen=True)
class WheelEvaluation:
    """Per-wheel figures of a run (arrays of one entry per wheel) and the governing wheel.

    Attributes
    ----------
    max_Y_Q : numpy.ndarray
        Maximum Y/Q after the 50 ms rule.
    max_Y_Q_raw : numpy.ndarray
        Maximum of the raw Y/Q series.
    max_Y_N, max_Q_N : numpy.ndarray
        Maxima of the lateral (outwards positive) and vertical wheel forces, N.
    unloading : numpy.ndarray
        Delta Q / Q0 after the 50 ms rule.
    unloading_raw : numpy.ndarray
        Delta Q / Q0 from the raw minimum.
    governing_wheel : int
        Index of the wheel with the largest ``max_Y_Q`` (-1 if none is finite).
    window : float
        Minimum peak duration used, s.
    """

    max_Y_Q: np.ndarray
    max_Y_Q_raw: np.ndarray
    max_Y_N: np.ndarray
    max_Q_N: np.ndarray
    unloading: np.ndarray
    unloading_raw: np.ndarray
    governing_wheel: int
    window: float

    @property
    def max_sustained(self):
        """Largest Y/Q after the 50 ms rule over all wheels."""
        return float(self.max_Y_Q[self.governing_wheel]) if self.governing_wheel >= 0 else float("nan")


def evaluate_wheels(dt, Y, Q, Q0, window=DEFAULT_WINDOW, min_load=1.0, start=0):
    """All per-wheel figures of a run from its sampled wheel forces.

    Parameters
    ----------
    dt : float
        Sample spacing, s.
    Y, Q : array_like, shape (n_times, n_wheels)
        Lateral and vertical wheel forces on the rails, N (module conventions).
    Q0 : array_like, shape (n_wheels,)
        Static wheel loads, N.
    window : float, default 0.05
        Minimum duration of a counted Y/Q peak, s.
    min_load : float
        See :func:`y_q_ratio`.
    start : int, default 0
        Samples before ``start`` (e.g. a settling phase) are left out.

    Returns
    -------
    WheelEvaluation
    """
    Y = np.asarray(Y, dtype=float)[start:]
    Q = np.asarray(Q, dtype=float)[start:]
    if Y.ndim != 2 or Y.shape != Q.shape:
        raise ValueError(f"Y and Q must be (time, wheel) arrays of one shape, got {Y.shape} and {Q.shape}")
    ratio = y_q_ratio(Y, Q, min_load)
    sustained = sustained_maximum(ratio, dt, window, axis=0)
    finite = np.where(np.isfinite(sustained), sustained, -np.inf)
    governing = int(np.argmax(finite)) if np.isfinite(finite).any() else -1
    return WheelEvaluation(
        max_Y_Q=sustained,
        max_Y_Q_raw=ratio.max(axis=0) if len(ratio) else np.full(Y.shape[1], np.nan),
        max_Y_N=Y.max(axis=0) if len(Y) else np.full(Y.shape[1], np.nan),
        max_Q_N=Q.max(axis=0) if len(Q) else np.full(Y.shape[1], np.nan),
        unloading=wheel_unloading(Q, Q0, dt, window),
        unloading_raw=wheel_unloading(Q, Q0) if len(Q) else np.full(Y.shape[1], np.nan),
        governing_wheel=governing,
        window=float(window),
    )


def track_shift_force(Y):
    """Track-shift force ``SigmaY`` of each wheelset from its wheels' lateral forces.

    Parameters
    ----------
    Y : array_like, shape (..., 2 n)
        Lateral wheel forces on the rails, N, wheels ordered left, right per
        wheelset, each positive towards its field side (module conventions).

    Returns
    -------
    numpy.ndarray, shape (..., n)
        ``H = Y_left - Y_right``: the net lateral force of the wheelset on
        the track, N, in track axes, positive to the left.
    """
    Y = np.asarray(Y, dtype=float)
    return Y[..., 0::2] - Y[..., 1::2]


def flanging_load(H, Q):
    """Vertical force of the wheel on the side the track-shift force points to, N.

    ``Q_left`` where ``H >= 0`` (the wheelset pushes the left rail), else
    ``Q_right``; ``Q`` of shape (..., 2 n) ordered as in
    :func:`track_shift_force`, ``H`` of shape (..., n).
    """
    Q = np.asarray(Q, dtype=float)
    return np.where(np.asarray(H) >= 0.0, Q[..., 0::2], Q[..., 1::2])


def prudhomme_limit(Q0, alpha=1.0):
    """Track-shift force limit of EN 14363 (Prud'homme), N.

    ``(SigmaY)_lim = alpha (10 kN + P0 / 3)`` with ``P0 = 2 Q0`` the static
    wheelset load (EN 14363, the module's references).

    Parameters
    ----------
    Q0 : array_like
        Static wheel load, N.
    alpha : float, default 1.0
        1 for locomotives and passenger vehicles, 0.85 for freight wagons.

    Returns
    -------
    numpy.ndarray or float
        Limit of ``|SigmaY|``, N.
    """
    return (alpha * (1.0e4 + 2.0 * np.asarray(Q0, dtype=float) / 3.0))[()]


def sliding_mean(series, distance, length=SLIDING_MEAN_LENGTH, axis=0):
    """Mean over the last ``length`` metres of track travelled (EN 14363's 2 m sliding mean).

    At each sample ``i`` the mean of the series over the distance
    ``[d_i - length, d_i]`` travelled before it (trapezoidal integral over
    the distance divided by ``length``), so the window follows the speed as
    it falls under braking. NaN until the first ``length`` metres are
    travelled.

    Parameters
    ----------
    series : array_like
        Sampled values, time along ``axis``.
    distance : array_like
        Distance travelled (e.g. the track position ``s``) of each sample, m:
        one column per series column, or one for all (shape of the time axis).
        A backwards step (a stopped train rocking) counts as no travel.
    length : float, default 2.0
        Window length, m.
    axis : int, default 0
        Time axis.

    Returns
    -------
    numpy.ndarray
        Same shape as ``series``.
    """
    if not length > 0:
        raise ValueError(f"sliding mean length must be positive (m), got {length}")
    f = np.moveaxis(np.asarray(series, dtype=float), axis, 0)
    d = np.asarray(distance, dtype=float)
    d = np.moveaxis(d, axis, 0) if d.ndim == f.ndim else d.reshape((-1,) + (1,) * (f.ndim - 1))
    d = np.broadcast_to(np.maximum.accumulate(d, axis=0), f.shape)
    n = f.shape[0]
    out = np.full(f.shape, np.nan)
    if n < 2:
        return np.moveaxis(out, 0, axis)
    integral = np.concatenate([np.zeros((1,) + f.shape[1:]),
                               np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(d, axis=0), axis=0)])
    cols_f = integral.reshape(n, -1)
    cols_d = d.reshape(n, -1)
    res = out.reshape(n, -1)
    for j in range(cols_f.shape[1]):
        back = cols_d[:, j] - length
        ok = back >= cols_d[0, j]
        res[ok, j] = (cols_f[ok, j] - np.interp(back[ok], cols_d[:, j], cols_f[:, j])) / length
    return np.moveaxis(res.reshape(f.shape), 0, axis)


def bogie_means(values, bogie_of_wheelset):
    """Mean over the wheelsets of each bogie: (..., n_wheelsets) -> (..., n_bogies).

    ``bogie_of_wheelset`` gives each wheelset's bogie index 0 .. n_bogies - 1.
    """
    group = np.asarray(bogie_of_wheelset, dtype=int)
    weights = np.zeros((group.size, group.max() + 1))
    weights[np.arange(group.size), group] = 1.0
    weights /= weights.sum(axis=0)
    return np.asarray(values, dtype=float) @ weights


@dataclass(frozen=True)
class BasisSeries:
    """Time histories of the net-force bases (b) and (c) of a run (module docstring).

    Attributes
    ----------
    H : (n_times, n_wheelsets) track-shift force SigmaY, N, positive left.
    H_Q : (n_times, n_wheelsets) ``|H| / Q_f``, Q_f the flanging wheel's load.
    bogie_H : (n_times, n_bogies) mean H of the bogie's wheelsets, N.
    bogie_H_Q : (n_times, n_bogies) ``|bogie_H|`` over the mean Q of the
        wheels on the side it points to.
    """

    H: np.ndarray
    H_Q: np.ndarray
    bogie_H: np.ndarray
    bogie_H_Q: np.ndarray


def basis_series(Y, Q, bogie_of_wheelset, min_load=1.0):
    """The wheelset and bogie bases' time histories from the wheel forces.

    Parameters
    ----------
    Y, Q : array_like, shape (n_times, 2 n_wheelsets)
        Lateral and vertical wheel forces, N (module conventions, left wheel first).
    bogie_of_wheelset : array_like, shape (n_wheelsets,)
        Bogie index of each wheelset.
    min_load : float
        See :func:`y_q_ratio`.

    Returns
    -------
    BasisSeries
    """
    Q = np.asarray(Q, dtype=float)
    H = track_shift_force(Y)
    bogie_H = bogie_means(H, bogie_of_wheelset)
    left, right = bogie_means(Q[..., 0::2], bogie_of_wheelset), bogie_means(Q[..., 1::2], bogie_of_wheelset)
    bogie_Q = np.where(bogie_H >= 0.0, left, right)
    return BasisSeries(H, y_q_ratio(np.abs(H), flanging_load(H, Q), min_load), bogie_H,
                       y_q_ratio(np.abs(bogie_H), bogie_Q, min_load))


@dataclass(frozen=True)
class BasisEvaluation:
    """Maxima of one quantity on one basis: after the 50 ms rule, raw, and of EN 14363's 2 m sliding mean.

    Arrays have one entry per wheel, wheelset or bogie.
    """

    sustained: np.ndarray
    raw: np.ndarray
    mean_2m: np.ndarray


def evaluate_series(series, dt, distance, window=DEFAULT_WINDOW, length=SLIDING_MEAN_LENGTH, magnitude=True):
    """Maxima of a series (time x item): after the 50 ms rule, raw, and of the 2 m sliding mean.

    With ``magnitude`` the maxima are of ``|series|`` (a track-shift force
    either way), the 2 m mean taken of the signed series (a force that
    changes sign averages out, as on the track), then its magnitude; without
    it, of the signed series (Y and Y/Q, positive on the climbing side).
    NaN for an item with no finite value.
    """
    series = np.asarray(series, dtype=float)
    mag = np.abs(series) if magnitude else series
    fold = np.abs if magnitude else np.asarray

    def top(x):
        x = np.where(np.isfinite(x), x, -np.inf)
        m = x.max(axis=0) if len(x) else np.full(series.shape[1:], -np.inf)
        return np.where(np.isfinite(m), m, np.nan)

    return BasisEvaluation(sustained=sustained_maximum(mag, dt, window, axis=0), raw=top(mag),
                           mean_2m=top(fold(sliding_mean(series, distance, length))))


#: chatter measure: a wheel load further than this from its own moving mean counts as chattering, N
CHATTER_FORCE = 1.0e4
#: s, the moving mean's window: a few periods of the 250 Hz output limit, short against a flange impact
CHATTER_WINDOW = 0.022


def chatter_time(Q, dt, force=CHATTER_FORCE, window=CHATTER_WINDOW, axis=0):
    """Time during which each wheel's load stands more than ``force`` away from its own moving mean, s.

    The moving mean is centred, over an odd number of samples spanning
    ``window`` (the record's ends padded with their edge values). A wheel
    rolling steadily, or through a flange impact that builds up and decays
    over tens of milliseconds, scores little; a load that oscillates by tens
    of kN near the sampling rate (wheels chattering on a stiff contact)
    scores the time it does so. A diagnostic of the contact model, not a
    criterion of EN 14363.

    Parameters
    ----------
    Q : array_like
        Vertical wheel force, N, time along ``axis``.
    dt : float
        Sample spacing, s.
    force : float, default 10 kN
    window : float, default 22 ms

    Returns
    -------
    numpy.ndarray
        Seconds per wheel (``axis`` reduced).
    """
    Q = np.moveaxis(np.asarray(Q, dtype=float), axis, 0)
    n = max(1, int(round(window / dt)))
    n += n % 2 == 0
    pad = [(n // 2, n // 2)] + [(0, 0)] * (Q.ndim - 1)
    mean = sliding_window_view(np.pad(Q, pad, mode="edge"), n, axis=0).mean(axis=-1)
    return (np.abs(Q - mean) > force).sum(axis=0) * dt
