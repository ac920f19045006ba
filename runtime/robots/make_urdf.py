"""Writes the project's URDFs: the bundled robot and the experiment's two.

Why generate them: the masses, inertias and link offsets of a 7-joint arm are
easier to keep consistent (and to change) as numbers in one table than as
hand-edited XML. The URDFs are committed too, so nothing runs this at load
time: `python3 -m recompile.runtime.robots.make_urdf` rewrites all three after
a change here. Each robot is one `Design` (a table of numbers, `DESIGNS`); all
follow the naming convention of runtime/robots/__init__.py.

Every robot has:
- a holonomic planar base modelled as three joints from a fixed `world` link
  (prismatic `base_x_joint`, prismatic `base_y_joint`, revolute
  `base_yaw_joint`), so PyBullet (fixed root) and placo (floating root, masked)
  see exactly the same kinematics; `base_link` is held 2 cm above the floor
  (no wheels are modelled, nothing drags);
- a fixed torso carrying one 7-joint arm (`arm_joint_1`..`arm_joint_7`) on the
  base's forward (+x) axis, pointing up at zero (axis-aligned, so the roll
  joints turn about z);
- a parallel gripper (`gripper_link`) with two prismatic fingers
  (`left_finger_joint`, `right_finger_joint`, 0 = closed, opening = the sum)
  and a `tool_frame` between the fingertips: z is the approach direction, y
  points from the right finger to the left one.
The robots:
- `recompile_mm` (the bundled one): round base r = 0.30 m, a KUKA-LWR-like
  arm (z/y alternating, joints spaced along the links), shoulder at 0.97 m,
  upper arm 0.40 m, forearm 0.39 m, opening 0.10 m;
- `pr2_like` (after Willow Garage's PR2): a square base 0.67 m a side, a tall
  torso (1.32 m; its lift is fixed low, where the tasks' heights need it), PR2's arm layout (shoulder pan, shoulder lift, upper-arm roll, elbow
  flex, forearm roll, wrist flex, wrist roll; each roll at its flex joint),
  upper arm 0.40 m, forearm 0.321 m, shoulder at 0.97 m, 0.20 m ahead, a six-axis
  force-torque sensor between the wrist and the gripper (`ft_sensor_joint`,
  `ft_sensor_link`, declared by `<gazebo reference><sensor
  type="force_torque">` as ROS users declare one), opening 0.09 m;
- `amigo_like` (after TU/e's AMIGO): a round omni base 0.60 m across, a lower
  shoulder (0.88 m: its torso lift fixed a little up, so the hand gets over a
  cabinet door's top in room 03.07.011 and still down to a bottle at 0.51 m), a shorter arm with a spherical shoulder (yaw, pitch,
  roll at one point), elbow, forearm roll, wrist pitch and a wrist YAW (the
  last axis is x, not z), upper arm 0.35 m, forearm 0.33 m, opening 0.08 m,
  and no force-torque sensor.
Collision shapes are boxes and cylinders only, so contacts stay cheap.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
D = math.pi / 180


def _box_inertia(m: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def _cyl_inertia(m: float, r: float, h: float) -> tuple[float, float, float]:
    side = m * (3 * r * r + h * h) / 12
    return (side, side, m * r * r / 2)


def _inertial(m: float, inertia: tuple[float, float, float], xyz=(0, 0, 0)) -> str:
    ixx, iyy, izz = inertia
    return (f'    <inertial><origin xyz="{_v(xyz)}" rpy="0 0 0"/><mass value="{m:g}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>\n')


def _v(xyz) -> str:
    return " ".join(f"{c:g}" for c in xyz)


def _shape(kind: str, dims, xyz=(0, 0, 0), rpy=(0, 0, 0), material: str | None = None) -> str:
    geom = (f'<box size="{_v(dims)}"/>' if kind == "box"
            else f'<cylinder radius="{dims[0]:g}" length="{dims[1]:g}"/>')
    origin = f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'
    mat = f'<material name="{material}"/>' if material else ""
    return (f"    <visual>{origin}<geometry>{geom}</geometry>{mat}</visual>\n"
            f"    <collision>{origin}<geometry>{geom}</geometry></collision>\n")


def _link(name: str, body: str = "", mass: float = 0.0, inertia=(0, 0, 0), com=(0, 0, 0)) -> str:
    inertial = _inertial(mass, inertia, com) if mass else _inertial(0.01, (1e-5, 1e-5, 1e-5))
    return f'  <link name="{name}">\n{inertial}{body}  </link>\n'


def _joint(name: str, kind: str, parent: str, child: str, xyz=(0, 0, 0), axis=(0, 0, 1),
           limit: tuple[float, float, float, float] | None = None, damping: float = 0.0) -> str:
    s = (f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/><child link="{child}"/>\n'
         f'    <origin xyz="{_v(xyz)}" rpy="0 0 0"/>\n')
    if kind != "fixed":
        s += f'    <axis xyz="{_v(axis)}"/>\n'
    if limit:
        lo, hi, effort, vel = limit
        s += f'    <limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{effort:g}" velocity="{vel:g}"/>\n'
    if damping:
        s += f'    <dynamics damping="{damping:g}" friction="0"/>\n'
    return s + "  </joint>\n"


@dataclass(frozen=True)
class ArmJoint:
    """One arm joint and the link after it."""

    axis: tuple[float, float, float]
    offset: tuple[float, float, float]   # from the previous joint (the first: from the mount)
    limits_deg: tuple[float, float]
    effort: float                        # N m
    velocity: float                      # rad/s
    mass: float                          # kg, of the link after it
    length: float                        # m, of that link's cylinder (0: no shape, a joint at the next one)
    radius: float


@dataclass(frozen=True)
class Design:
    """One robot, as numbers: what make_urdf writes for it."""

    name: str
    base_shapes: tuple[tuple, ...]       # (kind, dims, xyz, material) on base_link
    base_mass: float
    base_inertia: tuple[float, float, float]
    mount: tuple[float, float, float]    # arm mount on the torso, in base_link
    arm: tuple[ArmJoint, ...]
    flange: float                        # last arm joint -> the next part (sensor or gripper)
    palm: tuple[float, float, float]     # x, y (across the fingers), length along z
    finger_len: float
    finger_stroke: float                 # per finger: opening 0 .. 2 x stroke
    grip_inset: float                    # grasp centre below the fingertips
    ft_sensor: float | None = None       # length of a wrist force-torque sensor, None: none


def _arm(rows) -> tuple[ArmJoint, ...]:
    return tuple(ArmJoint(*row) for row in rows)


# (axis, offset, limits deg, effort, velocity, link mass, link length, radius)
RECOMPILE_MM = Design(
    name="recompile_mm",
    base_shapes=(("cyl", (0.30, 0.28), (0, 0, 0.16), "dark"),
                 ("box", (0.26, 0.30, 0.55), (-0.02, 0, 0.575), "grey")),
    base_mass=45.0, base_inertia=(2.2, 2.2, 2.0),
    mount=(0.12, 0, 0.85),
    arm=_arm([
        ((0, 0, 1), (0, 0, 0.02), (-170, 170), 200, 1.6, 3.0, 0.10, 0.065),
        ((0, 1, 0), (0, 0, 0.10), (-120, 120), 200, 1.6, 3.0, 0.20, 0.06),
        ((0, 0, 1), (0, 0, 0.20), (-170, 170), 120, 1.8, 2.5, 0.20, 0.06),
        ((0, 1, 0), (0, 0, 0.20), (-150, 150), 120, 1.8, 2.5, 0.20, 0.055),  # folds far, to reach near the chest
        ((0, 0, 1), (0, 0, 0.20), (-170, 170), 60, 2.2, 1.5, 0.19, 0.05),
        ((0, 1, 0), (0, 0, 0.19), (-120, 120), 40, 2.2, 1.0, 0.05, 0.045),
        ((0, 0, 1), (0, 0, 0.05), (-175, 175), 40, 2.2, 0.5, 0.03, 0.04),
    ]),
    flange=0.03, palm=(0.05, 0.13, 0.04), finger_len=0.07, finger_stroke=0.05, grip_inset=0.025,
)

# PR2: base 0.668 m square; arm joints pan/lift 0.1 m apart, upper arm roll at
# the lift, elbow 0.40 m on, forearm roll at the elbow, wrist 0.321 m on, its
# roll at the flex; the gripper's grasp centre ~0.18 m beyond the wrist.
# Limits follow PR2's right arm where the tasks allow it (the lift and the
# elbow flex turned to this convention: zero is the arm pointing up).
PR2_LIKE = Design(
    name="pr2_like",
    base_shapes=(("box", (0.67, 0.67, 0.30), (0, 0, 0.17), "dark"),
                 ("box", (0.30, 0.36, 1.00), (-0.12, 0, 0.82), "grey")),
    base_mass=80.0, base_inertia=(5.0, 5.0, 6.0),
    mount=(0.20, 0, 0.85),
    arm=_arm([
        ((0, 0, 1), (0, 0, 0.02), (-130, 130), 200, 2.0, 4.0, 0.10, 0.07),    # shoulder pan
        ((0, 1, 0), (0, 0, 0.10), (-30, 135), 200, 2.0, 2.0, 0.06, 0.065),    # shoulder lift
        ((0, 0, 1), (0, 0, 0.0), (-224, 44), 120, 2.5, 3.0, 0.40, 0.055),     # upper-arm roll
        ((0, 1, 0), (0, 0, 0.40), (0, 150), 120, 2.5, 1.0, 0.05, 0.05),       # elbow flex
        ((0, 0, 1), (0, 0, 0.0), (-180, 180), 60, 3.0, 1.6, 0.321, 0.045),    # forearm roll
        ((0, 1, 0), (0, 0, 0.321), (-130, 130), 40, 3.0, 0.6, 0.04, 0.04),    # wrist flex
        ((0, 0, 1), (0, 0, 0.0), (-180, 180), 40, 3.0, 0.4, 0.03, 0.04),      # wrist roll
    ]),
    flange=0.03, palm=(0.05, 0.12, 0.06), finger_len=0.08, finger_stroke=0.045, grip_inset=0.025,
    ft_sensor=0.035,
)

# AMIGO: a round omni base, a spindle torso (fixed here, a little up), and
# shorter arms with a spherical shoulder and a yawing wrist.
AMIGO_LIKE = Design(
    name="amigo_like",
    base_shapes=(("cyl", (0.30, 0.25), (0, 0, 0.145), "dark"),
                 ("box", (0.22, 0.34, 0.63), (-0.08, 0, 0.585), "grey")),
    base_mass=60.0, base_inertia=(3.0, 3.0, 2.7),
    mount=(0.10, 0, 0.80),
    arm=_arm([
        ((0, 0, 1), (0, 0, 0.02), (-150, 150), 150, 1.5, 2.5, 0.06, 0.06),    # shoulder yaw
        ((0, 1, 0), (0, 0, 0.06), (-90, 135), 150, 1.5, 1.5, 0.05, 0.06),     # shoulder pitch
        ((0, 0, 1), (0, 0, 0.0), (-170, 170), 100, 1.8, 2.0, 0.35, 0.05),     # shoulder roll
        ((0, 1, 0), (0, 0, 0.35), (0, 150), 100, 1.8, 0.8, 0.04, 0.045),      # elbow
        ((0, 0, 1), (0, 0, 0.0), (-170, 170), 40, 2.0, 1.2, 0.33, 0.04),      # forearm roll
        ((0, 1, 0), (0, 0, 0.33), (-120, 120), 30, 2.0, 0.5, 0.04, 0.035),    # wrist pitch
        ((1, 0, 0), (0, 0, 0.0), (-90, 90), 30, 2.0, 0.3, 0.03, 0.035),       # wrist yaw
    ]),
    flange=0.03, palm=(0.05, 0.11, 0.04), finger_len=0.07, finger_stroke=0.04, grip_inset=0.025,
)

DESIGNS = (RECOMPILE_MM, PR2_LIKE, AMIGO_LIKE)

FT_SENSOR = """  <gazebo reference="{joint}">
    <provideFeedback>true</provideFeedback>
    <sensor name="wrist_force_torque" type="force_torque">
      <update_rate>100</update_rate>
      <force_torque><frame>child</frame><measure_direction>child_to_parent</measure_direction></force_torque>
    </sensor>
  </gazebo>
