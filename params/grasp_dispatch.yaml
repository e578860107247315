# The grasp dispatcher (ExecuteGrasp on /afforddex/execute_grasp).
grasp_dispatch:
  ros__parameters:
    base_pose: [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0]   # arm base in the world: x y z roll pitch yaw
    table_top_z: 0.0
    approach_distance: 0.10
    lift_height: 0.10
    velocity_scale: 0.5
    tracking_tolerance: 0.15
    silence_timeout_s: 0.5
    rate_hz: 50.0
