"""The parameter measurement model of the physical loop, learned from its own posteriors.

The expected-change strategy needs to know how much one push will narrow
θ = (lower, upper, friction). In the toy world that is the known
measurement noise; here it is whatever the dynamics inference delivers. Each
time the belief's θ_k (prior Σ₀) is replaced by a posterior Σ₁, the
information the push added is Σ₁⁻¹ − Σ₀⁻¹; a conjugate update with a
measurement covariance R adds exactly R⁻¹. So R_k is the inverse of the
mean observed information gain of joint type k. Before the first push of a
type, one pseudo-observation stands in: a motion that narrows each sd of θ
to :data:`PSEUDO_SD_FRACTION` of the prior's. It is averaged with the real
gains and soon outweighed. It is optimistic against the prior (one push as
informative as the prior, the former stand-in, let a first motion whose
inference learned nothing make every later motion of its type look
worthless: a drawer whose bounces the first inference missed was left for
ten steps) and still pessimistic against what a push delivers (the sd of a
limit falls from about 1.1 to a few mm).

Objects differ: a small lever's track is noisy and its limits hard to pin
down, a door's one push may reveal both. So each object has its own
efficiency per component of θ: an exponentially weighted geometric mean
(weight :data:`OBJECT_GAIN_WEIGHT` on the newest, starting at 1) of the
share of its type's mean gain that each of its pushes delivered, and its
R_ik is that share of the type's current mean gain. Real posteriors are not
conjugate fusions — once systematic errors dominate, another push adds
little — so a push that fails to narrow an object's θ soon stops being
predicted to narrow it (down to :data:`TYPE_SHARE` of the type's mean). The
mean is geometric because the shares span orders of magnitude: a door's
first pull delivers its type's gain, a faucet spout's impulse (its friction
stops it within a sample or two, composed room) a ten-thousandth of it. An
arithmetic mean kept a quarter of the type's gain after the first such push,
a sixteenth after the second, and each push on the spout was still
predicted to narrow its limits from 0.5 rad to 3 cm: the spout drew 14 of
40 actions (seed 0), twelve impulses before the two strokes that measured
its stops. Geometric, one push that narrowed nothing leaves the
object 0.1 % of its type's gain, and an object whose θ is still wide is
still predicted to gain much from that (its sd falls from 1.1 rad to a few
cm). The weight is steep (¾ on the newest) because the type's mean gain is
that of first motions against the broad prior, large against any later
push: at ½ a lever whose friction stopped narrowing still drew 8 to 11 of
60 pushes.

The efficiency is kept per gesture too (push, pull, drag: ``gestures``),
each learned only from its own actions: a gesture moves a part its own
way. Measured on ``home``: a tap lever's pulls turn it by a tenth of its
range and stop short of its lower stop, its pushes swing it from stop to
stop; with one efficiency per object, seven pulls that did not measure the
lower limit made every action look unable to, and no push was tried.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dofscout.strategies import MeasurementModel

__all__ = ["OBJECT_GAIN_WEIGHT", "PSEUDO_SD_FRACTION", "TYPE_SHARE", "ContractionModel"]

#: The stand-in of a joint type's first motion narrows θ's sds to this share of the prior's.
PSEUDO_SD_FRACTION = 0.1
#: Weight of an object's newest information gain in its running estimate.
OBJECT_GAIN_WEIGHT = 0.75
#: Share of the type's mean gain kept in every object's prediction once it
#: has its own (0: a lever whose pushes stopped narrowing its friction is not
#: kept attractive by the doors' gains: a quarter of them, measured on
#: `home`, drew 36 of 60 pushes to the tap lever).
TYPE_SHARE = 0.0
#: The least share of its type's gain a push is counted to have delivered.
LEAST_SHARE = 1e-6

FloatArray = NDArray[np.float64]


def _psd_floor(m: FloatArray, floor: float) -> FloatArray:
    """Symmetrise and clip eigenvalues below ``floor`` (information never negative)."""
    w, v = np.linalg.eigh(0.5 * (m + m.T))
    out: FloatArray = (v * np.maximum(w, floor)) @ v.T
    return out


class ContractionModel:
    """Running mean of the information each push added, per joint type.

    Args:
        prior_cov: shape (3, 3), the belief's prior covariance of θ.
        noise: probability that an outcome is misread, for the strategy.
        n_objects: objects with their own model (0: one model per type only).
        gestures: ways of acting with their own efficiency per object (the
            model's rows are then object × gestures + gesture).
    """

    def __init__(
        self, prior_cov: FloatArray, noise: float = 0.0, n_objects: int = 0, gestures: int = 1
    ) -> None:
        info0 = np.linalg.inv(prior_cov)
        pseudo = info0 / PSEUDO_SD_FRACTION**2
        self._sum = np.stack([pseudo, pseudo])  # one pseudo-observation per type
        self._count = np.ones(2)
        self._obj_eff = np.ones((n_objects, gestures, 2, 3))
        self.noise = noise
        self._floor = 1e-6 * float(np.min(np.diag(info0)))

    def observe(
        self,
        joint: int,
        prior_cov: FloatArray,
        post_cov: FloatArray,
        *,
        obj: int | None = None,
        direction: float = 0.0,
        gesture: int = 0,
        predicted: float | None = None,
    ) -> None:
        """Record one replacement of θ_joint's covariance ``prior_cov`` by ``post_cov``.

        ``direction`` is the motion's sign in the joint coordinate (0:
        unknown): a motion towards the upper limit was not expected to measure
        the lower one, so that component's efficiency is left as it was.
        ``predicted`` is the sign the action was chosen for (``None`` or 0:
        none): the limit on that side was expected to be measured, so its
        efficiency learns too when the motion went the other way. Before, a
        faucet's spout (composed room, seed 0) was pulled and pushed twelve
        times, each predicted to move it up and measure its upper limit, each
        moving it down: the upper limit's efficiency stayed whole, and each
        action was predicted to narrow it from 0.8 rad to 8 mm.
        ``gesture``: how object ``obj`` was acted on.
        """
        gain = _psd_floor(np.linalg.inv(post_cov) - np.linalg.inv(prior_cov), self._floor)
        typical = np.diag(self._sum[joint]) / self._count[joint]
        sides = [direction] if not predicted else [direction, predicted]
        measured = np.array(
            [any(s <= 0.0 for s in sides), any(s >= 0.0 for s in sides), True], float
        )
        self._sum[joint] += gain
        self._count[joint] += 1.0
        if obj is not None and self._obj_eff.shape[0]:
            ratio = np.clip(np.diag(gain) / np.maximum(typical, self._floor), LEAST_SHARE, 1.0)
            w = OBJECT_GAIN_WEIGHT * measured
            eff = self._obj_eff[obj, gesture, joint]
            # A weighted geometric mean: shares span orders of magnitude.
            self._obj_eff[obj, gesture, joint] = eff ** (1.0 - w) * ratio**w

    def measurement_covariance(self) -> FloatArray:
        """Shape (2, 3, 3), the effective R of each joint type."""
        mean_info = self._sum / self._count[:, None, None]
        cov: FloatArray = np.linalg.inv(np.stack([_psd_floor(m, self._floor) for m in mean_info]))
        return cov

    def object_covariance(self) -> FloatArray:
        """Shape (n · gestures, 2, 3, 3), each row's R: its efficiency × the type's mean gain.

        Row ``i · gestures + g`` is object i acted on by gesture g.
        """
        type_mean = self._sum / self._count[:, None, None]
        eff = self._obj_eff.reshape(-1, 2, 3)
        root = np.sqrt(np.maximum(eff, TYPE_SHARE))  # (r, 2, 3)
        info = root[..., :, None] * type_mean[None] * root[..., None, :]
        flat = info.reshape(-1, 3, 3)
        cov: FloatArray = np.linalg.inv(np.stack([_psd_floor(m, self._floor) for m in flat]))
        return cov.reshape(info.shape)

    def model(self) -> MeasurementModel:
        """The strategies' measurement model as learned so far (per object where it has objects)."""
        cov = self.object_covariance() if self._obj_eff.shape[0] else self.measurement_covariance()
        return MeasurementModel(noise=self.noise, theta_cov=cov)
