"""The configuration of a catch: typed dataclasses, loadable from YAML with Drake's
``yaml_load_typed`` (unknown keys are rejected, so a typo fails loudly).

Named scenarios live in ``catchbot/scenarios/*.yaml``; ``Defaults`` is the physical catch,
``Thesis`` the thesis's set-up.
(No ``from __future__ import annotations`` here: yaml_load_typed reads real annotations.)"""

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from catchbot.contact import CONTACT_MODELS, DISCRETE_CONTACT_APPROXIMATION, ContactConfig
from catchbot.contract import CatchPhases
from catchbot.control_config import (
    ARM_JOINTS,
    GAIN_UNITS,
    MAX_PHASE_S,
    ArmGains,
    GraspConfig,
    HandGains,
    arm_gain_bounds,
    check_finite,
    in_range,
)
from catchbot.drag import DragConfig
from catchbot.kinematics import JOINT_LIMIT_SETS, IkConfig, JointLimits
from catchbot.planning import PlanConfig, arm_times
from catchbot.planning.waist import WaistConfig
from catchbot.sensing import SensingConfig
from catchbot.throwing import ThrowConfig, throw_phases

SCENARIOS_FILE = Path(__file__).parent / "scenarios" / "scenarios.yaml"

#: Drake's discrete contact approximations that use SAP (PD actuators and couplers need it).
SAP_APPROXIMATIONS = ("lagged", "similar", "sap")
MIN_TIME_STEP_S = 1e-5
#: The integrator a continuous plant (plant.time_step: 0) runs under: Drake's error-controlled
#: CENIC, the only one that handles the plant's PD actuators, the digits' couplers and stiff
#: contact. Its accuracy's range: from 1e-8 (a catch then takes minutes) to 1e-2.
CONTINUOUS_INTEGRATOR = "cenic"
ACCURACY_RANGE = (1e-8, 1e-2)
#: The default accuracy: the bounce within 0.05 of the contact law without a time step on a rigid
#: surface at 3-7 m/s and within 0.021 on the pads (catchbot bounce); the grid's verdicts and
#: maximum errors the same at a quarter and a sixteenth of it, its sub-millimetre mean errors
#: 0.1-0.2 mm off (docs/convergence_feedforward.md; the finer accuracies' cost there).
DEFAULT_ACCURACY = 1e-5
#: s; CENIC's step limit: above the 1 ms control period, so that the control events end the
#: steps (Scenario._validate_continuous says why).
DEFAULT_MAX_STEP_S = 2e-3


def default_simulator_config() -> SimulatorConfig:
    """The continuous plant's integrator: CENIC at DEFAULT_ACCURACY, steps of at most
    DEFAULT_MAX_STEP_S."""
    return SimulatorConfig(
        integration_scheme=CONTINUOUS_INTEGRATOR,
        accuracy=DEFAULT_ACCURACY,
        max_step_size=DEFAULT_MAX_STEP_S,
    )


def _config_text(config: SimulatorConfig) -> str:
    """Every field of a SimulatorConfig, as Drake writes it (it has no ==)."""
    return yaml_dump_typed(config, schema=SimulatorConfig)


#: m; how far from the shoulder the bin may stand (the room is 8 m across).
MAX_BIN_DISTANCE_M = 4.0


