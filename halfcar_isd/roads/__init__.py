"""Road inputs (layer 1): profiles, random roads, deterministic roads, two-track roads.

Independent of the networks: imports only :mod:`halfcar_isd._base`.
"""
