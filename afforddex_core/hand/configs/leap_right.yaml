# LEAP Hand (right), built-in model. Joint order = the real hand's motor order.
name: leap_right
model: {builtin: leap_right}
root_link: palm
joints: [if_abd, if_mcp, if_pip, if_dip, mf_abd, mf_mcp, mf_pip, mf_dip,
         rf_abd, rf_mcp, rf_pip, rf_dip, th_cmc, th_axl, th_mcp, th_ipl]
fingertips:
  index: {link: if_ds, offset: [0.0, -0.048, 0.015]}
  middle: {link: mf_ds, offset: [0.0, -0.048, 0.015]}
  ring: {link: rf_ds, offset: [0.0, -0.048, 0.015]}
  thumb: {link: th_ds, offset: [0.0, -0.060, -0.015]}
surface_points: 2048
contact:
  # link: pad-side direction in that link's frame (the pad faces -x on the distal
  # links; the thumb's proximal frame is turned 180 deg about z, so +x there)
  links: {if_md: [-1, 0, 0], if_ds: [-1, 0, 0], mf_md: [-1, 0, 0], mf_ds: [-1, 0, 0],
          rf_md: [-1, 0, 0], rf_ds: [-1, 0, 0], th_px: [1, 0, 0], th_ds: [-1, 0, 0]}
  max_angle_deg: 50
  count: 256
self_penetration:
  from_collision: {min_radius: 0.004}
  exclude_adjacent: true
poses:
  open: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
  pregrasp: [0, 0.3, 0.3, 0.3, 0, 0.3, 0.3, 0.3, 0, 0.3, 0.3, 0.3, 1.3, 0.4, 0.2, 0.2]
  closed: [0, 2.23, 1.885, 2.042, 0, 2.23, 1.885, 2.042, 0, 2.23, 1.885, 2.042, 2.094, 2.443, 1.9, 1.88]
driver_offset: 3.14159265358979
