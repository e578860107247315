"""Generate URDF (for pytorch-kinematics and RViz) from a RobotDescription.

Capsules have no URDF primitive: their collision is a cylinder plus two end
spheres and their visual a cylinder. Sites become fixed child links named
after the site, so every fingertip is a frame.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from afforddex_core.geometry.rotations import matrix_to_rpy
from afforddex_core.robots.description import Geom, Pose, RobotDescription


def _f(v: float) -> str:
    return repr(float(v))


def _origin(pose: Pose) -> str:
    rpy = matrix_to_rpy(pose.matrix[:3, :3])
    return f'<origin xyz="{" ".join(_f(v) for v in pose.xyz)}" rpy="{" ".join(_f(v) for v in rpy)}"/>'


def _shape(g: Geom, length_scale: float = 1.0) -> str:
    s = g.size
    if g.kind == "box":
        return f'<box size="{_f(2 * s[0])} {_f(2 * s[1])} {_f(2 * s[2])}"/>'
    if g.kind == "sphere":
        return f'<sphere radius="{_f(s[0])}"/>'
    return f'<cylinder radius="{_f(s[0])}" length="{_f(2 * s[1] * length_scale)}"/>'


def _geom_xml(g: Geom, index: int, link: str) -> list[str]:
    rgba = " ".join(_f(c) for c in g.rgba)
    out = [f'    <visual>{_origin(g.pose)}<geometry>{_shape(g)}</geometry>'
           f'<material name="{link}_m{index}"><color rgba="{rgba}"/></material></visual>',
           f'    <collision>{_origin(g.pose)}<geometry>{_shape(g)}</geometry></collision>']
    if g.kind == "capsule":
        m = g.pose.matrix
        for sign in (-1.0, 1.0):
            centre = m[:3, 3] + sign * g.size[1] * m[:3, 2]
            cap = Pose(tuple(centre), g.pose.quat)
            out.append(f'    <collision>{_origin(cap)}'
                       f'<geometry><sphere radius="{_f(g.size[0])}"/></geometry></collision>')
    return out


def to_urdf(desc: RobotDescription, world_from_root: Pose | None = None) -> str:
    """URDF text of the description; with `world_from_root`, a `world` link is its root, fixed at that pose
    (robot_state_publisher then puts the robot where it stands in the world frame)."""
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(desc.name)}>"]
    if world_from_root is not None:
        root = desc.tree_order()[0].name
        lines += ['  <link name="world"/>', '  <joint name="world_to_base" type="fixed">',
                  f'    <parent link="world"/><child link="{root}"/>{_origin(world_from_root)}', "  </joint>"]
    for link in desc.tree_order():
        com, diag = link.inertia()
        lines.append(f'  <link name="{link.name}">')
        if link.mass > 0:
            lines.append(f'    <inertial><origin xyz="{" ".join(_f(v) for v in com)}" rpy="0 0 0"/>'
                         f'<mass value="{_f(link.mass)}"/><inertia ixx="{_f(diag[0])}" ixy="0" ixz="0" '
                         f'iyy="{_f(diag[1])}" iyz="0" izz="{_f(diag[2])}"/></inertial>')
        for i, g in enumerate(link.geoms):
            lines += _geom_xml(g, i, link.name)
        lines.append("  </link>")
    for j in desc.joints:
        kind = j.kind
        lines.append(f'  <joint name="{j.name}" type="{kind}">')
        lines.append(f'    <parent link="{j.parent}"/><child link="{j.child}"/>{_origin(j.origin)}')
        if kind != "fixed":
            lines.append(f'    <axis xyz="{" ".join(_f(v) for v in j.axis)}"/>')
        if kind == "revolute":
            lines.append(f'    <limit lower="{_f(j.lower)}" upper="{_f(j.upper)}" velocity="{_f(j.velocity)}" '
                         f'effort="{_f(j.effort)}"/>')
        elif kind == "continuous":
            lines.append(f'    <limit velocity="{_f(j.velocity)}" effort="{_f(j.effort)}"/>')
        lines.append("  </joint>")
    for s in desc.sites:
        lines.append(f'  <link name="{s.name}"/>')
        lines.append(f'  <joint name="{s.name}_joint" type="fixed"><parent link="{s.link}"/><child link="{s.name}"/>'
                     f'{_origin(Pose(s.pos))}</joint>')
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
