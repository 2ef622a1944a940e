"""Every numerical tolerance of the package, named once, with what it separates.

A tolerance is a claim about rounding: below it a difference is taken to be rounding
error, above it a signal. Each constant says which two things it tells apart and why
its value does; modules import them from here instead of writing the literal. Values
that are physical defaults (a frequency step, a road length) are not tolerances and
live with the code that uses them.

Sections follow the layers that use them: floating point, exact/zero decisions,
linear algebra, peaks and frequency responses, stochastic RMS, design and control.
"""

from __future__ import annotations

import numpy as np

# ------------------------------------------------------------------ floating point

#: Unit roundoff of a double (2.2e-16): the relative rounding of one operation.
EPS = float(np.finfo(float).eps)
#: Unit roundoff of ``numpy.longdouble`` (1.1e-19 on x86-64, EPS where it is a double).
EPS_LONGDOUBLE = float(np.finfo(np.longdouble).eps)
#: Smallest positive normal double (2.2e-308): a floor that keeps a quotient finite
#: without changing any value that is not itself underflowing.
TINY = float(np.finfo(float).tiny)
#: Floor of a scale in a relative test, ``|x| <= tol * max(scale, FLOOR)``: separates
#: "relative to a zero scale" (then only an exact zero passes) from a division by zero.
#: Far below any physical value in SI units, far above underflow.
FLOOR = 1e-300
