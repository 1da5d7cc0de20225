#!/usr/bin/env python3
"""Writes the quadruped fixtures of tests/data/urdf-published/ in the styles their makers
publish: ANYmal-like (X forward, Z up, hip offsets, each actuator frame turned by rpy fixed
joints, axes x in turned frames), Go1-like (rotor links hanging off the hip and thigh, an IMU
on a fixed joint with a zero axis, <gazebo> and <transmission> elements) and a wheeled-legged
B2W/Go2W-like robot (a continuous wheel joint without limits at each foot, fixed joints with
<axis xyz="0 0 0"/>). The numbers are of the published robots' size, rounded.

usage: scripts/write_quadruped_urdfs.py [OUTDIR]
"""
import os
import sys

HALF_PI = "1.5707963267948966"
LEGS = [("LF", 1, 1), ("RF", 1, -1), ("LH", -1, 1), ("RH", -1, -1)]


def joint(name, kind, parent, child, xyz="0 0 0", rpy=None, axis=None, limit=None, extra=""):
    out = [f'  <joint name="{name}" type="{kind}">']
    out.append(f'    <parent link="{parent}"/>')
    out.append(f'    <child link="{child}"/>')
    if xyz is not None or rpy is not None:
        r = f' rpy="{rpy}"' if rpy is not None else ""
        out.append(f'    <origin xyz="{xyz}"{r}/>')
    if axis is not None:
        out.append(f'    <axis xyz="{axis}"/>')
    if limit is not None:
        out.append(f'    <limit effort="80" lower="{limit[0]}" upper="{limit[1]}" velocity="7.5"/>')
    out.append(extra + "  </joint>" if extra else "  </joint>")
    return "\n".join(out)


def link(name, mesh=None):
    if mesh is None:
        return f'  <link name="{name}"/>'
    return (f'  <link name="{name}">\n    <visual>\n      <geometry><mesh filename="{mesh}" '
            f'scale="1 1 1"/></geometry>\n    </visual>\n  </link>')


def anymal_like():
    parts = ['<?xml version="1.0" encoding="utf-8"?>',
             '<!-- ANYmal-like quadruped: X forward, Z up; each actuator frame turned by rpy '
             'on fixed joints so that its axis is x; hip offsets along y and x. -->',
             '<robot name="quadruped_hip_offsets">',
             link("base", "package://anymal_c_simple_description/meshes/base.dae"),
             link("base_inertia"),
             joint("base_to_base_inertia", "fixed", "base", "base_inertia")]
    for leg, sx, sy in LEGS:
        s = lambda v: f"{v}"
        haa_rpy = "2.61799387799 0 0.0" if sx > 0 else "-2.61799387799 0 -3.14159265359"
        parts += [
            link(f"{leg}_HIP"), link(f"{leg}_hip_fixed"), link(f"{leg}_HFE_frame"),
            link(f"{leg}_THIGH"), link(f"{leg}_thigh_fixed"), link(f"{leg}_KFE_frame"),
            link(f"{leg}_SHANK"), link(f"{leg}_shank_fixed"), link(f"{leg}_FOOT"),
            f"  <!-- {leg} leg -->",
            joint(f"{leg}_HAA", "revolute", "base", f"{leg}_HIP",
                  xyz=f"{0.2999 * sx:.4f} {0.104 * sy:.3f} 0.0", rpy=haa_rpy, axis="1 0 0",
                  limit=("-0.72", "0.49")),
            joint(f"{leg}_HIP_{leg}_hip_fixed", "fixed", f"{leg}_HIP", f"{leg}_hip_fixed",
                  xyz="0 0 0", rpy=("-2.61799387799 0 0.0" if sx > 0 else "-2.61799387799 0 -3.14159265359")),
            joint(f"{leg}_hip_fixed_{leg}_HFE", "fixed", f"{leg}_hip_fixed", f"{leg}_HFE_frame",
                  xyz=f"{0.0599 * sx:.4f} {0.08381 * sy:.5f} 0.0", rpy=f"0 0 {HALF_PI}"),
            joint(f"{leg}_HFE", "revolute", f"{leg}_HFE_frame", f"{leg}_THIGH", xyz=None,
                  axis="1 0 0", limit=("-9.42", "9.42")),
            joint(f"{leg}_THIGH_{leg}_thigh_fixed", "fixed", f"{leg}_THIGH",
                  f"{leg}_thigh_fixed", rpy=f"0 0 -{HALF_PI}"),
            joint(f"{leg}_thigh_fixed_{leg}_KFE", "fixed", f"{leg}_thigh_fixed",
                  f"{leg}_KFE_frame", xyz=f"0.0 {0.1003 * sy:.4f} -0.285", rpy=f"0 0 {HALF_PI}"),
            joint(f"{leg}_KFE", "revolute", f"{leg}_KFE_frame", f"{leg}_SHANK", xyz=None,
                  axis="1 0 0", limit=("-9.42", "9.42")),
            joint(f"{leg}_SHANK_{leg}_shank_fixed", "fixed", f"{leg}_SHANK",
                  f"{leg}_shank_fixed", rpy=f"0 0 -{HALF_PI}"),
            joint(f"{leg}_shank_fixed_{leg}_FOOT", "fixed", f"{leg}_shank_fixed", f"{leg}_FOOT",
                  xyz=f"{0.08795 * sx:.5f} {0.01305 * sy:.5f} -0.33797"),
        ]
    parts.append("</robot>\n")
    return "\n".join(parts)


