# Cross build for arm64 Linux on a Debian x86-64 host (scripts/test --cross arm64): Debian's
# g++-aarch64-linux-gnu against the multiarch arm64 -dev packages (headers in /usr/include,
# libraries and CMake configs in /usr/lib/aarch64-linux-gnu). Programs run under qemu-user with
# -L / : the multiarch arm64 libc lives in the host root; -L /usr/aarch64-linux-gnu would mix
# that toolchain's libc with the multiarch libraries and hang.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /)
# CMAKE_LIBRARY_ARCHITECTURE sends find_package and find_library to lib/aarch64-linux-gnu;
# headers (/usr/include) and header-only packages' configs (/usr/share) are the host's.
# pkg-config (FindOpenSSL asks it first) would give the host's x86-64 libraries: arm64's .pc files.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