@dataclasses.dataclass
class Scenario:
    """Everything that defines a catch simulation, except the throw."""

    # Drake's plant settings: continuous (time_step 0), integrated by simulator_config's
    # error-controlled CENIC, which resolves the ball's 3 ms bounce (catchbot bounce); a
    # time_step > 0 makes it discrete, SAP ("lagged") at that step, as the thesis's
    # reproduction runs (`Discrete`, `Thesis`). Its contact_model is set from `contact.model`.
    plant: MultibodyPlantConfig = dataclasses.field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.0, discrete_contact_approximation=DISCRETE_CONTACT_APPROXIMATION
        )
    )
    # Drake's simulator settings, used for a continuous plant only (a discrete plant has no
    # continuous state to integrate, and must leave them at these defaults).
    simulator_config: SimulatorConfig = dataclasses.field(default_factory=default_simulator_config)
    # Contact model ("hydroelastic" or "point") and the ball's contact parameters.
    contact: ContactConfig = dataclasses.field(default_factory=ContactConfig)
    # Air drag on the ball (catchbot.drag); off: the thesis's vacuum, which the predictor assumes.
    drag: DragConfig = dataclasses.field(default_factory=DragConfig)
    # How the ball is seen (catchbot.sensing): exactly once (the thesis's) or by a camera.
    sensing: SensingConfig = dataclasses.field(default_factory=SensingConfig)
    # Seeds every random draw of a run (the camera's noise and losses): the same seed, the
    # same run.
    random_seed: int = 0
    # Inverse kinematics: "robust" (default) or "thesis".
    ik: IkConfig = dataclasses.field(default_factory=IkConfig)
    # The thesis's catch and drop rules.
    plan: PlanConfig = dataclasses.field(default_factory=PlanConfig)
    arm_gains: ArmGains = dataclasses.field(default_factory=ArmGains)
    # Add the torques the planned motion needs (its inverse dynamics, gravity included:
    # catchbot.systems.ArmFeedforward) to the arm's PD, so that a fast reach is on time (without
    # it the PD lags; docs/region.md, "Why the reached throws are lost"); off: the thesis's PD
    # alone (Table 5.2), as `Thesis` runs it.
    arm_feedforward: bool = True
    # And to each digit's PD the torque that holds it still in the palm as the arm moves
    # (ArmFeedforward's digits): without it a fast reach swings the soft digits open. Off by
    # default: with the cup's 0.3 then really held, more balls meet a digit first than bounce
    # less (docs/region.md, "The digits held still").
    hand_feedforward: bool = False
    # deg: with hand_feedforward, the digits are held only for a catch whose ball comes in
    # within this of the palm's normal (180: every catch).
    hand_feedforward_max_slant_deg: float = 180.0
    hand_gains: HandGains = dataclasses.field(default_factory=HandGains)
    grasp: GraspConfig = dataclasses.field(default_factory=GraspConfig)
    # s; the IK trajectory source's rate (the thesis solves the IK every step).
    control_period_s: float = 1e-3
    # s; simulated time at least (the thesis's 2.2 s) ...
    min_duration_s: float = 2.2
    # ... and at least this long after the release, for the ball to settle in the bin.
    settle_time_s: float = 1.0
    # m; the centre of the bin's floor (top face) in W, under the drop pose.
    bin_position: list[float] = dataclasses.field(default_factory=lambda: [0.30, 0.40, -0.80])
    # m; the floor's height in W.
    floor_z: float = -1.2
    # Clamp every actuator to its torque limit (sdf/actuator_limits.yaml), as a real arm's
    # motors are; the planner ranks plans over them last and refuses a re-plan over them. Off in
    # Thesis and ThesisIk (the thesis ran its PD without limits) and NoTorqueLimits.
    apply_torque_limits: bool = True
    # The body the arm belongs to (sdf/body.sdf), which the planner keeps the arm clear of.
    # null: with it for a catch, without it for a catch thrown back (the throw's residual is
    # calibrated on the arm alone: docs/body.md); false in Thesis, ThesisIk and NoBody.
    body: bool | None = None
    # The trunk turns at the waist, with the body only (has_waist; catchbot.planning.waist).
    waist: WaistConfig = dataclasses.field(default_factory=WaistConfig)
    # The arm's joint ranges (catchbot.kinematics.JOINT_LIMIT_SETS): "human", the human arm's
    # (the SDF's), or "wide", the first sessions' (the thesis's catch poses need them).
    joint_limits: str = "human"
    # Throw the caught ball back to a target after the hold (catchbot.throwing), not drop it.
    throw: ThrowConfig = dataclasses.field(default_factory=ThrowConfig)

    @property
    def has_waist(self) -> bool:
        """A waist on the body, for a catch (a throw back is planned for a still body)."""
        return self.waist.enabled and self.has_body and not self.throw.enabled

    @property
    def has_body(self) -> bool:
        """Whether the scene has the body (Scenario.body; null: unless the ball is thrown back)."""
        return self.body if self.body is not None else not self.throw.enabled

    def arm_joint_limits(self) -> JointLimits:
        return JOINT_LIMIT_SETS[self.joint_limits]

    def validate(self) -> None:
        """Raises ValueError saying what is wrong and what is allowed.

        Every number anywhere in the scenario must be finite (checked generically, so a new
        field is covered without a line here); then each field's own range."""
        check_finite(self)
        if self.joint_limits not in JOINT_LIMIT_SETS:
            raise ValueError(
                f"joint_limits must be one of {list(JOINT_LIMIT_SETS)}, got {self.joint_limits!r}"
            )
        self.contact.validate()
        self.drag.validate()
        self.sensing.validate()
        if not 0 <= self.random_seed < 2**32:
            raise ValueError(f"random_seed must be in [0, 2^32), got {self.random_seed}")
        self.ik.validate()
        self.plan.validate()
        self.throw.validate()
        self.waist.validate()
        plant = self.plant
        # From 10 us (a run costs ~0.35 ms of wall time per step: 30 s at 10 us is ~18 min).
        if plant.time_step == 0.0:
            self._validate_continuous()
        elif not MIN_TIME_STEP_S <= plant.time_step <= 0.01:
            raise ValueError(
                f"the time step (plant.time_step) must be 0 (a continuous plant) "
                f"or in [{MIN_TIME_STEP_S:g}, 0.01] s, got {plant.time_step}"
            )
        elif _config_text(self.simulator_config) != _config_text(default_simulator_config()):
            raise ValueError(
                f"simulator_config applies to a continuous plant (plant.time_step: "
                f"0) only; this plant is discrete ({plant.time_step:g} s): leave "
                f"simulator_config at its defaults, or set plant.time_step to 0"
            )
        if plant.discrete_contact_approximation not in SAP_APPROXIMATIONS:
            raise ValueError(
                f"plant.discrete_contact_approximation is "
                f"{plant.discrete_contact_approximation!r}; allowed: "
                f"{sorted(SAP_APPROXIMATIONS)} (the digits' couplers and the plant's PD "
                f"actuators need Drake's SAP solver; TAMSI ignores them)"
            )
        if plant.contact_model != MultibodyPlantConfig().contact_model:
            raise ValueError(
                "plant.contact_model is set from contact.model; set contact.model "
                f"(one of {sorted(CONTACT_MODELS)}) instead"
            )
        if plant.contact_surface_representation not in ("polygon", "triangle"):
            raise ValueError(
                f"plant.contact_surface_representation is "
                f"{plant.contact_surface_representation!r}; allowed: "
                f"['polygon', 'triangle']"
            )
        for name in ("penetration_allowance", "stiction_tolerance"):
            in_range(f"plant.{name}", getattr(plant, name), 0.0, 1.0, low_open=True)
        in_range("plant.sap_near_rigid_threshold", plant.sap_near_rigid_threshold, 0.0, 10.0)
        # At least the discrete plant's step; on a continuous plant at least MIN_TIME_STEP_S
        # (the control events bound CENIC's steps).
        in_range(
            "control_period_s",
            self.control_period_s,
            plant.time_step if plant.time_step > 0.0 else MIN_TIME_STEP_S,
            0.1,
        )
        for name in ("kp", "kd"):
            value = getattr(self.arm_gains, name)
            if len(value) != 6 or not all(v >= 0.0 for v in value):
                raise ValueError(f"arm_gains.{name} must be 6 numbers >= 0, got {value}")
            for k, (gain, high) in enumerate(zip(value, arm_gain_bounds()[name])):
                if gain > high:
                    joint, unit, at = ARM_JOINTS[k], *GAIN_UNITS[name]
                    raise ValueError(
                        f"arm_gains.{name}[{k}] ({joint}) is {gain:g} {unit}; it must be in "
                        f"[0, {high:g}] (its motor's whole torque at {at}; "
                        "sdf/actuator_limits.yaml)"
                    )
        if self.continuous and not all(v > 0.0 for v in self.arm_gains.kp):
            # The CENIC workaround (diagram.build_catch_diagram) brings Kd vd in as qd + Kd vd / Kp.
            raise ValueError(
                f"arm_gains.kp must be 6 numbers > 0 on a continuous plant "
                f"(plant.time_step 0), got {self.arm_gains.kp}"
            )
        # The digits' motors give 1.5-2 N m (sdf/actuator_limits.yaml): kp 100 N m/rad asks
        # for that at 15-20 mrad, kd 10 N m s/rad at 0.15-0.2 rad/s, the arm's bounds' order.
        in_range("hand_gains.kp", self.hand_gains.kp, 0.0, 100.0, low_open=True)
        in_range("hand_gains.kd", self.hand_gains.kd, 0.0, 10.0)
        grasp, plan = self.grasp, self.plan
        grasp.validate()
        in_range("plan.hold_s", plan.hold_s, 0.0, MAX_PHASE_S, low_open=True)
        in_range("plan.drop_duration_s", plan.drop_duration_s, 0.0, MAX_PHASE_S, low_open=True)
        in_range("hand_feedforward_max_slant_deg", self.hand_feedforward_max_slant_deg, 0.0, 180.0)
        in_range("min_duration_s", self.min_duration_s, 0.0, MAX_PHASE_S)
        in_range("settle_time_s", self.settle_time_s, 0.0, MAX_PHASE_S)
        if len(self.bin_position) != 3:
            raise ValueError(f"bin_position must be 3 numbers, got {self.bin_position}")
        if np.linalg.norm(self.bin_position) > MAX_BIN_DISTANCE_M:
            raise ValueError(
                f"bin_position {self.bin_position} is more than "
                f"{MAX_BIN_DISTANCE_M} m from the shoulder"
            )
        in_range("floor_z", self.floor_z, -MAX_BIN_DISTANCE_M, self.bin_position[2])

    def _validate_continuous(self) -> None:
        config = self.simulator_config
        if config.integration_scheme != CONTINUOUS_INTEGRATOR:
            raise ValueError(
                f"a continuous plant (a time step of 0) needs "
                f"simulator_config.integration_scheme: {CONTINUOUS_INTEGRATOR} "
                f"(the plant's PD actuators and the digits' couplers need it), got "
                f"{config.integration_scheme!r}"
            )
        if not config.use_error_control:
            raise ValueError(
                "simulator_config.use_error_control must be true for a continuous "
                "plant: the error control is what resolves the ball's impacts"
            )
        in_range("simulator_config.accuracy", config.accuracy, *ACCURACY_RANGE)
        # Drake 1.51.1's CENIC blows up on a step of ~1e-16 s (its constraints divide by the
        # step; fixed in Drake 1.55, #24661). A step limit equal to the 1 ms events' period
        # leaves such a sliver before an event whose time rounds a bit later than t + max_step
        # (measured: the held arm, then the catch, jumped at t = 1.001 s); a larger limit lets
        # the events end the steps.
        if not config.max_step_size > 1.5 * self.control_period_s:
            raise ValueError(
                f"simulator_config.max_step_size must be more than 1.5 x "
                f"control_period_s ({1.5 * self.control_period_s:g} s), got "
                f"{config.max_step_size:g}: the control period's events then end "
                f"the steps, with no sliver steps (Drake 1.51.1's CENIC fails on "
                f"those)"
            )
        in_range("simulator_config.max_step_size", config.max_step_size, 0.0, 0.1)
        if self.sensing.mode == "camera" and not self._camera_events_on_control_events():
            raise ValueError(
                f"a continuous plant needs the camera's period (1 / sensing.rate_hz = "
                f"{1.0 / self.sensing.rate_hz:g} s) to be a whole number of control periods "
                f"({self.control_period_s:g} s) whose event times round alike (e.g. 50, 100 or "
                f"200 Hz with 1 ms): an event a hair from another leaves a sliver step, which "
                f"Drake 1.51.1's CENIC fails on"
            )

    def _camera_events_on_control_events(self) -> bool:
        """Whether every camera event time k / rate_hz, over the longest run, is the very
        number Drake computes for a control event (n k * control_period_s)."""
        return self.events_on_control_events(1.0 / self.sensing.rate_hz)

    def events_on_control_events(self, period: float) -> bool:
        """Whether every time k * period (s), over the longest run, is the very number Drake
        computes for a control event (n k * control_period_s): periodic events that are not
        leave sliver steps on a continuous plant (the camera's rate, the logs' period)."""
        control = self.control_period_s
        n = round(period / control)
        if n < 1 or n * control != period:
            return False
        k = np.arange(1, int(math.ceil(MAX_PHASE_S / period)) + 1, dtype=float)
        return bool(np.all(k * period == (n * k) * control))

    @property
    def continuous(self) -> bool:
        """Whether the plant is continuous (integrated by simulator_config), not discrete."""
        return self.plant.time_step == 0.0

    @property
    def sample_period_s(self) -> float:
        """s; the period of the logs and of the verdict's timing: the discrete plant's step, or
        the control period for a continuous plant."""
        return self.plant.time_step if self.plant.time_step > 0.0 else self.control_period_s

    def integration_label(self) -> str:
        """How the plant is advanced, for reports: "time step 0.001 s" or "cenic, accuracy
        1e-05"."""
        if self.continuous:
            return f"{CONTINUOUS_INTEGRATOR}, accuracy {self.simulator_config.accuracy:g}"
        return f"time step {self.plant.time_step:g} s"

    def phases(self, t_catch: float) -> CatchPhases:
        """The times of the catch's phases for a catch at t_catch (s): their one owner."""
        grasp = self.grasp
        hold_end, at_drop = arm_times(t_catch, self.plan)  # the planner's own times
        if self.throw.enabled:
            # The arm swings from the hold's end; the digits open as the ball is released.
            throw = throw_phases(hold_end, self.throw)
            return CatchPhases(
                close=t_catch - grasp.close_lead_s,
                catch=t_catch,
                hold_end=hold_end,
                at_drop=throw.swing,
                release=throw.release - self.throw.open_lead_s,
                open=throw.release,
                throw=throw,
            )
        release = at_drop + grasp.release_pause_s
        return CatchPhases(
            close=t_catch - grasp.close_lead_s,
            catch=t_catch,
            hold_end=hold_end,
            at_drop=at_drop,
            release=release,
            open=release + grasp.open_duration_s,
        )

    def plant_config(self) -> MultibodyPlantConfig:
        config = copy.copy(self.plant)
        config.contact_model = self.contact.drake_contact_model()
        return config


