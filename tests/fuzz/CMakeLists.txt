# Fuzz targets, one per parser (README.md). With FES_FUZZ=ON (the asan preset, clang) each
# is a libFuzzer binary (-fsanitize=fuzzer) and the parsing libraries get libFuzzer's
# coverage instrumentation; otherwise (gcc, preset ci) each is a plain replay executable
# (replay_main.cpp). Either way ctest replays the committed corpus (label fuzz-replay).
option(FES_FUZZ "Build the fuzz targets as libFuzzer binaries (clang only)" OFF)

set(FES_FUZZ_TARGETS setup_json pattern_json emg_csv session_recording sciencemode1_frames
    dds_samples)
set(fes_fuzz_libs_setup_json fescycle_engine)
set(fes_fuzz_libs_pattern_json fescycle_engine)
set(fes_fuzz_libs_emg_csv fescycle_engine)
set(fes_fuzz_libs_session_recording fescycle_engine)
set(fes_fuzz_libs_sciencemode1_frames fescycle_devices)
set(fes_fuzz_libs_dds_samples fescycle_dds)

if(FES_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FES_FUZZ=ON needs clang (libFuzzer); use the asan preset")
  endif()
  # edge coverage and comparison tracing in the code under test, not only in the targets
  foreach(lib fescycle_engine fescycle_devices fescycle_dds fescycle_dds_types)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

add_custom_target(fes_fuzz)  # every fuzz target (the asan build preset builds this)
foreach(name IN LISTS FES_FUZZ_TARGETS)
  set(target fuzz_${name})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(FES_FUZZ)
    add_executable(${target} ${target}.cpp)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    # -runs=0: every corpus file once, no mutation, nothing written to the corpus
    add_test(NAME fuzz_replay.${name} COMMAND ${target} -runs=0 ${corpus})
  else()
    add_executable(${target} ${target}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay.${name} COMMAND ${target} ${corpus})
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${fes_fuzz_libs_${name}} fes_warnings)
  set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS fuzz-replay TIMEOUT 120)
  add_dependencies(fes_fuzz ${target})
endforeach()

# The seed database of fuzz_session_recording, rebuilt by hand (make_recording_seed.cpp).
add_executable(fuzz_make_recording_seed EXCLUDE_FROM_ALL make_recording_seed.cpp)
target_link_libraries(fuzz_make_recording_seed PRIVATE fescycle_engine fes_warnings)
