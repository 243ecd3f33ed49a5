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

# Noise and filters must give the same bits on every x86-64 build: no FMA contraction.
add_compile_options(-Wall -Wextra -ffp-contract=off)
if(PARVO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(PARVO_SANITIZE=1)  # io keeps stderr visible for sanitizer reports
endif()

include(GNUInstallDirs)
find_package(OpenImageIO CONFIG REQUIRED)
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
