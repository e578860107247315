# Parameters for the real robot: the Gen3 runs ros2_kortex's
# joint_trajectory_controller and the LEAP hand runs its own ROS 2 node, so
# no AffordDex driver node is started. Later AffordDex nodes (perception,
# planner, dispatch) read their settings from here.
/**:
  ros__parameters: {}
