#!/usr/bin/env bash
# Builds vbm and installs the C/Fortran interface under PREFIX (default /usr/local):
#   PREFIX/lib/libvbm.so.VERSION (soname libvbm.so.MAJOR, both linked), PREFIX/lib/libvbm.a, PREFIX/include/vbm.h, PREFIX/include/vbm.f90,
#   PREFIX/lib/pkgconfig/vbm.pc, PREFIX/lib/cmake/vbm/vbmConfig{,Version}.cmake
# Then:  cc host.c $(pkg-config --cflags --libs vbm)
#   or, in CMake:  find_package(vbm 0.3 REQUIRED)  target_link_libraries(host vbm::vbm)
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=${1:-/usr/local}
cargo build --release -p vbm --lib
version=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
install -d "$prefix/lib/pkgconfig" "$prefix/lib/cmake/vbm" "$prefix/include"
major=${version%%.*}
install -m 0755 target/release/libvbm.so "$prefix/lib/libvbm.so.$version"
ln -sf "libvbm.so.$version" "$prefix/lib/libvbm.so.$major"
ln -sf "libvbm.so.$major" "$prefix/lib/libvbm.so"
install -m 0644 target/release/libvbm.a "$prefix/lib/"
install -m 0644 include/vbm.h include/vbm.f90 "$prefix/include/"
sed "s|@PREFIX@|$prefix|" packaging/vbm.pc.in > "$prefix/lib/pkgconfig/vbm.pc"
for f in vbmConfig vbmConfigVersion; do
  sed -e "s|@VERSION@|$version|g" -e "s|@MAJOR@|$major|g" "packaging/$f.cmake.in" > "$prefix/lib/cmake/vbm/$f.cmake"
done
echo "installed vbm into $prefix (pkg-config: PKG_CONFIG_PATH=$prefix/lib/pkgconfig)"
