#!/usr/bin/env bash
# Installs everything ndtloc needs to build, test and benchmark on Debian 12.
# Idempotent: packages already present are left as they are.
#   scripts/install-deps.sh           build + tests + benchmarks
#   scripts/install-deps.sh --peers   also PCL, for the optional peer benchmarks (large)
#   scripts/install-deps.sh --fuzz    also clang, for the libFuzzer harnesses (scripts/fuzz.sh)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libtbb-dev libnanoflann-dev   # core: math, threads, kd-tree
  liblzf-dev                                  # io: LZF, the codec of PCD binary_compressed
  libpcap-dev                                 # io: pcap and pcapng captures
  libbz2-dev liblz4-dev libzstd-dev           # io: ROS 1 bag chunks (bz2, lz4), MCAP chunks (zstd, lz4)
  libsqlite3-dev                              # io: rosbag2's sqlite3 storage
  libyaml-cpp-dev                             # drivers: Velodyne calibration files (ROS/nebula YAML)
  libtinyxml2-dev                             # io: URDF robot descriptions (the parser urdfdom uses)
  nlohmann-json3-dev                          # drivers: Ouster sensor metadata (JSON)
  libcli11-dev                                # tools: command line parsing
  libgeographiclib-dev                        # runtime: GNSS fixes to UTM / local ENU (navsat_transform)
  libboost-dev                                # viewer: HTTP + WebSocket on one port (Boost.Beast, header-only)
  libfastrtps-dev libfastcdr-dev fastddsgen   # transport: Fast DDS, its CDR, the IDL code generator
  cyclonedds-dev cyclonedds-tools openssl     # tests: an independent DDS peer (idlc), certificates
  libgtest-dev libbenchmark-dev               # tests/, bench/
  chromium                                    # tests: the viewer's page loaded in a headless browser
)
if [[ "${1:-}" == "--peers" ]]; then
  packages+=(libpcl-dev)
fi
if [[ "${1:-}" == "--fuzz" ]]; then
  packages+=(clang libclang-rt-14-dev)  # Debian 12: clang 14; libFuzzer and the sanitizers are in the runtime (only recommended)
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Independent peers the tests check our files against (Foxglove's MCAP reader), pinned by
# tests/js/package-lock.json; where there is no Node.js those tests skip.
js="$(dirname "$0")/../tests/js"
if command -v npm >/dev/null 2>&1 && [[ ! -d "$js/node_modules/@mcap/core" ]]; then
  echo "install-deps: npm ci in tests/js"
  npm ci --prefix "$js" --no-audit --no-fund --loglevel=error >/dev/null || echo "install-deps: npm ci failed; the MCAP peer test will skip"
fi
