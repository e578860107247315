# Pip-route launch description: `afforddex launch launch/mock_hardware.yaml`.
# Both mock drivers, each in its own process.
nodes:
  - name: mock_gen3_driver
    executable: mock_gen3_driver
    parameters: ../params/mock_hardware.yaml
  - name: mock_leap_driver
    executable: mock_leap_driver
    parameters: ../params/mock_hardware.yaml
