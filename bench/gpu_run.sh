#!/usr/bin/env bash
# Runs on the GPU machine (device tool), from the repository root, with .gl and .devbin
# carried (scripts/package-device.sh). Writes everything to $OUT.
#   bench/gpu_run.sh [tests|api|demo|bench|temporal|filtering|profile|batching|formats|sky|weather|flight|lighting|
#                     costmodel|farfield|targets|speed|speedmin|late|shadow|layers|cirrus|decks|decks2|decks3|decks4|cirrus2|
#                     layermap|layermap2|shafts|halo|colinc|deckerr|layerangle|incdefault|inctime|slowrow|deckspan|covinc|deckdiag|
#                     thinangle ...]
#   (default: tests demo bench)
set -uo pipefail
# The device tool brings back at most 8 files: the steps write into a temporary folder,
# packed into $OUT/gpu_results.tgz at the end (with the console output, gpu_run.log).
RESULTS=$OUT
OUT=$(mktemp -d)
exec > >(tee "$OUT/gpu_run.log") 2>&1
source .gl/activate.sh > "$OUT/nvidia-smi.txt" 2>&1
cat "$OUT/nvidia-smi.txt"
export LD_LIBRARY_PATH="$PWD/.devbin/lib"
export VK_LAYER_PATH="$PWD/.devbin/layers"
B=.devbin
# The three decks of the METAR FEW012 SCT025 BKN080 (400-760 m cumulus, 800-2050 m cumulus,
# 2450-4300 m stratocumulus) as cloudsky-bench variant fields, for the layer steps
L3="layer_bottom_m=400,layer_top_m=760,layer2_bottom_m=800,layer2_top_m=2050,layer2_coverage=1"
L3="$L3,layer2_type=1,layer3_bottom_m=2450,layer3_top_m=4300,layer3_coverage=1,layer3_type=0.5"
# This build against .devbin/base's library (package-device.sh --base), `high` and the three
# decks: 1440p time over every scenario, the builds alternating, REPS times; and 720p errors
# against each build's own `reference`. Files NAME_{base,new}_REP.json, NAME_error_{base,new}.json.
time_against_base() {  # NAME REPS
  local rep which lib
  for rep in $(seq 1 "$2"); do
    for which in base new; do
      lib="$PWD/.devbin/lib"; [ "$which" = base ] && lib="$PWD/.devbin/base/lib:$lib"
      LD_LIBRARY_PATH="$lib" $B/cloudsky-bench --time-only --presets high --variant "high_3_layers=high,$L3" \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/$1_${which}_$rep.json" 2> "$OUT/$1_${which}_$rep.log" || status=1
      echo "$which ($rep):"; grep -E " ms" "$OUT/$1_${which}_$rep.log" | tail -20
    done
  done
}
errors_against_base() {  # NAME
  local which lib
  for which in base new; do
    lib="$PWD/.devbin/lib"; [ "$which" = base ] && lib="$PWD/.devbin/base/lib:$lib"
    LD_LIBRARY_PATH="$lib" timeout 200 $B/cloudsky-bench --presets high --variant "high_3_layers=high,$L3" \
      --resolutions 1280x720 --scenarios cumulus_ground,overcast_stratus,flight_through_layer,sunset_above,paper_view_20,cruise \
      --frames 20 --warmup 5 --json "$OUT/$1_error_$which.json" 2> "$OUT/$1_error_$which.log" || status=1
    echo "$which, 720p:"; grep -E "err" "$OUT/$1_error_$which.log" | tail -12
  done
}
# Variants of `high` (VARIANTS: --variant arguments) in this build: 1440p time over every
# scenario after 1 s of warm-up (within TIME_LIMIT s), 720p errors on the comma-separated
# ERROR_SCENARIOS against each variant's own `reference` (within ERROR_LIMIT s). Files
# NAME_1440.json and NAME_720_error.json.
variants_time_and_error() {  # NAME TIME_LIMIT ERROR_LIMIT ERROR_SCENARIOS VARIANTS
  timeout "$2" $B/cloudsky-bench --time-only --presets high $5 --resolutions 2560x1440 --scenarios all \
    --frames 20 --warmup 5 --warmup-ms 1000 --json "$OUT/$1_1440.json" 2> "$OUT/$1_1440.log" || status=1
  grep -E " ms" "$OUT/$1_1440.log" | tail -70
  timeout "$3" $B/cloudsky-bench --presets high $5 --resolutions 1280x720 --scenarios "$4" \
    --frames 20 --warmup 5 --json "$OUT/$1_720_error.json" 2> "$OUT/$1_720_error.log" || status=1
  grep -E "err" "$OUT/$1_720_error.log" | tail -42
}
SIX="cumulus_ground,overcast_stratus,flight_through_layer,sunset_above,paper_view_20,cruise"
steps=("$@")
[ ${#steps[@]} -eq 0 ] && steps=(tests demo bench)
status=0
for step in "${steps[@]}"; do
  case "$step" in
    tests)  # GPU reference vs CPU reference on this card, validation layer on
      $B/csk_gpu_tests --gtest_filter='ReferenceMatch.*:Render.*:Harness.*' > "$OUT/gpu_tests.log" 2>&1 || status=1
      grep -E "rel_rmse|OK|FAILED|GPU tests on" "$OUT/gpu_tests.log" ;;
    api)  # the C API contract on a real driver: every GPU test, the thread test, the C99 host
      $B/csk_gpu_tests --gtest_filter='-ReferenceMatch.*' > "$OUT/api_tests.log" 2>&1 || status=1
      $B/csk_thread_tests > "$OUT/thread_tests.log" 2>&1 || status=1
      $B/csk_c_host > "$OUT/c_host.log" 2>&1 || status=1
      grep -hE "^\[  (PASSED|FAILED) |FAILED  \]|GPU tests on|prepare \(|views x|PASSED$|validation messages" \
        "$OUT/api_tests.log" "$OUT/thread_tests.log" "$OUT/c_host.log" ;;
    demo)
      $B/cloudsky-sim --headless --frames 30 --out "$OUT/demo_gpu.png" --stats "$OUT/demo_gpu.json" || status=1 ;;
    bench)
      $B/cloudsky-bench --presets ultra,high,medium,low,paper \
        --resolutions 1280x720,1920x1080,2560x1440,3840x2160 --scenarios all \
        --frames 40 --warmup 10 --fetch-counts --json "$OUT/bench_gpu.json" 2> "$OUT/bench_gpu.log" || status=1
      tail -3 "$OUT/bench_gpu.log" ;;
    filtering)  # what the sampler's 8-bit filter weights cost in error, exact filtering in time
      $B/cloudsky-bench --presets reference,high \
        --variant reference_hardware_filter=reference,exact_filtering=off \
        --variant high_exact_filter=high,exact_filtering=on \
        --resolutions 1280x720 --scenarios all --frames 20 --warmup 5 \
        --json "$OUT/filtering_gpu.json" 2> "$OUT/filtering_gpu.log" || status=1
      tail -3 "$OUT/filtering_gpu.log" ;;
    profile)  # where `high`'s time goes, by differences: variants that leave one stage out
      $B/cloudsky-bench --presets high \
        --variant high_light_1=high,light_steps=1 \
        --variant high_light_cheap=high,light_detail=off \
        --variant high_detail_always=high,cheap_sample_first=off \
        --variant high_no_jitter=high,jitter=off \
        --variant high_exact_filter=high,exact_filtering=on \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --fetch-counts \
        --json "$OUT/profile_gpu.json" 2> "$OUT/profile_gpu.log" || status=1
      tail -3 "$OUT/profile_gpu.log" ;;
    temporal)  # the temporal patterns against marching every pixel, converged and in flight
      $B/cloudsky-bench --presets ultra,high,medium,low,paper \
        --variant high_every_pixel=high,temporal_pattern=1 --variant ultra_every_pixel=ultra,temporal_pattern=1 \
        --resolutions 1920x1080,2560x1440,3840x2160 --scenarios all \
        --frames 40 --warmup 10 --json "$OUT/temporal_gpu.json" 2> "$OUT/temporal_gpu.log" || status=1
      tail -3 "$OUT/temporal_gpu.log" ;;
    batching)  # the march's fetch order: work-efficient (CPU default) against batched (GPU default)
      for b in off on; do
        CLOUDSKY_FETCH_BATCHING=$b $B/cloudsky-bench --presets high,low \
          --variant high_every_pixel=high,temporal_pattern=1 --variant low_every_pixel=low,temporal_pattern=1 \
          --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 \
          --json "$OUT/batching_$b.json" 2> "$OUT/batching_$b.log" || status=1
        tail -1 "$OUT/batching_$b.log"
      done ;;
    formats)  # the sky-only pass (empty sky) and one cloud scenario per target format
      for f in rgba8 rgba16f rgba32f; do
        $B/cloudsky-bench --presets high --scenarios empty_sky,cumulus_ground \
          --resolutions 1280x720,2560x1440,3840x2160 --frames 40 --warmup 10 --target-format $f \
          --json "$OUT/formats_$f.json" 2> "$OUT/formats_$f.log" || status=1
        tail -1 "$OUT/formats_$f.log"
      done ;;
    sky)  # the empty sky with one, 2x2 and 4x4 pixels an invocation (CLOUDSKY_SKY_TILE), twice each
      for rep in 1 2; do
        for t in 1 2 4; do
          CLOUDSKY_SKY_TILE=$t $B/cloudsky-bench --presets high --scenarios empty_sky \
            --resolutions 1280x720,2560x1440,3840x2160 --frames 40 --warmup 10 \
            --json "$OUT/sky_tile${t}_$rep.json" 2> "$OUT/sky_tile${t}_$rep.log" || status=1
          echo "tile $t: $(grep -E "empty_sky" "$OUT/sky_tile${t}_$rep.log" | tr -s ' ' | tr '\n' ';')"
        done
      done ;;
    weather)  # the weather API's costs at 1440p, and its tests on this driver (validation on)
      $B/cloudsky-bench --weather-costs --resolutions 2560x1440 --frames 30 --json "$OUT/weather_costs_gpu.json" \
        2> "$OUT/weather_costs_gpu.log" || status=1
      cat "$OUT/weather_costs_gpu.log"
      $B/csk_gpu_tests --gtest_filter='Weather.*' > "$OUT/weather_tests.log" 2>&1 || status=1
      grep -E "^\[  (PASSED|FAILED) |FAILED  \]|waits|region update|transition" "$OUT/weather_tests.log" ;;
    costmodel)  # times (no error) over presets x scenarios x resolutions: what the cost model is fitted to
      $B/cloudsky-bench --time-only --cost-model --presets ultra,high,low,paper --variant high_every_pixel=high,temporal_pattern=1 \
        --resolutions 1280x720,2560x1440,3840x2160 --scenarios all --frames 20 --warmup 5 --warmup-ms 200 \
        --json "$OUT/costmodel_gpu.json" 2> "$OUT/costmodel_gpu.log" || status=1
      tail -2 "$OUT/costmodel_gpu.log" ;;
    farfield)  # the march's time against the far field (steps growing beyond 5, 10, 20 km; cut at 30 km) and parts per ray
      $B/cloudsky-bench --time-only --cost-model --presets high --variant high_far5k=high,far_step_distance_m=5000 \
        --variant high_far10k=high,far_step_distance_m=10000 --variant high_far20k=high,far_step_distance_m=20000 \
        --variant high_30km=high,max_distance_m=30000 --variant high_parts2=high,march_segments=2 \
        --variant high_parts4=high,march_segments=4 --variant high_far20k_parts2=high,far_step_distance_m=20000,march_segments=2 \
        --resolutions 2560x1440 --scenarios cruise,paper_view_level,paper_view_20,cumulus_ground,sunset_above,overcast_stratus,flight_through_layer,straight_down \
        --frames 30 --warmup 5 --json "$OUT/farfield_gpu.json" 2> "$OUT/farfield_gpu.log" || status=1
      grep -E "ms" "$OUT/farfield_gpu.log" | tr -s ' ' ;;
    targets)  # the issue's targets at 1440p with their errors: high, paper, high marching every pixel
      $B/cloudsky-bench --presets high,paper --variant high_every_pixel=high,temporal_pattern=1 \
        --resolutions 2560x1440 --scenarios all --frames 40 --warmup 10 \
        --json "$OUT/targets_gpu.json" 2> "$OUT/targets_gpu.log" || status=1
      grep -E "ms" "$OUT/targets_gpu.log" | tr -s ' ' ;;
    speed)  # the speed issue in one lease, most needed first: the new settings against the baseline
            # build and 0.3's march at 1440p, the targets' errors, the light batch, the sky tiles,
            # then the other resolutions for the cost model's fit
      # high_base: the march of 0.3 (no far field, whole rays); high_far: the far field alone.
      V="--variant high_base=high,far_step_distance_m=10000000,march_segments=1 --variant high_far=high,march_segments=1"
      V="$V --variant high_every_pixel=high,temporal_pattern=1"
      $B/cloudsky-bench --time-only --cost-model --presets ultra,high,paper $V --resolutions 2560x1440 --scenarios all \
        --frames 20 --warmup 5 --warmup-ms 200 --json "$OUT/speed_1440.json" 2> "$OUT/speed_1440.log" || status=1
      tail -1 "$OUT/speed_1440.log"
      if [ -x $B/base/cloudsky-bench ]; then  # the library before this work (scripts/package-device.sh --base)
        LD_LIBRARY_PATH="$PWD/$B/base/lib:$LD_LIBRARY_PATH" $B/base/cloudsky-bench --time-only --presets high,paper \
          --variant high_every_pixel=high,temporal_pattern=1 --resolutions 2560x1440 --scenarios all \
          --frames 20 --warmup 5 --warmup-ms 200 --json "$OUT/speed_base.json" 2> "$OUT/speed_base.log" || status=1
        tail -1 "$OUT/speed_base.log"
      fi
      timeout 80 $B/cloudsky-bench --presets high --variant high_base=high,far_step_distance_m=10000000,march_segments=1 \
        --resolutions 2560x1440 --scenarios cumulus_ground,overcast_stratus,flight_through_layer,sunset_above,straight_down,cruise \
        --frames 40 --warmup 10 --json "$OUT/speed_targets.json" 2> "$OUT/speed_targets.log" || status=1
      tail -1 "$OUT/speed_targets.log"
      CLOUDSKY_LIGHT_BATCH=8 $B/cloudsky-bench --time-only --cost-model --presets high \
        --variant high_base=high,far_step_distance_m=10000000,march_segments=1 \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 200 \
        --json "$OUT/speed_light8.json" 2> "$OUT/speed_light8.log" || status=1
      tail -1 "$OUT/speed_light8.log"
      for t in 1 2 4; do
        CLOUDSKY_SKY_TILE=$t $B/cloudsky-bench --time-only --presets high --scenarios empty_sky \
          --resolutions 2560x1440 --frames 40 --warmup 10 --json "$OUT/speed_sky$t.json" 2>/dev/null || status=1
        python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['rows'][0]; print('sky tile', sys.argv[2], r['gpu_ms_median'])" \
          "$OUT/speed_sky$t.json" $t
      done
      $B/cloudsky-bench --time-only --cost-model --presets high,paper $V --resolutions 1280x720,3840x2160 --scenarios all \
        --frames 20 --warmup 5 --warmup-ms 200 --json "$OUT/speed_fit.json" 2> "$OUT/speed_fit.log" || status=1
      tail -1 "$OUT/speed_fit.log" ;;
    speedmin)  # the speed step's first rows only, for a lease of about two minutes
      V="--variant high_base=high,far_step_distance_m=10000000,march_segments=1 --variant high_far=high,march_segments=1"
      $B/cloudsky-bench --time-only --cost-model --presets high,paper $V --variant high_every_pixel=high,temporal_pattern=1 \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/speed_1440.json" 2> "$OUT/speed_1440.log" || status=1
      tail -1 "$OUT/speed_1440.log"
      LD_LIBRARY_PATH="$PWD/$B/base/lib:$LD_LIBRARY_PATH" $B/base/cloudsky-bench --time-only --presets high \
        --variant high_every_pixel=high,temporal_pattern=1 --resolutions 2560x1440 --scenarios all \
        --frames 20 --warmup 5 --warmup-ms 100 --json "$OUT/speed_base.json" 2> "$OUT/speed_base.log" || status=1
      tail -1 "$OUT/speed_base.log"
      for t in 1 2 4; do
        CLOUDSKY_SKY_TILE=$t $B/cloudsky-bench --time-only --presets high --scenarios empty_sky \
          --resolutions 2560x1440 --frames 40 --warmup 10 --json "$OUT/speed_sky$t.json" 2>/dev/null || status=1
      done
      CLOUDSKY_LIGHT_BATCH=8 $B/cloudsky-bench --time-only --cost-model --presets high $V \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/speed_light8.json" 2> "$OUT/speed_light8.log" || status=1
      tail -1 "$OUT/speed_light8.log" ;;
    shadow)  # the cloud shadow map (0.4.2): the sim's pass times at 2560x1440 `high` over the
             # default scene with the map (its defaults) and without, and its tests on this card
      for cfg in "on" "off"; do
        $B/cloudsky-sim --headless --width 2560 --height 1440 --flight default --frames 60 \
          --cloud-shadows $cfg --out "$OUT/shadow_$cfg.png" --stats "$OUT/shadow_$cfg.json" \
          > "$OUT/shadow_$cfg.log" 2>&1 || status=1
        echo "cloud shadows $cfg:"; grep -E "cloud_shadow|clouds |temporal|scene |total" "$OUT/shadow_$cfg.log"
      done
      $B/csk_gpu_tests --gtest_filter='CloudShadow.*' > "$OUT/shadow_tests.log" 2>&1 || status=1
      grep -E "sun |ground pixels|OK \]|FAILED  \]" "$OUT/shadow_tests.log" ;;
    layers)  # several layers (0.5): three decks (the METAR FEW012 SCT025 BKN080's altitudes)
             # against the single layer, and a single layer with two empty ones configured
      LE="layer2_bottom_m=6000,layer2_top_m=7000,layer3_bottom_m=8000,layer3_top_m=9000"
      $B/cloudsky-bench --time-only --presets high --variant "high_3_layers=high,$L3" \
        --variant "high_empty_layers=high,$LE" --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 \
        --warmup-ms 100 --json "$OUT/layers.json" 2> "$OUT/layers.log" || status=1
      tail -4 "$OUT/layers.log" ;;
    decks)  # three decks at equal error (issue 26): 1280x720 with errors against each variant's own
            # reference (more steps for the decks), then 2560x1440 time only; and `high`'s four
            # parts against whole rays (0.5 made whole rays the default, measured on an H200 only)
      V="--variant high_3_layers=high,$L3 --variant high_3_layers_steps768=high,$L3,max_steps=768"
      V="$V --variant high_3_layers_short45=high,$L3,short_step_m=45 --variant high_3_layers_light8=high,$L3,light_steps=8"
      V="$V --variant high_3_layers_empty6=high,$L3,empty_samples_to_long=6"
      timeout 240 $B/cloudsky-bench --presets high $V --resolutions 1280x720 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
        --json "$OUT/decks_error.json" 2> "$OUT/decks_error.log" || status=1
      tail -30 "$OUT/decks_error.log"
      $B/cloudsky-bench --time-only --presets high $V --variant high_parts4=high,march_segments=4 \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/decks_1440.json" 2> "$OUT/decks_1440.log" || status=1
      tail -4 "$OUT/decks_1440.log" ;;
    decks2)  # 0.5.1 (issue 26): each deck alone against the three together at 1280x720 with errors
             # (does the multi-layer march add error beyond its decks'?), the three decks' 1440p
             # time now that each deck shadows the ones below, the thin high layer's shadow, the
             # layer and shadow tests on this card, and paper_view_level alone twice (its 4 ms
             # rows of the first run: a slow GPU state, or the view?)
      DECK1="layer_bottom_m=400,layer_top_m=760"
      DECK2="layer2_bottom_m=800,layer2_top_m=2050,layer2_coverage=1,layer2_type=1"
      DECK3="layer3_bottom_m=2450,layer3_top_m=4300,layer3_coverage=1,layer3_type=0.5"
      V="--variant high_3_layers=high,$DECK1,$DECK2,$DECK3 --variant high_deck1=high,$DECK1"
      V="$V --variant high_deck2=high,coverage=0,$DECK2 --variant high_deck3=high,coverage=0,$DECK3"
      timeout 300 $B/cloudsky-bench --presets high $V --resolutions 1280x720 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
        --json "$OUT/decks2_error.json" 2> "$OUT/decks2_error.log" || status=1
      tail -21 "$OUT/decks2_error.log"
      $B/cloudsky-bench --time-only --presets high --variant "high_3_layers=high,$DECK1,$DECK2,$DECK3" \
        --variant "high_3_layers_cirrus=high,$DECK1,$DECK2,$DECK3,cirrus_coverage=0.6" --variant high_cirrus=high,cirrus_coverage=0.6 \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/decks2_1440.json" 2> "$OUT/decks2_1440.log" || status=1
      tail -2 "$OUT/decks2_1440.log"
      for rep in 1 2; do
        $B/cloudsky-bench --time-only --presets high --resolutions 2560x1440 --scenarios paper_view_level \
          --frames 40 --warmup 20 --warmup-ms 500 --json "$OUT/paper_level_$rep.json" 2> "$OUT/paper_level_$rep.log" || status=1
        tail -2 "$OUT/paper_level_$rep.log" | head -1
      done
      $B/csk_gpu_tests --gtest_filter='Layers.*:CloudShadow.*:Weather.*:ReferenceMatch.*Layer*' \
        > "$OUT/decks2_tests.log" 2>&1 || status=1
      grep -E "octave|own maps|3 layers|cirrus|OK \]|FAILED  \]" "$OUT/decks2_tests.log" ;;
    decks3)  # the three decks' time with the other layers' light reads batched (0.5.1), 1440p, and
             # their error at 720p, against `high`'s single layer
      $B/cloudsky-bench --time-only --presets high --variant "high_3_layers=high,$L3" --resolutions 2560x1440 \
        --scenarios all --frames 20 --warmup 5 --warmup-ms 100 --json "$OUT/decks3_1440.json" \
        2> "$OUT/decks3_1440.log" || status=1
      tail -2 "$OUT/decks3_1440.log"
      timeout 200 $B/cloudsky-bench --presets high --variant "high_3_layers=high,$L3" --resolutions 1280x720 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
        --json "$OUT/decks3_error.json" 2> "$OUT/decks3_error.log" || status=1
      tail -9 "$OUT/decks3_error.log" ;;
    decks4)  # what the decks' light costs on the GPU: the three decks against one, each with fewer
             # light steps and without the light march's detail (1440p, time only)
      V="--variant high_3_layers=high,$L3 --variant high_3_layers_light3=high,$L3,light_steps=3"
      V="$V --variant high_3_layers_nodetail=high,$L3,light_detail=1 --variant high_light3=high,light_steps=3"
      V="$V --variant high_nodetail=high,light_detail=1"
      $B/cloudsky-bench --time-only --presets high $V --resolutions 2560x1440 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/decks4_1440.json" 2> "$OUT/decks4_1440.log" || status=1
      tail -25 "$OUT/decks4_1440.log" ;;
    layermap)  # 0.5.2: three decks reading the decks above a point from the layer shadow map (the
               # GPU default) against marching them (CLOUDSKY_LAYER_SHADOW_MAP=off: 0.5.1's way),
               # each against `high`'s single layer of its own run: 1440p time (with the cost
               # model's figures, and the passes: the map is in "cloud_shadow"), 720p errors; each
               # deck alone at 1440p (what the decks cost without one another); the layer tests
      DECK1="layer_bottom_m=400,layer_top_m=760"
      DECK2="layer2_bottom_m=800,layer2_top_m=2050,layer2_coverage=1,layer2_type=1"
      DECK3="layer3_bottom_m=2450,layer3_top_m=4300,layer3_coverage=1,layer3_type=0.5"
      for m in on off; do
        CLOUDSKY_LAYER_SHADOW_MAP=$m $B/cloudsky-bench --time-only --cost-model --presets high \
          --variant "high_3_layers=high,$DECK1,$DECK2,$DECK3" --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 \
          --warmup-ms 100 --json "$OUT/layermap_${m}_1440.json" 2> "$OUT/layermap_${m}_1440.log" || status=1
        echo "layer shadow map $m:"; grep -E "high_3_layers" "$OUT/layermap_${m}_1440.log" | tail -10
        CLOUDSKY_LAYER_SHADOW_MAP=$m timeout 200 $B/cloudsky-bench --presets high --variant "high_3_layers=high,$DECK1,$DECK2,$DECK3" \
          --resolutions 1280x720 --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
          --json "$OUT/layermap_${m}_error.json" 2> "$OUT/layermap_${m}_error.log" || status=1
        grep -E "err" "$OUT/layermap_${m}_error.log" | tail -8
      done
      $B/cloudsky-bench --time-only --presets high --variant high_deck1=high,$DECK1 \
        --variant high_deck2=high,coverage=0,$DECK2 --variant high_deck3=high,coverage=0,$DECK3 \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/layermap_decks_1440.json" 2> "$OUT/layermap_decks_1440.log" || status=1
      tail -1 "$OUT/layermap_decks_1440.log"
      $B/csk_gpu_tests --gtest_filter='Layers.*:CloudShadow.*:ReferenceMatch.*Layer*' \
        > "$OUT/layermap_tests.log" 2>&1 || status=1
      grep -E "octave|layer shadow map|three decks|lower deck|OK \]|FAILED  \]" "$OUT/layermap_tests.log" ;;
    layermap2)  # the layer shadow map again, time only, 6 scenarios at 1440p, map on and off in turn,
                # twice (the first layermap run's map rows met the card's slow state: 2.7 ms for
                # the single layer's overcast_stratus)
      for rep in 1 2; do
        for m in on off; do
          CLOUDSKY_LAYER_SHADOW_MAP=$m $B/cloudsky-bench --time-only --presets high --variant "high_3_layers=high,$L3" \
            --resolutions 2560x1440 --scenarios cumulus_ground,overcast_stratus,flight_through_layer,sunset_above,paper_view_20,cruise \
            --frames 40 --warmup 10 --warmup-ms 300 --json "$OUT/layermap2_${m}_$rep.json" \
            2> "$OUT/layermap2_${m}_$rep.log" || status=1
          echo "layer shadow map $m ($rep):"; grep -E "ms$" "$OUT/layermap2_${m}_$rep.log" | tr -s ' ' | cut -d' ' -f3-6
        done
      done ;;
    shafts)  # 0.5.2: the light shafts' cost: the sim's pass times at 2560x1440 `high` over the default
             # scene with the cloud shadow map, with the shafts and without (CLOUDSKY_LIGHT_SHAFTS=off),
             # twice each, and the shadow tests on this card
      for rep in 1 2; do
        for m in on off; do
          CLOUDSKY_LIGHT_SHAFTS=$m $B/cloudsky-sim --headless --width 2560 --height 1440 --flight default --frames 60 \
            --cloud-shadows on --out "$OUT/shafts_$m.png" --stats "$OUT/shafts_${m}_$rep.json" \
            > "$OUT/shafts_${m}_$rep.log" 2>&1 || status=1
          echo "light shafts $m ($rep):"; grep -E "cloud_shadow|clouds |temporal|total" "$OUT/shafts_${m}_$rep.log"
        done
      done
      $B/csk_gpu_tests --gtest_filter='CloudShadow.*' > "$OUT/shafts_tests.log" 2>&1 || status=1
      grep -E "lit air|OK \]|FAILED  \]" "$OUT/shafts_tests.log" ;;
    colinc)  # 0.5.3: the column incidence on trial in the cloud pass (CLOUDSKY_COLUMN_INCIDENCE=on) against
             # without it, and with package-device.sh --base the base build's library too: `high`
             # at 2560x1440 over every scenario, time only, alternating, twice (what it costs), with
             # `high` lit as 0.2 was (single scattering: the issue's lighting budget is counted
             # over it), and its test on this card
      for rep in 1 2; do
        for m in base off on; do
          lib="$PWD/.devbin/lib"
          if [ "$m" = base ]; then
            [ -d "$PWD/.devbin/base/lib" ] || continue
            lib="$PWD/.devbin/base/lib:$lib"
          fi
          LD_LIBRARY_PATH="$lib" CLOUDSKY_COLUMN_INCIDENCE=$([ "$m" = on ] && echo on || echo off) \
            $B/cloudsky-bench --time-only --presets high --resolutions 2560x1440 \
            --variant high_0_2_lighting=high,scattering_octaves=1,ambient_model=1,ambient=1.2,aerial_perspective=1 \
            --scenarios all --frames 20 --warmup 5 --warmup-ms 100 --json "$OUT/colinc_${m}_$rep.json" \
            2> "$OUT/colinc_${m}_$rep.log" || status=1
          echo "column incidence $m ($rep):"; grep -E "high " "$OUT/colinc_${m}_$rep.log" | tail -9
        done
      done
      $B/csk_gpu_tests --gtest_filter='ReferenceMatch.ColumnIncidence*:ReferenceMatch.GpuReferencePreset*' \
        > "$OUT/colinc_tests.log" 2>&1 || status=1
      grep -E "overcast deck|OK \]|FAILED  \]" "$OUT/colinc_tests.log" ;;
    deckerr)  # where the three decks' error against `reference` comes from: each of `high`'s
              # approximations replaced by the reference's in turn (steps, light steps, the
              # vertical rays' longer steps), for the three decks and the single layer, errors at
              # 1280x720 and time at 2560x1440 (time only)
      FINE="short_step_m=10,long_step_m=10,long_short_steps=1,max_steps=40000"
      V=""
      for look in "1=high" "3=high,$L3"; do
        n=${look%%=*}; a=${look#*=}
        V="$V --variant d${n}=$a --variant d${n}_fine=$a,$FINE --variant d${n}_light12=$a,light_steps=12"
        V="$V --variant d${n}_light48=$a,light_steps=48 --variant d${n}_angle1=$a,step_angle_scale=1"
        V="$V --variant d${n}_short30=$a,short_step_m=30 --variant d${n}_fine_light48=$a,$FINE,light_steps=48"
        V="$V --variant d${n}_ultra=ultra${a#high}"
      done
      timeout 300 $B/cloudsky-bench --presets high $V --resolutions 1280x720 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
        --json "$OUT/deckerr_720.json" 2> "$OUT/deckerr_720.log" || status=1
      grep -E "err" "$OUT/deckerr_720.log" | tail -68
      $B/cloudsky-bench --time-only --presets high $V --resolutions 2560x1440 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/deckerr_1440.json" 2> "$OUT/deckerr_1440.log" || status=1
      grep -E " ms" "$OUT/deckerr_1440.log" | tail -68 ;;
    layerangle)  # 2026-12-25: a thin layer's vertical steps lengthened less (the angle scale in proportion
                 # to its thickness under 2.5 km): this build against .devbin/base's library
                 # (package-device.sh --base), three decks and the single layer: 1440p time over
                 # every scenario (alternating, twice), 720p errors, and the layer tests
      time_against_base layerangle 2
      errors_against_base layerangle
      $B/csk_gpu_tests --gtest_filter='Layers.*:CloudShadow.*' > "$OUT/layerangle_tests.log" 2>&1 || status=1
      grep -E "OK \]|FAILED  \]|PASSED|validation" "$OUT/layerangle_tests.log" | tail -30 ;;
    incdefault)  # 0.5.4: the column incidence on by default and the light steps growing by 1.3, against
                 # .devbin/base's library (package-device.sh --base, 0.5.3): `high`, one layer and
                 # the three decks, 1440p time over every scenario (alternating, twice), 720p errors
                 # against each build's own `reference`, and the GPU tests the lighting touches
      time_against_base incdefault 2
      errors_against_base incdefault
      $B/csk_gpu_tests --gtest_filter='ReferenceMatch.*:Layers.*:CloudShadow.*' > "$OUT/incdefault_tests.log" 2>&1 || status=1
      grep -E "OK \]|FAILED  \]|PASSED|validation|incidence takes" "$OUT/incdefault_tests.log" | tail -40 ;;
    deckspan)  # issue 26: the three decks against one layer over the decks' whole span (400-4300 m),
               # which holds as much cloud depth as they do and more, and against `high`'s 2.5 km
               # layer: 1440p time (after 1 s of warm-up), 720p errors against each variant's own
               # `reference`
      variants_time_and_error deckspan 150 200 cumulus_ground,overcast_stratus,sunset_above,cruise \
        "--variant high_3_layers=high,$L3 --variant high_span=high,layer_bottom_m=400,layer_top_m=4300" ;;
    thinangle)  # 0.5.6: no angle scale in a layer under 2 km, against .devbin/base's library (0.5.5 as
                # committed): `high` (its 2.5 km layer unchanged) and the three decks, 1440p time
                # (alternating, twice), 720p errors against each build's own `reference`; the span
                # layer once more (raw files of deckspan/deckdiag); the layers' GPU tests, with the
                # three decks toward the horizon that lavapipe's loop cap cut short
      time_against_base thinangle 2
      errors_against_base thinangle
      variants_time_and_error thinangle_span 120 150 "$SIX" "--variant span=high,layer_bottom_m=400,layer_top_m=4300"
      timeout 150 $B/csk_gpu_tests --gtest_filter='ReferenceMatch.*:Layers.*' > "$OUT/thinangle_tests.log" 2>&1 || status=1
      grep -E "OK \]|FAILED  \]|PASSED|toward the horizon|360 m deck|2.5 km layer" "$OUT/thinangle_tests.log" | tail -30 ;;
    deckdiag)  # issue 26: which of the march's settings closes the three decks' error against the span
               # layer's (lavapipe's own `reference` cuts long rays short, docs/validation.md): 1440p
               # time (1 s of warm-up), 720p errors against each look's own `reference`
      V="--variant d3=high,$L3 --variant d3_light12=high,$L3,light_steps=12 --variant d3_short30=high,$L3,short_step_m=30"
      V="$V --variant d3_angle1=high,$L3,step_angle_scale=1 --variant d3_s30_a1=high,$L3,short_step_m=30,step_angle_scale=1"
      V="$V --variant span=high,layer_bottom_m=400,layer_top_m=4300"
      variants_time_and_error deckdiag 200 330 "$SIX" "$V" ;;
    covinc)  # 0.5.5: the column incidence's exponent by the coverage (p c^3), against .devbin/base's
             # library (0.5.4 as committed): `high` and the three decks, 1440p time (alternating,
             # twice), 720p errors against each build's own `reference`, the lighting's GPU tests
      time_against_base covinc 2
      errors_against_base covinc
      $B/csk_gpu_tests --gtest_filter='ReferenceMatch.*:Layers.*' > "$OUT/covinc_tests.log" 2>&1 || status=1
      grep -E "OK \]|FAILED  \]|PASSED|incidence takes" "$OUT/covinc_tests.log" | tail -30 ;;
    inctime)  # incdefault's 1440p time alone, once (a short lease)
      time_against_base inctime 1 ;;
    slowrow)  # paper_view_level's slow row after cumulus_mostly_occluded (docs/benchmarks.md): the host
              # scene there is drawn on the CPU each frame (3.7M pixels), so the GPU idles between
              # frames; if it drops its clocks, the next scenario's short warm-up (100 ms) would not
              # bring them back. The pair with 100 ms and with 2000 ms of warm-up, and the
              # scenario alone, twice each
      for rep in 1 2; do
        for w in 100 2000; do
          $B/cloudsky-bench --time-only --presets high --resolutions 2560x1440 \
            --scenarios cumulus_mostly_occluded,paper_view_level,cumulus_ground --frames 20 --warmup 5 --warmup-ms $w \
            --json "$OUT/slowrow_${w}_$rep.json" 2> "$OUT/slowrow_${w}_$rep.log" || status=1
          echo "after the host scene, warm-up $w ms ($rep):"; grep -E " ms" "$OUT/slowrow_${w}_$rep.log" | tail -3
        done
        $B/cloudsky-bench --time-only --presets high --resolutions 2560x1440 --scenarios paper_view_level \
          --frames 20 --warmup 5 --warmup-ms 100 --json "$OUT/slowrow_alone_$rep.json" 2> "$OUT/slowrow_alone_$rep.log" || status=1
        echo "alone ($rep):"; grep -E " ms" "$OUT/slowrow_alone_$rep.log" | tail -1
      done ;;
    halo)  # 0.5.3: near a silhouette the history of the pixel's own surface: the mountain-edge test
           # with this build and with .devbin/base's library (package-device.sh --base: the
           # Catmull-Rom filter across the edge), its images (CSK_TEST_DUMP_DIR), and the sim's
           # pass times over the default scene at 2560x1440 `high`, 60 frames, alternating, twice
      for which in new base; do
        lib="$PWD/.devbin/lib"; [ "$which" = base ] && lib="$PWD/.devbin/base/lib:$lib"
        mkdir -p "$OUT/halo_$which"
        LD_LIBRARY_PATH="$lib" CSK_TEST_DUMP_DIR="$OUT/halo_$which" $B/csk_gpu_tests \
          --gtest_filter='Scene.FlyingPastAMountainEdgeLeavesNoHalo' > "$OUT/halo_$which.log" 2>&1 || status=1
        echo "$which: $(grep -E 'flight past|OK \]|FAILED  \]' "$OUT/halo_$which.log" | tr '\n' ' ')"
      done
      for rep in 1 2; do
        for which in new base; do
          lib="$PWD/.devbin/lib"; [ "$which" = base ] && lib="$PWD/.devbin/base/lib:$lib"
          LD_LIBRARY_PATH="$lib" $B/cloudsky-sim --headless --width 2560 --height 1440 --flight default --frames 60 \
            --out "$OUT/halo_flight_$which.png" --stats "$OUT/halo_flight_${which}_$rep.json" \
            > "$OUT/halo_flight_${which}_$rep.log" 2>&1 || status=1
          echo "flight $which ($rep):"; grep -E "clouds |temporal|total" "$OUT/halo_flight_${which}_$rep.log"
        done
      done ;;
    cirrus2)  # the thin high layer's shadow on the clouds, read once a stretch (0.5.1): its cost over
              # `high`'s clouds at 1440p, and its error at 720p
      $B/cloudsky-bench --time-only --presets high --variant high_cirrus=high,cirrus_coverage=0.6 \
        --resolutions 2560x1440 --scenarios all --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/cirrus2_1440.json" 2> "$OUT/cirrus2_1440.log" || status=1
      tail -2 "$OUT/cirrus2_1440.log"
      timeout 200 $B/cloudsky-bench --presets high --variant high_cirrus=high,cirrus_coverage=0.6 --resolutions 1280x720 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
        --json "$OUT/cirrus2_error.json" 2> "$OUT/cirrus2_error.log" || status=1
      tail -9 "$OUT/cirrus2_error.log" ;;
    cirrus)  # the thin high layer (0.5): its cost over the empty sky and over `high`'s clouds, and
             # three decks' error against their own reference (1280x720, `high`)
      C="cirrus_coverage=0.6"
      $B/cloudsky-bench --time-only --presets high --variant "high_cirrus=high,$C" --resolutions 2560x1440 \
        --scenarios empty_sky,cumulus_ground,sunset_above,cruise --frames 20 --warmup 5 --warmup-ms 100 \
        --json "$OUT/cirrus.json" 2> "$OUT/cirrus.log" || status=1
      tail -9 "$OUT/cirrus.log"
      $B/cloudsky-bench --presets high --variant "high_3_layers=high,$L3" --resolutions 1280x720 \
        --scenarios cumulus_ground,overcast_stratus,sunset_above,cruise --frames 20 --warmup 5 \
        --json "$OUT/layers_error.json" 2> "$OUT/layers_error.log" || status=1
      tail -9 "$OUT/layers_error.log" ;;
    late)  # the temporal pass with its samples staged in shared memory and without (0.4's GPU
           # default against reading them per pixel), and the mountain-edge test per GPU option
      for st in on off; do
        CLOUDSKY_TEMPORAL_STAGING=$st $B/cloudsky-bench --time-only --presets high \
          --variant high_base=high,far_step_distance_m=10000000,march_segments=1 --resolutions 2560x1440,3840x2160 \
          --scenarios all --frames 20 --warmup 5 --warmup-ms 100 --json "$OUT/late_staging_$st.json" \
          2> "$OUT/late_staging_$st.log" || status=1
        tail -1 "$OUT/late_staging_$st.log"
      done
      for option in CLOUDSKY_TEMPORAL_STAGING=on CLOUDSKY_TEMPORAL_STAGING=off CLOUDSKY_MARCH_PARTS=off; do
        env "$option" $B/csk_gpu_tests --gtest_filter='Scene.FlyingPastAMountainEdgeLeavesNoHalo' \
          > "$OUT/late_edge_${option//[^A-Za-z0-9]/_}.log" 2>&1 || status=1
        echo "$option: $(grep -E 'flight past|OK \]|FAILED  \]' "$OUT/late_edge_${option//[^A-Za-z0-9]/_}.log" | tr '\n' ' ')"
      done ;;
    flight)  # the shipped flight over the default scene, headless, at 1440p (the sky pass recomputed every frame)
      for r in 2560x1440; do
        $B/cloudsky-sim --headless --width "${r%x*}" --height "${r#*x}" --flight default --frames 240 \
          --out "$OUT/flight_$r.png" --stats "$OUT/flight_$r.json" > "$OUT/flight_$r.log" 2>&1 || status=1
        grep -E "frame:|clouds|temporal|scene|sky|total" "$OUT/flight_$r.log"
      done ;;
    lighting)  # the lighting and the sky (0.3) at 1440p: every preset, and high with 0.2's lighting
      $B/cloudsky-bench --presets ultra,high,medium,low,paper \
        --variant high_0_2_lighting=high,scattering_octaves=1,ambient_model=1,ambient=1.2,aerial_perspective=1 \
        --variant high_one_octave=high,scattering_octaves=1 --variant high_no_aerial=high,aerial_perspective=1 \
        --resolutions 2560x1440 --scenarios cumulus_ground,sunset_above,empty_sky,paper_view_20 --frames 30 --warmup 5 \
        --json "$OUT/lighting_gpu.json" 2> "$OUT/lighting_gpu.log" || status=1
      tail -3 "$OUT/lighting_gpu.log" ;;
  esac
done
tar czf "$RESULTS/gpu_results.tgz" -C "$OUT" .
exit $status
