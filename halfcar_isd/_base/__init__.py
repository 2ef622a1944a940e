"""The private base (layer 0): what every other layer may use and that uses none of them.

Frozen values (:mod:`.frozen`), input validation (:mod:`.validate`), numerical
tolerances (:mod:`.tolerances`), exact polynomial arithmetic (:mod:`.exact`), linear
algebra helpers (:mod:`.linalg`), atomic file writes (:mod:`.atomic`), progress bars
(:mod:`.progress`) and notes on exceptions (:mod:`.notes`). Nothing here imports
another subpackage of :mod:`halfcar_isd`.
"""
