find_package(Catch2 REQUIRED)
include(Catch)

# Unit tests: one Catch2 executable from every tests/unit/*_test.cpp.
file(GLOB parvo_unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(parvo_tests unit/main.cpp ${parvo_unit_sources})
target_include_directories(parvo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
target_link_libraries(parvo_tests PRIVATE parvo::parvo Catch2::Catch2 fmt::fmt)
target_compile_definitions(parvo_tests PRIVATE
  PARVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PARVO_BINARY_DIR="${PROJECT_BINARY_DIR}")
catch_discover_tests(parvo_tests PROPERTIES ENVIRONMENT "PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")

# The summed-area table builder picks AVX-512, AVX2 or scalar kernels at run time: its tests
# run again on the kernels of a machine without AVX-512 and of one without AVX2.
foreach(path NO_AVX512 NO_SIMD)
  add_test(NAME sat_kernels.${path} COMMAND parvo_tests "[sat]")
  set_tests_properties(sat_kernels.${path} PROPERTIES
    ENVIRONMENT "PARVO_${path}=1;PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/sat_kernels.${path}")
endforeach()

# CLI and corpus tests run the installed layout, staged into the build tree first.
set(PARVO_STAGE ${PROJECT_BINARY_DIR}/stage)
add_test(NAME stage_install COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${PARVO_STAGE})
set_tests_properties(stage_install PROPERTIES FIXTURES_SETUP staged)

if(DEFINED ENV{PARVO_CORPUS})
  set(PARVO_CORPUS_DIR $ENV{PARVO_CORPUS})
else()
  get_filename_component(PARVO_CORPUS_DIR ${PROJECT_SOURCE_DIR}/../shared/corpus ABSOLUTE)
endif()

# Each script is one test; exit 77 means skipped (e.g. the corpus is absent), and says why.
file(GLOB parvo_script_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.sh)
foreach(script ${parvo_script_tests})
  get_filename_component(name ${script} NAME_WE)
  get_filename_component(kind ${script} DIRECTORY)
  get_filename_component(kind ${kind} NAME)
  add_test(NAME ${kind}.${name} COMMAND bash ${script})
  set_tests_properties(${kind}.${name} PROPERTIES
    FIXTURES_REQUIRED staged SKIP_RETURN_CODE 77 TIMEOUT 900
    ENVIRONMENT "PARVO_BIN=${PARVO_STAGE}/bin;PARVO_CORPUS=${PARVO_CORPUS_DIR};PARVO_SOURCE_DIR=${PROJECT_SOURCE_DIR};PARVO_STAGE=${PARVO_STAGE};PARVO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/${kind}.${name}")
endforeach()