def go1_like(wheels):
    name = "wheeled_legged" if wheels else "quadruped_rotor_links"
    what = ("B2W/Go2W-like wheeled-legged robot: a continuous wheel joint without limits at "
            "each foot, fixed joints with zero axes" if wheels else
            "Go1-like quadruped: rotor links on fixed joints off the hip and thigh, an IMU on "
            "a fixed joint with a zero axis")
    parts = ['<?xml version="1.0" ?>', f"<!-- {what}; X forward, Z up. -->",
             f'<robot name="{name}">',
             '  <gazebo><plugin filename="libgazebo_ros_control.so" name="gazebo_ros_control">'
             "<robotNamespace>/robot</robotNamespace></plugin></gazebo>",
             link("base"), link("trunk", "package://go1_description/meshes/trunk.dae"),
             joint("floating_base", "fixed", "base", "trunk", axis="0 0 0"),
             link("imu_link"),
             joint("imu_joint", "fixed", "trunk", "imu_link", xyz="-0.01592 -0.06659 -0.00617",
                   rpy="0 0 0", axis="0 0 0")]
    legs = [("FL", 1, 1), ("FR", 1, -1), ("RL", -1, 1), ("RR", -1, -1)]
    for leg, sx, sy in legs:
        calf = 0.213 if not wheels else 0.35
        parts += [
            link(f"{leg}_hip"), link(f"{leg}_thigh"), link(f"{leg}_calf"), link(f"{leg}_foot"),
            joint(f"{leg}_hip_joint", "revolute", "trunk", f"{leg}_hip",
                  xyz=f"{0.1881 * sx:.4f} {0.04675 * sy:.5f} 0", rpy="0 0 0", axis="1 0 0",
                  limit=("-0.863", "0.863")),
            joint(f"{leg}_thigh_joint", "revolute", f"{leg}_hip", f"{leg}_thigh",
                  xyz=f"0 {0.08 * sy:.2f} 0", rpy="0 0 0", axis="0 1 0",
                  limit=("-0.686", "4.501")),
            joint(f"{leg}_calf_joint", "revolute", f"{leg}_thigh", f"{leg}_calf",
                  xyz=f"0 0 -{calf}", rpy="0 0 0", axis="0 1 0", limit=("-2.818", "-0.888")),
        ]
        if wheels:
            parts += [
                joint(f"{leg}_foot_joint", "continuous", f"{leg}_calf", f"{leg}_foot",
                      xyz=f"0 {0.0355 * sy:.4f} -{calf}", rpy="0 0 0", axis="0 1 0"),
                link(f"{leg}_calf_protector"),
                joint(f"{leg}_calf_protector_joint", "fixed", f"{leg}_calf",
                      f"{leg}_calf_protector", xyz="0.02 0 -0.1", rpy="0 0 0", axis="0 0 0"),
            ]
        else:
            parts += [
                joint(f"{leg}_foot_fixed", "fixed", f"{leg}_calf", f"{leg}_foot",
                      xyz=f"0 0 -{calf}", axis="0 0 0"),
                link(f"{leg}_hip_rotor"), link(f"{leg}_thigh_rotor"), link(f"{leg}_calf_rotor"),
                joint(f"{leg}_hip_rotor_fix", "fixed", "trunk", f"{leg}_hip_rotor",
                      xyz=f"{0.11215 * sx:.5f} {0.04675 * sy:.5f} 0", rpy="0 0 0"),
                joint(f"{leg}_thigh_rotor_fix", "fixed", f"{leg}_hip", f"{leg}_thigh_rotor",
                      xyz=f"0 {0.00015 * sy:.5f} 0", rpy="0 0 0"),
                joint(f"{leg}_calf_rotor_fix", "fixed", f"{leg}_thigh", f"{leg}_calf_rotor",
                      xyz=f"0 {0.03235 * sy:.5f} 0", rpy="0 0 0"),
            ]
        parts.append(
            f'  <transmission name="{leg}_calf_tran">\n'
            "    <type>transmission_interface/SimpleTransmission</type>\n"
            f'    <joint name="{leg}_calf_joint"><hardwareInterface>'
            "hardware_interface/EffortJointInterface</hardwareInterface></joint>\n"
            f'    <actuator name="{leg}_calf_motor"><mechanicalReduction>1</mechanicalReduction>'
            "</actuator>\n  </transmission>")
        parts.append(f'  <gazebo reference="{leg}_calf"><mu1>0.2</mu1><mu2>0.2</mu2></gazebo>')
    parts.append("</robot>\n")
    return "\n".join(parts)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "tests/data/urdf-published"
    os.makedirs(out, exist_ok=True)
    for name, text in [("quadruped-hip-offsets-turned-frames.urdf", anymal_like()),
                       ("quadruped-rotor-links.urdf", go1_like(False)),
                       ("wheeled-legged-continuous-wheels.urdf", go1_like(True))]:
        with open(os.path.join(out, name), "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
