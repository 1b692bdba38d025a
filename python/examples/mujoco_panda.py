"""MuJoCo simulation of a Franka Panda driven at 1 kHz by elude's per-tick controller.

The arm is loaded by MuJoCo from ``../shared/robots/panda.urdf`` with its collision meshes (MuJoCo
collides their convex hulls); the script adds a position actuator and joint sensors per arm joint, and
a sphere moved by the simulation (a mocap body) into the space the forearm occupies (without
avoidance MuJoCo reports contact). Every millisecond:

1. the sphere's pose is read from the simulation and given to the controller;
2. elude's ``Controller.step`` computes the joint command from the pose target (the tool pointing
   down, moving 0.27 m along a line in 3 s, then held) and the sphere;
3. MuJoCo's position actuators follow the command, ``mj_step`` advances the physics by 1 ms;
4. MuJoCo reports: its contact detection (arm–sphere contacts), its joint position sensors, the
   distance between the arm's collision meshes and the sphere (``mj_geomDistance``), and the pose of
   the ``panda_hand_tcp`` body against the target.

elude reads the same collision meshes (``package_path``) and avoids the sphere with capsules enclosing
them and a security margin ``MARGIN`` (``GEOMETRY = "segments"``: capsules of radius ``LINK_RADIUS``
on the segments between joint origins instead); MuJoCo checks the meshes themselves.

    python python/examples/mujoco_panda.py [--seconds 3.5] [--no-avoid] [--plot out.png]

Needs ``pip install mujoco`` (and ``matplotlib`` for ``--plot``). Frames: the Panda's base link
``panda_link0`` is MuJoCo's world frame; metres, radians, seconds.
"""

import argparse
import pathlib
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np

import elude

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
ARM_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
TIP = "panda_hand_tcp"
DT = 0.001  # tick period and MuJoCo time step [s]
Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # the Panda's ready pose [rad]
GOAL = np.array([0.5, 0.0, 0.3])  # where the tool moves [m]
MOVE = 3.0  # duration of the move [s]
DOWN = np.diag([1.0, -1.0, -1.0])  # tool z axis pointing down (rpy = [pi, 0, 0])
BALL_RADIUS = 0.08  # [m]
BALL_FROM, BALL_TO = np.array([-0.3, 0.4, 0.6]), np.array([0.05, 0.15, 0.6])
BALL_T0, BALL_T1 = 0.3, 2.3  # the sphere moves between these times [s]
LINK_RADIUS = 0.08  # elude's capsule radius for the Panda links with GEOMETRY = "segments" [m]
MARGIN = 0.08  # elude's security margin around the sphere [m]
JOINT_LIMITS_WEIGHT = 1.0  # weight of the term keeping the joints from their limits
GEOMETRY = "collision"  # elude's arm model: the same collision meshes, enclosed by capsules ("segments": capsules on the joint axes)
SERVO_HZ = 25.0  # bandwidth of MuJoCo's position servos, critically damped [Hz]
TIP_TOLERANCE = 2e-3  # tip position error at the end, as MuJoCo measures it [m]
TIP_ANGLE_TOLERANCE = 5e-3  # tip orientation error at the end [rad]


def ball_position(t):
    """The sphere's scripted motion: a cosine blend from BALL_FROM to BALL_TO."""
    s = np.clip((t - BALL_T0) / (BALL_T1 - BALL_T0), 0.0, 1.0)
    s = 0.5 - 0.5 * np.cos(np.pi * s)
    return BALL_FROM + s * (BALL_TO - BALL_FROM)


def smooth_line(start, t):
    """The tool's target position: 3u² − 2u³ from start to GOAL over MOVE seconds, then held."""
    u = np.clip(t / MOVE, 0.0, 1.0)
    return start + (3 * u**2 - 2 * u**3) * (GOAL - start)


