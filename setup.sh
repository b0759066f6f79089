#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine (as root, or with sudo):
#   ./setup.sh demo   install what is missing, build (Release), run `subdiv demo`
#   ./setup.sh test   install what is missing, build (Release), run the whole test suite
#   ./setup.sh sanitize   only the sanitizer build, the fuzzers and the sanitizer tests
# Under CI=true warnings are errors, the clang-format check runs before the tests, and `test`
# then also builds with ASan + UBSan and the libFuzzer harnesses (Clang) in build-sanitize,
# fuzzes each harness for SUBDIV_FUZZ_SECONDS (60) and runs the sanitizer test subset
# (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")"
mode=${1:-demo}
case "$mode" in demo|test|build|sanitize) ;; *) echo "usage: $0 demo|test|build|sanitize" >&2; exit 2 ;; esac

packages=(cmake g++ make pkg-config libvulkan-dev mesa-vulkan-drivers glslang-tools libglm-dev
          libvulkan-volk-dev libgtest-dev libcli11-dev nlohmann-json3-dev
          vulkan-validationlayers libbenchmark-dev python3-numpy python3-scipy
          python3-meshio assimp-utils)  # the last two read our meshes in the tests
[ "${CI:-}" = true ] && packages+=(clang-format)
# Clang and its sanitizer and libFuzzer runtimes, for the sanitizer build (docs/testing.md).
if [ "${CI:-}" = true ] || [ "$mode" = sanitize ]; then packages+=(clang libclang-rt-14-dev); fi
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

# The sanitizer build: Clang with ASan + UBSan (every report fatal) and the fuzzers; each fuzzer
# for a bounded time from its seed corpus, then the tests that do not need the largest jobs.
sanitizer_checks() {
  local dir=${SUBDIV_SANITIZE_BUILD_DIR:-build-sanitize}
  local flags="-O1 -gline-tables-only"
  echo "setup: sanitizer build in $dir"
  CC=clang CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
    -DSUBDIV_SANITIZE=ON -DSUBDIV_FUZZ=ON -DSUBDIV_WERROR=ON >/dev/null
  cmake --build "$dir" -j"$(nproc)"
  # The three fuzzers side by side (new inputs and any crash file go to a folder of each, not
  # into the committed corpus); any crash, hang or sanitizer report fails.
  local seconds=${SUBDIV_FUZZ_SECONDS:-60} name failed=0
  local -A work pid
  for name in spec points_file npy; do
    work[$name]=$(mktemp -d)
    local dict=()
    [ -f "tests/fuzz/$name.dict" ] && dict=(-dict="tests/fuzz/$name.dict")
    "$dir/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 "${dict[@]}" -artifact_prefix="${work[$name]}/" "${work[$name]}" \
      "tests/fuzz/corpus/$name" </dev/null >"${work[$name]}/log" 2>&1 &
    pid[$name]=$!
  done
  echo "setup: fuzzing spec, points_file and npy for $seconds s"
  for name in spec points_file npy; do
    if wait "${pid[$name]}"; then
      echo "setup: fuzz_$name: $(grep -E '^stat::number_of_executed_units' "${work[$name]}/log")"
      rm -rf "${work[$name]}"
    else
      tail -n 60 "${work[$name]}/log"
      echo "setup: fuzz_$name found a crash, a hang or a sanitizer report; see ${work[$name]}" >&2
      failed=1
    fi
  done
  [ "$failed" = 0 ] || return 1
  # The driver and the validation layer are not instrumented; preloaded, what their globals hold
  # stays reachable after the loader unloads them (tests/sanitize/lsan.supp).
  local lib=/usr/lib/$(gcc -print-multiarch)
  echo "setup: sanitizer tests"
  LD_PRELOAD="$lib/libvulkan_lvp.so $lib/libVkLayer_khronos_validation.so" \
    LSAN_OPTIONS="suppressions=$PWD/tests/sanitize/lsan.supp" \
    UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" -L "$sanitizer_tests" -E StreamedMemory
}
# What the sanitizer build runs (ctest labels: one per test file): the unit suites, the CLI, the
# GPU suites and the fuzz corpora; not the million-point and full-size jobs, the benchmarks, the
# install consumer, the shader-access comparisons (test_gpu_words), the repeats under other
# variables, nor the peak-memory test (ASan's allocator holds far more than the job). About 3
# minutes on 2 idle cores (docs/testing.md).
sanitizer_tests="^(fuzz|test_(spec|host_formats|host_inputs|plan|stream_plan|schemes|reference_ifs|reference_mask|device|gpu_ceilings|gpu_mask|gpu_ifs|gpu_stream|cli|cli_inputs|cli_stream))$"

if [ "$mode" != sanitize ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSUBDIV_WERROR=$werror >/dev/null
  cmake --build "$build" -j"$(nproc)"
fi

case "$mode" in
  build) ;;
  sanitize)
    sanitizer_checks ;;
  demo)
    "$build/host/subdiv" demo ;;
  test)
    if [ "${CI:-}" = true ]; then
      echo "setup: clang-format check"
      git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format --dry-run --Werror
    fi
    ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
    if [ "${CI:-}" = true ]; then sanitizer_checks; fi ;;
esac
