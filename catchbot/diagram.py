"""The catch as a Drake systems diagram: the station (catchbot.scene), ball sensing and
prediction, the trajectory source (the catch plan), PD control (inside the plant) and the
grasp, with loggers.

    ball state --> BallSensor --> BallPredictor --catch--> CatchTrajectorySource --+
       (or --> BallCamera --> BallFilter --catch-->)            |plan                |
                                                                v                    |
                                                          GraspSequencer ------------+
    plant (implicit PD actuators) <-- desired state [arm q_d, v_d; hand q_d, v_d] <------+

``catch`` carries a PredictedCatch or NoCatch and ``plan`` a PlanRecord (catchbot.contract).
With air the ball is dragged: by its floating joint's damping on a continuous plant
(JointDampingDrag, updated by CatchDiagram.advance_to), by AirDrag on the plant's applied-force
input on a discrete one.

PD control: the arm's Table 5.2 gains (and the digits') are the plant's own PD actuators
(``JointActuator.set_controller_gains``), which CENIC and SAP both integrate implicitly: the
distal links are so light that the thesis's explicit law, evaluated once a 1 ms step, is
unstable (kp h^2 / I >> 1). It is the same law: tau = -kp (q - q_d) - kd (v - v_d)."""

import dataclasses
import math

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)
from pydrake.visualization import AddDefaultVisualization

from catchbot.arm_model import (
    Digit,
    actuator_limits,
    digit_bases_P,
    half_step_velocity,
    instance_position_index,
    set_ball,
    set_hand,
)
from catchbot.clearance import shared_arm_clearance
from catchbot.contact import BALL_MASS, BALL_RADIUS
from catchbot.drag import AirDrag, JointDampingDrag
from catchbot.estimation import FlightModel
from catchbot.kinematics import JOINT_NAMES, Q_HOME
from catchbot.run_logs import add_contact_monitors, add_loggers
from catchbot.scenario import Scenario
from catchbot.scene import STATION_OUTPUTS, Scene, add_scene, waist_drive
from catchbot.systems import (
    ArmFeedforward,
    BallCamera,
    BallFilter,
    BallPredictor,
    BallSensor,
    CatchTrajectorySource,
    ContactMonitor,
    GraspSequencer,
)
from catchbot.throwing.plan import ThrowPlanner, bin_keep_out


