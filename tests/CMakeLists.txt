find_package(Catch2 REQUIRED)
find_package(TIFF REQUIRED)
include(Catch)

# Unit tests: one Catch2 executable from every tests/unit/*_test.cpp.
file(GLOB parvo_unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
# A build without OpenImageIO (PARVO_OIIO=OFF) leaves out the files that compare with OIIO or
# fabricate inputs through it, and the cases tagged [oiio] (they read or write a format through
# the plugin); both are listed as skipped by ctest (oiio_tests.absent) so the gap stays visible.
set(parvo_oiio_unit_files exr_write_test.cpp io_test.cpp tiff_read_test.cpp tiff_write_test.cpp tiles_oiio_test.cpp
  exr_tiled_codecs_test.cpp)
if(NOT PARVO_OIIO)
  foreach(f ${parvo_oiio_unit_files})
    list(REMOVE_ITEM parvo_unit_sources ${CMAKE_CURRENT_SOURCE_DIR}/unit/${f})
  endforeach()
endif()
add_executable(parvo_tests unit/main.cpp ${parvo_unit_sources})
# lib/io/src: unit tests of internal pieces (the PNG reader against OIIO's).
target_include_directories(parvo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit ${PROJECT_SOURCE_DIR}/lib/io/src)
# OIIO only to fabricate inputs parvo cannot write itself (signed TIFFs, deep EXRs); libtiff to
# write the TIFF variants the reader is checked on.
target_link_libraries(parvo_tests PRIVATE parvo::parvo parvo_cli Catch2::Catch2 fmt::fmt TIFF::TIFF
  $<$<BOOL:${PARVO_OIIO}>:OpenImageIO::OpenImageIO>)
target_compile_definitions(parvo_tests PRIVATE
  PARVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PARVO_BINARY_DIR="${PROJECT_BINARY_DIR}")

# The shared corpus (OpenEXR's test images), for the cases tagged [corpus] and the scripts:
# $PARVO_CORPUS when CMake runs, else ../shared/corpus beside the source tree.
if(DEFINED ENV{PARVO_CORPUS})
  set(PARVO_CORPUS_DIR $ENV{PARVO_CORPUS})
else()
  get_filename_component(PARVO_CORPUS_DIR ${PROJECT_SOURCE_DIR}/../shared/corpus ABSOLUTE)
endif()

# Every case is a test of its own, run in its own process. The cases tagged [corpus] read the
# corpus; without it they exit 77 (test::corpus_path, unit/main.cpp), which ctest reports as
# Skipped. Any other case exiting 77 fails. PARVO_CORPUS goes in ENVIRONMENT_MODIFICATION: a
# PROPERTIES value cannot hold a second variable (catch_discover_tests splits it at the ";").
set(parvo_not_oiio "")
if(NOT PARVO_OIIO)
  set(parvo_not_oiio "~[oiio]")
  add_test(NAME oiio_tests.absent COMMAND ${CMAKE_COMMAND} -E echo
    "skipped: built with PARVO_OIIO=OFF: unit files ${parvo_oiio_unit_files}, cases [oiio], CLI tests needing OIIO")
  set_tests_properties(oiio_tests.absent PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
endif()
foreach(cases IN ITEMS plain corpus)
  if(cases STREQUAL corpus)
    set(spec "[corpus]${parvo_not_oiio}")
    set(skip SKIP_RETURN_CODE 77)
  else()
    set(spec "~[corpus]${parvo_not_oiio}")
    set(skip "")
  endif()
  catch_discover_tests(parvo_tests TEST_SPEC "${spec}" TEST_LIST parvo_${cases}_cases
    PROPERTIES LABELS unit ${skip} ENVIRONMENT "PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp"
               ENVIRONMENT_MODIFICATION "PARVO_CORPUS=set:${PARVO_CORPUS_DIR}")
endforeach()

# The summed-area table builder picks AVX-512, AVX2 or scalar kernels at run time: its tests
# run again on the kernels of a machine without AVX-512 and of one without AVX2. (arm64 has
# no AVX-512 variant: only NO_SIMD there, which turns NEON off.)
set(parvo_simd_variants NO_SIMD)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(parvo_simd_variants NO_AVX512 NO_SIMD)
endif()
foreach(path ${parvo_simd_variants})
  add_test(NAME sat_kernels.${path} COMMAND parvo_tests "[sat]${parvo_not_oiio}")
  set_tests_properties(sat_kernels.${path} PROPERTIES LABELS unit
    ENVIRONMENT "PARVO_${path}=1;PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/sat_kernels.${path}")
endforeach()
# So does the resampler (AVX2 horizontal taps and half conversion, or scalar loops).
add_test(NAME pyramid_kernels.NO_SIMD COMMAND parvo_tests "[pyramid]${parvo_not_oiio}")
set_tests_properties(pyramid_kernels.NO_SIMD PROPERTIES LABELS unit
  ENVIRONMENT "PARVO_NO_SIMD=1;PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/pyramid_kernels.NO_SIMD")
# So do the noise kernels, solid sums and colour ramps (AVX-512, AVX2 or baseline; the known-
# answer fingerprints pin each) and the fused 3×3 normal rows (checked against the generic loop).
foreach(path ${parvo_simd_variants})
  add_test(NAME solid_kernels.${path} COMMAND parvo_tests
    "[noise]${parvo_not_oiio},[solid]${parvo_not_oiio},[ramp]${parvo_not_oiio},[normal_kernels]${parvo_not_oiio}")
  set_tests_properties(solid_kernels.${path} PROPERTIES LABELS unit
    ENVIRONMENT "PARVO_${path}=1;PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/solid_kernels.${path}")
endforeach()

# The fingerprints (known answers for the same bits on every build) hold on the scalar loops too.
add_test(NAME fingerprint_kernels.NO_SIMD COMMAND parvo_tests "[fingerprint]")
set_tests_properties(fingerprint_kernels.NO_SIMD PROPERTIES LABELS unit
  ENVIRONMENT "PARVO_NO_SIMD=1;PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/fingerprint_kernels.NO_SIMD")

# CLI and corpus tests run the installed layout, staged into the build tree first.
set(PARVO_STAGE ${PROJECT_BINARY_DIR}/stage)
add_test(NAME stage_install COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${PARVO_STAGE})
set_tests_properties(stage_install PROPERTIES FIXTURES_SETUP staged)

# A cross build (scripts/cross-arm64) runs its programs under CMAKE_CROSSCOMPILING_EMULATOR:
# ctest does that for the Catch2 cases; the scripts call tools by path, so they get wrappers
# that run the staged tools (and the test helpers) under the emulator.
set(parvo_tool_bin ${PARVO_STAGE}/bin)
set(parvo_helper_bin ${CMAKE_CURRENT_BINARY_DIR}/tools)
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " parvo_emulator)
  set(parvo_tool_bin ${PROJECT_BINARY_DIR}/emulated/bin)
  set(parvo_helper_bin ${PROJECT_BINARY_DIR}/emulated/tools)
  foreach(dir ${parvo_app_dirs})
    get_filename_component(tool ${dir} NAME)
    file(CONFIGURE OUTPUT ${parvo_tool_bin}/${tool}
      CONTENT "#!/bin/sh\nexec ${parvo_emulator} \"${PARVO_STAGE}/bin/${tool}\" \"$@\"\n")
  endforeach()
  foreach(tool parvo-read-check)
    file(CONFIGURE OUTPUT ${parvo_helper_bin}/${tool}
      CONTENT "#!/bin/sh\nexec ${parvo_emulator} \"${CMAKE_CURRENT_BINARY_DIR}/tools/${tool}\" \"$@\"\n")
  endforeach()
  file(GLOB parvo_wrappers ${parvo_tool_bin}/* ${parvo_helper_bin}/*)
  file(CHMOD ${parvo_wrappers} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
    WORLD_READ WORLD_EXECUTE)
endif()

# Sanitized builds run 2-3x slower: the scripts' per-run limits (PARVO_TIME_SCALE) and ctest's
# scale with them.
set(parvo_time_scale 1)
if(PARVO_SANITIZE)
  set(parvo_time_scale 3)
endif()
if(CMAKE_CROSSCOMPILING_EMULATOR)  # qemu-user runs parvo 5-20x slower than the host
  set(parvo_time_scale 10)
endif()
math(EXPR parvo_script_timeout "900 * ${parvo_time_scale}")
math(EXPR parvo_corpus_timeout "2400 * ${parvo_time_scale}")

# Each script is one test, labelled with its folder (ctest -L cli, -L corpus; the Catch2 cases
# and kernel groups are -L unit); exit 77 means skipped (e.g. the corpus is absent), and says why.
file(GLOB parvo_script_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.sh)
foreach(script ${parvo_script_tests})
  get_filename_component(name ${script} NAME_WE)
  get_filename_component(kind ${script} DIRECTORY)
  get_filename_component(kind ${kind} NAME)
  add_test(NAME ${kind}.${name} COMMAND bash ${script})
  set_tests_properties(${kind}.${name} PROPERTIES
    FIXTURES_REQUIRED staged SKIP_RETURN_CODE 77 LABELS ${kind} TIMEOUT ${parvo_script_timeout}
    ENVIRONMENT "PARVO_TIME_SCALE=${parvo_time_scale};PARVO_BIN=${parvo_tool_bin};PARVO_TEST_BIN=${parvo_helper_bin};PARVO_CORPUS=${PARVO_CORPUS_DIR};PARVO_SOURCE_DIR=${PROJECT_SOURCE_DIR};PARVO_STAGE=${PARVO_STAGE};PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/${kind}.${name}")
endforeach()

# Test helpers: built for the script tests, never installed.
add_executable(parvo-read-check tools/parvo-read-check.cpp)
target_link_libraries(parvo-read-check PRIVATE parvo_cli)
set_target_properties(parvo-read-check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tools)
if(PARVO_OIIO)
  # TextureSystem's view of two texture files' levels (the OCIO comparison with maketx).
  add_executable(parvo-texsys-diff tools/parvo-texsys-diff.cpp)
  target_link_libraries(parvo-texsys-diff PRIVATE OpenImageIO::OpenImageIO)
  # OIIO's TextureSystem reading a texture, as renderers do (maketx_compare.sh).
  add_executable(parvo-texsys tools/parvo-texsys.cpp)
  target_link_libraries(parvo-texsys PRIVATE OpenImageIO::OpenImageIO)
  set_target_properties(parvo-texsys-diff parvo-texsys PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tools)
endif()
# 186 files x 4 tools, each a process loading ~260 shared libraries: ~150 s on 2 idle cores,
# much more on a shared machine.
set_tests_properties(corpus.damaged_corpus PROPERTIES TIMEOUT ${parvo_corpus_timeout})

# Inputs the fuzzers found (tests/fuzz/HARNESS/*) replay through the same harness in every build,
# without libFuzzer (fuzz/replay_main.cpp).
file(GLOB parvo_fuzz_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*)
foreach(dir ${parvo_fuzz_dirs})
  get_filename_component(harness ${dir} NAME)
  file(GLOB inputs CONFIGURE_DEPENDS ${dir}/*)
  add_executable(replay_${harness} ${PROJECT_SOURCE_DIR}/fuzz/${harness}.cpp ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_link_libraries(replay_${harness} PRIVATE parvo_cli)
  set_target_properties(replay_${harness} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tools)
  add_test(NAME fuzz_regressions.${harness} COMMAND replay_${harness} ${inputs})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/layers/layers.cmake)
