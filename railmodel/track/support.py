"""The track's support under a wheel: receptance of a rail on a discretely supported foundation, co-running section fit.

Plain numpy. The rail is an infinite Euler-Bernoulli beam on a continuous
(smeared) foundation of rail pad, sleeper and ballast, each rail seat's pad
in series with its half sleeper on the ballast. The point receptance
(displacement per force at the load, complex, m/N) under a harmonic load
``P e^{i omega t}`` is [1]_ ::

    alpha(omega) = beta / (2 k_eff),   beta^4 = k_eff / (4 EI),  Re(beta) > 0
    k_eff = s(omega) - m_r omega^2,    s = 1 / (1/p + 1/q)
    p = (k_p + i omega c_p) / a,       q = (k_b + i omega c_b - m_s omega^2) / a

with ``a`` the sleeper spacing, ``m_r`` the rail mass per length, ``k_p,
c_p`` the pad, ``m_s`` the half sleeper, ``k_b, c_b`` the ballast under it.
The static point stiffness is ``1 / alpha(0)`` (for a massless Winkler
foundation of modulus ``k`` it is ``8 EI beta^3 = 2 k / beta``).

:func:`co_running_section` reduces the receptance to the one mass, spring
and damper of a co-running track section (:mod:`railmodel.model.track_section`):
the spring the static stiffness, the mass placing the resonance at the
receptance peak, the damper giving the peak's height.
:func:`two_layer_section` fits the two layers of a co-running section, the
rail on its pads over the sleepers on the ballast, to the same receptance:
one mass, as the one-layer section is, is 6-18 times too stiff between 300
and 500 Hz, where a wheel rings on the contact stiffness.

References
----------
.. [1] Knothe, K. and Grassie, S. L., Modelling of railway track and
   vehicle/track interaction at high frequencies, Vehicle System Dynamics
   22 (1993) 209-262 (beam on a continuous pad-sleeper-ballast foundation).
.. [2] Zhai, W., Wang, K. and Lin, J., Modelling and experiment of railway
   ballast vibrations, Journal of Sound and Vibration 270 (2004) 673-683
   (component values of a ballasted track).
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares


def point_receptance(omega, bending_stiffness, rail_mass, pad_stiffness, pad_damping, sleeper_mass,
                     ballast_stiffness, ballast_damping, spacing):
    """Point receptance of a rail on a smeared pad-sleeper-ballast foundation, m/N (complex).

    Parameters
    ----------
    omega : array_like
        Angular frequency, rad/s (0 gives the static compliance).
    bending_stiffness : float
        EI of the rail about the axis of the load's bending, N m^2.
    rail_mass : float
        Rail mass per length, kg/m.
    pad_stiffness, pad_damping : float
        Per rail seat, N/m and N s/m.
    sleeper_mass : float
        Sleeper mass per rail seat (half a sleeper), kg.
    ballast_stiffness, ballast_damping : float
        Under one rail seat's half sleeper, N/m and N s/m.
    spacing : float
        Sleeper spacing, m.

    Returns
    -------
    numpy.ndarray
        ``alpha(omega)``, same shape as ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    pad = (pad_stiffness + 1j * w * pad_damping) / spacing
    ballast = (ballast_stiffness + 1j * w * ballast_damping - sleeper_mass * w ** 2) / spacing
    k_eff = 1.0 / (1.0 / pad + 1.0 / ballast) - rail_mass * w ** 2
    # the principal fourth root has its argument within +-pi/4: the root with a positive real part,
    # the wave that decays away from the load
    beta = (k_eff / (4.0 * bending_stiffness)).astype(complex) ** 0.25
    return beta / (2.0 * k_eff)


@dataclass(frozen=True)
class SectionFit:
    """One mass, spring and damper standing for a rail's support under a wheel (per rail), SI units."""

    stiffness: float  # N/m, the static point stiffness
    mass: float  # kg, resonance at the receptance peak
    damping: float  # N s/m, the peak's height
    peak_frequency: float  # Hz

    @property
    def damping_ratio(self):
        return self.damping / (2.0 * np.sqrt(self.stiffness * self.mass))


def co_running_section(frequencies_hz=None, **track):
    """Fit of a co-running track section (per rail) to the point receptance.

    ``k = 1 / alpha(0)``; the receptance peak at ``omega_0`` gives ``m =
    k / omega_0^2`` and ``c = 1 / (|alpha(omega_0)| omega_0)`` (a damped
    single degree of freedom has ``|alpha| = 1 / (c omega_0)`` at its
    resonance).

    Parameters
    ----------
    frequencies_hz : array_like, optional
        Grid searched for the peak, Hz (default 1-300 Hz in 0.1 Hz steps).
    **track
        The parameters of :func:`point_receptance` after ``omega``.

    Returns
    -------
    SectionFit
    """
    f = np.arange(1.0, 300.0, 0.1) if frequencies_hz is None else np.asarray(frequencies_hz, dtype=float)
    stiffness = 1.0 / float(point_receptance(0.0, **track).real)
    magnitude = np.abs(point_receptance(2.0 * np.pi * f, **track))
    i = int(np.argmax(magnitude))
    omega0 = 2.0 * np.pi * f[i]
    return SectionFit(stiffness, stiffness / omega0 ** 2, 1.0 / (magnitude[i] * omega0), float(f[i]))


