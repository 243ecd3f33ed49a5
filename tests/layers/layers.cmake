# Layering (docs/architecture.md): a layer that includes a header of a layer it does not link
# must fail to compile. One probe per layer includes a header from above it; a control probe
# per layer includes its own and lower headers and must build. The probes are built only by
# the test (EXCLUDE_FROM_ALL).
set(parvo_layer_probes
  "core:parvo/image.h:parvo/io.h"
  "io:parvo/io.h:parvo/pyramid.h"
  "ocio:parvo/ocio.h:parvo/io.h"
  "pyramid:parvo/pyramid.h:parvo/sat.h"
  "sat:parvo/sat.h:parvo/pyramid.h"
  "normal:parvo/normal.h:parvo/sat.h"
  "solid:parvo/solid.h:parvo/pyramid.h"
  "texfile:parvo/texfile.h:parvo/sample.h"
  "sample:parvo/sample.h:parvo/render.h"
  "render:parvo/render.h:parvo/scene_file.h"
  "scene:parvo/needs.h:parvo/report.h"
  "jobs:parvo/report.h:parvo_cli/cli.h")
set(parvo_probe_dir ${CMAKE_CURRENT_BINARY_DIR}/layer_probes)
set(parvo_probe_list "")
foreach(entry ${parvo_layer_probes})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 layer)
  list(GET parts 1 own)
  list(GET parts 2 above)
  file(WRITE ${parvo_probe_dir}/${layer}_ok.cpp "#include <${own}>\n")
  file(WRITE ${parvo_probe_dir}/${layer}_backedge.cpp "#include <${above}>\n")
  foreach(kind ok backedge)
    add_library(layer_probe_${layer}_${kind} OBJECT EXCLUDE_FROM_ALL ${parvo_probe_dir}/${layer}_${kind}.cpp)
    target_link_libraries(layer_probe_${layer}_${kind} PRIVATE parvo_${layer})
  endforeach()
  list(APPEND parvo_probe_list "${layer}:${above}")
endforeach()
add_test(NAME layers.backedge
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/probe.sh ${PROJECT_BINARY_DIR} ${parvo_probe_list})
add_test(NAME layers.no_json_below_scene COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/no_json.sh ${PROJECT_SOURCE_DIR})
add_test(NAME layers.no_cli_words_below_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/no_cli_words.sh ${PROJECT_SOURCE_DIR})
