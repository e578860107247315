# Parameters for the mock-hardware setup (MuJoCo-free kinematic mocks of the
# Gen3 6-DoF arm and the LEAP Hand). Node names match launch/mock_hardware.yaml.
mock_gen3_driver:
  ros__parameters:
    rate_hz: 100.0
    initial_positions: [0.0, 0.262, -2.269, 0.0, 0.960, 1.571]
mock_leap_driver:
  ros__parameters:
    rate_hz: 100.0
    time_constant_s: 0.05
    initial_positions: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
