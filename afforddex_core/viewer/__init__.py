"""The web viewer (`afforddex view`): a scene cloud in affordance colours and ranked grasps, in a browser."""
