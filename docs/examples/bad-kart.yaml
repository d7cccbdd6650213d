# The reference kart with a slip of the keyboard: G placed 1400 mm ahead of the rear
# axle, ahead of the front one. Named by bad-configs.yaml (docs/ci.md).
name: Reference kart, G misplaced
description: A kart file with one problem, for the CI examples.
mass: 165 kg                          # kart + driver, kg
yaw_inertia: 25 kg m^2                # about the vertical axis through G, kg m²
wheelbase: 1045 mm                    # front to rear axle, m
cg_to_rear_axle: 1400 mm              # meant 400 mm: G ahead of the rear axle (b), m
rear_track: 1200 mm                   # rear track (t2), m
front_cornering_stiffness: 25000 N/rad  # whole front axle (C1), N/rad
rear_cornering_stiffness: 42000 N/rad   # whole rear axle (C2), N/rad
rear_slip_stiffness: 24000 N          # whole rear axle, per unit longitudinal slip (Cx2), N
front_track: 1055 mm                  # m; shown, unused by the linear model
cg_height: 250 mm                     # m; shown, unused by the linear model
rolling_radius: 139 mm                # rear tyre (R0), m; used by a viscous or clutch differential
