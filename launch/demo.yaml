# The end-to-end demo's suite (`afforddex demo`): the MuJoCo twin holding the demo bag's mug (radius 4 cm,
# 10 cm tall, handle on +y) behind the real drivers' interfaces, perception, intention, planning and
# dispatch, each in its own process. The demo replays the bag into cloud_fusion and drives the rest.
nodes:
  - name: sim_world
    executable: sim_world
    parameters: ../params/twin_demo.yaml
  - name: cloud_fusion
    executable: cloud_fusion
    parameters: [{mode: triggered, pose_source: pose_topic}]
  - name: intention
    executable: intention
    parameters: ../params/intention.yaml
  - name: affordance
    executable: affordance
    parameters: ../params/planner.yaml
  - name: grasp_generation
    executable: grasp_generation
    parameters: ../params/planner.yaml
  - name: grasp_dispatch
    executable: grasp_dispatch
    parameters: ../params/grasp_dispatch.yaml
