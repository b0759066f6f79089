#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine (as root, or with sudo):
#   ./setup.sh demo   install what is missing, build (Release), run `subdiv demo`
#   ./setup.sh test   install what is missing, build (Release), run the whole test suite
# Under CI=true warnings are errors and the clang-format check runs before the tests.
set -euo pipefail
cd "$(dirname "$0")"
mode=${1:-demo}
case "$mode" in demo|test|build) ;; *) echo "usage: $0 demo|test|build" >&2; exit 2 ;; esac

packages=(cmake g++ make pkg-config libvulkan-dev mesa-vulkan-drivers glslang-tools libglm-dev
          libvulkan-volk-dev libgtest-dev libcli11-dev nlohmann-json3-dev
          vulkan-validationlayers libbenchmark-dev python3-numpy python3-scipy
          python3-meshio assimp-utils)  # the last two read our meshes in the tests
[ "${CI:-}" = true ] && packages+=(clang-format)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi

build=${SUBDIV_BUILD_DIR:-build}
werror=OFF
[ "${CI:-}" = true ] && werror=ON
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSUBDIV_WERROR=$werror >/dev/null
cmake --build "$build" -j"$(nproc)"

case "$mode" in
  demo)
    "$build/host/subdiv" demo ;;
  test)
    if [ "${CI:-}" = true ]; then
      echo "setup: clang-format check"
      git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format --dry-run --Werror
    fi
    ctest --test-dir "$build" --output-on-failure -j"$(nproc)" ;;
esac
