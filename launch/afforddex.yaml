# Pip-route launch description of the suite: `afforddex launch launch/afforddex.yaml [hardware:=twin]`.
# params/robot.yaml (where the arm and the table stand) comes first for every node that reads it.
# hardware: mock (the simple mock drivers) | twin (the MuJoCo twin behind the same interfaces)
#           | real (no drivers: the Kinova and LEAP nodes run elsewhere, see params/real_hardware.yaml)
arguments: {hardware: mock}
nodes:
  - name: mock_gen3_driver
    executable: mock_gen3_driver
    parameters: ../params/mock_hardware.yaml
    when: {hardware: mock}
  - name: mock_leap_driver
    executable: mock_leap_driver
    parameters: ../params/mock_hardware.yaml
    when: {hardware: mock}
  - name: sim_world
    executable: sim_world
    parameters: [../params/robot.yaml, ../params/twin.yaml]
    when: {hardware: twin}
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
  - name: cloud_fusion
    executable: cloud_fusion
    parameters: ../params/robot.yaml
  - name: robot_description
    executable: robot_description
    parameters: ../params/robot.yaml
