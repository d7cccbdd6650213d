# kartcli's fictional club kart (docs/examples/club-kart.xml) with its Magic Formula
# tyres in place of axle stiffnesses: kartcli linearises each tyre at its static load.
# Every number is kartcli's own, chosen to be plausible; none is measured.
name: Club kart, Magic Formula tyres
mass: 172 kg
yaw_inertia: 26.4 kg m^2
wheelbase: 1040 mm
cg_to_rear_axle: 412 mm
rear_track: 1180 mm
front_tyre: {pKy1: 31.8, pKy2: 1.45, pKy4: 1.85, nominal_load: 480 N, lambda_Fz0: 1.5}
rear_tyre:
  pKy1: 38.0           # lateral: gives rear_cornering_stiffness
  pKy2: 1.55
  pKy4: 1.9
  pKx1: 22.5           # longitudinal: gives rear_slip_stiffness
  pKx2: 2.5
  pKx3: -0.3
  nominal_load: 520 N
  lambda_Fz0: 1.5
