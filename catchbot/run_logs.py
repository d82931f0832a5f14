"""What a catch diagram logs of a run: the contact monitors (what the ball touches, what of the
arm touches the body) and the VectorLogSinks catchbot.measurement reads."""

from pydrake.systems.framework import TriggerType
from pydrake.systems.primitives import LogVectorOutput

from catchbot.arm_model import BODY_ADJACENT_LINKS
from catchbot.scene import Scene
from catchbot.systems import ContactMonitor


def add_contact_monitors(builder, scene: Scene) -> tuple[ContactMonitor, ContactMonitor | None]:
    """What the ball touches: the palm, each digit, the arm's other links (a ball that touches
    them is in the arm's way: the forearm, say) or the body; and, with a body, what of the arm
    touches it (its links past the upper arm, the hand)."""
    plant, arm = scene.plant, scene.arm
    groups = {"palm": [plant.GetBodyByName("palm", arm)]}
    for digit in scene.digits:
        groups[digit.name] = digit.bodies(plant, arm)
    hand = {b.index() for bodies in groups.values() for b in bodies}
    groups["arm"] = [plant.get_body(i) for i in plant.GetBodyIndices(arm) if i not in hand]
    body = None if scene.body is None else plant.GetBodyByName("body", scene.body)
    if body is not None:
        groups["body"] = [body]
    ball = ContactMonitor(plant, plant.GetBodyByName("ball", scene.ball), groups)
    monitors = [builder.AddNamedSystem("contact_monitor", ball), None]
    if body is not None:
        touching = {
            "arm": [b for b in groups["arm"] if b.name() not in BODY_ADJACENT_LINKS],
            "hand": [plant.get_body(i) for i in sorted(hand)],
        }
        arm_on_body = ContactMonitor(plant, body, touching, port_name="body_contacts")
        monitors[1] = builder.AddNamedSystem("body_contact_monitor", arm_on_body)
    for monitor in filter(None, monitors):
        builder.Connect(scene.port("contact_results"), monitor.get_input_port())
    return tuple(monitors)


def add_loggers(builder, scene, scenario, source, grasp, monitors, log_period):
    """VectorLogSinks of what a run measures, at the scenario's sample period (or log_period);
    on a continuous plant also the arm's net actuation at every integrator step, for the
    torques' peaks (a light joint's torque changes within a millisecond at the impact)."""
    period = log_period if log_period is not None else scenario.sample_period_s
    loggers = {
        "arm_state": LogVectorOutput(scene.port("arm.state"), builder, period),
        "desired_state": LogVectorOutput(source.GetOutputPort("desired_state"), builder, period),
        "actuation": LogVectorOutput(scene.port("arm.net_actuation"), builder, period),
        "ball_state": LogVectorOutput(scene.port("ball.state"), builder, period),
        "hand_closed": LogVectorOutput(grasp.GetOutputPort("closed"), builder, period),
        "ball_contacts": LogVectorOutput(monitors[0].get_output_port(), builder, period),
    }
    if scene.has_waist:  # the waist's yaw
        loggers["waist_state"] = LogVectorOutput(scene.port("body.state"), builder, period)
    if monitors[1] is not None:  # the body's
        loggers["body_contacts"] = LogVectorOutput(monitors[1].get_output_port(), builder, period)
    if scenario.continuous:
        loggers["step_actuation"] = LogVectorOutput(
            scene.port("arm.net_actuation"), builder, {TriggerType.kPerStep}
        )
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    return loggers
