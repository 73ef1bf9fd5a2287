# Sourced by the cross builds (.ci/build-windows.sh, .ci/build-aarch64.sh) once they have set
# $target (the Rust target triple) and their own environment: reads their argument (`lib`, or
# `all`, the default) into $what and its cargo selection into $select, installs what is missing
# (.ci/install-system.sh), and defines `cross_cargo COMMAND ARGS...`: Debian's cargo COMMAND
# for $target into $cross_dir.
#
# rustup here has no standard library for these targets, so Debian's rustc (rustc-web, which
# knows them) compiles std from source (rust-web-src) with -Zbuild-std; RUSTC_BOOTSTRAP admits
# that flag on a stable compiler. The Debian tools are called by full path because rustup's
# cargo and rustc come first on PATH. The separate target directory (one subfolder per target)
# keeps the Linux build's artefacts valid.
what=${1:-all}
case "$what" in
  lib) select=(--lib) ;;
  all) select=(--lib --bin terrafmu) ;;
  *) echo "usage: $0 [lib|all]" >&2; exit 2 ;;
esac
bash .ci/install-system.sh
export RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1
cross_dir=${CARGO_TARGET_DIR:-target}/cross
cross_cargo() {
  nice -n "${NICE:-0}" /usr/bin/cargo "$1" --release --locked -p terrafmu "${@:2}" \
    --target "$target" -Zbuild-std=std,panic_unwind --target-dir "$cross_dir"
}
