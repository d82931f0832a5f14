"""Stand-ins for a batch's simulation (catchbot.batch.runner.run_one), for tests of what the
batch and the command line do around it: module-level functions, so that a spawned worker
process can import them too."""

import os
import signal

from catchbot.measurement import CatchResult


def fake_row(scenario_yaml, item):
    """What run_one returns for a caught throw, without simulating (wall time 1.0 + test/8)."""
    throw = item.throw
    result = CatchResult(
        verdict="caught",
        caught=True,
        in_bin=True,
        catch_time_s=0.5,
        catch_point_m=[0.1, 0.35, 0.1],
        impact_time_s=0.5,
        release_time_s=1.7,
        held_from_s=0.51,
        held_until_s=1.7,
        ball_final_position_m=[0.3, 0.4, -0.78],
        ball_final_speed_m_s=0.0,
        max_position_error_mm=5.0,
        mean_position_error_mm=2.0,
        max_position_error_before_catch_mm=4.0,
        max_orientation_error_deg=1.0,
        max_orientation_error_before_catch_deg=0.5,
        mean_orientation_error_deg=0.1,
        mean_largest_euler_error_deg=0.2,
        outcome_decided_s=2.1,
        max_geodesic_error_deg=1.0,
        mean_geodesic_error_deg=0.1,
        peak_torque_nm=[100.0] * 6,
        peak_torque_reach_nm=[10.0] * 6,
        peak_torque_closing_nm=[20.0] * 6,
        peak_torque_impact_nm=[50.0] * 6,
        peak_torque_carry_nm=[30.0] * 6,
        peak_torque_release_nm=[5.0] * 6,
        peak_torque_over_limit=[0.5] * 6,
        catch_orientation_shortfall_deg=0.0,
        impact_speed_m_s=5.0,
        rebound_mm=2.0,
        first_touch="palm",
        arm_touch_s=None,
        body_touch_s=None,
        arm_body_touch_s=None,
        catch_roll_deg=0.0,
        catch_clearance_mm=20.0,
        plan_body_clearance_mm=None,
        plan_torque_ratio=None,
        shoulder_excess_deg=0.0,
        replans=0,
        waist_yaw_deg=0.0,
        catch_prediction_error_mm=1.0,
        prediction_error_by_lead_mm=None,
        palm_off_catch_mm=3.0,
        palm_speed_at_arrival_m_s=0.2,
        incidence_deg=5.0,
        digit_closure_at_arrival=0.6,
        loss_cause=None,
        ik_method="robust",
        ik_iterations_mean=2.0,
        contact_model="point",
        time_step_s=0.001,
        accuracy=None,
        sim_time_s=2.2,
        wall_time_s=1.0 + item.test / 8,
        p_WBall0=list(map(float, throw.p_WBall)),
        v_WBall0=list(map(float, throw.v_WBall)),
        target=throw.target,
    )
    row = {"test": item.test, "target_x": None, "target_h": None}
    if throw.target is not None:
        row["target_x"], row["target_h"] = throw.target
    row.update(result.to_dict())
    row["error"] = None
    return row


def kill_on_test_2(scenario_yaml, item):
    """fake_row, but the worker process running test 2 is killed (SIGKILL: as the kernel's OOM
    killer ends a process)."""
    if item.test == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    return fake_row(scenario_yaml, item)


def install_fake_sim(monkeypatch) -> list:
    """Every batch without simulating: run_one is fake_row on a one-thread pool (the camera
    study's own pool too). Returns the test numbers run_one was called for, in order."""
    import concurrent.futures

    from catchbot import camera_study
    from catchbot.batch import runner

    ran = []

    def fake_run_one(scenario_yaml, item):
        ran.append(item.test)
        return fake_row(scenario_yaml, item)

    def pool(workers=None):
        return concurrent.futures.ThreadPoolExecutor(1)

    monkeypatch.setattr(runner, "run_one", fake_run_one)
    monkeypatch.setattr(runner, "default_executor", pool)
    monkeypatch.setattr(camera_study, "default_executor", pool)
    return ran
