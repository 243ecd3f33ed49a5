cmake_minimum_required(VERSION 3.20)
project(parvo VERSION 0.1.0 DESCRIPTION "texture-processing toolkit" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(PARVO_TESTS "Build the tests" ON)
option(PARVO_BENCH "Build benchmark programs against peers (needs their -dev packages)" OFF)
option(PARVO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PARVO_OCIO "Colour spaces of OpenColorIO configs (libopencolorio-dev); OFF: the built-in linear, srgb, raw only" ON)
option(PARVO_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; implies the sanitizers)" OFF)
# Without OpenImageIO: no plugin (lib/oiio, which also holds OpenVDB), only the formats parvo reads
# and writes itself (OpenEXR, PNG, TIFF); other formats fail naming the format. Lean installs and
# the arm64 cross build (scripts/test --cross arm64) use it.
option(PARVO_OIIO "Build the OpenImageIO plugin (formats beyond OpenEXR, PNG and TIFF; OpenVDB)" ON)

# Noise, filters, tables, normals and encoded files give the same bits on every x86-64 and arm64
# build: no FMA contraction (GCC's default on arm64 is -ffp-contract=fast, which fuses a*b+c).
add_compile_options(-Wall -Wextra -ffp-contract=off)
# GCC 12 reports -Wrestrict inside libstdc++ for "literal" + std::string&& at -O3 (GCC bug
# 105329, a false positive fixed in GCC 13). The arm64 build turns it off so that its log shows
# real warnings only; the native build still shows the one in image.cpp (turning it off there
# would rebuild every object of every tree). -Wno-psabi: GCC's arm64 note that passing
# std::pair<double, double> changed in GCC 10.1, moot when one compiler builds everything.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-psabi)
  if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-restrict)
  endif()
endif()
if(PARVO_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(PARVO_SANITIZE ON)
endif()
if(PARVO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(PARVO_SANITIZE=1)  # code may ask; reports go to log files (scripts/test)
endif()

include(GNUInstallDirs)
if(PARVO_OIIO)
  find_package(OpenImageIO CONFIG REQUIRED)
endif()
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

add_subdirectory(lib)
add_subdirectory(cli)

# Every folder under apps/ is one tool.
file(GLOB parvo_app_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*)
foreach(dir ${parvo_app_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

file(GLOB parvo_man_pages CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/man/man1/*.1)
install(FILES ${parvo_man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

if(PARVO_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PARVO_BENCH)
  add_subdirectory(bench)
endif()
if(PARVO_FUZZ)
  add_subdirectory(fuzz)
endif()