def urdf_for_mujoco(shared):
    """The Panda URDF as MuJoCo should read it: visual elements dropped (their .dae meshes are not
    shipped), package:// mesh URIs made absolute, the fingers welded (their joints fixed), and a
    <mujoco> element that keeps every link as a body (the TCP frame included)."""
    tree = ET.parse(shared / "robots" / "panda.urdf")
    robot = tree.getroot()
    for link in robot.findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    for mesh in robot.iter("mesh"):
        uri = mesh.get("filename")
        if uri.startswith("package://"):
            mesh.set("filename", str(shared / "robots" / uri[len("package://") :]))
    for joint in robot.findall("joint"):
        if joint.get("name", "").startswith("panda_finger_joint"):
            joint.set("type", "fixed")
            for child in list(joint):
                if child.tag in ("limit", "mimic", "axis", "dynamics"):
                    joint.remove(child)
    mj = ET.SubElement(robot, "mujoco")
    ET.SubElement(mj, "compiler", strippath="false", fusestatic="false", discardvisual="true", balanceinertia="true")
    return ET.tostring(robot, encoding="unicode")


def build_model(shared=SHARED):
    """The MuJoCo model: the URDF converted to MJCF, plus actuators, sensors and the sphere."""
    import mujoco

    urdf = mujoco.MjModel.from_xml_string(urdf_for_mujoco(shared))
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "panda.xml"
        mujoco.mj_saveLastXML(str(path), urdf)
        mjcf = ET.parse(path).getroot()
    option = mjcf.find("option")
    if option is None:
        option = ET.SubElement(mjcf, "option")
    option.set("timestep", str(DT))
    option.set("integrator", "implicitfast")
    world = mjcf.find("worldbody")
    for body in world.iter("body"):
        body.set("gravcomp", "1")  # gravity compensation, as the real arm's controller has
    for joint in world.iter("joint"):
        joint.set("armature", "0.1")  # rotor inertia
        joint.set("damping", "1")
    for geom in world.iter("geom"):
        # Arm geoms collide with the sphere only (contype 1 · sphere conaffinity 1), not with each other.
        geom.set("contype", "1")
        geom.set("conaffinity", "0")
    ball = ET.SubElement(world, "body", name="ball", mocap="true", pos=" ".join(map(str, BALL_FROM)))
    ET.SubElement(
        ball, "geom", name="ball", type="sphere", size=str(BALL_RADIUS), contype="0", conaffinity="1", rgba="0.9 0.2 0.2 1"
    )
    actuator = ET.SubElement(mjcf, "actuator")
    sensor = ET.SubElement(mjcf, "sensor")
    for j in ARM_JOINTS:
        ET.SubElement(actuator, "position", name=f"servo_{j}", joint=j, kp="1", kv="1")
        ET.SubElement(sensor, "jointpos", name=f"q_{j}", joint=j)
        ET.SubElement(sensor, "jointvel", name=f"qd_{j}", joint=j)
    model = mujoco.MjModel.from_xml_string(ET.tostring(mjcf, encoding="unicode"))
    # Servo gains from the joint-space inertia at Q0: kp = M_ii ω², kv = 2 M_ii ω (critical damping).
    data = mujoco.MjData(model)
    dofs = [model.jnt_dofadr[model.joint(j).id] for j in ARM_JOINTS]
    data.qpos[[model.jnt_qposadr[model.joint(j).id] for j in ARM_JOINTS]] = Q0
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, M)  # MuJoCo >= 4
    except TypeError:
        mujoco.mj_fullM(model, M, data.qM)
    w = 2 * np.pi * SERVO_HZ
    for a, d in enumerate(dofs):
        kp, kv = M[d, d] * w * w, 2 * M[d, d] * w
        model.actuator_gainprm[a, 0] = kp
        model.actuator_biasprm[a, 1] = -kp
        model.actuator_biasprm[a, 2] = -kv
    return model


