#!/usr/bin/env bash
# Cross-builds the Windows x86-64 binaries from Linux:
#   ${CARGO_TARGET_DIR:-target}/cross/x86_64-pc-windows-gnu/release/terrafmu.dll   (packaged by fmu-build as win64)
#   ${CARGO_TARGET_DIR:-target}/cross/x86_64-pc-windows-gnu/release/terrafmu.exe   (the master, for the Wine tests)
# Usage: .ci/build-windows.sh [lib|all]   (default all; `lib` builds the DLL only)
#
# Debian's rustc builds std for the target (.ci/cross-cargo.sh says how); mingw-w64's gcc
# links. Missing packages are installed by .ci/install-system.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
target=x86_64-pc-windows-gnu
export CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc
# No link time stamp in the PE header: the same sources give the same DLL bytes, hence the
# same .fmu bytes. No symbol table (the exports are in the export directory): the DLL
# is stored uncompressed in every archive, and its symbols would be 30 % of it.
export CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS="-C link-arg=-Wl,--no-insert-timestamp -C strip=symbols"
source .ci/cross-cargo.sh
cross_cargo build "${select[@]}"
