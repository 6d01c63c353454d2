#!/usr/bin/env bash
# Fuzz every target (or those named) for SECONDS each, then merge what adds coverage into the
# checked-in corpus fuzz/corpus/<target>/ (which the stable tests replay). A crash leaves its
# input in fuzz/artifacts/<target>/: fix it, then copy the input into fuzz/regressions/<target>/.
#   scripts/fuzz.sh SECONDS [TARGET...]
#   FUZZ_SANITIZER=none FUZZ_TIMEOUT=5 scripts/fuzz.sh SECONDS texture_file matcap_file
# AddressSanitizer and a 1 s timeout by default. The file targets run without the sanitizer
# (the image decoders run 15× slower under it) and with a 5 s timeout: a file within the
# texture bounds may take up to 4 s to decode here (a 16384² PNG; a 1 KB JPEG declaring
# 10194×8452 pixels, 2 s), which is the bounds' cost, not a hang (docs/reliability.md).
# Needs the nightly toolchain (rustup toolchain install nightly) and cargo-fuzz
# (cargo install cargo-fuzz). Limits as docs/reliability.md states them.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/fuzz.sh SECONDS [TARGET...]}
shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(recipe_json painting_json texture_file matcap_file mesh_file)
sanitizer=${FUZZ_SANITIZER:-address}
# A build directory per sanitizer: runs with either can go on side by side.
build=(-s "$sanitizer" --target-dir "fuzz/target/$sanitizer")
found=$(mktemp -d)
trap 'rm -rf "$found"' EXIT
for target in "${targets[@]}"; do
  mkdir -p "$found/$target"
  cargo +nightly fuzz run "${build[@]}" "$target" "$found/$target" "fuzz/corpus/$target" -- \
    -max_total_time="$seconds" -timeout="${FUZZ_TIMEOUT:-1}" -rss_limit_mb=1024 -malloc_limit_mb=1024 -print_final_stats=1
  cargo +nightly fuzz run "${build[@]}" "$target" "fuzz/corpus/$target" "$found/$target" -- -merge=1
done
