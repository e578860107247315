# State of a joint trajectory controller (published by mock_gen3_driver).

uint8 IDLE=0
uint8 MOVING=1
uint8 DONE=2
uint8 REJECTED=3

std_msgs/Header header
uint8 state
# Human-readable reason for REJECTED (and a short note for the other states).
string reason
string[] joint_names
float64[] desired_positions
float64[] actual_positions
# Seconds since the running trajectory started, and its total duration.
float64 elapsed
float64 duration
