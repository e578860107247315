"""Generate MJCF (for MuJoCo and mink) from a RobotDescription.

Each link is a body placed by its parent joint's origin; the joint sits at the
body origin with its axis in the body frame, exactly as in the URDF. Joint
ranges become position-actuator ctrlranges. Sites carry the fingertips.
Collision between touching links (parent-child, and the description's
exclusions) is switched off with <exclude>.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from afforddex_core.robots.description import Geom, Link, RobotDescription


def _v(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def _geom(g: Geom) -> str:
    size = g.size
    return (f'<geom type="{g.kind}" size="{_v(size)}" pos="{_v(g.pose.xyz)}" quat="{_v(g.pose.quat)}" '
            f'rgba="{_v(g.rgba)}"/>')


def to_mjcf(desc: RobotDescription, *, floating_root: bool = False, actuators: bool = True,
            kp: float = 3.0, damping: float = 0.03) -> str:
    """MJCF text. `floating_root` gives the root body a free joint (a hand moved by forces)."""
    out = [f"<mujoco model={quoteattr(desc.name)}>", '  <compiler angle="radian" autolimits="true"/>',
           '  <option timestep="0.002" integrator="implicitfast"/>',
           f'  <default><joint damping="{damping}" armature="0.001" frictionloss="0.001"/>'
           '<geom contype="1" conaffinity="1" condim="4" friction="1 0.02 0.001"/></default>',
           "  <worldbody>"]

    def body(link: Link, depth: int, pos=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0), joint=None) -> None:
        pad = "  " * depth
        out.append(f'{pad}<body name="{link.name}" pos="{_v(pos)}" quat="{_v(quat)}">')
        if link.mass > 0:
            com, diag = link.inertia()
            out.append(f'{pad}  <inertial pos="{_v(com)}" mass="{link.mass!r}" diaginertia="{_v(diag)}"/>')
        if joint is None and floating_root and depth == 2:
            out.append(f'{pad}  <freejoint name="{link.name}_free"/>')
        if joint is not None and joint.actuated:
            rng = f' range="{joint.lower!r} {joint.upper!r}"' if joint.kind == "revolute" else ""
            out.append(f'{pad}  <joint name="{joint.name}" type="hinge" axis="{_v(joint.axis)}"{rng}/>')
        for g in link.geoms:
            out.append(f"{pad}  {_geom(g)}")
        for s in desc.sites:
            if s.link == link.name:
                out.append(f'{pad}  <site name="{s.name}" pos="{_v(s.pos)}" size="0.003"/>')
        for j in desc.children(link.name):
            body(desc.link(j.child), depth + 1, j.origin.xyz, j.origin.quat, j)
        out.append(f"{pad}</body>")

    body(desc.link(desc.root), 2)
    out.append("  </worldbody>")
    pairs = {tuple(sorted((j.parent, j.child))) for j in desc.joints} | set(desc.collision_exclusions)
    out.append("  <contact>")
    out += [f'    <exclude body1="{a}" body2="{b}"/>' for a, b in sorted(pairs)]
    out.append("  </contact>")
    if actuators and desc.actuated_joints:
        out.append("  <actuator>")
        for j in desc.actuated_joints:
            rng = f' ctrlrange="{j.lower!r} {j.upper!r}"' if j.kind == "revolute" else ""
            out.append(f'    <position name="{j.name}_act" joint="{j.name}" kp="{kp!r}"{rng}/>')
        out.append("  </actuator>")
    out.append("</mujoco>")
    return "\n".join(out) + "\n"
