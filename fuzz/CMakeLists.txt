# libFuzzer harnesses (clang only; configured by scripts/fuzz with -DPARVO_FUZZ=ON, which also
# builds the library with -fsanitize=fuzzer-no-link,address,undefined).
function(parvo_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
parvo_fuzzer(fuzz_read_image parvo::parvo)
foreach(tool mkmip mksat mknormal texrender obj scene)
  parvo_fuzzer(fuzz_${tool} parvo::parvo)
endforeach()
parvo_fuzzer(fuzz_options parvo_cli)
# Writes the generated part of the seed corpus (small images made by parvo itself).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE parvo::parvo)
