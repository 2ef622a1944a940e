"""Design an LQR active suspension on the toolbox's quarter car with python-control
================================================================================

The actuator input ``Fa`` (force in parallel with the strut, positive extends it) makes every
vehicle model a plant for control design; the road input ``zr`` is the disturbance.

Run:  python examples/active_quarter_car_lqr.py
"""

import control as ct
import numpy as np

import halfcar_isd as hc

passive = hc.quarter_car(hc.QuarterCarParams(), hc.paper_isd())
plant = passive[:, ["Fa"]]                         # keep all outputs, actuator input only
# penalise body acceleration and suspension deflection (weights in SI units)
C = plant.C[[plant.output_labels.index("body_acc"), plant.output_labels.index("defl")]]
D = plant.D[[plant.output_labels.index("body_acc"), plant.output_labels.index("defl")]]
Q = np.diag([1.0, 1e4])
R = np.array([[1e-6]])
# LQR on z = C x + D u: cost x' C'QC x + 2 x' C'QD u + u'(D'QD + R) u
K, _, _ = ct.lqr(plant.A, plant.B, C.T @ Q @ C, D.T @ Q @ D + R, C.T @ Q @ D)
closed = ct.ss(passive.A - passive.B[:, [2]] @ K, passive.B[:, [0]],
               passive.C - passive.D[:, [2]] @ K, passive.D[:, [0]],
               inputs=["zr"], outputs=passive.output_labels)
omega = np.geomspace(0.5, 100.0, 400)
for label, sys in (("passive ISD", passive[:, ["zr"]]), ("LQR active", closed)):
    mag = np.abs(ct.frequency_response(sys, omega).complex)
    i = sys.output_labels.index("body_acc")
    print(f"{label:12s}: peak |body_acc/zr| = {mag[i, 0].max():8.1f} 1/s^2")
