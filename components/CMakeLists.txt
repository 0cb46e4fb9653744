# Each folder is one library (components/<name>/include/stance/<name>/...) or one program.
add_subdirectory(core)
add_subdirectory(lcp)
add_subdirectory(contact)

# Folders under construction by parallel work land here once they have a CMakeLists.txt
# (replaced by plain add_subdirectory lines when they are merged).
foreach(dir model estimator synthetic reference stand)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
