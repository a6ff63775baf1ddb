#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the whole test suite twice: a Release build, then an
# AddressSanitizer + UndefinedBehaviorSanitizer build (tests labelled "slow" skipped there).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh

jobs=$(nproc)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs"
ctest --test-dir build --output-on-failure -j "$jobs"

# -O1 -g1 (line tables: what a sanitizer's stack trace needs) instead of -O2 -g: the build that took
# most of the CI run compiles in half the time (ndt_registration.cpp 45 -> 24 s, viewer_server.cpp
# 148 -> 78 s here), and ASan's own guidance is -O1.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNDTLOC_SANITIZE=ON -DNDTLOC_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
cmake --build build-asan -j "$jobs"
# new_delete_type_mismatch=0: Fast DDS 2.9.1 deletes its statistics writers through the base class
# with a sized delete of the wrong size (RTPSWriter::~RTPSWriter), inside the library.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE slow
