"""The source paper (layer 6): Fig. 2, Fig. 3, Table 2 and the reproduction report.

Imports every layer below (control included).
"""
