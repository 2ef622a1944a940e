"""Named suspension layouts (strut networks).

Each function returns a :class:`~halfcar_isd.network.OnePort`; values are SI
(N/m, N s/m, kg) and may be numpy arrays for grid sweeps.
"""

from __future__ import annotations

from .elements import Damper, Inerter, Spring

__all__ = ["LAYOUTS", "conventional", "conventional_rigid", "paper_isd"]


def paper_isd(k1=22e3, k2=10e3, c=1100.0, b=220.0):
    r"""The paper's ISD strut: ``k1 | ((k2 | c) + b)``.

    Main spring ``k1`` body-to-wheel, in parallel with the branch ``k2 || c`` from
    the body to the inerter node, in series with the inerter ``b`` from that node to
    the wheel (Fig. 1 of the paper). Admittance

    .. math:: Y(s) = \frac{k_1}{s} + \left(\frac{s}{k_2 + c s} + \frac{1}{b s}\right)^{-1}.

    Parameters
    ----------
    k1 : float
        Main spring stiffness, N/m.
    k2 : float
        Secondary ("deputy") spring stiffness, N/m.
    c : float
        Damping, N s/m.
    b : float
        Inertance, kg.

    Examples
    --------
    >>> paper_isd()
    Spring(k=22000) | ((Spring(k=10000) | Damper(c=1100)) + Inerter(b=220))
    """
    return Spring(k1) | ((Spring(k2) | Damper(c)) + Inerter(b))


def conventional(k=22e3, c=1100.0):
    """The conventional strut ``k | c`` (spring parallel to a damper).

    With ``k = k1`` it has the ISD strut's static stiffness (the inerter branch of
    :func:`paper_isd` carries no static load).

    Examples
    --------
    >>> conventional(k=22e3, c=1100)
    Spring(k=22000) | Damper(c=1100)
    """
    return Spring(k) | Damper(c)


def conventional_rigid(k1=22e3, k2=10e3, c=1100.0):
    """The ISD strut with the inerter made rigid: ``(k1 + k2) | c``.

    This is the limit ``b -> inf`` of :func:`paper_isd`.

    Examples
    --------
    >>> conventional_rigid()
    Spring(k=32000) | Damper(c=1100)
    """
    return Spring(k1 + k2) | Damper(c)


#: Layout name -> strut factory, as accepted by ``paper_model(suspension=...)``.
LAYOUTS = {
    "isd": paper_isd,
    "conventional": lambda k1=22e3, c=1100.0: conventional(k1, c),
    "conventional_rigid": conventional_rigid,
}
