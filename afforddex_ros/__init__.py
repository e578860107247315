"""AffordDex ROS 2 nodes: thin adapters between messages and afforddex_core."""
