# The MuJoCo twin (node sim_world): Gen3 + LEAP on the table, a shelf, one object (base_pose:
# params/robot.yaml).
sim_world:
  ros__parameters:
    rate_hz: 100.0
    object_kind: cylinder        # cylinder | box | mug | none
    object_size: [0.04, 0.08]    # cylinder/mug: radius, half height; box: three half extents (m)
    object_xy: [0.0, 0.0]
    object_mass: 0.15
