# Shared set-up for scripts/demo and scripts/test: installs the Debian
# packages that are missing, configures and builds (Release, -Werror).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${PGLOC_BUILD_DIR:-$ROOT/build}"
PACKAGES=(cmake g++ make libceres-dev libeigen3-dev libsuitesparse-dev
          libgoogle-glog-dev libgflags-dev libgeographiclib-dev libgtest-dev
          libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
          libopencv-features2d-dev libopencv-calib3d-dev
          libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
          python3 python3-matplotlib)

# took STAGE: prints the seconds since the last call (or the script's start),
# so that a CI log shows where its time goes.
stage_t0=$SECONDS
took() {
  echo "-- $1: $((SECONDS - stage_t0)) s"
  stage_t0=$SECONDS
}

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "== installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
  fi
}

build() {
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j"$(nproc)"
}

# One instrumented build serves both scripts/sanitize (the whole test suite
# under ASan + UBSan) and scripts/fuzz (the libFuzzer targets): clang++, the
# sanitizers everywhere, libFuzzer's coverage instrumentation in the libraries
# (tests/fuzz/CMakeLists.txt), line tables only for the stack traces. Built
# once instead of twice (g++ ASan + clang fuzz), that took CI from 44 min to
# the figure in the README. Both scripts configure it identically, so the
# second configure is a no-op. Its tests link one executable per module
# (tests/CMakeLists.txt, PGLOC_TESTS_PER_MODULE): 19 ASan links instead of 94.
SAN_BUILD="${PGLOC_SANITIZE_BUILD_DIR:-$ROOT/build-san}"
# Linked with lld (Debian's lld, LLVM's linker) instead of GNU ld: the 30
# instrumented executables (19 test modules, pgloc, 10 fuzz targets) each
# carry the sanitizer runtimes and line tables; lld links them in a half to
# a fifth of the CPU time (user+sys: pgloc 0.7 s against 3.0 s,
# csv_table_fuzz 0.30 against 0.62, odometry_tests 0.28 against 0.69). The
# checks are the compiler's, not the linker's.
SAN_PACKAGES=(clang libclang-rt-dev lld)
configure_instrumented() {
  cmake -S "$ROOT" -B "$SAN_BUILD" -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined -fuse-ld=lld" \
    -DPGLOC_FUZZ=ON -DBUILD_TESTING=ON -DPGLOC_TESTS_PER_MODULE=ON \
    -DPGLOC_WERROR="${PGLOC_SAN_WERROR:-OFF}" "$@" >/dev/null
}
