# Lemke's algorithm: pure math, no I/O.
add_library(stance_lcp src/lemke.cpp src/low_rank_lemke.cpp)
stance_library(stance_lcp lcp)
target_link_libraries(stance_lcp PUBLIC stance_core)

# The plain-text LCP file format (for stance-solve and the tests).
add_library(stance_lcp_text src/lcp_text.cpp)
stance_library(stance_lcp_text lcp)
target_link_libraries(stance_lcp_text PUBLIC stance_lcp)
