# A dexterous grasp: the hand root pose and joint angles, in header.frame_id.

std_msgs/Header header
# Hand description name, e.g. "leap_right" or "shadow".
string hand_name
# Pose of the hand root frame (documented per hand) in header.frame_id.
geometry_msgs/Pose wrist_pose
# Joint names of the hand, in the order of the two position arrays below.
string[] joint_names
# Joint angles of the grasp (radians, the model's convention, not the driver's).
float64[] joint_positions
# Joint angles of the pre-grasp shape used during the approach.
float64[] pregrasp_joint_positions
# Higher is better; the planner's ranking score.
float32 score
# Maximum penetration depth of the object into the hand, metres.
float32 max_penetration
# Mean affordance value at the hand's contact points, 0..1.
float32 affordance_contact
# The planner's execution check (the arm's whole motion from home against the table and the cloud, or IK of
# the grasp and pre-grasp poses when the node's check_motion is false): whether it ran and what it found.
uint8 EXECUTION_UNCHECKED=0
uint8 EXECUTION_OK=1
uint8 EXECUTION_REFUSED=2
uint8 execution
# Why the arm cannot execute the grasp (execution == EXECUTION_REFUSED), else empty.
string execution_note
