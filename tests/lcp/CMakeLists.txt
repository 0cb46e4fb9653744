stance_add_test(lemke_test SOURCES lemke_test.cpp LIBS stance_lcp stance_test_alloc)
