# libFuzzer targets (STANCE_FUZZ=ON with clang; deploy/fuzz.sh builds and
# runs them), one per input path: the LCP reader + Lemke, contact JSON +
# Phase I + Phase II, the stand config, URDF import, and raw CDR bytes of
# each IDL type through its conversion. Seed corpora: tests/fuzz/corpus/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "STANCE_FUZZ needs clang: CXX=clang++-14 (deploy/fuzz.sh sets it)")
endif()
function(stance_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
stance_fuzz_target(fuzz_lcp_text stance_lcp_text)
stance_fuzz_target(fuzz_contact_json stance_contact_json)
stance_fuzz_target(fuzz_stand_config stance_config)
stance_fuzz_target(fuzz_urdf stance_model)
if(STANCE_WITH_DDS)
  stance_fuzz_target(fuzz_cdr stance_bus)
endif()
