# Requirements on a logged lap, each config replayed through it as `kartcli replay`
# does: the best lap of the SSKC excerpt (sskc-laps.csv, beside this file). The
# reference kart scrubs more than 13 kJ on it, so `kartcli check` exits 4.
configs: [reference, narrow-rear]
requirements:
  - name: scrub on the reference lap
    figure: rear_scrub_energy         # Σ −Mz2 r dt over the lap, J
    log: sskc-laps.csv                # relative to this file
    lap: best                         # the default; or a lap number
    max: 13 kJ
  - figure: peak_steer_angle
    log: sskc-laps.csv
    lap: 2
    max: 12 deg
