r"""Natural frequencies, damping ratios and mode shapes.

The modes solve the quadratic eigenvalue problem
:math:`(\lambda^2 M + \lambda C + K)\,\phi = 0`, linearised as the generalized
problem

.. math::
    \begin{bmatrix} 0 & I \\ -K & -C \end{bmatrix} x
    = \lambda \begin{bmatrix} I & 0 \\ 0 & M \end{bmatrix} x,
    \qquad x = [\phi;\ \lambda\phi],

which also works when massless strut nodes make :math:`M` singular (their
infinite eigenvalues are dropped). Zero eigenvalues of strut nodes without
stiffness (their position drifts without force) are dropped too.
For :math:`\lambda = -\zeta\omega_n \pm
i\omega_n\sqrt{1-\zeta^2}`: natural frequency :math:`f_n = |\lambda|/2\pi` (Hz),
damping ratio :math:`\zeta = -\mathrm{Re}\,\lambda / |\lambda|`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["Modes", "modes"]


@dataclass(frozen=True)
class Modes:
    """Modal data of a vehicle model (from :func:`modes`).

    Attributes
    ----------
    frequency : ndarray
        Undamped natural frequencies :math:`|\\lambda|/2\\pi`, Hz, ascending.
    damping : ndarray
        Damping ratios (1 for real, non-oscillating eigenvalues).
    eigenvalues : ndarray
        One eigenvalue per mode (the one with ``Im >= 0``), 1/s.
    shapes : ndarray, shape (ndof, nmodes), complex
        Mode shapes, normalised to a largest component of 1.
    dofs : tuple of str
        Labels of the rows of ``shapes``.
    masses : ndarray
        Masses (kg) and inertias (kg m^2) of the rigid coordinates (the first rows).

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> print(hc.modes(hc.paper_model('conventional')))
    mode   f_n [Hz]     zeta  dominant DOF
       1     1.2048   0.1698  zs
       2     1.2048   0.1698  theta
       3    10.5422   0.1704  zu_f
       4    10.5422   0.1704  zu_f
    """

    frequency: np.ndarray
    damping: np.ndarray
    eigenvalues: np.ndarray
    shapes: np.ndarray
    dofs: tuple
    masses: np.ndarray

    def dominant(self):
        r"""The rigid coordinate holding most of each mode's kinetic energy.

        Shares :math:`m_{ii}|\phi_i|^2` over the rigid bodies (body bounce and pitch,
        wheels), so metres and radians compare on equal terms; strut nodes are internal
        coordinates and never named.
        """
        n = self.masses.size
        return [self.dofs[i] for i in
                np.argmax(self.masses[:, None] * np.abs(self.shapes[:n]) ** 2, axis=0)]

    def __len__(self):
        return len(self.frequency)

    def __repr__(self):
        lines = [f"{'mode':>4}  {'f_n [Hz]':>9}  {'zeta':>7}  dominant DOF"]
        for i, (f, z, d) in enumerate(zip(self.frequency, self.damping, self.dominant(),
                                          strict=True)):
            lines.append(f"{i + 1:>4}  {f:9.4f}  {z:7.4f}  {d}")
        return "\n".join(lines)


def modes(model):
    """Natural frequencies (Hz), damping ratios and mode shapes of a vehicle model.

    Parameters
    ----------
    model : HalfCar or QuarterCar or MCK
        Scalar-valued model.

    Returns
    -------
    Modes

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> m = hc.modes(hc.paper_model('conventional'))
    >>> len(m), m.dominant()[:2]
    (4, ['zs', 'theta'])
    >>> round(float(m.frequency[0]), 3)
    1.205
    """
    mck = model if hasattr(model, "M") else model.matrices()
    if mck.shape != ():
        raise ValueError(f"modes() needs a single model; this one has grid {mck.shape}")
    n = mck.ndof
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-mck.K, -mck.C]])
    E = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), mck.M]])
    lam, vec = scipy.linalg.eig(A, E)
    finite = np.isfinite(lam) & (np.abs(lam) < 1e12)
    lam, vec = lam[finite], vec[:n, finite]
    # a strut node joined only through dampers/inerters has no stiffness: its position
    # drifts freely (lambda = 0) without any force; that is no vibration mode
    drift = np.abs(lam) < 1e-9 * max(np.abs(lam).max(initial=1.0), 1.0)
    lam, vec = lam[~drift], vec[:, ~drift]
    scale = np.maximum(np.abs(lam), 1.0)
    keep = lam.imag > 1e-9 * scale
    real = np.abs(lam.imag) <= 1e-9 * scale
    lam = np.concatenate([lam[keep], lam[real].real.astype(complex)])
    vec = np.concatenate([vec[:, keep], vec[:, real]], axis=1)
    wn = np.abs(lam)
    zeta = np.where(np.abs(lam.imag) > 0, -lam.real / np.where(wn > 0, wn, 1.0), 1.0)
    order = np.argsort(wn, kind="stable")
    lam, vec, wn, zeta = lam[order], vec[:, order], wn[order], zeta[order]
    big = vec[np.argmax(np.abs(vec), axis=0), np.arange(vec.shape[1])]
    shapes = vec / np.where(big == 0, 1.0, big)
    nr = mck.ndof if mck.n_rigid is None else mck.n_rigid
    return Modes(frequency=wn / (2 * np.pi), damping=zeta, eigenvalues=lam, shapes=shapes,
                 dofs=mck.dofs, masses=np.diag(mck.M)[:nr].copy())
