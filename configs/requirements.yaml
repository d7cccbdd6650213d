# Handling requirements every shipped kart setup meets, checked on every change:
#   kartcli check configs/requirements.yaml --junit kartcli-check.xml
# (see docs/commands/check.md). Config names, paths and globs are relative to
# this file; bare numbers are SI, as everywhere in kartcli.
configs: [reference, seat-forward, narrow-rear, oversteer]
requirements:
  - name: stable to 120 km/h
    figure: stable
    speed: 20:120:5 km/h              # a range, as on the command line
    equals: true
  - figure: critical_speed            # none (stable at every speed) counts as +∞
    model: both                       # the kart and its ordinary counterpart
    min: 100 km/h
  - name: understeer at 54 km/h
    figure: understeer_gradient
    manoeuvre: constant-speed
    speed: 15                         # m/s
    min: 0.2 deg/g
    max: 1.5 deg/g
  - figure: neutral_steer_speed       # none (understeers at every speed) counts as +∞
    min: 60 km/h
  - figure: damping_ratio
    speed: 5:30:5                     # a range, not YAML 1.1's base-60 integer 19805
    min: 0.7
  - figure: yaw_rate_gain
    speed: [10, 15, 20]
    min: 5                            # 1/s
    max: 25
