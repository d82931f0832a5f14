#!/usr/bin/env bash
# Re-make the numbers of the docs pages from the commands that printed them.
#
#   docs/regenerate.sh list            print every command with its page, --out and cost
#   docs/regenerate.sh PAGE [PAGE...]  run one page's commands (readme grid bounce convergence
#                                      clearance catcher camera region speed)
#   docs/regenerate.sh quick           run every command marked "quick" (minutes in all)
#   docs/regenerate.sh all             run everything (days of CPU: see the costs)
#
# Run it from a checkout with the README's set-up done (.venv). Outputs go to $OUT (default
# regen/), one folder per page: a batch's --out folder, or NAME.txt with what a command printed.
# Nothing is written into docs/: the committed maps in docs/region*/ and docs/grid/ stay as
# they are; copy a result there by hand if it is to replace one. Costs are wall times on two
# workers of the machines the pages were measured on; machines differ by up to 3 times.
# DRY=1 prints the commands instead of running them.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-regen}
CB=${CB:-$( [ -x .venv/bin/catchbot ] && echo .venv/bin/catchbot || echo catchbot )}
PY=${PY:-$( [ -x .venv/bin/python ] && echo .venv/bin/python || echo python3 )}
MODE=${1:-list}
shift || true
PAGES=" ${MODE} $* "

FLAT_OLD='{grasp: {preshape_fraction: 0.0}, plan: {shoulder_ranges: false}}'
LEAD035='{plan: {plane_min_lead_s: 0.35}}'

# run PAGE NAME COST "command" : COST is quick (under ~5 min), or a wall time.
run() {
    local page=$1 name=$2 cost=$3 cmd=$4
    cmd=${cmd//@OUT@/$OUT/$page/$name}
    cmd=${cmd//@CB@/$CB}
    cmd=${cmd//@PY@/$PY}
    if [ "$MODE" = list ]; then
        case "$cmd" in
            *--out*) printf '%-12s %-7s %s\n' "$page" "$cost" "$cmd" ;;
            *) printf '%-12s %-7s %s > %s\n' "$page" "$cost" "$cmd" "$OUT/$page/$name.txt" ;;
        esac
        return
    fi
    case "$MODE" in
        all) ;;
        quick) [ "$cost" = quick ] || return 0 ;;
        *) [[ "$PAGES" == *" $page "* ]] || return 0 ;;
    esac
    mkdir -p "$OUT/$page"
    echo "+ $cmd" >&2
    if [ "${DRY:-0}" = 1 ]; then return; fi
    # A command that exits 1 (a ball not caught, a study not converged) still printed its figures.
    bash -c "$cmd" > "$OUT/$page/$name.txt" 2> "$OUT/$page/$name.log" || [ $? -eq 1 ]
}