def yaml_load_unique(text: str):
    """yaml.safe_load that refuses a mapping with a key twice (PyYAML, like Drake's loader,
    keeps the last silently): yaml.constructor.ConstructorError naming the key and its lines."""

    class UniqueKeyLoader(yaml.SafeLoader):
        pass

    def construct_mapping(loader, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # `<<: *base` merges may be overridden: that is what they are for
            key = loader.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                first = seen.get(key)
                seen.setdefault(key, line)
            except TypeError:  # an unhashable key: SafeLoader says so itself
                continue
            if first is not None:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"the key {key!r} appears twice (lines {first} and {line})",
                    key_node.start_mark,
                )
        return yaml.SafeLoader.construct_mapping(loader, node, deep)

    UniqueKeyLoader.add_constructor(
        yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_mapping
    )
    return yaml.load(text, Loader=UniqueKeyLoader)  # noqa: S506 - a SafeLoader


def _yaml_problem(e) -> str:
    """A YAML error on one line: its problem and line."""
    mark = getattr(e, "problem_mark", None)
    where = f" at line {mark.line + 1}" if mark is not None else ""
    return f"{getattr(e, 'problem', None) or type(e).__name__}{where}"


def _field_names(path: list[str]) -> list[str] | None:
    """The fields of the scenario's part at path (["plan"]: PlanConfig's), None if unknown."""
    node = Scenario()
    for key in path:
        node = getattr(node, key, None)
    if dataclasses.is_dataclass(node):
        return [f.name for f in dataclasses.fields(node)]
    fields = getattr(type(node), "__fields__", None)
    return [f.name for f in fields] if fields else None


