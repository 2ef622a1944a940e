"""Design (layer 4): layout optimisation, Pareto fronts, layout studies, network search.

Imports the layers below (analysis and under).
"""