@dataclasses.dataclass(frozen=True)
class CatchDiagram:
    """The built diagram and handles to what is inside it: the station (``scene``, whose
    plant, arm, ball and digits are also attributes here) and the catch's systems. The diagram
    exports the station's outputs and the systems' ``catch`` and ``plan`` by name."""

    diagram: Diagram
    scene: Scene
    predictor: BallPredictor | BallFilter  # what turns the ball's sensing into the catch
    trajectory_source: CatchTrajectorySource
    grasp: GraspSequencer
    contact_monitor: ContactMonitor
    loggers: dict[str, VectorLogSink]
    actuator_joints: list[str]  # joint of each entry of the actuation log, in order
    arm_q_index: np.ndarray  # where the six arm joints are in the arm's logged positions
    digit_q_index: np.ndarray  # ... and each digit's proximal joint
    camera: BallCamera | None = None  # a camera scenario's
    # A continuous plant's drag (JointDampingDrag), updated once every drag_period_s by
    # advance_to (a plain simulator.AdvanceTo would keep the damping at the throw's speed).
    # None without air, or with AirDrag in the diagram.
    drag_damping: JointDampingDrag | None = None
    drag_period_s: float = 1e-3  # s: the scenario's control period

    @property
    def plant(self) -> MultibodyPlant:
        return self.scene.plant

    @property
    def scene_graph(self) -> SceneGraph:
        return self.scene.scene_graph

    @property
    def arm(self):
        return self.scene.arm

    @property
    def ball(self):
        return self.scene.ball

    @property
    def digits(self) -> tuple[Digit, ...]:
        return self.scene.digits

    def advance_to(self, simulator, t_final: float):
        """simulator.AdvanceTo(t_final) on this diagram's context, with the drag's damping set
        from the ball's speed once every drag_period_s where the plant has it (a Simulator
        monitor may not modify the context, so the loop does); stops at a termination
        condition. The damping is left set from the speed at the end, so that a later call
        goes on as one call would. Returns the last AdvanceTo's SimulatorStatus."""
        if self.drag_damping is None:
            return simulator.AdvanceTo(t_final)
        context = simulator.get_mutable_context()
        k = int(math.floor(context.get_time() / self.drag_period_s + 1e-9))
        while True:
            k += 1
            status = simulator.AdvanceTo(min(k * self.drag_period_s, t_final))
            if status.reason() == status.ReturnReason.kReachedTerminationCondition:
                return status
            self.drag_damping.update(context)
            if context.get_time() >= t_final:
                return status

    def set_throw_target(self, context, p_WTarget) -> None:
        """The throw's target (m, W) in a root context (a scenario with a throw)."""
        source = self.trajectory_source
        source.set_target(source.GetMyMutableContextFromRoot(context), p_WTarget)

    def new_context(self, random_seed: int):
        """A fresh root context for one run (every state, log and parameter at its default),
        the camera's draws seeded with random_seed."""
        context = self.diagram.CreateDefaultContext()
        if self.camera is not None:
            self.camera.set_seed(self.camera.GetMyMutableContextFromRoot(context), random_seed)
        return context

    def set_initial_state(self, context, p_WBall, v_WBall, q_arm=Q_HOME) -> None:
        """Arm at q_arm (the thesis's home pose), hand open, ball at p_WBall moving at v_WBall
        (m, m/s, at t = 0).

        The discrete plant moves a body by its end-of-step velocity (symplectic Euler), so its
        velocity state is the body's mean velocity over the step just taken: the velocity half
        a step earlier. The ball's state is set to that, v_WBall - g h / 2, so that its free
        flight is the parabola of (p_WBall, v_WBall) at every step (started at v_WBall it falls
        g h t / 2 below it: 3.7 mm after 0.75 s at 1 ms)."""
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        for name, q in zip(JOINT_NAMES, q_arm):
            self.plant.GetJointByName(name, self.arm).set_angle(plant_context, q)
        set_hand(self.plant, plant_context, self.arm, self.digits, closed=False)
        set_ball(
            self.plant,
            plant_context,
            self.ball,
            p_WBall,
            np.asarray(v_WBall, dtype=float) - half_step_velocity(self.plant),
        )
        if self.drag_damping is not None:
            self.drag_damping.update(context)


#: Feed a continuous plant's PD vd = 0 and qd + (Kd / Kp) vd (build_catch_diagram says why); a
#: test turns it off to show the fault it works around is still there.
CENIC_DESIRED_VELOCITY_WORKAROUND = True