def _override_problem(tree: dict, scenario: Scenario, path: list[str]) -> str | None:
    """Where an override that Drake's loader refused goes wrong: the first field whose value
    alone is refused, named by its path ("plan.hold_s: could not convert ..."), or an unknown
    field with the allowed ones."""
    for key, value in tree.items():
        here = [*path, str(key)]
        nested = value
        for k in reversed(here):
            nested = {k: nested}
        try:
            yaml_load_typed(schema=Scenario, data=_plain_yaml(nested), defaults=scenario)
            continue
        except (RuntimeError, ValueError, TypeError, AssertionError) as e:
            message = " ".join(str(e).split())
        allowed = _field_names(path)
        if allowed is not None and str(key) not in allowed:
            where = ".".join(path) or "the scenario"
            return f"{where} has no field {key!r} (its fields: {', '.join(allowed)})"
        if isinstance(value, dict) and value:
            inner = _override_problem(value, scenario, here)
            if inner:
                return inner
        return f"{'.'.join(here)}: {message}"
    return None


def _plain_yaml(data) -> str:
    """Plain data (dicts, lists, scalars) as flow-style YAML."""

    return yaml.safe_dump(data, default_flow_style=True)


def apply_overrides(scenario: Scenario, overrides: str) -> Scenario:
    """The scenario with a YAML override string applied on top (Drake's yaml_load_typed:
    unknown keys raise). ValueError naming the field for a value or key it refuses, and for a
    key given twice."""

    try:
        tree = yaml_load_unique(overrides)
    except yaml.YAMLError as e:
        raise ValueError(f"--set is not valid YAML ({_yaml_problem(e)})") from None
    if not isinstance(tree, dict):
        raise ValueError(
            f"--set must be a mapping of the scenario's fields, e.g. '{{plan: {{hold_s: 0.3}}}}', "
            f"got {'nothing' if tree is None else 'a ' + type(tree).__name__}"
        )
    try:
        return yaml_load_typed(schema=Scenario, data=overrides, defaults=scenario)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        problem = _override_problem(tree, scenario, [])
        raise ValueError(problem or " ".join(str(e).split())) from None


def load_scenario(
    name: str = "Defaults",
    filename: Path | str | None = None,
    overrides: str | None = None,
    validate: bool = True,
) -> Scenario:
    """The scenario `name` from a YAML file of named scenarios (the package's by default), with
    an optional YAML override string applied on top. Unknown keys raise, and so does a name or
    a key given twice in the file. validate: check the result (Scenario.validate); a caller
    that changes it further validates once it is final instead."""

    path = Path(filename) if filename else SCENARIOS_FILE
    try:
        data = yaml_load_unique(path.read_text(encoding="utf-8-sig"))
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML ({_yaml_problem(e)})") from None
    if data is not None and not isinstance(data, dict):
        raise ValueError(f"{path}: must map scenario names to scenarios")
    names = list(data or {})
    if name not in names:
        raise ValueError(f"no scenario {name!r} in {path}; there are {names}")
    scenario = yaml_load_typed(
        schema=Scenario, filename=str(path), child_name=name, defaults=Scenario()
    )
    if overrides:
        scenario = apply_overrides(scenario, overrides)
    if validate:
        scenario.validate()
    return scenario