def simulate(seconds=3.5, avoid=True, shared=SHARED, plot=None):
    """Runs the simulation and returns what MuJoCo and elude reported (see the module docs)."""
    import mujoco

    model = build_model(shared)
    data = mujoco.MjData(model)
    qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in ARM_JOINTS])
    lower = np.array([model.jnt_range[model.joint(j).id][0] for j in ARM_JOINTS])
    upper = np.array([model.jnt_range[model.joint(j).id][1] for j in ARM_JOINTS])
    sensor_q = np.array([model.sensor_adr[model.sensor(f"q_{j}").id] for j in ARM_JOINTS])
    ball_body, ball_geom = model.body("ball").id, model.geom("ball").id
    tcp = model.body(TIP).id
    arm_geoms = [g for g in range(model.ngeom) if g != ball_geom]

    robot = elude.Robot.from_urdf(
        shared / "robots" / "panda.urdf",
        TIP,
        root="panda_link0",
        package_path=shared / "robots" if GEOMETRY == "collision" else None,
    )
    assert robot.joint_names == ARM_JOINTS
    sphere = {
        "name": "ball",
        "shape": {"kind": "sphere", "r": BALL_RADIUS},
        "pose": {"xyz": list(BALL_FROM)},
        "constraints": [
            {"kind": "euclidean", "margin": MARGIN, "weight": 0.01, "penalty": {"kind": "limited_internal", "h0": -0.2}}
        ],
    }
    controller = elude.Controller(
        robot,
        task="pose",
        objective=[{"kind": "min_displacement"}, {"kind": "joint_limits", "weight": JOINT_LIMITS_WEIGHT}],
        obstacles=[sphere],
        settings={
            "dt": DT,
            "geometry": GEOMETRY,
            "link_radius": LINK_RADIUS,
            "avoid": avoid,
            "solver": {"jacobian": "reuse", "warm_start": "quadratic"},
        },
        q0=Q0,
    )
    data.qpos[qadr] = Q0
    data.ctrl[:] = Q0
    data.mocap_pos[0] = BALL_FROM
    mujoco.mj_forward(model, data)
    start, _ = robot.fk(Q0)
    steps = int(round(seconds / DT))
    rec = {k: [] for k in ("t", "q_sensor", "q_command", "mj_distance", "elude_clearance", "tip_error", "tip_angle")}
    contact_steps, statuses, step_times = 0, {}, []
    for k in range(1, steps + 1):
        t = k * DT
        data.mocap_pos[0] = ball_position(t)  # the world moves the sphere
        mujoco.mj_kinematics(model, data)
        seen = data.xpos[ball_body].copy()  # the controller's sensor: the sphere's pose in the simulation
        target = smooth_line(start, t)
        t0 = time.perf_counter()
        out = controller.step(target, DOWN, obstacle_poses=[seen])
        step_times.append(time.perf_counter() - t0)
        statuses[out.status] = statuses.get(out.status, 0) + 1
        data.ctrl[:] = out.q
        mujoco.mj_step(model, data)
        # What MuJoCo reports after the step.
        touching = any(
            ball_geom in (data.contact[i].geom1, data.contact[i].geom2) for i in range(data.ncon)
        )
        contact_steps += int(touching)
        distance = min(mujoco.mj_geomDistance(model, data, g, ball_geom, 1.0, None) for g in arm_geoms)
        R_tip = data.xmat[tcp].reshape(3, 3)
        angle = np.linalg.norm(_log(DOWN @ R_tip.T))
        rec["t"].append(t)
        rec["q_sensor"].append(data.sensordata[sensor_q].copy())
        rec["q_command"].append(out.q)
        rec["mj_distance"].append(distance)
        rec["elude_clearance"].append(out.clearance)
        rec["tip_error"].append(np.linalg.norm(data.xpos[tcp] - target))
        rec["tip_angle"].append(angle)
    rec = {k: np.array(v) for k, v in rec.items()}
    q = rec["q_sensor"]
    report = {
        "seconds": seconds,
        "avoid": avoid,
        "contact_steps": contact_steps,
        "mujoco_distance_min": float(rec["mj_distance"].min()),
        "elude_clearance_min": float(rec["elude_clearance"].min()),
        "joint_limit_excess_max": float(np.max(np.maximum(lower - q, q - upper))),
        "joint_margin_min": float(np.min(np.minimum(q - lower, upper - q))),
        "tip_error_final": float(rec["tip_error"][-1]),
        "tip_angle_final": float(rec["tip_angle"][-1]),
        "tip_error_max": float(rec["tip_error"].max()),
        "servo_lag_max": float(np.abs(rec["q_sensor"] - rec["q_command"]).max()),
        "statuses": statuses,
        "step_us_median": 1e6 * float(np.median(step_times)),
        "step_us_p99": 1e6 * float(np.percentile(step_times, 99)),
        "record": rec,
    }
    if plot is not None:
        _plot(rec, lower, upper, plot)
    return report