def build_catch_diagram(
    scenario: Scenario, meshcat=None, log_period: float | None = None
) -> CatchDiagram:
    """The catch diagram for a scenario. Visualization only when a Meshcat is given. log_period
    (s): the logs' period instead of scenario.sample_period_s; on a continuous plant a whole
    number of control periods whose event times round alike, as the camera's."""
    if (
        log_period is not None
        and scenario.continuous
        and not (scenario.events_on_control_events(log_period))
    ):
        # Its events would fall a hair from the control events: CENIC's sliver steps threw the
        # centre catch's ball 100 m (docs/HISTORY.md).
        raise ValueError(
            f"log_period {log_period:g} s is not a whole number of control "
            f"periods ({scenario.control_period_s:g} s) whose event times round "
            f"alike (e.g. 0.002, 0.005 or 0.01 s): on a continuous plant its events "
            f"would leave sliver steps, which Drake 1.51.1's CENIC fails on"
        )
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    desired = _add_desired_state(builder, scene, scenario)
    camera, predictor, replan_tolerance = _add_sensing(builder, scene, scenario)
    source = _add_trajectory_source(builder, scene, scenario, replan_tolerance)
    builder.Connect(predictor.GetOutputPort("catch"), source.GetInputPort("catch"))
    builder.Connect(source.GetOutputPort("desired_state"), desired.arm)
    grasp = _add_grasp(builder, scene, scenario)
    # The hand closes for the catch the arm is going to, not for one it cannot reach, at the
    # times of the scenario's phases (which the plan carries).
    builder.Connect(source.GetOutputPort("plan"), grasp.GetInputPort("plan"))
    builder.Connect(grasp.GetOutputPort("hand_desired_state"), desired.hand)
    _connect_plant_inputs(builder, scene, scenario, source, desired)
    monitor, body_monitor = add_contact_monitors(builder, scene)
    drag_damping = _add_drag(builder, scene, scenario)
    loggers = add_loggers(
        builder, scene, scenario, source, grasp, (monitor, body_monitor), log_period
    )
    for name in STATION_OUTPUTS:
        builder.ExportOutput(scene.port(name), name)
    builder.ExportOutput(predictor.GetOutputPort("catch"), "catch")
    builder.ExportOutput(source.GetOutputPort("plan"), "plan")
    if meshcat is not None:
        AddDefaultVisualization(builder, meshcat)
    diagram = builder.Build()
    diagram.set_name("catchbot")
    plant, arm = scene.plant, scene.arm
    return CatchDiagram(
        diagram,
        scene,
        predictor,
        source,
        grasp,
        monitor,
        loggers,
        desired.actuator_joints,
        instance_position_index(plant, arm, JOINT_NAMES),
        instance_position_index(plant, arm, [d.joint for d in scene.digits]),
        camera,
        drag_damping,
        scenario.control_period_s,
    )


@dataclasses.dataclass(frozen=True)
class _DesiredState:
    """Where the arm's and the hand's desired states go in, and what the plant's PD gets."""

    arm: object  # input port: [arm q_d (6), arm v_d (6)]
    hand: object  # input port: [hand q_d, hand v_d]
    output: object  # output port: the plant's desired state, in actuator order
    actuator_joints: list[str]
    kp: np.ndarray  # the actuators' PD gains, in actuator order
    folded: bool  # the CENIC workaround's form (velocity folded into the position)


def _add_desired_state(builder, scene: Scene, scenario: Scenario) -> _DesiredState:
    """[arm q, arm v, hand q, hand v] -> the arm instance's desired state [q_d; v_d] in
    actuator order (a Multiplexer and a MatrixGain)."""
    plant, arm = scene.plant, scene.arm
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(arm)]
    names = [a.joint().name() for a in actuators]
    ordered = list(JOINT_NAMES) + [d.joint for d in scene.digits]
    if sorted(names) != sorted(ordered):
        raise RuntimeError(f"the arm's actuators {names} are not the joints {ordered}")
    n = len(ordered)
    P = np.zeros((2 * n, 2 * n))  # [arm q, arm v, hand q, hand v] -> [q in actuator order, v]
    for i, joint in enumerate(ordered):
        k = names.index(joint)
        src_q, src_v = (i, 6 + i) if i < 6 else (12 + (i - 6), 12 + (n - 6) + (i - 6))
        P[k, src_q] = 1.0
        P[n + k, src_v] = 1.0
    mux = builder.AddNamedSystem("desired_state_mux", Multiplexer([12, 2 * (n - 6)]))
    kp = np.array([a.get_controller_gains().p for a in actuators])
    folded = scenario.continuous and CENIC_DESIRED_VELOCITY_WORKAROUND
    if folded:
        # Drake 1.51.1's CENIC applies a PD actuator's desired velocity with the wrong sign
        # (docs/drake_reports.md). So the plant's PD gets vd = 0 and qd + (Kd / Kp) vd, whose
        # torque -Kp (q - qd) - Kd (v - vd) is the PD's own in CENIC's linearization and in
        # the plant's (on the actuation input CENIC would finite-difference it every step).
        kd = np.array([a.get_controller_gains().d for a in actuators])
        to_plant = np.zeros((2 * n, 2 * n))
        to_plant[:n] = P[:n] + np.diag(kd / kp) @ P[n:]
        P = to_plant
    order = builder.AddNamedSystem("actuator_order", MatrixGain(P))
    builder.Connect(mux.get_output_port(), order.get_input_port())
    return _DesiredState(
        mux.get_input_port(0), mux.get_input_port(1), order.get_output_port(), names, kp, folded
    )


