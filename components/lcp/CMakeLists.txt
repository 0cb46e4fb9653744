# Lemke's algorithm: pure math, no I/O.
add_library(stance_lcp src/lemke.cpp src/low_rank_lemke.cpp)
target_include_directories(stance_lcp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_lcp PUBLIC stance_core)

# The plain-text LCP file format (for stance-solve and the tests).
add_library(stance_lcp_text src/lcp_text.cpp)
target_link_libraries(stance_lcp_text PUBLIC stance_lcp)
