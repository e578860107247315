# A parsed grasp instruction (the paper's "intention pre-understanding").
# Fields that could not be inferred are empty strings (direction) or "unknown".

# Object category, open vocabulary: the noun the user said for unseen categories.
string category
# One of: use, hold, lift, handover, unknown.
string intention
# Contact part, e.g. "handle", "body", "blade"; "unknown" when not inferred.
string part
# One of: front, back, left, right, up, down; empty when unknown.
string direction
# Approach direction as a unit vector in the world frame; zero when unknown.
geometry_msgs/Vector3 direction_world
# Compact sentence, e.g. "use the mug from the left by contacting the handle".
string sentence
# 0..1, how sure the parser is of the whole instruction.
float32 confidence
# Who produced it: "rule" (offline parser) or "mllm".
string source
