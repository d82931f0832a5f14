"""The forces the hand's parts put on the ball, and what one touch does: the ball's bounce off
the palm and how the digits then stop it, from the plant's contact results (point and
hydroelastic contact alike), so that two contact models can be compared part by part.

    python tools/studies/touch_forces.py THROWS.csv --contact point hydroelastic

prints it for the throws of a throws file (the script says what each column is)."""

import dataclasses

import numpy as np
from pydrake.multibody.tree import BodyIndex


class BallContactForces:
    """The contact forces on the ball by body, from the plant's ContactResults.

    ``__call__(plant_context)`` returns {body name: F_W (3,), N} summed over that body's point
    contacts and hydroelastic surfaces with the ball: the force *on the ball*, in W; with
    ``normal=True`` only each contact's part along its normal (a point pair's nhat; a
    hydroelastic surface's centroid to the ball's centre).

    The normal parts are what the integrator applied, and the whole force is too on a discrete
    plant and for hydroelastic contact under CENIC; but under CENIC the point contacts'
    friction in ContactResults is the plant's own regularized Coulomb friction at the state,
    not the friction CENIC applied, and can be several times larger
    (tests/test_touch.py measures it against the ball's momentum)."""

    def __init__(self, plant, ball_body):
        self._plant = plant
        self._ball_body = ball_body
        self._ball = ball_body.index()
        self._ball_geometries = set(plant.GetCollisionGeometriesForBody(ball_body))
        self._names = {}
        self._geometry_body = {}
        for i in range(plant.num_bodies()):
            body = plant.get_body(BodyIndex(i))
            self._names[body.index()] = body.name()
            for geometry in plant.GetCollisionGeometriesForBody(body):
                self._geometry_body[geometry] = body.name()

    def __call__(self, plant_context, normal: bool = False) -> dict[str, np.ndarray]:
        results = self._plant.get_contact_results_output_port().Eval(plant_context)
        forces: dict[str, np.ndarray] = {}

        def add(name, f, n):
            if normal:
                f = np.dot(f, n) * n
            forces[name] = forces.get(name, np.zeros(3)) + f

        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            f = np.asarray(info.contact_force())  # on B, by A
            n = np.asarray(info.point_pair().nhat_BA_W)
            if b == self._ball:
                add(self._names[a], f, n)
            elif a == self._ball:
                add(self._names[b], -f, n)
        if results.num_hydroelastic_contacts():
            p_WBall = self._plant.EvalBodyPoseInWorld(plant_context, self._ball_body).translation()
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            f = np.asarray(info.F_Ac_W().translational())  # on the body of id_M, by id_N's
            n = p_WBall - np.asarray(surface.centroid())
            n = n / max(np.linalg.norm(n), 1e-12)
            m, g = surface.id_M(), surface.id_N()
            if m in self._ball_geometries:
                add(self._geometry_body[g], f, n)
            elif g in self._ball_geometries:
                add(self._geometry_body[m], -f, n)
        return forces


@dataclasses.dataclass
class TouchRecord:
    """Per integrator step: time (s), the ball's centre and its velocity relative to the palm
    frame P (m, m/s, in P: z_P the palm normal) and the contact forces on it by body, their
    normal parts (N, in P; BallContactForces says why)."""

    t: list = dataclasses.field(default_factory=list)
    p_PBall: list = dataclasses.field(default_factory=list)
    v_PBall: list = dataclasses.field(default_factory=list)
    forces_P: list = dataclasses.field(default_factory=list)


class TouchRecorder:
    """Called with a root context after each step (catchbot.experiment.run_catch's
    after_each_step), fills a TouchRecord of the ball's instance `ball` and the arm's `arm` on
    `plant` (a CatchDiagram's or a HeldScene's)."""

    def __init__(self, plant, ball, arm):
        self.record = TouchRecord()
        self._plant = plant
        self._ball = plant.GetBodyByName("ball", ball)
        self._palm = plant.GetFrameByName("palm_frame", arm)
        self._forces = BallContactForces(plant, self._ball)

    def __call__(self, root_context) -> None:
        plant, pc = self._plant, self._plant.GetMyContextFromRoot(root_context)
        X_WP = self._palm.CalcPoseInWorld(pc)
        R_PW = X_WP.rotation().inverse()
        p_WB = plant.EvalBodyPoseInWorld(pc, self._ball).translation()
        v_WB = plant.EvalBodySpatialVelocityInWorld(pc, self._ball).translational()
        V_WP = self._palm.CalcSpatialVelocityInWorld(pc)
        # The ball's velocity relative to the palm's point at the ball's centre.
        v_rel = v_WB - V_WP.translational() - np.cross(V_WP.rotational(), p_WB - X_WP.translation())
        r = self.record
        r.t.append(root_context.get_time())
        r.p_PBall.append(X_WP.inverse() @ p_WB)
        r.v_PBall.append(R_PW @ v_rel)
        r.forces_P.append({k: R_PW @ f for k, f in self._forces(pc, normal=True).items()})


@dataclasses.dataclass(frozen=True)
class FirstBounce:
    """The ball's first touch of the palm: its normal speed towards the palm before it (m/s),
    its normal speed away from the palm when that contact ends (m/s), their ratio (the
    restitution against the moving palm), the contact's length (s), its largest normal force
    (N); then the largest normal force any other body (a phalanx, or an arm's link) put on it
    in the `after_s` after the palm let go (N, and which body), and how far the ball's centre
    rose along z_P above its lowest point in that time (m)."""

    speed_in: float
    speed_out: float
    restitution: float
    contact_s: float
    peak_palm_force_N: float
    peak_digit_force_N: float
    peak_digit: str | None
    rise_m: float


def first_bounce(
    record: TouchRecord, palm: str = "palm", after_s: float = 0.03
) -> FirstBounce | None:
    """The FirstBounce of a TouchRecord; None if the palm never touched the ball."""
    t = np.asarray(record.t)
    on_palm = np.array([palm in f for f in record.forces_P])
    if not on_palm.any():
        return None
    i0 = int(np.argmax(on_palm))
    i1 = i0 + int(np.argmin(on_palm[i0:])) if not on_palm[i0:].all() else len(t) - 1
    v = np.asarray(record.v_PBall)[:, 2]
    speed_in = float(-v[max(i0 - 1, 0)])
    speed_out = float(v[i1])
    peak_palm = max(float(f[palm][2]) for f in record.forces_P[i0:i1])
    later = (t >= t[i1]) & (t <= t[i1] + after_s)
    peak, part = 0.0, None
    for k in np.flatnonzero(later):
        for name, f in record.forces_P[k].items():
            if name != palm and np.linalg.norm(f) > peak:
                peak, part = float(np.linalg.norm(f)), name
    z = np.asarray(record.p_PBall)[:, 2]
    window = z[(t >= t[i0]) & (t <= t[i1] + after_s)]
    lowest = int(np.argmin(window))
    return FirstBounce(
        speed_in,
        speed_out,
        speed_out / speed_in,
        float(t[i1] - t[i0]),
        peak_palm,
        peak,
        part,
        float(window[lowest:].max() - window[lowest]),
    )
