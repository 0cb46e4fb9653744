# Each folder is one library (components/<name>/include/stance/<name>/...) or one program.
add_subdirectory(core)
add_subdirectory(lcp)
