# Shadow Hand as DexGraspNet / DexGYS use it: 22 independent joints, palm root.
name: shadow
model: {builtin: shadow}
root_link: palm
joints: [FFJ3, FFJ2, FFJ1, FFJ0, MFJ3, MFJ2, MFJ1, MFJ0, RFJ3, RFJ2, RFJ1, RFJ0,
         LFJ4, LFJ3, LFJ2, LFJ1, LFJ0, THJ4, THJ3, THJ2, THJ1, THJ0]
fingertips:
  index: {link: ffdistal, offset: [0, 0, 0.026]}
  middle: {link: mfdistal, offset: [0, 0, 0.026]}
  ring: {link: rfdistal, offset: [0, 0, 0.026]}
  little: {link: lfdistal, offset: [0, 0, 0.026]}
  thumb: {link: thdistal, offset: [0, 0, 0.0275]}
surface_points: 2048
contact:
  links: {ffproximal: [0, -1, 0], ffmiddle: [0, -1, 0], ffdistal: [0, -1, 0],
          mfproximal: [0, -1, 0], mfmiddle: [0, -1, 0], mfdistal: [0, -1, 0],
          rfproximal: [0, -1, 0], rfmiddle: [0, -1, 0], rfdistal: [0, -1, 0],
          lfproximal: [0, -1, 0], lfmiddle: [0, -1, 0], lfdistal: [0, -1, 0],
          thmiddle: [-1, 0, 0], thdistal: [-1, 0, 0]}
  max_angle_deg: 40
  count: 140
self_penetration:
  # DexGraspNet's 19 keypoints, each a sphere of radius 1 cm; all pairs count.
  spheres:
    - [ffproximal, 0, 0, 0.024, 0.01]
    - [ffmiddle, 0, 0, 0, 0.01]
    - [ffmiddle, 0, 0, 0.025, 0.01]
    - [ffdistal, 0, 0, 0.024, 0.01]
    - [mfproximal, 0, 0, 0.024, 0.01]
    - [mfmiddle, 0, 0, 0, 0.01]
    - [mfmiddle, 0, 0, 0.025, 0.01]
    - [mfdistal, 0, 0, 0.024, 0.01]
    - [rfproximal, 0, 0, 0.024, 0.01]
    - [rfmiddle, 0, 0, 0, 0.01]
    - [rfmiddle, 0, 0, 0.025, 0.01]
    - [rfdistal, 0, 0, 0.024, 0.01]
    - [lfproximal, 0, 0, 0.024, 0.01]
    - [lfmiddle, 0, 0, 0, 0.01]
    - [lfmiddle, 0, 0, 0.025, 0.01]
    - [lfdistal, 0, 0, 0.024, 0.01]
    - [thproximal, 0, 0, 0.038, 0.01]
    - [thmiddle, 0, 0, 0.032, 0.01]
    - [thdistal, 0, 0, 0.026, 0.01]
  exclude_adjacent: false
poses:
  open: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
  pregrasp: [0.1, 0, 0.6, 0, 0, 0, 0.6, 0, -0.1, 0, 0.6, 0, 0, -0.2, 0, 0.6, 0, 0, 1.2, 0, -0.2, 0]
  closed: [0, 1.571, 1.571, 1.571, 0, 1.571, 1.571, 1.571, 0, 1.571, 1.571, 1.571,
           0.785, 0, 1.571, 1.571, 1.571, 1.047, 1.222, 0.209, 0.524, -1.571]
