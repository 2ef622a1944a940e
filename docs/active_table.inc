.. list-table::
   :header-rows: 1

   * - design
     - body_acc (m/s^2)
     - pitch_acc (rad/s^2)
     - defl_f (mm)
     - tire_f (N)
     - Fa_f (N)
     - peak abs(Fa_f) (N)
   * - passive conventional
     - 0.3146
     - 0.2861
     - 5.052
     - 363.1
     - 0
     - 0
   * - passive ISD (paper)
     - 0.2964
     - 0.2731
     - 4.572
     - 350.9
     - 0
     - 0
   * - LQR (API weights)
     - 0.478
     - 0.4427
     - 3.244
     - 255.7
     - 192.6
     - 757
   * - LQR (comfort weights)
     - 0.2913
     - 0.2648
     - 3.784
     - 322.3
     - 77.02
     - 284
   * - H2 (API weights, noise 1e-4)
     - 0.3936
     - 0.2834
     - 4.045
     - 332.2
     - 78.31
     - 298
   * - H2 (comfort weights)
     - 0.2897
     - 0.2602
     - 3.713
     - 328.3
     - 72.83
     - 252
   * - skyhook c_sky = 3000
     - 0.2635
     - 0.2192
     - 3.951
     - 362.8
     - 65.77
     - 231
   * - semi-active skyhook 300..4000
     - 0.3195 ± 0.0056
     - 0.2691 ± 0.004
     - 3.433 ± 0.077
     - 325.9 ± 4
     - 73.83 ± 1.7
     - 417
   * - groundhook c_gnd = 1000
     - 0.4068
     - 0.3669
     - 5.53
     - 322.1
     - 78.48
     - 310