"""


def urdf(design: Design = RECOMPILE_MM) -> str:
    out = ['<?xml version="1.0"?>\n<!-- generated by runtime/robots/make_urdf.py: edit that, not this -->\n'
           f'<robot name="{design.name}">\n',
           '  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>\n',
           '  <material name="orange"><color rgba="0.95 0.5 0.1 1"/></material>\n',
           '  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>\n']
    # Planar base: two massless-ish carriages, then the base body.
    out.append(_link("world"))
    out.append(_link("base_x_link", mass=0.5, inertia=(1e-3, 1e-3, 1e-3)))
    out.append(_link("base_y_link", mass=0.5, inertia=(1e-3, 1e-3, 1e-3)))
    out.append(_joint("base_x_joint", "prismatic", "world", "base_x_link", axis=(1, 0, 0),
                      limit=(-50, 50, 5000, 1.0), damping=0))
    out.append(_joint("base_y_joint", "prismatic", "base_x_link", "base_y_link", axis=(0, 1, 0),
                      limit=(-50, 50, 5000, 1.0)))
    # 2 cm ground clearance: the base glides (its joints move it), a floor
    # contact would only add friction and disturb the arm's motors.
    base = "".join(_shape(kind, dims, xyz, material=mat) for kind, dims, xyz, mat in design.base_shapes)
    out.append(_link("base_link", base, mass=design.base_mass, inertia=design.base_inertia, com=(0, 0, 0.2)))
    # The base turns without end; a revolute joint of +-5 turns stands in for
    # a continuous one (which pinocchio would represent by cos/sin, not an angle).
    out.append(_joint("base_yaw_joint", "revolute", "base_y_link", "base_link", axis=(0, 0, 1),
                      limit=(-10 * math.pi, 10 * math.pi, 3000, 1.5)))
    out.append(_arm_urdf(design))
    out.append(_gripper_urdf(design))
    out.append("</robot>\n")
    return "".join(out)


def _arm_urdf(design: Design) -> str:
    out = [_link("arm_mount_link", _shape("cyl", (0.07, 0.02), (0, 0, 0.01), material="grey"),
                 mass=0.5, inertia=_cyl_inertia(0.5, 0.07, 0.02)),
           _joint("arm_mount_joint", "fixed", "base_link", "arm_mount_link", xyz=design.mount)]
    parent = "arm_mount_link"
    for i, j in enumerate(design.arm, start=1):
        link = f"arm_link_{i}"
        body = (_shape("cyl", (j.radius, j.length), (0, 0, j.length / 2), material="orange" if i % 2 else "grey")
                if j.length else "")
        out.append(_link(link, body, mass=j.mass, inertia=_cyl_inertia(j.mass, j.radius, j.length),
                         com=(0, 0, j.length / 2)))
        lo, hi = j.limits_deg
        out.append(_joint(f"arm_joint_{i}", "revolute", parent, link, xyz=j.offset, axis=j.axis,
                          limit=(lo * D, hi * D, j.effort, j.velocity), damping=0.5))
        parent = link
    if design.ft_sensor:
        # A six-axis sensor between the wrist and the gripper: its own link,
        # measured at its fixed joint (Gazebo's force_torque sensors sit on joints).
        ln = design.ft_sensor
        out.append(_link("ft_sensor_link", _shape("cyl", (0.045, ln), (0, 0, ln / 2), material="dark"),
                         mass=0.3, inertia=_cyl_inertia(0.3, 0.045, ln), com=(0, 0, ln / 2)))
        out.append(_joint("ft_sensor_joint", "fixed", parent, "ft_sensor_link", xyz=(0, 0, design.flange)))
        out.append(FT_SENSOR.format(joint="ft_sensor_joint"))
    return "".join(out)


def _gripper_urdf(design: Design) -> str:
    """Palm on the flange (or the sensor), two fingers closing along the palm's y axis."""
    px, py, plen = design.palm
    flen = design.finger_len
    parent, at = (("ft_sensor_link", design.ft_sensor) if design.ft_sensor
                  else (f"arm_link_{len(design.arm)}", design.flange))
    out = [_link("gripper_link", _shape("box", design.palm, (0, 0, plen / 2), material="dark"), mass=0.4,
                 inertia=_box_inertia(0.4, px, py, plen), com=(0, 0, plen / 2)),
           _joint("gripper_joint", "fixed", parent, "gripper_link", xyz=(0, 0, at))]
    for side, sign in (("left", 1), ("right", -1)):
        # The finger's inner face lies on its joint origin, so the opening is
        # left + right joint position.
        finger = _shape("box", (0.025, 0.012, flen), (0, sign * 0.006, flen / 2), material="grey")
        out.append(_link(f"{side}_finger_link", finger, mass=0.08,
                         inertia=_box_inertia(0.08, 0.025, 0.012, flen), com=(0, sign * 0.006, flen / 2)))
        out.append(_joint(f"{side}_finger_joint", "prismatic", "gripper_link", f"{side}_finger_link",
                          xyz=(0, 0, plen), axis=(0, sign, 0), limit=(0, design.finger_stroke, 60, 0.15),
                          damping=1.0))
    out.append(_link("tool_frame"))
    out.append(_joint("tool_joint", "fixed", "gripper_link", "tool_frame", xyz=(0, 0, plen + flen - design.grip_inset)))
    return "".join(out)


def path_of(design: Design) -> Path:
    return HERE / f"{design.name}.urdf"


def main() -> None:
    for design in DESIGNS:
        path_of(design).write_text(urdf(design))
        print(f"wrote {path_of(design)}")


if __name__ == "__main__":
    main()