# --- README: the headline table -------------------------------------------------------------
run readme grid         quick     "@CB@ grid --out @OUT@"
run readme catch        quick     "@CB@ catch --target 0.2 0.14"
run readme catch_camera quick     "@CB@ catch --target 0.2 0.14 --scenario Camera"
run readme camera_study 25min     "@CB@ camera-study --out @OUT@"
run readme region_path  45min     "@CB@ region --scenario Camera --catch-point path --throws 1000 --out @OUT@"
run readme region_52    40min     "@CB@ region --scenario Camera --speed-range 5.2 5.2 --catch-point path --throws 2000 --out @OUT@"
run region losses        20min     "@CB@ region --scenario Camera --catch-point path --throws 1000 --out @OUT@"
run region losses_before 20min     "@CB@ region --scenario Camera --catch-point path --throws 1000 --set '{arm_feedforward: false, grasp: {turn_cup: false}, plan: {path_facing_deg: 0, path_min_lead_s: 0.35, path_step_s: 0.02}}' --out @OUT@"
run region losses_ff     20min     "@CB@ region --scenario Camera --catch-point path --throws 1000 --set '{grasp: {turn_cup: false}, plan: {path_min_lead_s: 0.35, path_step_s: 0.02}}' --out @OUT@"
run region tried_ff      5min      "@CB@ grid --throws docs/region_losses_before/throws130.csv --scenario Camera --catch-point path --set '{grasp: {turn_cup: false}, plan: {path_facing_deg: 0, path_min_lead_s: 0.35, path_step_s: 0.02}}' --out @OUT@"
run region tried_before  5min      "@CB@ grid --throws docs/region_losses_before/throws130.csv --scenario Camera --catch-point path --set '{grasp: {turn_cup: false}, plan: {path_min_lead_s: 0.35, path_step_s: 0.02}}' --out @OUT@"
run region tried_cup     5min      "@CB@ grid --throws docs/region_losses_before/throws130.csv --scenario Camera --catch-point path --set '{plan: {path_min_lead_s: 0.35, path_step_s: 0.02}}' --out @OUT@"
run region tried_today   5min      "@CB@ grid --throws docs/region_losses_before/throws130.csv --scenario Camera --catch-point path --out @OUT@"
# The facing bound reads the losses map's results.csv (run region losses first).
run region facing_bound  15min     "@PY@ tools/studies/facing_bound.py $OUT/region/losses/results.csv"
run convergence feedforward 16min  "@CB@ convergence --out @OUT@"
run speed region_bench   10min     "@PY@ benchmarks/region_benchmark.py --throws 100 --rounds 2"
run readme show_arm     quick     "@CB@ show-arm --out @OUT@.png"

# --- docs/grid.md ----------------------------------------------------------------------------
run grid defaults       quick     "@CB@ grid --out @OUT@"
run grid discrete       quick     "@CB@ grid --scenario Discrete --out @OUT@"
run grid thesis         quick     "@CB@ grid --scenario Thesis --out @OUT@"

# --- docs/bounce.md --------------------------------------------------------------------------
run bounce table        quick     "@CB@ bounce"
for a in 8e-5 4e-5 1e-5 4e-6 1.6e-6; do   # each prints A and A / 16: 1e-5 ... 1e-7
    run bounce "rigid_$a" 5min "@CB@ bounce --surfaces rigid --contact point --accuracy $a"
done
run bounce step_1e-4    quick     "@CB@ bounce --time-step 1e-4 --speeds 5"
run bounce acc_5e-6     quick     "@CB@ bounce --accuracy 5e-6"
run bounce digits       quick     "@CB@ bounce --surfaces padding --shapes slab digit cored_digit"
run bounce cenic_trial  quick     "@PY@ benchmarks/cenic_trial.py"
run bounce restitution  quick     "@PY@ benchmarks/restitution_vs_step.py"
run bounce centre_cenic quick     "@CB@ catch --target 0.2 0.14"
run bounce centre_1ms   quick     "@CB@ catch --target 0.2 0.14 --scenario Discrete"
run bounce centre_01ms  quick     "@CB@ catch --target 0.2 0.14 --scenario Discrete --time-step 0.0001"
run bounce centre_5e-6  quick     "@CB@ catch --target 0.2 0.14 --set '{simulator_config: {accuracy: 5.0e-6}}'"

# --- docs/convergence.md and docs/convergence_*.md --------------------------------------------
run convergence default   7min    "@CB@ convergence --out @OUT@"
run convergence cenic     55min   "@CB@ convergence --throws grid --out @OUT@"
run convergence discrete  40min   "@CB@ convergence --scenario FlatHand --time-step 0.001 --throws grid --out @OUT@"
run convergence half_ms   15min   "@CB@ convergence --scenario FlatHand --time-step 0.0005 --out @OUT@"
run convergence thesis    10min   "@CB@ convergence --scenario Thesis --out @OUT@"
run convergence map_point 30min   "@CB@ convergence --scenario Camera --catch-point path --contact point --set '$LEAD035' --throws docs/region_convergence_throws.csv --out @OUT@"

