"""Robots standing in an imported scene: found by their actuated chains, left out of the objects.

A scene written for a robot-learning package (a robosuite task, a MuJoCo
menagerie kitchen) often keeps the robot it was written for: its base, its
links, its gripper's fingers. They are no furniture to explore: driven by
their actuators, they are the other robot's joints, and scored as parts
(the links of an arm are compound) they draw the strategy's actions and
count against the identification. A robot is recognised by what furniture
almost never has: two actuated joints one below the other in a chain (an
arm's shoulder and elbow; a motorised door, one actuator, is none; two
motorised doors side by side are none). It is left out with everything
below its base, as ``--exclude`` does, with one warning naming it and the
way to keep it (``keep_robots``, ``--keep-robots``).

The robot's base is the body its topmost actuated joint's body hangs from:
climbing through the bodies with joints of their own (a mobile base's
unactuated slides), then one jointless body (the mount or base link), then
the jointless bodies that hold just that one (a stand, a pedestal; not a
table with more things on it), never the world. A mocap body the robot is welded to (what holds a
floating arm up) is left out with it. A robot with no actuators (a URDF arm without
transmissions) is not found: name it with ``--exclude``.
"""

from collections.abc import Collection

from dofscout.worlds._mj import mujoco

__all__ = ["actuated_joints", "robot_bases"]


def actuated_joints(m: "mujoco.MjModel") -> set[int]:
    """The joints an actuator drives: directly, or through a fixed tendon it pulls."""
    joint_trn = (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT))
    out: set[int] = set()
    wrap_joint = int(mujoco.mjtWrap.mjWRAP_JOINT)
    for a in range(m.nu):
        trn, target = int(m.actuator_trntype[a]), int(m.actuator_trnid[a, 0])
        if trn in joint_trn and target >= 0:
            out.add(target)
        elif trn == int(mujoco.mjtTrn.mjTRN_TENDON) and target >= 0:
            start, n = int(m.tendon_adr[target]), int(m.tendon_num[target])
            out.update(
                int(m.wrap_objid[w]) for w in range(start, start + n)
                if int(m.wrap_type[w]) == wrap_joint
            )  # fmt: skip
    return out


def robot_bases(m: "mujoco.MjModel", dropped: Collection[int] = ()) -> list[int]:
    """The base bodies of the robots in ``m``, in body order (see the module).

    Args:
        m: compiled model.
        dropped: bodies already left out (with their subtrees: an
            ``--exclude`` prefix, the agent's own robot); a robot among them
            is not reported.

    Returns:
        Body ids; each robot's subtree hangs below its base.
    """
    actuated_bodies = {int(m.jnt_bodyid[j]) for j in actuated_joints(m)} - set(dropped)
    # A chain: an actuated joint's body with another actuated joint's body above it.
    chained: set[int] = set()
    for b in actuated_bodies:
        above = next((a for a in _ancestors(m, b) if a in actuated_bodies), None)
        if above is not None:
            chained.update((b, above))
    bases: set[int] = set()
    for b in chained:
        p = int(m.body_parentid[b])
        if any(a in chained for a in _ancestors(m, b)):
            continue  # not the chain's topmost actuated body
        base = b
        while p > 0 and int(m.body_jntnum[p]) > 0:  # a mobile base's own joints
            base, p = p, int(m.body_parentid[p])
        if p > 0:  # the jointless mount or base link it stands on ...
            base, p = p, int(m.body_parentid[p])
        # ... and what holds just that: a stand, a pedestal (a table with more on it does not).
        while p > 0 and int(m.body_jntnum[p]) == 0 and _children(m, p) == [base]:
            base, p = p, int(m.body_parentid[p])
        bases.add(base)
    # A base below another robot's (a gripper's on an arm) is that robot's.
    bases = {b for b in bases if not any(a in bases for a in _ancestors(m, b))}
    return sorted(bases | _holders(m, bases))


def _holders(m: "mujoco.MjModel", bases: set[int]) -> set[int]:
    """The mocap bodies a weld or connect equality ties one of the robots to (what holds it up)."""
    if not bases:
        return set()
    body = int(mujoco.mjtObj.mjOBJ_BODY)
    ties = (int(mujoco.mjtEq.mjEQ_WELD), int(mujoco.mjtEq.mjEQ_CONNECT))
    out: set[int] = set()
    for e in range(m.neq):
        if int(m.eq_type[e]) not in ties or int(m.eq_objtype[e]) != body:
            continue
        pair = (int(m.eq_obj1id[e]), int(m.eq_obj2id[e]))
        for mine, other in (pair, pair[::-1]):
            robot = mine in bases or any(a in bases for a in _ancestors(m, mine))
            if robot and other > 0 and int(m.body_mocapid[other]) >= 0:
                out.add(other)
    return out


def _children(m: "mujoco.MjModel", body: int) -> list[int]:
    """The bodies hanging directly from ``body``."""
    return [int(c) for c in range(1, m.nbody) if int(m.body_parentid[c]) == body]


def _ancestors(m: "mujoco.MjModel", body: int) -> list[int]:
    """The bodies above ``body``, the world left out."""
    out: list[int] = []
    p = int(m.body_parentid[body])
    while p > 0:
        out.append(p)
        p = int(m.body_parentid[p])
    return out
