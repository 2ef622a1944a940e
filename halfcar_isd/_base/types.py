"""Type aliases used in the annotations of the public API.

Values are SI throughout; an alias says only what kind of Python object a value is.
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

__all__ = ["ComplexArray", "FloatArray", "Value"]

#: An array of floats.
FloatArray: TypeAlias = NDArray[np.float64]
#: An array of complex numbers (frequency responses, eigenvalues).
ComplexArray: TypeAlias = NDArray[np.complex128]
#: A validated physical value (:func:`halfcar_isd._base.validate.check_value`): a float,
#: or an array of floats for a parameter grid.
Value: TypeAlias = float | FloatArray
