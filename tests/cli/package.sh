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
oiiotool --pattern constant:color=0.5 8x8 3 -d uint8 -o "$T/in.tif"
oiiotool --pattern constant:color=0.5 8x8 3 -d uint8 -o "$T/in.jpg"
if cmake -S "$T/src" -B "$T/build" -G Ninja -DCMAKE_PREFIX_PATH="$PARVO_STAGE" -DCMAKE_BUILD_TYPE=Release >"$T/cmake.log" 2>&1 &&
   cmake --build "$T/build" >>"$T/cmake.log" 2>&1; then ok; else fail "find_package(parvo) build: $(tail -20 "$T/cmake.log")"; fi
expect_status 0 "$T/build/consumer" "$T/in.png"
# OIIO lives in a plugin loaded on first use: an installed tool loads the installed plugin for a
# JPEG, and an OpenEXR-only, plain-PNG or plain-TIFF run loads neither it nor OIIO (that saves
# ~0.45 s per process).
[ -f "$PARVO_STAGE/lib/parvo/libparvo_oiio.so" ] && ok || fail "plugin not installed in lib/parvo"
LD_DEBUG=files "$PARVO_BIN/mkmip" -q "$T/in.jpg" -o "$T/in.exr" 2>"$T/ld.jpg" && ok || fail "mkmip jpg -> exr"
grep -q "fini: $PARVO_STAGE/lib/parvo/libparvo_oiio.so" "$T/ld.jpg" && ok || fail "the installed plugin was not the one loaded"
LD_DEBUG=files "$PARVO_BIN/mkmip" -q "$T/in.tif" -o "$T/tif.exr" 2>"$T/ld.tif" && ok || fail "mkmip tif -> exr"
! grep -q "libparvo_oiio\|libOpenImageIO" "$T/ld.tif" && ok || fail "a plain TIFF -> .exr run loaded OIIO"
LD_DEBUG=files "$PARVO_BIN/mkmip" -q "$T/in.exr" -o "$T/out.exr" 2>"$T/ld.exr" && ok || fail "mkmip exr -> exr"
! grep -q "libparvo_oiio\|libOpenImageIO" "$T/ld.exr" && ok || fail "an OpenEXR-only run loaded OIIO"
LD_DEBUG=files "$PARVO_BIN/mkmip" -q "$T/in.png" -o "$T/png.tx" 2>"$T/ld.png" && ok || fail "mkmip png -> tx"
! grep -q "libparvo_oiio\|libOpenImageIO" "$T/ld.png" && ok || fail "a plain PNG -> .tx run loaded OIIO"
PARVO_OIIO_PLUGIN="$T/nowhere.so" "$PARVO_BIN/mkmip" -q "$T/in.jpg" -o "$T/x.exr" 2>"$T/err"
[ $? = 1 ] && grep -q "libparvo_oiio.so not found" "$T/err" && ok || fail "missing plugin: $(cat "$T/err")"
PKG_CONFIG_PATH="$PARVO_STAGE/lib/pkgconfig" pkg-config --cflags --libs parvo >"$T/pc" 2>&1 && grep -q -- "-lparvo" "$T/pc" && ok || fail "pkg-config: $(cat "$T/pc")"
for page in "$PARVO_STAGE"/share/man/man1/*.1; do
  [ -e "$page" ] || { fail "no man pages installed"; break; }
  out=$(mandoc -Tlint -Wwarning "$page" 2>&1) && [ -z "$out" ] && ok || fail "mandoc -Tlint $(basename "$page"): $out"
done
finish
