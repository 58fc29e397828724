# The reference motion carrying payloads from 0 to 1.5 kg at the tool frame's origin: how
# the minimum time and the effort grow with the mass. Each mass is another model of the
# arm, so each case builds its own NLP. Run: planner sweep scenarios/sweeps/payload_sweep.yaml
scenario: ../reference.yaml
vary:
  payload.mass: [0.0, 0.5, 1.0, 1.5]
