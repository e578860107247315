# Pip-route launch description of the suite so far: `afforddex launch launch/afforddex.yaml`.
# The mock drivers and the intention node, each in its own process.
nodes:
  - name: mock_gen3_driver
    executable: mock_gen3_driver
    parameters: ../params/mock_hardware.yaml
  - name: mock_leap_driver
    executable: mock_leap_driver
    parameters: ../params/mock_hardware.yaml
  - name: intention
    executable: intention
    parameters: ../params/intention.yaml
