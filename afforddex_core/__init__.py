"""AffordDex core: everything that is not ROS. Never imports rclpy."""

__version__ = "0.1.0"

import os as _os

# MuJoCo picks its OpenGL backend when first imported: headless EGL unless the user chose one
# (the twin's wrist depth camera renders offscreen).
_os.environ.setdefault("MUJOCO_GL", "egl")
