# Which library may use which (docs/architecture.md, "Layers"): the test reads
# the doc's table and fails when a library or program of components/ or
# simulator/ links, or includes the headers of, a library the table does not
# allow it (directly or through what it links).

# Every target of components/ and simulator/, one line each,
# "target|type|folder|stance targets it links|its sources" (lists ;-separated),
# written at configure time.
function(stance_collect_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    stance_collect_targets(${sub} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
stance_collect_targets(${PROJECT_SOURCE_DIR}/components targets)
stance_collect_targets(${PROJECT_SOURCE_DIR}/simulator more)
list(APPEND targets ${more})
set(graph "")
foreach(t IN LISTS targets)
  get_target_property(type ${t} TYPE)
  if(type STREQUAL "UTILITY")
    continue()
  endif()
  if(type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(libs ${t} INTERFACE_LINK_LIBRARIES)
  else()
    get_target_property(libs ${t} LINK_LIBRARIES)
  endif()
  get_target_property(dir ${t} SOURCE_DIR)
  file(RELATIVE_PATH dir ${PROJECT_SOURCE_DIR} ${dir})
  set(deps "")
  foreach(l IN LISTS libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
    if(l MATCHES "^stance_" OR l MATCHES "^stance::")
      list(APPEND deps ${l})
    endif()
  endforeach()
  set(sources "")
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(sources ${t} SOURCES)
  endif()
  string(APPEND graph "${t}|${type}|${dir}|${deps}|${sources}\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/link_graph.txt "${graph}")

add_test(NAME architecture.layers
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
                 --source ${PROJECT_SOURCE_DIR} --graph ${CMAKE_CURRENT_BINARY_DIR}/link_graph.txt
                 --doc ${PROJECT_SOURCE_DIR}/docs/architecture.md)
set_tests_properties(architecture.layers PROPERTIES TIMEOUT 60 LABELS architecture)

# No function of components/ or simulator/ over 120 lines (issue 20): each
# reads as its named steps (deploy/long-functions lists the longest).
add_test(NAME architecture.function_length
         COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/long-functions --check -n 120)
set_tests_properties(architecture.function_length PROPERTIES TIMEOUT 60 LABELS architecture)
