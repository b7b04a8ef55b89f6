"""Robots standing in an imported scene: found by their actuated chains, left out of the objects.

A scene written for a robot-learning package (a robosuite task, a MuJoCo
menagerie kitchen) often keeps the robot it was written for: its base, its
links, its gripper's fingers. They are no furniture to explore: driven by
their actuators, they are the other robot's joints, and scored as parts
(the links of an arm are compound) they draw the strategy's actions and
count against the identification. A robot is recognised by what furniture
almost never has: two actuated joints one below the other in a chain (an
arm's shoulder and elbow; a motorised door, one actuator, is none; two
motorised doors side by side are none), or, where a model has no actuators
(a URDF arm without transmissions), an arm's kinematic shape
(:func:`arm_chains`): at least three hinged links one below the other, each
the only moving part on the one above, their axes not all parallel. The
furniture shipped and in the test fixtures chains two hinges at most (a
safe's dial on its door, a latch on a door). It is left out with everything
below its base, as ``--exclude`` does, with one warning naming it and the
way to keep it (``keep_robots``, ``--keep-robots``).

The robot's base is the body its topmost actuated joint's body hangs from:
climbing through the bodies with joints of their own (a mobile base's
unactuated slides), then one jointless body (the mount or base link), then
the jointless bodies that hold just that one (a stand, a pedestal; not a
table with more things on it), never the world. A mocap body the robot is welded to (what holds a
floating arm up) is left out with it. A robot whose arm has fewer than three hinges
and no actuators is not found: name it with ``--exclude``.
"""

from collections.abc import Collection

import numpy as np

from dofscout.worlds._mj import mujoco

__all__ = ["ARM_HINGES", "actuated_joints", "arm_chains", "robot_bases"]

ARM_HINGES = 3
"""Hinged links one below the other making an unactuated chain an arm (furniture: two at most)."""

_PARALLEL = 0.999
"""|cos| between two hinge axes above which they count as parallel (a folding screen's panels)."""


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
    # An arm found by its shape (one without actuators: a URDF arm without transmissions).
    gone = set(dropped)
    chained.update(b for b in arm_chains(m) if not gone.intersection((b, *_ancestors(m, b))))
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


def arm_chains(m: "mujoco.MjModel") -> set[int]:
    """The links of the arms in ``m`` found by their shape, actuated or not.

    An arm: at least :data:`ARM_HINGES` bodies, each with one hinge joint
    and no other, each hanging (through jointless bodies, a hand or a
    flange) from the one before, which has no other body with joints
    directly below it (a gripper's fingers may hang from the last), and the
    hinges' axes, at the model's reference pose, not all parallel (an arm
    turns its shoulder and lifts it; a folding screen's panels or a door's
    leaves fold about parallel axes).

    Returns:
        The chains' links (body ids); empty where there is none.
    """
    hinge = int(mujoco.mjtJoint.mjJNT_HINGE)
    jointed = [b for b in range(1, m.nbody) if int(m.body_jntnum[b]) > 0]
    below: dict[int, list[int]] = {}  # a body's jointed bodies with no jointed body between
    for b in jointed:
        above = next((a for a in _ancestors(m, b) if int(m.body_jntnum[a]) > 0), 0)
        below.setdefault(above, []).append(b)

    def one_hinge(b: int) -> bool:
        return int(m.body_jntnum[b]) == 1 and int(m.jnt_type[m.body_jntadr[b]]) == hinge

    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    out: set[int] = set()
    for top in jointed:
        parent = next((a for a in _ancestors(m, top) if int(m.body_jntnum[a]) > 0), 0)
        if not one_hinge(top) or (one_hinge(parent) and below.get(parent) == [top]):
            continue  # not where a chain begins
        chain = [top]
        while len(below.get(chain[-1], [])) == 1 and one_hinge(below[chain[-1]][0]):
            chain.append(below[chain[-1]][0])
        if len(chain) < ARM_HINGES:
            continue
        axes = np.array([d.xaxis[int(m.body_jntadr[b])] for b in chain])
        if np.min(np.abs(axes @ axes[0])) < _PARALLEL:
            out.update(chain)
    return out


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
