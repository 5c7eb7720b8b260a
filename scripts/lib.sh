# Sourced by scripts/setup, scripts/test and scripts/demo: the set-up steps they share. Each step
# is idempotent: installed packages are not reinstalled, a configured build/ is reused, ninja
# rebuilds only what changed. Run from the repository root.

rsoi_packages=(
  build-essential cmake ninja-build pkg-config ccache git
  libboost-dev libboost-filesystem-dev
  libeigen3-dev nlohmann-json3-dev libvalijson-dev libcli11-dev libspdlog-dev libfmt-dev
  cyclonedds-dev cyclonedds-tools
  libopencv-dev opencv-doc libpcl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liblz4-dev libzstd-dev zlib1g-dev libssl-dev
  graphviz clang-format clang-tidy libfuzzer-14-dev libclang-rt-14-dev
  libopenigtlink-dev openigtlink-examples
  iproute2 iptables libnetfilter-queue-dev
  chromium
)

# Installs the Debian packages that are missing (apt-get, with sudo unless root).
rsoi_install_packages() {
  local missing=() p
  for p in "${rsoi_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]} == 0)); then
    echo "$rsoi_script: all Debian packages present"
    return
  fi
  echo "$rsoi_script: installing ${missing[*]}"
  local sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# The Node packages of the independent interop checkers (tests/interop/node, run by ctest with
# RSOI_NODE_MODULES=build/node/node_modules): `npm ci` into build/node/ from the committed lockfile,
# run again only when package.json or package-lock.json changed since the last successful install
# (copies kept in build/node/.installed/). Needs node and npm (Node 20) and the npm registry;
# without them it says so and goes on (only those tests need the packages, and they fail).
rsoi_install_npm() {
  local src=tests/interop/node dst=build/node
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "$rsoi_script: node or npm not found: skipping the Node packages of $src (Node 20 needed)"
    return
  fi
  if [ -d "$dst/node_modules" ] && cmp -s "$src/package.json" "$dst/.installed/package.json" &&
    cmp -s "$src/package-lock.json" "$dst/.installed/package-lock.json"; then
    echo "$rsoi_script: all Node packages present ($dst/node_modules)"
    return
  fi
  echo "$rsoi_script: installing the Node packages of $src into $dst (npm ci)"
  mkdir -p "$dst"
  rm -rf "$dst/.installed"
  cp "$src/package.json" "$src/package-lock.json" "$dst/"
  # A failure (no network) does not stop the build or the demo: only the checkers need these.
  if ! (cd "$dst" && npm ci --no-audit --no-fund --loglevel=error >/dev/null); then
    echo "$rsoi_script: npm ci failed in $dst: the tests that run tests/interop/node will fail"
    return 0
  fi
  mkdir -p "$dst/.installed"
  cp "$src/package.json" "$src/package-lock.json" "$dst/.installed/"
}

# Parallel compile jobs: one per core, but no more than available memory allows — the heaviest
# translation units (PCL and OpenCV includes) peak at about 1 GiB each, so 1.5 GiB per job
# keeps a small machine out of swap. RSOI_JOBS overrides.
rsoi_jobs() {
  if [ -n "${RSOI_JOBS:-}" ]; then
    echo "$RSOI_JOBS"
    return
  fi
  local cores avail_kib by_memory
  cores=$(nproc)
  avail_kib=$(awk '/^MemAvailable:/ {print $2}' /proc/meminfo)
  by_memory=$((avail_kib / (1536 * 1024)))
  ((by_memory >= 1)) || by_memory=1
  echo $((by_memory < cores ? by_memory : cores))
}

# ccache when installed (it may have just been): the compiler launcher for cmake, and a base
# directory so that clones in other directories (CI, worktrees) share the cache.
rsoi_ccache() {
  rsoi_launcher=()
  command -v ccache >/dev/null || return 0
  rsoi_launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  # Sources compiled with a precompiled header are cached only with these (cmake/RsoiPrecompiledHeaders.cmake).
  export CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
}

# Configures build/ (Ninja, RelWithDebInfo, warnings as errors, ccache when present); extra
# arguments are cmake -D options, e.g. -DRSOI_BUILD_BENCHMARKS=ON.
rsoi_configure() {
  rsoi_ccache
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSOI_WERROR=ON "${rsoi_launcher[@]}" "$@"
}

rsoi_configured() { [ -f build/build.ninja ]; }

# Installs what is missing and configures build/ unless it already is: what scripts/test and
# scripts/demo do on a fresh clone.
rsoi_ensure_configured() {
  rsoi_install_packages
  rsoi_install_npm
  rsoi_configured || rsoi_configure
}

# Builds build/: everything, or what --target names.
rsoi_build() {
  rsoi_ccache
  cmake --build build -j "$(rsoi_jobs)" "$@"
}