def _add_sensing(builder, scene: Scene, scenario: Scenario):
    """(camera or None, the system whose ``catch`` output predicts the catch, the re-plan
    tolerance in m): the camera and its filter, or the exact sensor and the ballistic
    predictor (the thesis's)."""
    plant, ball = scene.plant, scene.ball
    sensing = scenario.sensing
    if sensing.mode != "camera":
        sensor = builder.AddNamedSystem("ball_sensor", BallSensor(half_step_velocity(plant)))
        builder.Connect(scene.port("ball.state"), sensor.get_input_port())
        predictor = builder.AddNamedSystem(
            "ball_predictor", BallPredictor(floor_z=scenario.floor_z)
        )
        builder.Connect(sensor.get_output_port(), predictor.get_input_port())
        return None, predictor, 0.0
    camera = builder.AddNamedSystem(
        "ball_camera",
        BallCamera(
            sensing.rate_hz,
            sensing.latency_s,
            sensing.noise_m,
            sensing.dropout,
            scenario.random_seed,
        ),
    )
    builder.Connect(scene.port("ball.state"), camera.get_input_port())
    # The filter models the drag the scenario's air has (none without it).
    k = (
        scenario.drag.k(plant.GetBodyByName("ball", ball).default_mass(), BALL_RADIUS)
        if sensing.filter_drag and scenario.drag.enabled
        else 0.0
    )
    predictor = builder.AddNamedSystem(
        "ball_filter",
        BallFilter(
            FlightModel(k=k),
            sensing.noise_m,
            scenario.control_period_s,
            sensing.min_measurements,
            max_sigma_m=sensing.max_catch_sigma_m,
        ),
    )
    builder.Connect(camera.get_output_port(), predictor.get_input_port())
    return camera, predictor, sensing.replan_tolerance_m


def _add_trajectory_source(builder, scene: Scene, scenario: Scenario, replan_tolerance: float):
    """The planner's system, with the arm's clearance for the roll's choice, the body's (a
    scenario with a body) and the motors' limits for the plans' ranking where the scenario asks
    for them; with a waist, driving the waist's PD too."""
    waist = waist_drive(scene, scenario, scenario.continuous and CENIC_DESIRED_VELOCITY_WORKAROUND)
    clearance = (
        shared_arm_clearance().path_clearance if scenario.plan.roll_choice == "best" else None
    )
    body = shared_arm_clearance(body=True) if scenario.has_body else None
    torque_limits = None
    motors = actuator_limits()
    if scenario.apply_torque_limits and scenario.plan.check_torques:
        torque_limits = np.array([motors[name] for name in JOINT_NAMES])
    throw_planner = None
    if scenario.throw.enabled:  # the throw keeps within the motors' limits, applied or not
        k = scenario.drag.k(BALL_MASS, BALL_RADIUS) if scenario.drag.enabled else 0.0
        throw_planner = ThrowPlanner(
            scenario.throw,
            k,
            scenario.arm_joint_limits(),
            [motors[name] for name in JOINT_NAMES],
            [bin_keep_out(scenario.bin_position)],
            scenario.contact.model,
            body,
        )
    source = builder.AddNamedSystem(
        "trajectory_source",
        CatchTrajectorySource(
            Q_HOME,
            scenario.phases,
            scenario.plan,
            scenario.ik,
            scenario.control_period_s,
            scenario.arm_joint_limits(),
            clearance,
            replan_tolerance,
            scenario.floor_z,
            torque_limits,
            throw_planner,
            body,
            waist,
        ),
    )
    if waist is not None:
        builder.Connect(
            source.GetOutputPort("waist_desired_state"), scene.port("body.desired_state")
        )
    return source


