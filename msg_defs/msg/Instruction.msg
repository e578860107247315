# A parsed grasp instruction (the paper's "intention pre-understanding").
# Fields that could not be inferred are empty strings (direction) or "unknown".

# Object category, open vocabulary: the noun the user said for unseen categories.
string category
# One of: use, hold, lift, handover, unknown.
string intention
# Contact part, e.g. "handle", "body", "blade"; "unknown" when not inferred.
string part
# World-frame approach side, one of: front (-x), back (+x), left (+y), right (-y), up, down;
# empty when unknown.
string direction
# The viewer-relative word the command or image gave (left = the camera's left); empty when unknown.
string direction_view
# Unit vector in the world frame from the object towards the side the hand comes from; zero when unknown.
geometry_msgs/Vector3 direction_world
# Compact sentence, e.g. "use the mug from the left by contacting the handle".
string sentence
# 0..1, how sure the parser is of the whole instruction.
float32 confidence
# Who produced it: "rule" (offline parser) or "mllm".
string source
# Why a backend fell back, and which slots were inferred rather than said; empty when neither.
string note
