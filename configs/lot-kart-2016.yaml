# The kart of R. Lot and N. Dal Bianco, "Lap time optimisation of a racing go-kart",
# Vehicle System Dynamics 54 (2016), with the data as published in fastest-lap
# (https://github.com/juanmanzanero/fastest-lap), database/vehicles/kart/
# roberto-lot-kart-2016.xml, commit 767665d9745fa8a8299c56a98591a4ae1fce51df:
# Copyright (c) 2021 Juan Manzanero, MIT License (the notice is in kartcli's
# tests/data/roberto-lot-kart-2016.LICENSE). Below the name and description, this
# is what `kartcli import roberto-lot-kart-2016.xml` writes (tests/test_cli_import.py
# checks it). The `reference` kart is the same kart with its stiffnesses rounded.
#
# Kart file written by kartcli import from the fastest-lap vehicle roberto-lot-kart-2016.xml.
# Values in SI, as fastest-lap keeps them; each comment says where a value came from.
# Tyre stiffnesses: the Magic Formula slope at zero slip at each tyre's static load,
# the axle's share of m g (g = 9.81 m/s², fastest-lap's) halved; an axle's is twice a tyre's.
# The tyre blocks are the whole Magic Formula tyres of the nonlinear model (limit,
# handling, turn --model nonlinear); the linear model takes the stiffnesses above.
name: "Lot & Dal Bianco 2016 kart (fastest-lap)"     # as published: Lot & Dal Bianco (2016)
description: "Published kart with driver, its Magic Formula tyres and chassis stiffnesses, from fastest-lap"  # not measured by kartcli
mass: 165.0 kg                                       # vehicle/chassis/mass
yaw_inertia: 25.0 kg m²                              # vehicle/chassis/inertia/Izz
wheelbase: 1.045 m                                   # vehicle/chassis: front_axle x − rear_axle x = 0.645 − (−0.4) m
cg_to_rear_axle: 0.4 m                               # −(vehicle/chassis/rear_axle x): x points forward from G
rear_track: 1.2 m                                    # vehicle/rear-axle/track
front_cornering_stiffness: 25231.355628072088 N/rad  # 2 × 12,616 N/rad: vehicle/front-tire lateral pKy1, pKy2, pKy4 at Fz = 309.8 N per tyre (m g b / 2l, g = 9.81 m/s²)
rear_cornering_stiffness: 41872.35554949425 N/rad    # 2 × 20,936 N/rad: vehicle/rear-tire lateral pKy1, pKy2, pKy4 at Fz = 499.5 N per tyre (m g a / 2l, g = 9.81 m/s²)
rear_slip_stiffness: 24377.770872843284 N            # 2 × 12,189 N: vehicle/rear-tire longitudinal pKx1, pKx2, pKx3 at Fz = 499.5 N per tyre (m g a / 2l, g = 9.81 m/s²)
front_track: 1.055 m                                 # vehicle/front-axle/track
cg_height: 0.25 m                                    # −(vehicle/chassis/com z): z points down
rolling_radius: 0.139 m                              # vehicle/rear-tire/radius (R0)
rear_roll_share: 0.7385304707408474                  # k2 t2² / (k1 t1² + k2 t2²) = 0.7385, k = kt (kc + 2 ka) / (kc + 2 ka + kt) per wheel: vehicle/*-axle/stiffness/chassis, antiroll, vehicle/*-tire/radial-stiffness
drag_area: 0.7 m²                                    # vehicle/chassis/aerodynamics: cd × area = 0.7 × 1 m²
air_density: 1.2 kg/m³                               # vehicle/chassis/aerodynamics/rho
front_tyre:                                          # vehicle/front-tire: Magic Formula, the nonlinear model's front tyre
  nominal_load: 560.0 N                              # vehicle/front-tire/nominal-vertical-load
  lambda_Fz0: 1.6                                    # vehicle/front-tire/lambdaFz0
  pCy1: 2.13                                         # vehicle/front-tire/lateral/pure/pCy1
  pDy1: 1.5                                          # vehicle/front-tire/lateral/pure/pDy1
  pEy1: 0.8                                          # vehicle/front-tire/lateral/pure/pEy1
  pKy1: 34.1                                         # vehicle/front-tire/lateral/pure/pKy1
  pKy2: 1.6                                          # vehicle/front-tire/lateral/pure/pKy2
  pKy4: 2.0                                          # vehicle/front-tire/lateral/pure/pKy4
rear_tyre:                                           # vehicle/rear-tire: Magic Formula, the nonlinear model's rear tyres
  nominal_load: 560.0 N                              # vehicle/rear-tire/nominal-vertical-load
  lambda_Fz0: 1.6                                    # vehicle/rear-tire/lambdaFz0
  pCy1: 2.3                                          # vehicle/rear-tire/lateral/pure/pCy1
  pDy1: 1.5                                          # vehicle/rear-tire/lateral/pure/pDy1
  pEy1: 0.9                                          # vehicle/rear-tire/lateral/pure/pEy1
  pKy1: 37.6                                         # vehicle/rear-tire/lateral/pure/pKy1
  pKy2: 1.6                                          # vehicle/rear-tire/lateral/pure/pKy2
  pKy4: 2.0                                          # vehicle/rear-tire/lateral/pure/pKy4
  pCx1: 2.3                                          # vehicle/rear-tire/longitudinal/pure/pCx1
  pDx1: 0.9                                          # vehicle/rear-tire/longitudinal/pure/pDx1
  pEx1: 0.95                                         # vehicle/rear-tire/longitudinal/pure/pEx1
  pKx1: 20.0                                         # vehicle/rear-tire/longitudinal/pure/pKx1
  pKx2: 1.0                                          # vehicle/rear-tire/longitudinal/pure/pKx2
  pKx3: -0.5                                         # vehicle/rear-tire/longitudinal/pure/pKx3
  rBx1: 14.0                                         # vehicle/rear-tire/longitudinal/combined/rBx1
  rCx1: 1.0                                          # vehicle/rear-tire/longitudinal/combined/rCx1
  rBy1: 12.0                                         # vehicle/rear-tire/lateral/combined/rBy1
  rCy1: 0.6                                          # vehicle/rear-tire/lateral/combined/rCy1