def _add_grasp(builder, scene: Scene, scenario: Scenario) -> GraspSequencer:
    preshape, wall = scenario.grasp.preshape_fraction, scenario.grasp.cup_wall_fraction
    digits = scene.digits
    return builder.AddNamedSystem(
        "grasp",
        GraspSequencer(
            [d.open_rad for d in digits],
            [d.closed_rad + scenario.grasp.squeeze_rad for d in digits],
            [d.open_rad + preshape * (d.closed_rad - d.open_rad) for d in digits],
            digit_bases_P(scene) if scenario.grasp.turn_cup else None,
            [d.open_rad + wall * (d.closed_rad - d.open_rad) for d in digits],
            scenario.grasp.upstream_close_lag_s if scenario.grasp.turn_cup else None,
        ),
    )


def _connect_plant_inputs(builder, scene: Scene, scenario, source, desired: _DesiredState):
    """The desired state into the plant's PD actuators, with the arm's feedforward where the
    scenario has it: folded into the desired position (continuous plant) or on the actuation
    input (discrete)."""
    desired_state = desired.output
    names, n = desired.actuator_joints, len(desired.actuator_joints)
    actuation_terms = []
    if scenario.arm_feedforward or scenario.hand_feedforward:
        digits = [d.joint for d in scene.digits] if scenario.hand_feedforward else None
        feedforward = builder.AddNamedSystem(
            "arm_feedforward",
            ArmFeedforward(
                Q_HOME,
                names,
                digits,
                scenario.arm_feedforward,
                scenario.hand_feedforward_max_slant_deg,
                waist=scene.has_waist,
            ),
        )
        builder.Connect(source.GetOutputPort("plan"), feedforward.GetInputPort("plan"))
        if desired.folded:
            # As qd + tau_ff / Kp: the same torque before the plant's effort clamp, which acts
            # on the sum either way. The entries fed nothing are zero.
            fed = [*(JOINT_NAMES if scenario.arm_feedforward else []), *(digits or [])]
            entries = [names.index(j) for j in fed]
            to_position = np.zeros((2 * n, n))
            to_position[entries, entries] = 1.0 / desired.kp[entries]
            fold = builder.AddNamedSystem("feedforward_to_position", MatrixGain(to_position))
            total = builder.AddNamedSystem("desired_state_sum", Adder(2, 2 * n))
            builder.Connect(feedforward.GetOutputPort("actuation"), fold.get_input_port())
            builder.Connect(desired_state, total.get_input_port(0))
            builder.Connect(fold.get_output_port(), total.get_input_port(1))
            desired_state = total.get_output_port()
        else:
            actuation_terms.append(feedforward.GetOutputPort("actuation"))
    builder.Connect(desired_state, scene.port("arm.desired_state"))
    if len(actuation_terms) == 1:
        builder.Connect(actuation_terms[0], scene.port("arm.actuation"))
    elif actuation_terms:
        adder = builder.AddNamedSystem("actuation_sum", Adder(len(actuation_terms), n))
        for k, term in enumerate(actuation_terms):
            builder.Connect(term, adder.get_input_port(k))
        builder.Connect(adder.get_output_port(), scene.port("arm.actuation"))


def _add_drag(builder, scene: Scene, scenario: Scenario) -> JointDampingDrag | None:
    """The air's drag on the ball, if the scenario has air: the ball's joint damping on a
    continuous plant (returned, for CatchDiagram.advance_to), else an AirDrag system."""
    if not scenario.drag.enabled:
        return None
    body = scene.plant.GetBodyByName("ball", scene.ball)
    if scenario.continuous and scenario.drag.on_continuous_plant == "joint_damping":
        return JointDampingDrag(scene.plant, body, scenario.drag, BALL_RADIUS)
    # Held over each control period on the continuous plant (AirDrag says why).
    hold = scenario.control_period_s if scenario.continuous else None
    drag = builder.AddNamedSystem("air_drag", AirDrag(body, scenario.drag, BALL_RADIUS, hold))
    builder.Connect(scene.port("ball.state"), drag.get_input_port())
    builder.Connect(drag.get_output_port(), scene.port("applied_spatial_force"))
    return None
