# Parameters of the affordance (AFM) and grasp_generation (GFM + optimisation) nodes.
# Empty checkpoint paths load the shipped LEAP Hand / Open Set A models. base_pose, table_top_z (both nodes:
# the AFM's known fixtures stand on the table) and approach_distance: params/robot.yaml.
affordance:
  ros__parameters:
    afm_checkpoint: ""
    afm_steps: 10
    points: 4096
    service_name: /afforddex/generate_affordance
    scene_cloud_topic: /afforddex/scene_cloud
    cloud_wait_s: 5.0  # a request without a cloud waits this long for the first scene cloud
    affordance_topic: /afforddex/affordance
    fixtures: ""  # known fixtures whose points get no affordance: all, none, base,holder,stand; "": the AFM file's
grasp_generation:
  ros__parameters:
    afm_checkpoint: ""
    gfm_checkpoint: ""
    afm_steps: 10
    gfm_steps: 20
    gfm_temperature: -1.0  # the GFM's starting-noise scale; negative: the checkpoint's (the shipped GFM: 0.5)
    num_grasps: 8
    optimize_iterations: 200
    fixtures: ""  # as the affordance node's: for a map made here, and for the reply's note on what the map skips
    compile: false  # true: torch.compile the GFM and the optimisation (~1 s less a request; ~1 min at start)
    use_table: true
    table_clearance: 0.008  # m the hand's spheres stay above the table top (covers the arm planner's larger hand geoms)
    check_reachability: true  # rank grasps the arm cannot execute last (base_pose, approach_distance: robot.yaml)
    arm_state_topic: /joint_states  # the execution check plans from the arm's latest joints there
    arm_state_max_age_s: 1.0  # older (or none): it plans from the home pose and the reply says so
    check_motion: true  # plan each grasp's whole motion as grasp_dispatch does (~0.1 s a grasp); false: IK only
    service_timeout_s: 30.0
    world_frame: world
    service_name: /afforddex/plan_grasp
    scene_cloud_topic: /afforddex/scene_cloud
    cloud_wait_s: 5.0  # a request without a cloud waits this long for the first scene cloud
    intention_service: /afforddex/parse_intention
    affordance_service: /afforddex/generate_affordance
