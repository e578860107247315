# The end-to-end demo's suite (`afforddex demo`): the MuJoCo twin holding the demo bag's mug (radius 4 cm,
# 10 cm tall, handle on +y) behind the real drivers' interfaces, perception, intention, planning and
# dispatch, each in its own process. The demo replays the bag into cloud_fusion and drives the rest.
# params/robot.yaml (where the arm and the table stand) comes first for every node that reads it.
nodes:
  - name: sim_world
    executable: sim_world
    parameters: [../params/robot.yaml, ../params/twin_demo.yaml]
  - name: cloud_fusion
    executable: cloud_fusion
    parameters: [../params/robot.yaml, {mode: triggered, pose_source: pose_topic}]
  - name: intention
    executable: intention
    parameters: ../params/intention.yaml
  - name: affordance
    executable: affordance
    parameters: [../params/robot.yaml, ../params/planner.yaml]
  - name: grasp_generation
    executable: grasp_generation
    parameters: [../params/robot.yaml, ../params/planner.yaml]
  - name: grasp_dispatch
    executable: grasp_dispatch
    parameters: [../params/robot.yaml, ../params/grasp_dispatch.yaml]
