#!/usr/bin/env bash
# The system libraries that the bpy module loads and that its headless Workbench renders
# need (EGL on Mesa's software OpenGL), and qemu-user with Debian's arm64 glibc, which run the
# arm64 build in tests/test_cross_check.py, and Mesa's Vulkan drivers with the loader, whose
# software adapter (lavapipe) runs the GPU tests. Installs only what is missing; a no-op
# otherwise.
set -euo pipefail
packages="libx11-6 libxrender1 libxfixes3 libxi6 libxkbcommon0 libsm6 libxext6 libxxf86vm1
libgl1 libegl1 libegl-mesa0 libgl1-mesa-dri libglx-mesa0
qemu-user libc6-arm64-cross libgcc-s1-arm64-cross
mesa-vulkan-drivers libvulkan1"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "installing system packages:$missing"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing
