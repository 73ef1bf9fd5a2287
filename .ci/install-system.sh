#!/usr/bin/env bash
# Debian packages the tests and tools need:
#   fonts-dejavu-core  font for the PNG plots (loaded at run time)
#   libtbb12           ecospy's engine links it
#   binutils           nm, for the exported-symbol test
#   gcc                the C logger shim of our master (cc crate)
#   libclang-dev       bindgen, for building the fmi-sim tool
#   rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64
#                      the Windows cross build (.ci/build-windows.sh): a rustc that knows
#                      x86_64-pc-windows-gnu, std's source, the mingw-w64 linker
#   wine               runs the Windows binaries in tests/windows/run.sh
#   gcc-aarch64-linux-gnu libc6-dev-arm64-cross
#                      the aarch64 Linux cross build (.ci/build-aarch64.sh, same rustc and
#                      std source as above): the linker and the target's glibc
#   qemu-user          runs the aarch64 binaries in tests/aarch64/run.sh
# Installs the missing ones with apt-get as root (or through passwordless sudo); otherwise
# says in one line what to install and fails. Nothing missing: no apt-get, no output.
set -euo pipefail
packages=(fonts-dejavu-core libtbb12 binutils gcc libclang-dev
  rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine
  gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user)
if ! command -v dpkg-query >/dev/null; then
  echo "install-system: no dpkg-query (not Debian): make sure the equivalents of ${packages[*]} are installed" >&2
  exit 0
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]})) || exit 0
if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
  as_root=(sudo -n)
else
  echo "install-system: missing Debian packages ${missing[*]}: install them as root with 'apt-get install ${missing[*]}', then run this again" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
${as_root[@]+"${as_root[@]}"} apt-get update -qq
${as_root[@]+"${as_root[@]}"} apt-get install -y -qq --no-install-recommends "${missing[@]}"
