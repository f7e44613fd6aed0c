# Fuzz targets (tests/fuzz/README.md). Each fuzz_<target>.cpp defines LLVMFuzzerTestOneInput.
# Ordinary build: each is linked with replay_main.cpp into tests/fuzz_replay_<target>, and
# ctest (label "fuzz") runs it on the committed seeds (corpus/<target>) and the inputs of past
# findings (regressions/<target>). With -DAPVT_FUZZ=ON and clang (scripts/fuzz.sh, its own
# build folder), the whole tree is built with ASan + UBSan and libFuzzer's coverage, and each
# target is also a libFuzzer program bin/fuzz_<target>.
set(APVT_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The log reader is compiled in rather than linked as apvt_replay, which would bring the
# publishers and the experiment layer into the fuzz build for nothing (CI builds it).
add_library(apvt_fuzz_support STATIC harness.cpp ${CMAKE_SOURCE_DIR}/replay/log.cpp)
target_include_directories(apvt_fuzz_support PUBLIC ${APVT_FUZZ_DIR} ${CMAKE_SOURCE_DIR}/replay)
target_link_libraries(apvt_fuzz_support PUBLIC apvt_node_lib apvt_api)
target_compile_definitions(apvt_fuzz_support PRIVATE APVT_FUZZ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(make_corpus make_corpus.cpp)
target_link_libraries(make_corpus PRIVATE apvt_fuzz_support)
set_target_properties(make_corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

set(APVT_FUZZ_TARGETS)
function(apvt_fuzz_target name)
  set(src ${APVT_FUZZ_DIR}/fuzz_${name}.cpp)
  add_executable(fuzz_replay_${name} ${src} ${APVT_FUZZ_DIR}/replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${ARGN} apvt_fuzz_support)
  set_target_properties(fuzz_replay_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set(inputs ${APVT_FUZZ_DIR}/corpus/${name})
  if(EXISTS ${APVT_FUZZ_DIR}/regressions/${name})
    list(APPEND inputs ${APVT_FUZZ_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay_${name} ${inputs})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS "fuzz;unit" TIMEOUT 120)
  if(APVT_FUZZ)
    add_executable(fuzz_${name} ${src})
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN} apvt_fuzz_support)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(APVT_FUZZ_TARGETS ${APVT_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
  endif()
endfunction()

apvt_fuzz_target(rinex_obs apvt_formats)
apvt_fuzz_target(rinex_nav apvt_formats)
apvt_fuzz_target(rinex_met apvt_formats)
apvt_fuzz_target(sp3 apvt_formats)
apvt_fuzz_target(ini apvt_api)
apvt_fuzz_target(lcm_ephemeris)
apvt_fuzz_target(lcm_iono)
apvt_fuzz_target(lcm_obs)
apvt_fuzz_target(lcm_baro)
apvt_fuzz_target(solve apvt_api)
if(APVT_FUZZ)
  add_custom_target(fuzz_all DEPENDS ${APVT_FUZZ_TARGETS})
endif()
