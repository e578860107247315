# The grasp dispatcher (ExecuteGrasp on /afforddex/execute_grasp). base_pose, table_top_z and
# approach_distance: params/robot.yaml.
grasp_dispatch:
  ros__parameters:
    lift_height: 0.10
    velocity_scale: 0.5
    tracking_tolerance: 0.15
    silence_timeout_s: 0.5
    rate_hz: 50.0
