#!/usr/bin/env bash
# Builds the C ABI (release) and installs it under PREFIX:
#   PREFIX/include/gic.h, gic.hpp
#   PREFIX/lib/libgic.so -> libgic.so.0 -> libgic.so.0.1.0 (soname libgic.so.0)
#   PREFIX/lib/libgic.a
#   PREFIX/lib/pkgconfig/gic.pc
#   PREFIX/lib/cmake/gic/gicConfig.cmake, gicConfigVersion.cmake
#     (imported targets gic::gic, shared, and gic::gic_static)
# The mechanism: cargo builds the gic-capi crate (lib gic_capi); this script
# copies its outputs under the names above and writes the package files.
#
#   capi/install.sh PREFIX
#
# Then: g++ -std=c++17 x.cpp $(pkg-config --cflags --libs gic)   (PKG_CONFIG_PATH=PREFIX/lib/pkgconfig)
#   or: find_package(gic CONFIG REQUIRED) ... target_link_libraries(x gic::gic)   (CMAKE_PREFIX_PATH=PREFIX)
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: $0 PREFIX" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
mkdir -p "$1"
prefix=$(cd "$1" && pwd)

version=$(sed -n 's/^version = "\(.*\)"/\1/p' "$here/Cargo.toml" | head -1)
major=${version%%.*}
# The C runtime the Rust standard library of the static archive needs
# (`cargo rustc --crate-type staticlib -- --print native-static-libs` on Linux).
static_libs="-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc"

target_dir=${CARGO_TARGET_DIR:-"$root/target"}
(cd "$root" && cargo build --release --locked -p gic-capi)
out="$target_dir/release"

mkdir -p "$prefix/include" "$prefix/lib/pkgconfig" "$prefix/lib/cmake/gic"
install -m 644 "$here/include/gic.h" "$here/include/gic.hpp" "$prefix/include/"
install -m 755 "$out/libgic_capi.so" "$prefix/lib/libgic.so.$version"
ln -sf "libgic.so.$version" "$prefix/lib/libgic.so.$major"
ln -sf "libgic.so.$major" "$prefix/lib/libgic.so"
install -m 644 "$out/libgic_capi.a" "$prefix/lib/libgic.a"

cat > "$prefix/lib/pkgconfig/gic.pc" <<EOF
prefix=$prefix
libdir=\${prefix}/lib
includedir=\${prefix}/include

Name: gic
Description: Geometric impedance control on SE(3) with a safety layer (C ABI)
Version: $version
Cflags: -I\${includedir}
Libs: -L\${libdir} -Wl,-rpath,\${libdir} -lgic
Libs.private: $static_libs
EOF

cat > "$prefix/lib/cmake/gic/gicConfig.cmake" <<EOF
# gic $version: imported targets gic::gic (shared, libgic.so.$major) and
# gic::gic_static (libgic.a with the C runtime it needs).
get_filename_component(_gic_prefix "\${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET gic::gic)
  add_library(gic::gic SHARED IMPORTED)
  set_target_properties(gic::gic PROPERTIES
    IMPORTED_LOCATION "\${_gic_prefix}/lib/libgic.so.$version"
    IMPORTED_SONAME "libgic.so.$major"
    INTERFACE_INCLUDE_DIRECTORIES "\${_gic_prefix}/include")
endif()
if(NOT TARGET gic::gic_static)
  add_library(gic::gic_static STATIC IMPORTED)
  set_target_properties(gic::gic_static PROPERTIES
    IMPORTED_LOCATION "\${_gic_prefix}/lib/libgic.a"
    INTERFACE_INCLUDE_DIRECTORIES "\${_gic_prefix}/include"
    INTERFACE_LINK_LIBRARIES "gcc_s;util;rt;pthread;m;dl")
endif()
set(gic_VERSION "$version")
unset(_gic_prefix)
EOF

minor=${version#*.}
minor=${minor%%.*}
cat > "$prefix/lib/cmake/gic/gicConfigVersion.cmake" <<EOF
# Compatible: not older than asked, the same major version (for 0.x the same minor).
set(PACKAGE_VERSION "$version")
set(PACKAGE_VERSION_COMPATIBLE FALSE)
set(PACKAGE_VERSION_EXACT FALSE)
if("\${PACKAGE_FIND_VERSION}" STREQUAL "")
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
elseif(NOT PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION
       AND "\${PACKAGE_FIND_VERSION_MAJOR}" STREQUAL "$major"
       AND ($major GREATER 0 OR "\${PACKAGE_FIND_VERSION_MINOR}" STREQUAL "$minor"))
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
if(PACKAGE_FIND_VERSION VERSION_EQUAL PACKAGE_VERSION)
  set(PACKAGE_VERSION_EXACT TRUE)
endif()
EOF

echo "gic $version installed under $prefix"
