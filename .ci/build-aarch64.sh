#!/usr/bin/env bash
# Cross-builds the aarch64 (ARM64) Linux binaries from x86-64 Linux:
#   ${CARGO_TARGET_DIR:-target}/cross/aarch64-unknown-linux-gnu/release/libterrafmu.so       (packaged by fmu-build as aarch64-linux)
#   ${CARGO_TARGET_DIR:-target}/cross/aarch64-unknown-linux-gnu/release/terrafmu             (the master, for the qemu tests)
#   ${CARGO_TARGET_DIR:-target}/cross/aarch64-unknown-linux-gnu/release/terrafmu-unit-tests  (the library's unit tests, likewise)
# Usage: .ci/build-aarch64.sh [lib|all]   (default all; `lib` builds the shared library only)
#
# Debian's rustc builds std for the target (.ci/cross-cargo.sh says how); Debian's cross gcc
# links against the target's glibc (libc6-dev-arm64-cross) and compiles the C logger shim.
# Like linux64's, the library keeps its symbol table, and its GNU build ID is a hash of its
# contents: the same sources give the same bytes. Missing packages are installed by
# .ci/install-system.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CC_aarch64_unknown_linux_gnu=aarch64-linux-gnu-gcc AR_aarch64_unknown_linux_gnu=aarch64-linux-gnu-ar
source .ci/cross-cargo.sh
cross_cargo build "${select[@]}"
[ "$what" = all ] || exit 0
# The unit-test executable's name carries a hash: cargo's JSON messages tell it, and a hard
# link gives it the fixed name tests/aarch64/run.sh runs (its stem must start with
# `terrafmu`, which a unit test of src/fmi2/binary.rs checks).
tests=$(cross_cargo test --lib --no-run --message-format=json | python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["profile"]["test"] and m.get("executable"):
        print(m["executable"])')
ln -f "$tests" "$cross_dir/$target/release/terrafmu-unit-tests"
