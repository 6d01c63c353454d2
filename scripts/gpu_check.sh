#!/usr/bin/env bash
# The GPU path on a machine with a real GPU, in one short run (a few minutes): builds, checks
# the kernels against their CPU twins and the adaptive bound against the f64 reference at 512²,
# then prints the speed table of docs/speed.md with the adapter it ran on. Needs Rust (rustup)
# and a Vulkan (or, on Windows, DirectX 12) driver; `make test` is not needed first.
set -euo pipefail
cd "$(dirname "$0")/.."
export MATCAP_REQUIRE_GPU=1
cargo build --release -q -p matcap_core --features gpu,reference --example gpu_speed
echo "== agreement: the kernels against their CPU twins (128²), adaptive against the reference (512²)"
MATCAP_GPU_CHECK_SIZE=512 cargo test --release -q -p matcap_core --features gpu,reference --lib gpu:: \
  -- --nocapture 2>&1 | grep -E "GPU tests on|against the reference|test result|panicked|FAILED" | sort -u
cargo test --release -q -p matcap_core --features gpu,reference --test shaders
echo "== speed (median wall time of whole bakes, upload and read-back included)"
cargo run --release -q -p matcap_core --features gpu,reference --example gpu_speed -- "${1:-4096}"