# --- docs/clearance.md -----------------------------------------------------------------------
run clearance no_ranges     quick "@CB@ grid --set '{plan: {shoulder_ranges: false}}' --out @OUT@"
run clearance shoulder_path quick "@PY@ tools/studies/shoulder_path.py"
run clearance shoulder_old  quick "@PY@ tools/studies/shoulder_path.py --set '{plan: {shoulder_ranges: false}}'"
run clearance shoulder_sim  quick "@PY@ tools/studies/shoulder_path.py --simulate"
run clearance hard          10min "@CB@ grid --throws docs/hard_throws.csv --out @OUT@"
run clearance hard_no_range 10min "@CB@ grid --throws docs/hard_throws.csv --set '{plan: {shoulder_ranges: false}}' --out @OUT@"
run clearance sweep         quick "@CB@ sweep --elevations 25 30 35 40 45 50 55 60 65 --out @OUT@"
run clearance slow_flat     quick "@CB@ catch --target 0.2 0.14 --speed 4 --elevation 25"

# --- docs/catcher.md ---------------------------------------------------------------------------
# The variants were measured on the discrete 1 ms plant, from the flat hand, before the shoulder's
# ranges were the default: each S below adds to FlatHand's flat hand (Cushion's plan settings
# come from --scenario Cushion, whose hand is set flat again).
NR='plan: {shoulder_ranges: false}'
CU='cushion_speed_fraction: 0.35, cushion_stroke_m: 0.1, cushion_runup_m: 0.05'
for v in "Flat|{$NR}" \
         "Cupped|{grasp: {preshape_fraction: 0.3}, $NR}" \
         "Cushion|{plan: {shoulder_ranges: false, $CU}}" \
         "Feedforward|{arm_feedforward: true, $NR}" \
         "Cupped_FF|{grasp: {preshape_fraction: 0.3}, arm_feedforward: true, $NR}" \
         "Cushion_FF|{arm_feedforward: true, plan: {shoulder_ranges: false, $CU}}" \
         "Catcher|{grasp: {preshape_fraction: 0.3}, arm_feedforward: true, plan: {shoulder_ranges: false, $CU}}"; do
    n=${v%%|*}; s=${v#*|}
    run catcher "grid_$n" quick "@CB@ grid --scenario FlatHand --time-step 0.001 --set '$s' --out @OUT@"
    run catcher "hard_$n" 10min "@CB@ grid --throws docs/hard_throws.csv --scenario FlatHand --time-step 0.001 --set '$s' --out @OUT@"
done
run catcher compare        quick  "@PY@ tools/studies/compare_regions.py $OUT/catcher/hard_Flat $OUT/catcher/hard_Cupped $OUT/catcher/hard_Cushion $OUT/catcher/hard_Feedforward $OUT/catcher/hard_Cupped_FF $OUT/catcher/hard_Cushion_FF $OUT/catcher/hard_Catcher"
run catcher grid_catcher_now quick "@CB@ grid --scenario Catcher --out @OUT@"
run catcher hard_defaults  10min  "@CB@ grid --throws docs/hard_throws.csv --out @OUT@"
run catcher torque_limits  10min  "@CB@ grid --throws docs/hard_throws.csv --scenario TorqueLimits --out @OUT@"
run catcher no_check       10min  "@CB@ grid --throws docs/hard_throws.csv --scenario TorqueLimits --set '{plan: {check_torques: false}}' --out @OUT@"
run catcher dropped_cenic  quick  "@CB@ grid --throws docs/hard_throws_dropped_by_cenic.csv --scenario FlatHand --set '{simulator_config: {accuracy: 2.5e-6}}' --out @OUT@"
run catcher conv_catcher   10min  "@CB@ convergence --scenario Catcher --out @OUT@"
run catcher conv_catcher_1ms 10min "@CB@ convergence --scenario Catcher --time-step 0.001 --out @OUT@"

# --- docs/camera.md --------------------------------------------------------------------------
run camera study          25min   "@CB@ camera-study --out @OUT@"
run camera no_filter_drag 25min   "@CB@ camera-study --set '{sensing: {filter_drag: false}}' --out @OUT@"
run camera noise_rate     30min   "@CB@ camera-study --seeds 0 --noises-mm 0 2 5 10 --rates-hz 50 100 200 --out @OUT@"
run camera drag_exact     quick   "@CB@ grid --drag --time-step 0.001 --out @OUT@"
run camera thesis_camera  5min    "@CB@ grid --scenario Thesis --noise-mm 5 --sensor-rate 100 --latency 0.03 --drag --out @OUT@"
run camera air            quick   "@PY@ benchmarks/air_and_camera.py"
run camera air_2000       10min   "@PY@ benchmarks/air_and_camera.py --flights 2000"

# --- docs/region.md (the committed maps are docs/region*/; these re-make them elsewhere) -----
run region plane          45min   "@CB@ region --scenario Camera --throws 1000 --out @OUT@"
run region path           45min   "@CB@ region --scenario Camera --catch-point path --throws 1000 --out @OUT@"
run region plane_52       2h      "@CB@ region --scenario Camera --speed-range 5.2 5.2 --throws 2000 --out @OUT@"
run region path_52        2h      "@CB@ region --scenario Camera --speed-range 5.2 5.2 --catch-point path --throws 2000 --out @OUT@"
run region reached_52     quick   "@PY@ tools/studies/map_throws.py docs/region_path_thesis_speed_lead0 --speed-range 5.2 5.2 --all --verdicts caught dropped missed --shuffle --out @OUT@.csv"
run region hydro_52       70min   "@CB@ grid --scenario Camera --catch-point path --contact hydroelastic --throws $OUT/region/reached_52.csv --out @OUT@"
run region bones_52       70min   "@CB@ grid --scenario Camera --catch-point path --contact point --throws $OUT/region/reached_52.csv --out @OUT@"
run region merge_bones    quick   "@PY@ tools/studies/merge_map.py docs/region_path_thesis_speed_lead0 $OUT/region/bones_52 --out @OUT@"
run region lost_throws    5min    "@CB@ grid --throws docs/region_lost_throws.csv --scenario Camera --out @OUT@"
run region compare_path   quick   "@PY@ tools/studies/compare_regions.py docs/region docs/region_path_lead0"
run region compare_52     quick   "@PY@ tools/studies/compare_regions.py docs/region_thesis_speed docs/region_path_thesis_speed_lead0"
run region compare_hydro  quick   "@PY@ tools/studies/compare_regions.py docs/region_path_thesis_speed_bones docs/region_path_thesis_speed_hydro_bones"

run region compare_cup    quick   "@PY@ tools/studies/compare_regions.py docs/region_losses_ff docs/region_losses"
run region speed52_500    10min   "@CB@ region --scenario Camera --speed-range 5.2 5.2 --catch-point path --throws 500 --out @OUT@"
run region hydro_300      30min   "@CB@ region --scenario Camera --catch-point path --throws 300 --contact hydroelastic --out @OUT@"

# --- docs/body.md ----------------------------------------------------------------------------
run body map              40min   "@CB@ region --scenario Camera --catch-point path --throws 1000 --out @OUT@"
run body map_alone        40min   "@CB@ region --scenario Camera --catch-point path --throws 1000 --set '{body: false}' --out @OUT@"
run body throw_grid       10min   "@CB@ grid --throw-to launch --set '{body: true}' --out @OUT@"
run body throw_calibrate  5min    "@CB@ throw-study --distances 2 2.5 3 3.5 4 --heights -0.45 -0.2 0 0.2 --set '{body: true, throw: {release_residual: [], release_residual_slope: []}}' --out @OUT@"
run body catch_bench      quick   "@PY@ benchmarks/catch_benchmark.py --scenarios Defaults NoBody"
# The torso's turn bound reads the body map's results.csv (run body map first) and its 38 facing / digits losses.
run body torso_bound      15min   "@PY@ tools/studies/facing_bound.py $OUT/body/map/results.csv --tests \$(awk -F, '\$3 == \"facing\" || \$3 == \"digits\" {print \$1}' docs/region_body/verdicts.csv) --seeds 15 --torso-yaw-deg -40 -20 20 40"
run body clearance_5mm    quick   "@CB@ grid --throws docs/region_body/changed48.csv --scenario Camera --catch-point path --set '{plan: {min_body_clearance_m: 0.005}}' --out @OUT@"

# --- docs/body.md: the waist (the body map's lost and caught throws, then the map) ------------
for pair in "waist|{}" "welded|{waist: {limit_deg: 0}}" \
    "halves|{waist: {turn_fractions: [1.0, 0.5, -0.5, -1.0], settle_s: 0.05}}"; do
    run body "lost61_${pair%%|*}"    5min "@CB@ grid --throws docs/region_body/lost61.csv --scenario Camera --catch-point path --set '${pair#*|}' --out @OUT@"
    run body "caught120_${pair%%|*}" 6min "@CB@ grid --throws docs/region_body/caught120.csv --scenario Camera --catch-point path --set '${pair#*|}' --out @OUT@"
done
run body waist_tracking   quick   "@PY@ tools/studies/waist_tracking.py docs/region_body/lost61.csv --tests 95 169"
run body waist_tracking_soft quick "@PY@ tools/studies/waist_tracking.py docs/region_body/lost61.csv --tests 95 169 --set '{waist: {kp: 3000, kd: 150}}'"
run body waist_convergence 5min   "@CB@ convergence --workers 2 --out @OUT@"
run body waist_hard       5min    "@CB@ grid --throws docs/hard_throws.csv --out @OUT@"
run body waist_hard_path  7min    "@CB@ grid --throws docs/hard_throws.csv --catch-point path --out @OUT@"
run body waist_speed52    25min   "@CB@ region --scenario Camera --speed-range 5.2 5.2 --catch-point path --throws 500 --out @OUT@"
run body waist_grid_welded quick  "@CB@ grid --scenario NoWaist --out @OUT@"
run body waist_map        35min   "@CB@ region --scenario Camera --catch-point path --throws 1000 --out @OUT@"
run body waist_map_welded 25min   "@CB@ region --scenario Camera --catch-point path --throws 1000 --set '{waist: {limit_deg: 0}}' --out @OUT@"

# --- docs/body.md: the arm's feedforward on the turning trunk (the waist map's turned throws) --
run body ff_turned_lost   5min    "@CB@ grid --throws docs/region_waist/turned_lost17.csv --scenario Camera --catch-point path --workers 1 --out @OUT@"
run body ff_turned_caught 8min    "@CB@ grid --throws docs/region_waist/turned_caught25.csv --scenario Camera --catch-point path --workers 1 --out @OUT@"
run body ff_turned_convergence 15min "@CB@ convergence --scenario Camera --catch-point path --throws docs/region_waist/turned5.csv --out @OUT@"
# (docs/region_waist_ff/ is "body waist_map" above on today's defaults: there it was the waist
# map's folder with its 165 turned throws' rows taken out, run again with --resume.)
run body ff_speed52       90min   "@CB@ region --scenario Camera --speed-range 5.2 5.2 --catch-point path --throws 2000 --out @OUT@"

# --- docs/region.md: when the digits close (the body map's lost and caught throws) -----------
for pair in "defaults|{}" "lead10ms|{grasp: {close_lead_s: 0.01}}" "lead0|{grasp: {close_lead_s: 0.0}}" \
    "late10ms|{grasp: {close_lead_s: -0.01}}" "up0|{grasp: {upstream_close_lag_s: 0.0}}" \
    "up10ms|{grasp: {upstream_close_lag_s: 0.01}}"; do
    run region "lost61_${pair%%|*}" 5min "@CB@ grid --throws docs/region_body/lost61.csv --scenario Camera --catch-point path --set '${pair#*|}' --out @OUT@"
done
run region caught120_lead0 quick "@CB@ grid --throws docs/region_body/caught120.csv --scenario Camera --catch-point path --set '{grasp: {close_lead_s: 0.0}}' --out @OUT@"
run region caught120_up0   quick "@CB@ grid --throws docs/region_body/caught120.csv --scenario Camera --catch-point path --set '{grasp: {upstream_close_lag_s: 0.0}}' --out @OUT@"

# --- docs/catcher.md: the hard throws with the body -------------------------------------------
run catcher hard_body      5min  "@CB@ grid --throws docs/hard_throws.csv --out @OUT@"
run catcher hard_body_path 5min  "@CB@ grid --throws docs/hard_throws.csv --catch-point path --out @OUT@"

# --- docs/throw.md ---------------------------------------------------------------------------
run throw grid            10min   "@CB@ grid --throw-to launch --out @OUT@"
run throw grid_camera     10min   "@CB@ grid --throw-to launch --scenario Camera --out @OUT@"
run throw study           5min    "@CB@ throw-study --out @OUT@"
run throw calibrate       5min    "@CB@ throw-study --distances 2 2.5 3 3.5 4 --heights -0.45 -0.2 0 0.2 --set '{throw: {release_residual: [], release_residual_slope: []}}' --out @OUT@"
run throw practice        5min    "@CB@ throw-study --distances 2 2.5 3 3.5 4 --heights -0.45 -0.2 0 0.2 --out @OUT@"
run throw calibrate_hydro 10min   "@CB@ throw-study --distances 2 2.5 3 3.5 4 --heights -0.45 -0.2 0 0.2 --contact hydroelastic --set '{throw: {release_residual: [], release_residual_slope: []}}' --out @OUT@"
run throw grid_hydro      10min   "@CB@ grid --throw-to launch --contact hydroelastic --out @OUT@"
run throw grid_45         10min   "@CB@ grid --throw-to launch --set '{throw: {elevation_rule: fixed, release_residual: [0.0316, -0.0391, 0.1179], release_residual_slope: [-0.0205, 0.0053, -0.0071]}}' --out @OUT@"
run throw convergence     10min   "@CB@ convergence --throw-to launch --out @OUT@"
for s in 0 1 2; do
    run throw "rally_$s"  5min    "@CB@ rally --cycles 20 --seed $s --out @OUT@"
done

# --- docs/speed.md ---------------------------------------------------------------------------
run speed grid_bench      5min    "@PY@ benchmarks/grid_benchmark.py"
run speed grid_discrete   quick   "@PY@ benchmarks/grid_benchmark.py --scenario Discrete"
run speed catch_bench     quick   "@PY@ benchmarks/catch_benchmark.py"
run speed catch_profile   quick   "@PY@ benchmarks/catch_benchmark.py --profile"
run speed catch_models    5min    "@PY@ benchmarks/catch_benchmark.py --contact hydroelastic point --scenarios Defaults --repeat 3"
run speed catch_bones     5min    "@PY@ benchmarks/catch_benchmark.py --bones"
run speed plan_bench      5min    "@PY@ benchmarks/plan_benchmark.py"
run speed region_profile  10min   "@PY@ benchmarks/region_profile.py B"
run speed region_profileA 10min   "@PY@ benchmarks/region_profile.py A"
run speed camera_bench    10min   "@PY@ benchmarks/camera_benchmark.py --repeat 5"
run speed goals           25min   "@PY@ benchmarks/goals_benchmark.py"
run speed tests           10min   "@PY@ -m pytest"
