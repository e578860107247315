"""AffordDex core: everything that is not ROS. Never imports rclpy."""

__version__ = "0.1.0"
