#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, ASan + UBSan) and runs each for a given time, one at
# a time, single process. Nothing is written into the repository: the build goes to build-fuzz/,
# corpora, crashes and logs to $FUZZ_WORK (default /tmp/mfcalib-fuzz).
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]      (default 600 s, every target)
#   e.g. scripts/fuzz.sh 60 fuzz_pcd fuzz_ply
#
# A finding leaves WORK/artifacts/TARGET/crash-* (or leak-, timeout-, oom-); reproduce it with
#   build-fuzz/fuzz/TARGET WORK/artifacts/TARGET/crash-...
# Summary per target (seconds, executions, corpus size, findings): WORK/summary.tsv. Exits 1 when
# any target found something. Fuzzing is not part of CI (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-600}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(fuzz_pcd fuzz_ply fuzz_kitti_bin fuzz_camera fuzz_extrinsic fuzz_manifest fuzz_gltf
                                      fuzz_text_limits fuzz_rig)
command -v clang++ >/dev/null || { echo "fuzz.sh: needs clang (apt-get install clang)" >&2; exit 1; }
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
WORK=${FUZZ_WORK:-/tmp/mfcalib-fuzz}
JOBS=${JOBS:-2}

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMFCALIB_FUZZ=ON -DMFCALIB_BUILD_CALIB=OFF -DMFCALIB_BUILD_TESTS=OFF
fi
nice -n 10 cmake --build "$BUILD" --parallel "$JOBS" --target "${TARGETS[@]}" fuzz_make_seeds

mkdir -p "$WORK/seeds" "$WORK/logs"
rm -rf "$WORK/seeds"/*
"$BUILD/fuzz/fuzz_make_seeds" "$WORK/seeds"
# Every class of the hostile and bad-input corpora (tests/hardening/) seeds the target of its format:
# deep nesting, alias expansion, lying counts, path escapes, ... (docs/reliability.md).
seed_from_corpus() {  # TARGET_SEED_DIR GLOB...
  local dir="$1"; shift
  mkdir -p "$dir"
  for pattern in "$@"; do
    for f in tests/hardening/hostile/*/$pattern tests/hardening/corpus/*/$pattern; do
      [ -f "$f" ] && cp "$f" "$dir/$(basename "$(dirname "$f")")_$(basename "$f")"
    done
  done
  return 0
}
seed_from_corpus "$WORK/seeds/camera" 'camera.*'
seed_from_corpus "$WORK/seeds/extrinsic" 'initial.*'
seed_from_corpus "$WORK/seeds/manifest" capture.yaml
seed_from_corpus "$WORK/seeds/gltf" scene.glb scene.gltf
seed_from_corpus "$WORK/seeds/rig" '*.rig.yaml' rig.yaml
seed_from_corpus "$WORK/seeds/text_limits" 'camera.*' 'initial.*' capture.yaml config.yaml '*.rig.yaml'
cp "$WORK/seeds/camera"/* "$WORK/seeds/extrinsic"/* "$WORK/seeds/text_limits/" 2>/dev/null || true
seed_from_corpus "$WORK/seeds/pcd" '*.pcd'
seed_from_corpus "$WORK/seeds/ply" '*.ply'
seed_from_corpus "$WORK/seeds/kitti_bin" '*.bin'
[ -f "$WORK/summary.tsv" ] || printf 'target\tseconds\texecs\tcorpus\tfindings\tdate\n' > "$WORK/summary.tsv"

status=0
for t in "${TARGETS[@]}"; do
  seeds="$WORK/seeds/${t#fuzz_}"
  corpus="$WORK/corpus/$t"
  artifacts="$WORK/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  dict=()
  [ -f "fuzz/${t#fuzz_}.dict" ] && dict=("-dict=fuzz/${t#fuzz_}.dict")
  max_len=65536 timeout=10
  if [ "$t" = fuzz_gltf ]; then
    max_len=300000  # the hostile scenes (deep extras, texture bombs) are larger
    # A scene at the triangle budget (2^20) takes about 1 s to flatten and build in a Release build,
    # several under ASan on a shared machine: 30 s, and every timeout is replayed in Release.
    timeout=30
  fi
  echo "== $t: ${SECONDS_PER_TARGET} s (log $WORK/logs/$t.log)"
  start=$(date +%s)
  marker="$WORK/logs/$t.start"
  touch "$marker"
  # -timeout: one input taking 10 s (30 s for glTF) is a hang; -rss_limit_mb: an absurd declared size must be
  # refused, not allocated. Single process, lowest priority: the machine is shared. The nested
  # formats (camera, extrinsic, manifest, glTF, rig, text_limits) mutate structurally as well
  # (fuzz/structure_mutator.hpp).
  set +e
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} nice -n 19 "$BUILD/fuzz/$t" \
    -max_total_time="$SECONDS_PER_TARGET" -timeout="$timeout" -rss_limit_mb=2048 -max_len="$max_len" \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" "$corpus" "$seeds" \
    > "$WORK/logs/$t.log" 2>&1
  rc=$?
  set -e
  secs=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$WORK/logs/$t.log" | tail -1)
  findings=$(find "$artifacts" -type f -newer "$marker" | wc -l)  # this run's only
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$secs" "${execs:-?}" "$(ls "$corpus" | wc -l)" "$findings" \
    "$(date -u +%FT%TZ)" >> "$WORK/summary.tsv"
  echo "   $secs s, ${execs:-?} executions, $findings findings (exit $rc)"
  if [ "$rc" -ne 0 ] || [ "$findings" -ne 0 ]; then status=1; fi
done
column -t "$WORK/summary.tsv"
exit $status