def _log(R):
    """Rotation vector of R [rad]."""
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    angle = np.arccos(c)
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.linalg.norm(v)
    return v if s < 1e-12 else v / s * angle


def _plot(rec, lower, upper, path):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot", file=sys.stderr)
        return
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for i in range(7):
        (line,) = a.plot(rec["t"], rec["q_sensor"][:, i], label=f"q{i + 1}")
        a.axhline(lower[i], color=line.get_color(), lw=0.5, ls=":")
        a.axhline(upper[i], color=line.get_color(), lw=0.5, ls=":")
    a.set_ylabel("joint position (MuJoCo sensor) [rad]")
    a.legend(ncol=7, fontsize=7)
    b.plot(rec["t"], rec["mj_distance"], label="MuJoCo: collision meshes to sphere")
    b.plot(rec["t"], rec["elude_clearance"], label="elude: its clearance monitor (arm bodies to sphere)")
    b.axhline(0.0, color="k", lw=0.5)
    b.set_xlabel("t [s]")
    b.set_ylabel("clearance [m]")
    b.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.5)
    parser.add_argument("--no-avoid", action="store_true", help="switch the obstacle constraints off")
    parser.add_argument("--plot", type=pathlib.Path, help="write q(t) and clearance to this PNG")
    parser.add_argument("--shared", type=pathlib.Path, default=SHARED, help="the shared robots folder's parent")
    args = parser.parse_args()
    if not (args.shared / "robots" / "panda.urdf").exists():
        sys.exit(f"{args.shared / 'robots' / 'panda.urdf'} not found (pass --shared)")
    r = simulate(args.seconds, avoid=not args.no_avoid, shared=args.shared, plot=args.plot)
    print(f"{r['seconds']} s at 1 kHz, avoidance {'on' if r['avoid'] else 'off'}")
    print(f"MuJoCo: arm-sphere contact at {r['contact_steps']} steps; smallest mesh-sphere distance {r['mujoco_distance_min']:.4f} m")
    print(f"elude: smallest capsule clearance {r['elude_clearance_min']:.4f} m; statuses {r['statuses']}")
    print(
        f"joints (MuJoCo sensors): largest excess over a limit {r['joint_limit_excess_max']:.2e} rad "
        f"(negative: inside), smallest margin {r['joint_margin_min']:.4f} rad; servo lag up to {r['servo_lag_max']:.4f} rad"
    )
    print(
        f"tip (MuJoCo): final error {1e3 * r['tip_error_final']:.3f} mm, {r['tip_angle_final']:.2e} rad; "
        f"largest while moving {1e3 * r['tip_error_max']:.2f} mm"
    )
    print(f"Controller.step: median {r['step_us_median']:.1f} µs, p99 {r['step_us_p99']:.1f} µs")
    ok = (
        r["contact_steps"] == 0
        and r["joint_limit_excess_max"] <= 0
        and r["tip_error_final"] <= TIP_TOLERANCE
        and r["tip_angle_final"] <= TIP_ANGLE_TOLERANCE
    )
    print("OK" if ok else "FAILED: contact, a joint outside its limits, or the tip off the target")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
