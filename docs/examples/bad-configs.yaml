# A requirements file naming a kart file that cannot be loaded: `kartcli check`
# computes nothing and exits 2, and still writes its --junit report (docs/ci.md).
configs: [reference, bad-kart.yaml]
requirements:
  - figure: critical_speed
    min: 100 km/h