def two_layer_receptance(omega, rail_mass, pad_stiffness, pad_damping, sleeper_mass, ballast_stiffness,
                         ballast_damping):
    """Receptance at the rail of a rail mass on a pad over a sleeper mass on the ballast, m/N (complex).

    ``alpha = (D_p + B) / (D_p (B - m_r omega**2) - m_r omega**2 B)`` with
    ``D_p = k_p + i omega c_p`` and ``B = k_b + i omega c_b - m_s
    omega**2``: the two-degree-of-freedom chain under a harmonic force on the
    rail mass (written so that a stiff pad loses no digits).

    Parameters
    ----------
    omega : array_like
        Angular frequency, rad/s.
    rail_mass : float
        kg.
    pad_stiffness, pad_damping : float
        Between rail and sleeper, N/m and N s/m.
    sleeper_mass : float
        kg.
    ballast_stiffness, ballast_damping : float
        Between sleeper and ground, N/m and N s/m.

    Returns
    -------
    numpy.ndarray
        ``alpha(omega)``, same shape as ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    pad = pad_stiffness + 1j * w * pad_damping
    ballast = ballast_stiffness + 1j * w * ballast_damping - sleeper_mass * w ** 2
    inertia = rail_mass * w ** 2
    return (pad + ballast) / (pad * (ballast - inertia) - inertia * ballast)


@dataclass(frozen=True)
class TwoLayerFit:
    """The two layers standing for a rail's support under a wheel (per rail), SI units."""

    rail_mass: float  # kg
    pad_stiffness: float  # N/m, rail to sleeper
    pad_damping: float  # N s/m
    sleeper_mass: float  # kg
    ballast_stiffness: float  # N/m, sleeper to ground
    ballast_damping: float  # N s/m
    largest_error: float  # the largest |log(alpha_fit / alpha)| over the fit's band (magnitude and phase)

    @property
    def stiffness(self):
        """Static stiffness at the rail, N/m (pad and ballast in series)."""
        return 1.0 / (1.0 / self.pad_stiffness + 1.0 / self.ballast_stiffness)

    def receptance(self, omega):
        """:func:`two_layer_receptance` of the fit, m/N."""
        return two_layer_receptance(omega, self.rail_mass, self.pad_stiffness, self.pad_damping, self.sleeper_mass,
                                    self.ballast_stiffness, self.ballast_damping)


def two_layer_section(frequencies_hz=None, **track):
    """Fit of a two-layer co-running section (per rail) to the point receptance of the rail on its foundation.

    The static stiffness is kept exactly, pad and ballast in series ``1 /
    alpha(0)``; the other five values minimise ``log(alpha_fit / alpha)``
    (its real part the error of the magnitude, its imaginary part that of
    the phase) over the band, by Levenberg-Marquardt from the one-layer fit
    (:func:`co_running_section`): deterministic.

    Parameters
    ----------
    frequencies_hz : array_like, optional
        The band, Hz (default 300 frequencies log-spaced over 2-1000 Hz: up
        to the pinned-pinned resonance of sleepers at 0.6 m, beyond which the
        smeared foundation does not hold).
    **track
        The parameters of :func:`point_receptance` after ``omega``.

    Returns
    -------
    TwoLayerFit
    """
    f = np.geomspace(2.0, 1000.0, 300) if frequencies_hz is None else np.asarray(frequencies_hz, dtype=float)
    omega = 2.0 * np.pi * f
    target = point_receptance(omega, **track)
    static = 1.0 / float(point_receptance(0.0, **track).real)

    def values(p):
        rail_mass, pad_stiffness, pad_damping, sleeper_mass, ballast_damping = np.exp(p)
        return rail_mass, pad_stiffness, pad_damping, sleeper_mass, 1.0 / (1.0 / static - 1.0 / pad_stiffness), \
            ballast_damping

    def residual(p):
        v = values(p)
        if v[4] <= 0.0:  # the pad softer than the whole support: no ballast stiffness left
            return np.full(2 * f.size, 1e3)
        r = np.log(two_layer_receptance(omega, *v) / target)
        return np.concatenate([r.real, r.imag])

    one = co_running_section(**track)
    start = np.log([0.1 * one.mass, 4.0 * static, 0.3 * one.damping, one.mass, one.damping])
    fit = least_squares(residual, start, method="lm")
    return TwoLayerFit(*map(float, values(fit.x)), largest_error=float(np.abs(residual(fit.x)).max()))
