# The installed library is usable: a tiny program built with find_package(parvo) and with
# pkg-config against the staged install, run on a real image.
. "$(dirname "$0")/../lib/common.sh"
: "${PARVO_STAGE:?}"
mkdir -p "$T/src"
cat >"$T/src/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.20)
project(consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(parvo CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE parvo::parvo)
CM
cat >"$T/src/main.cpp" <<'CPP'
#include <parvo/pyramid.h>
#include <parvo/io.h>
#include <cstdio>
int main(int argc, char** argv) {
    parvo::Pyramid p = parvo::build_mip(parvo::read_image(argv[1]));
    std::printf("%zu\n", p.levels.size());
    return p.levels.size() == 4 ? 0 : 1;
}
CPP
oiiotool --pattern constant:color=0.5 8x8 3 -d uint8 -o "$T/in.png"
if cmake -S "$T/src" -B "$T/build" -G Ninja -DCMAKE_PREFIX_PATH="$PARVO_STAGE" -DCMAKE_BUILD_TYPE=Release >"$T/cmake.log" 2>&1 &&
   cmake --build "$T/build" >>"$T/cmake.log" 2>&1; then ok; else fail "find_package(parvo) build: $(tail -20 "$T/cmake.log")"; fi
expect_status 0 "$T/build/consumer" "$T/in.png"
PKG_CONFIG_PATH="$PARVO_STAGE/lib/pkgconfig" pkg-config --cflags --libs parvo >"$T/pc" 2>&1 && grep -q -- "-lparvo" "$T/pc" && ok || fail "pkg-config: $(cat "$T/pc")"
for page in "$PARVO_STAGE"/share/man/man1/*.1; do
  [ -e "$page" ] || { fail "no man pages installed"; break; }
  out=$(mandoc -Tlint -Wwarning "$page" 2>&1) && [ -z "$out" ] && ok || fail "mandoc -Tlint $(basename "$page"): $out"
done
finish
