"""The human arm's ranges of motion: joint limits (JointLimits), the clinical angles of the
elbow, forearm and wrist (anatomical_angles) and of the shoulder (shoulder_angles), and how far a
configuration is past them, with their sources."""

import dataclasses
import math

import numpy as np

from catchbot.kinematics.fk import R_W_T, _joint_frames, cross3, dh_frames

# ---------------------------------------------------------------------------------------------
# Joint limits.


@dataclasses.dataclass(frozen=True)
class JointLimits:
    """Position limits (rad) of the six arm joints, in joint order."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def contains(self, q: np.ndarray, margin: float = 0.0) -> bool:
        q = np.asarray(q)
        return bool(
            np.all(q >= np.asarray(self.lower) - margin)
            and np.all(q <= np.asarray(self.upper) + margin)
        )

    def clip(self, q: np.ndarray) -> np.ndarray:
        return np.clip(q, self.lower, self.upper)


#: The human arm's ranges of motion (deg) at the elbow, the forearm and the wrist: the AAOS's
#: values (American Academy of Orthopaedic Surgeons, "Joint motion: method of measuring and
#: recording", 1965) as Norkin & White tabulate them beside measured means (Measurement of Joint
#: Motion: A Guide to Goniometry, 5th ed., F.A. Davis 2016, Table A.1): elbow flexion 0-150,
#: pronation 80, supination 80, wrist flexion 80, extension 70. Supination is allowed 90 here: the
#: thesis's home pose (palm up, the elbow at 90 deg, section 5.2.1) is 90 deg of supination, and
#: the measured means of that table reach 96. Angles as :func:`anatomical_angles` measures them.
HUMAN_RANGES_DEG: dict[str, tuple[float, float]] = {
    "elbow_flexion": (0.0, 150.0),
    "forearm_supination": (-80.0, 90.0),  # negative: pronation
    "wrist_extension": (-80.0, 70.0),  # negative: flexion
}


def anatomical_angles(q: np.ndarray) -> dict[str, float]:
    """The clinical angles (deg) of the elbow, forearm and wrist at arm joints q, measured on the
    geometry of the DH frames: elbow flexion, the angle between the upper arm and the forearm
    about the elbow's axis (0 straight, negative past straight); forearm supination, the palm
    normal's turn about the forearm from facing the body's midline (thumb up; the thesis's
    palm-up home is 90); wrist extension, the turn of the hand's long axis (x_P) back from the
    forearm's line (0 in line, negative: flexion). The elbow's axis (z of DH frame 5) gives
    flexion its sign and the midline its way, so both hold with the elbow straight and past
    it (as shoulder_angles' rotation does)."""
    frames = dh_frames(q)
    p = [f[:3, 3] for f in frames]
    upper, fore = p[5] - p[4], p[9] - p[8]
    fore_axis = fore / np.linalg.norm(fore)
    elbow_axis = frames[5][:3, 2]  # upper x fore points along it where the elbow is bent
    x_P, z_P = frames[10][:3, 0], frames[10][:3, 2]
    flexion = math.atan2(float(cross3(upper, fore) @ elbow_axis), float(upper @ fore))
    midline = -elbow_axis  # the palm's way at thumb-up
    normal = z_P - fore_axis * float(fore_axis @ z_P)
    supination = math.atan2(float(cross3(midline, normal) @ fore_axis), float(midline @ normal))
    extension = math.atan2(float(fore_axis @ z_P), float(fore_axis @ x_P))
    return {
        "elbow_flexion": math.degrees(flexion),
        "forearm_supination": math.degrees(supination),
        "wrist_extension": math.degrees(extension),
    }


#: The shoulder's ranges (deg), the American Academy of Orthopaedic Surgeons' values (the same
#: source as HUMAN_RANGES_DEG): flexion and abduction 0-180, extension 0-60, medial (internal)
#: rotation 0-70, lateral (external) rotation 0-90.
SHOULDER_RANGES_DEG: dict[str, float] = {
    "flexion": 180.0,
    "abduction": 180.0,
    "extension": 60.0,
    "internal_rotation": 70.0,
    "external_rotation": 90.0,
}


def shoulder_angles(q: np.ndarray, frames=None) -> dict[str, float]:
    """The shoulder's clinical angles (deg) at arm joints q, measured on the DH frames' geometry
    in W (up +z, forward +y, the arm's side +x): `elevation`, the upper arm's angle from hanging
    down; `plane`, the plane it is raised in (0 sideways: abduction; 90 forward: flexion; -90
    backward: extension; nan when hanging); `rotation`, the forearm's turn about the upper arm
    from where it would point had the arm been raised from hanging with the forearm forward,
    along the great circle (the clinical test's neutral at 90 deg of abduction), internal
    positive (the hand towards the body).

    The rotation is the upper arm's own, so it is measured on the elbow's axis (z of DH frame
    5, perpendicular to the upper arm), not on the forearm: the forearm's direction about the
    upper arm is (elbow axis) x (upper arm) wherever the elbow is bent (tests check it), and the
    axis keeps it with the elbow straight, where the forearm's direction gives none, and past
    straight, where it flips by 180 deg (a compliant joint limit lets a run go there).
    frames: joint_frames(q)[0], if the caller has them (the same numbers)."""
    upper, elbow_axis = _shoulder_axes(q, frames)
    return shoulder_angles_of(upper, cross3(elbow_axis, upper))


def _shoulder_axes(q, frames=None) -> tuple[np.ndarray, np.ndarray]:
    """The upper arm's direction (shoulder 3's axis, towards the elbow) and the elbow's axis,
    unit vectors in W: the joint frames up to the elbow's (those of joint_frames(q), if
    given: the same numbers)."""
    frames = shoulder_frames(q) if frames is None else frames
    return R_W_T @ frames[2][:3, 2], R_W_T @ frames[3][:3, 2]


def shoulder_frames(q, prefix=()) -> list[np.ndarray]:
    """The first four of joint_frames(q)'s frames (the shoulder's three joint axes and the
    elbow's), the same numbers, which are all the shoulder's angles need; prefix: as for
    _joint_frames (a finite difference in joint j keeps frames 0..j)."""
    frames, X = _joint_frames(np.asarray(q, dtype=float), count=3, prefix=prefix)
    return [*frames, X]


def shoulder_angles_of(upper, fore) -> dict[str, float]:
    """shoulder_angles for the upper arm's and the forearm's directions in W (any lengths).
    Written out on the components, W's down (0, 0, -1), forward (0, 1, 0) and side (1, 0, 0)
    folded in: numpy's per-call overhead on 3-vectors made it 49 us a call, against 6 us
    written out (`python benchmarks/plan_benchmark.py` prints today's), and the planner's fits
    call it about 2,400 times a grid throw (tests check it against scipy's rotations)."""
    ux, uy, uz = (float(v) for v in upper)
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / norm, uy / norm, uz / norm
    elevation = math.degrees(math.acos(min(max(-uz, -1.0), 1.0)))
    plane = math.degrees(math.atan2(uy, ux)) if elevation > 1e-6 else math.nan
    # The great-circle rotation taking the hanging arm to u carries the forward forearm to the
    # neutral one (Rodrigues' formula about down x u = (uy, -ux, 0)).
    s, c = math.hypot(uy, ux), -uz
    if s > 1e-12:
        kx, ky = uy / s, -ux / s
        nx, ny, nz = kx * ky * (1 - c), c + ky * ky * (1 - c), kx * s
    else:
        nx, ny, nz = 0.0, (1.0 if c > 0 else -1.0), 0.0
    fx, fy, fz = (float(v) for v in fore)
    along = ux * fx + uy * fy + uz * fz
    fx, fy, fz = fx - ux * along, fy - uy * along, fz - uz * along
    rotation = math.nan
    if math.sqrt(fx * fx + fy * fy + fz * fz) > 1e-9:
        along = ux * nx + uy * ny + uz * nz
        nx, ny, nz = nx - ux * along, ny - uy * along, nz - uz * along
        # About u, from neutral to the forearm; internal (towards -x at the hanging arm) is a
        # turn about +z there, i.e. about -u.
        sine = (ny * fz - nz * fy) * ux + (nz * fx - nx * fz) * uy + (nx * fy - ny * fx) * uz
        rotation = -math.degrees(math.atan2(sine, nx * fx + ny * fy + nz * fz))
    return {"elevation": elevation, "plane": plane, "rotation": rotation}


def shoulder_excess_deg(q: np.ndarray, frames=None) -> float:
    """How far (deg) the shoulder at q is outside SHOULDER_RANGES_DEG (0 within): see
    shoulder_excess_of. frames: joint_frames(q)[0], if the caller has them."""
    return shoulder_excess_of(shoulder_angles(q, frames))


def shoulder_excess_of(a: dict[str, float]) -> float:
    """How far (deg) shoulder angles `a` (shoulder_angles') are outside SHOULDER_RANGES_DEG:
    the upper arm's elevation past the limit of its plane (180 in front of and beside the body,
    falling linearly to the extension's 60 straight back, 60 behind the body; the table gives
    no limit across the body) and the rotation past its internal or external limit."""
    r = SHOULDER_RANGES_DEG
    excess = 0.0
    if not math.isnan(a["plane"]):
        plane = a["plane"]
        if plane >= 0.0:
            limit = r["flexion"] if plane >= 90.0 else r["abduction"]
        elif plane >= -90.0:
            limit = r["abduction"] + (r["abduction"] - r["extension"]) * plane / 90.0
        else:
            limit = r["extension"]
        excess = max(excess, a["elevation"] - limit)
    if not math.isnan(a["rotation"]):
        excess = max(
            excess, a["rotation"] - r["internal_rotation"], -a["rotation"] - r["external_rotation"]
        )
    return excess


def _human_limits() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Joint limits (rad) from HUMAN_RANGES_DEG. With this DH table's offsets (tests check it
    against :func:`anatomical_angles`): q4 = flexion - pi, q5 = supination - pi / 2,
    q6 = pi / 2 - extension."""
    r = {k: tuple(math.radians(v) for v in values) for k, values in HUMAN_RANGES_DEG.items()}
    elbow = (r["elbow_flexion"][0] - math.pi, r["elbow_flexion"][1] - math.pi)
    forearm = tuple(v - math.pi / 2 for v in r["forearm_supination"])
    wrist = (math.pi / 2 - r["wrist_extension"][1], math.pi / 2 - r["wrist_extension"][0])
    # The shoulder's three DH angles are not the clinical shoulder angles (flexion, abduction,
    # rotation are a nonlinear function of all three); they keep the model's ranges.
    lower = (-0.5, 1.5, -3.7, elbow[0], forearm[0], wrist[0])
    upper = (2.9, 4.0, -0.9, elbow[1], forearm[1], wrist[1])
    return lower, upper


#: The human arm's limits (HUMAN_RANGES_DEG; the SDF's): the default.
HUMAN_JOINT_LIMITS = JointLimits(*_human_limits())
#: The first sessions' limits, wide enough for the thesis's catch poses, which fold the wrist back
#: 90-147 deg (no human wrist extends past about 70) and pronate the forearm up to 124 deg (a
#: human's 80): the thesis's scenario, which reproduces its grid.
WIDE_JOINT_LIMITS = JointLimits(
    lower=(-0.5, 1.5, -3.7, -3.0, -1.3, -1.3),
    upper=(2.9, 4.0, -0.9, -0.4, 1.8, 1.9),
)
JOINT_LIMIT_SETS: dict[str, JointLimits] = {"human": HUMAN_JOINT_LIMITS, "wide": WIDE_JOINT_LIMITS}
ARM_JOINT_LIMITS = HUMAN_JOINT_LIMITS
