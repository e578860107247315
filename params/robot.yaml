# Where the robot and its table stand, for every node that needs it (cloud_fusion, robot_description,
# affordance, grasp_generation, grasp_dispatch, sim_world): the launch files give this file to each node before the
# node's own file, so moving the arm is one edit here. A node's own file may still override a value.
/**:
  ros__parameters:
    base_pose: [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0]   # arm base in the world: x y z roll pitch yaw (m, rad)
    table_top_z: 0.0         # z of the table top in the world (the twin's and the demo's world: 0)
    approach_distance: 0.10  # pre-grasp stand-off (m): the planner checks it is reachable, dispatch moves there
