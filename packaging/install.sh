#!/usr/bin/env bash
# Builds vbm and installs the C/Fortran interface under PREFIX (default /usr/local):
#   PREFIX/lib/libvbm.so, PREFIX/lib/libvbm.a, PREFIX/include/vbm.h, PREFIX/include/vbm.f90,
#   PREFIX/lib/pkgconfig/vbm.pc
# Then:  cc host.c $(pkg-config --cflags --libs vbm)
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=${1:-/usr/local}
cargo build --release --lib
install -d "$prefix/lib/pkgconfig" "$prefix/include"
install -m 0755 target/release/libvbm.so "$prefix/lib/"
install -m 0644 target/release/libvbm.a "$prefix/lib/"
install -m 0644 include/vbm.h include/vbm.f90 "$prefix/include/"
sed "s|@PREFIX@|$prefix|" packaging/vbm.pc.in > "$prefix/lib/pkgconfig/vbm.pc"
echo "installed vbm into $prefix (pkg-config: PKG_CONFIG_PATH=$prefix/lib/pkgconfig)"
