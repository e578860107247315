# The MuJoCo twin holding the demo bag's mug (radius 4 cm, 10 cm tall, handle on +y) at the world origin:
# `ros2 launch afforddex afforddex.launch.py use_twin:=true twin_params:=<share>/afforddex/params/twin_demo.yaml`
# and launch/demo.yaml (`afforddex demo`). base_pose: params/robot.yaml.
sim_world:
  ros__parameters:
    rate_hz: 100.0
    object_kind: mug
    object_size: [0.04, 0.05]
    object_xy: [0.0, 0.0]
    object_mass: 0.15
