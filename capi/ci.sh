#!/usr/bin/env bash
# The C and C++ checks of the C ABI (issue 25), run by .ci/run after the Rust
# checks: the header is current, the fixture is the library's numbers,
# install.sh into a temporary prefix, the headers alone under strict C99 and
# C++17, the examples and the C tests (bit equality, hostile inputs under
# ASan+UBSan, the malloc count) built and run, the benchmark built, and a
# user's program outside the repository built through pkg-config and
# through find_package. Installs what it needs: cmake from PyPI (into a
# virtual environment), pkg-config from Debian's packages if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
strict_c=(-std=c99 -Wall -Wextra -Werror -pedantic)
strict_cxx=(-std=c++17 -Wall -Wextra -Werror -pedantic)
static_libs=(-lgcc_s -lutil -lrt -lpthread -lm -ldl)

# cbindgen (a dev build, ~50 s of CPU from cold) in its own target directory,
# alongside the release build of the ABI: two cargo processes keep both cores
# busy where one build's chain of crates would leave one idle.
echo "-- the committed header is cbindgen's output (capi/include/gic.h), checked in the background"
header_target=${CARGO_TARGET_DIR:-target}/capi-header
CARGO_TARGET_DIR="$header_target" cargo run -q -p gic-capi-header -- --check >"$tmp/header.log" 2>&1 &
header_pid=$!

echo "-- the C ABI's own unit tests, and its fixture is the library's numbers"
cargo test -q --release -p gic-capi --lib
cargo build -q --release -p gic-capi --examples
"${CARGO_TARGET_DIR:-target}/release/examples/capi_fixture" "$tmp/rust_fixture.txt" >/dev/null
cmp "$tmp/rust_fixture.txt" capi/tests/data/rust_fixture.txt ||
    { echo "capi/tests/data/rust_fixture.txt is stale: cargo run --release -p gic-capi --example capi_fixture" >&2; exit 1; }

wait "$header_pid" || { cat "$tmp/header.log" >&2; exit 1; }
cat "$tmp/header.log"

echo "-- tools: pkg-config, cmake"
if ! command -v pkg-config >/dev/null; then
    apt-get update -qq && apt-get install -y -qq pkgconf >/dev/null
fi
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install --quiet --disable-pip-version-check cmake
cmake="$tmp/venv/bin/cmake"
"$cmake" --version | head -1

echo "-- capi/install.sh into a fresh prefix"
prefix="$tmp/prefix"
bash capi/install.sh "$prefix" >/dev/null
for f in include/gic.h include/gic.hpp lib/libgic.so lib/libgic.so.0 lib/libgic.so.0.1.0 lib/libgic.a \
    lib/pkgconfig/gic.pc lib/cmake/gic/gicConfig.cmake lib/cmake/gic/gicConfigVersion.cmake; do
    test -e "$prefix/$f" || { echo "install.sh did not install $f" >&2; exit 1; }
done
readelf -d "$prefix/lib/libgic.so.0.1.0" | grep -q 'SONAME.*\[libgic\.so\.0\]' ||
    { echo "libgic.so has no soname libgic.so.0" >&2; exit 1; }
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
read -r -a gic_flags <<<"$(pkg-config --cflags --libs gic)"
inc="-I$prefix/include"
static=("$prefix/lib/libgic.a" "${static_libs[@]}")

echo "-- the headers alone: C99 and C++17, -Wall -Wextra -Werror -pedantic"
printf '#include <gic.h>\nint main(void) { return gic_version()[0] == 0; }\n' >"$tmp/h.c"
gcc "${strict_c[@]}" "$inc" "$tmp/h.c" -c -o "$tmp/h.o"
cp "$tmp/h.c" "$tmp/h.cpp"
g++ "${strict_cxx[@]}" "$inc" "$tmp/h.cpp" -c -o "$tmp/h.o"
printf '#include <gic.hpp>\nint main() { return gic::version()[0] == 0; }\n' >"$tmp/hpp.cpp"
g++ "${strict_cxx[@]}" "$inc" "$tmp/hpp.cpp" -c -o "$tmp/hpp.o"

echo "-- examples (each checks its own claims)"
gcc "${strict_c[@]}" capi/examples/loop.c "${gic_flags[@]}" -lm -o "$tmp/loop"
"$tmp/loop"
g++ "${strict_cxx[@]}" -pthread capi/examples/impedance_controller.cpp "${gic_flags[@]}" -o "$tmp/impedance"
"$tmp/impedance"
g++ "${strict_cxx[@]}" capi/examples/franka_callback.cpp "${gic_flags[@]}" -o "$tmp/franka"
"$tmp/franka" tests/data/panda.urdf

echo "-- C tests: bit equality, run-time changes, hostile inputs under ASan+UBSan, the malloc count"
gcc "${strict_c[@]}" capi/tests/fixture.c "${gic_flags[@]}" -o "$tmp/fixture"
"$tmp/fixture" capi/tests/data/rust_fixture.txt tests/data/panda.urdf
gcc "${strict_c[@]}" capi/tests/runtime.c "${gic_flags[@]}" -lm -o "$tmp/runtime"
"$tmp/runtime"
gcc "${strict_c[@]}" -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer \
    capi/tests/hostile.c "$inc" "${static[@]}" -o "$tmp/hostile"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 "$tmp/hostile" tests/data/panda.urdf
gcc -std=c99 -O2 -Wall -Wextra -Werror capi/tests/malloc_count.c "$inc" "${static[@]}" -o "$tmp/malloc_count"
"$tmp/malloc_count" tests/data/panda.urdf
gcc "${strict_c[@]}" -O2 capi/bench/step_bench.c "$inc" "${static[@]}" -o "$tmp/step_bench"

echo "-- a user's program outside the repository: pkg-config, then find_package(gic)"
user="$tmp/user"
mkdir -p "$user"
cp capi/tests/consumer/consumer.cpp capi/tests/consumer/CMakeLists.txt "$user/"
(cd "$user" && g++ -std=c++17 consumer.cpp $(pkg-config --cflags --libs gic) -o consumer_pc && ./consumer_pc)
(cd "$user" && "$cmake" -S . -B build -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null &&
    "$cmake" --build build >/dev/null && ./build/consumer)

echo "-- the README's C++ example, as written"
awk '/^```cpp/{f=1;next} /^```/{if(f){f=0;exit}} f' README.md >"$user/readme.cpp"
test -s "$user/readme.cpp"
g++ "${strict_cxx[@]}" "$user/readme.cpp" "${gic_flags[@]}" -o "$user/readme" && "$user/readme"
cd "$root"
