# The tests mirror the layers (docs/ARCHITECTURE.md): tests/<layer>/test_*.cpp is one cmocka
# program and one ctest, linked with that layer and what it needs. Tests named *_realdata read
# real recordings and carry the label "realdata": the USNO day the repository carries
# (tests/data/usno-2005-020) and, for ESBC and POTS, ../shared/data (path in APVT_DATA_DIR),
# which a clone lacks: those tests are skipped with a one-line reason (exit 77, ctest's
# "Skipped"), and are failures when APVT_REQUIRE_SHARED=1 (.ci/run). The others use only
# hand-made fixtures in tests/data (label "unit"). Shared helpers are in tests/support.
set(APVT_TEST_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/support)
set(APVT_TEST_ENV "APVT_DATA_DIR=${APVT_SHARED_DATA};APVT_FIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/data;APVT_BIN=${CMAKE_BINARY_DIR}/bin")

function(apvt_add_cmocka_test src)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${APVT_TEST_SUPPORT})
  target_link_libraries(${name} PRIVATE ${T_LIBS} ${CMOCKA_LIBRARIES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  set(labels ${T_LABELS})
  if(name MATCHES "_realdata$")
    list(APPEND labels realdata)
  elseif(NOT labels)
    set(labels unit)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" ENVIRONMENT "${APVT_TEST_ENV}"
    SKIP_RETURN_CODE 77)
endfunction()

# Every test_*.cpp of a layer's folder, linked with the given libraries.
function(apvt_layer_tests folder)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  foreach(src ${srcs})
    apvt_add_cmocka_test(${src} ${ARGN})
  endforeach()
endfunction()

apvt_layer_tests(gnss LIBS apvt_gnss apvt_formats apvt_experiment)
apvt_layer_tests(formats LIBS apvt_formats apvt_experiment)
apvt_layer_tests(aiding LIBS apvt_aiding apvt_solver apvt_formats apvt_experiment)
apvt_layer_tests(solver LIBS apvt_solver)
apvt_layer_tests(experiment LIBS apvt_experiment)

# Accuracy against RTKLIB on the real data sets: apvt-solve and rnx2rtkp run with equivalent
# options in the same script; fails when apvt is worse than RTKLIB by more than
# max(5 %, 0.1 m) on any axis or has lower availability (bench/compare_rtklib.sh).
# esbc-c6i (B3) is left out: rnx2rtkp cannot solve B3 alone, so there is nothing to hold
# apvt to there; the script still reports apvt's B3 figures.
foreach(ds usno esbc-c2i esbc-gps)
  add_test(NAME compare_rtklib_${ds}
    COMMAND bash ${CMAKE_SOURCE_DIR}/bench/compare_rtklib.sh --bin ${CMAKE_BINARY_DIR}/bin
            --data ${APVT_SHARED_DATA} --out ${CMAKE_BINARY_DIR}/compare/${ds} --only ${ds})
  set_tests_properties(compare_rtklib_${ds} PROPERTIES LABELS realdata TIMEOUT 600
    SKIP_RETURN_CODE 77)
endforeach()

# The C API (tests/api): the configuration keys, and a C consumer of libapvt
# (test_capi.c): compiled as C, including only <apvt/apvt.h>, linked against the shared
# library. Its fixture (real USNO epochs as C API structs, and apvt-solve's CSV of the same
# day) is written at test time.
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/api/test_config.cpp LIBS apvt_api)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/api/test_api_errors.cpp LIBS apvt_api)
set(APVT_CAPI_DIR ${CMAKE_BINARY_DIR}/tests/capi)
file(MAKE_DIRECTORY ${APVT_CAPI_DIR})
add_executable(make_capi_fixture api/make_capi_fixture.cpp)
target_link_libraries(make_capi_fixture PRIVATE apvt_sensors apvt_node_lib)
set_target_properties(make_capi_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_executable(test_capi api/test_capi.c)
set_source_files_properties(api/test_capi.c PROPERTIES LANGUAGE C)
target_include_directories(test_capi PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_capi PRIVATE apvt ${CMOCKA_LIBRARIES} m)
set_target_properties(test_capi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests
  C_STANDARD 99 C_EXTENSIONS OFF)
set(APVT_USNO ${CMAKE_CURRENT_SOURCE_DIR}/data/usno-2005-020)
add_test(NAME capi_fixture COMMAND make_capi_fixture ${APVT_USNO}/usno0200.05o.gz
  ${APVT_USNO}/brdc0200.05n.gz 120 ${APVT_CAPI_DIR}/usno.fixture)
add_test(NAME capi_fixture_solve COMMAND apvt-solve --obs ${APVT_USNO}/usno0200.05o.gz
  --nav ${APVT_USNO}/brdc0200.05n.gz --systems G --out ${APVT_CAPI_DIR}/usno_solve.csv --quiet)
set_tests_properties(capi_fixture capi_fixture_solve PROPERTIES FIXTURES_SETUP capi
  LABELS "realdata;capi")
add_test(NAME test_capi COMMAND test_capi)
set_tests_properties(test_capi PROPERTIES FIXTURES_REQUIRED capi LABELS "realdata;capi"
  ENVIRONMENT "APVT_CAPI_DIR=${APVT_CAPI_DIR}")

# The bus adapters. In-process tests over memq:// (the publishers' code path -> the node ->
# the test, one thread, deterministic) and unit tests of the publishers' sources; label "bus".
set(APVT_BUS_LIBS apvt_sensors apvt_node_lib apvt_lcmtypes_c)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/sensors/test_sensors.cpp
  LIBS ${APVT_BUS_LIBS} LABELS unit bus)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/node/test_bus_memq.cpp
  LIBS ${APVT_BUS_LIBS} LABELS realdata bus)
set_tests_properties(test_sensors test_bus_memq PROPERTIES TIMEOUT 60)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/node/test_lcm_decode.cpp
  LIBS apvt_lcmtypes_cpp Eigen3::Eigen LABELS unit bus)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/sensors/test_nmea.cpp LIBS apvt_nmea)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/sensors/test_gnss_sdr_bridge.cpp
  LIBS apvt_gnss_sdr apvt_lcmtypes_c LABELS unit bus gnss-sdr)

# Over real sockets: apvt-node, apvt-rinex-pub and apvt-baro-pub as processes on a udpm
# multicast group of their own (random group and port per run, so parallel runs and a live
# bus on the default group never mix), driven by Python with the generated types.
get_filename_component(APVT_LCM_SITE "${lcm_DIR}/../../.." ABSOLUTE)
find_program(APVT_BUS_PYTHON NAMES python3 python
  HINTS "${APVT_LCM_SITE}/../../../bin" NO_DEFAULT_PATH)
if(NOT APVT_BUS_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(APVT_BUS_PYTHON ${Python3_EXECUTABLE})
endif()
set(APVT_PY_ENV "PYTHONPATH=${APVT_LCM_PYTHONPATH}:${APVT_LCM_SITE}:${APVT_TEST_SUPPORT};APVT_BIN=${CMAKE_BINARY_DIR}/bin;APVT_FIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/data")
add_test(NAME test_bus_udpm COMMAND ${APVT_BUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/node/test_bus_udpm.py)
add_test(NAME test_baro_pub COMMAND ${APVT_BUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sensors/test_baro_pub.py)
set_tests_properties(test_bus_udpm test_baro_pub PROPERTIES TIMEOUT 60 ENVIRONMENT "${APVT_PY_ENV}")
set_tests_properties(test_bus_udpm PROPERTIES LABELS "bus;udpm;realdata")
set_tests_properties(test_baro_pub PROPERTIES LABELS "bus;udpm")

# A real software receiver end to end (label "gnss-sdr"; ~3 min, the receiver runs its 120 s
# of signal in real time): gps-sdr-sim built from ../shared at test time, GNSS-SDR, the bridge,
# the node, apvt-nmea and gpsd. Alone (RUN_SERIAL): a receiver starved of CPU by parallel tests
# falls behind real time. Skips (77) only when ../shared is absent.
# The bridge's .proto files against GNSS-SDR 0.0.17's (reference copies in ../shared): the
# same field numbers, types and labels.
add_test(NAME test_gnss_sdr_proto COMMAND ${APVT_BUS_PYTHON}
  ${CMAKE_CURRENT_SOURCE_DIR}/sensors/test_gnss_sdr_proto.py ${CMAKE_SOURCE_DIR}/sensors/gnss_sdr/proto
  ${CMAKE_SOURCE_DIR}/../shared)
set_tests_properties(test_gnss_sdr_proto PROPERTIES LABELS "gnss-sdr;realdata" SKIP_RETURN_CODE 77)
add_test(NAME test_gnss_sdr_e2e COMMAND ${APVT_BUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sensors/test_gnss_sdr_e2e.py)
set_tests_properties(test_gnss_sdr_e2e PROPERTIES LABELS "gnss-sdr;bus;udpm;realdata" TIMEOUT 400
  RUN_SERIAL TRUE SKIP_RETURN_CODE 77
  ENVIRONMENT "${APVT_PY_ENV};APVT_SHARED=${CMAKE_SOURCE_DIR}/../shared;APVT_E2E_DIR=${CMAKE_BINARY_DIR}/gnss_sdr_e2e")

# Installation: a receiver outside the tree builds against the installed libapvt with the
# CMake package and with pkg-config, shared and static.
string(JOIN " " APVT_CONSUMER_FLAGS ${APVT_SANITIZE_FLAGS})
add_test(NAME test_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh
  ${CMAKE_BINARY_DIR} "${APVT_CONSUMER_FLAGS}")
set_tests_properties(test_install PROPERTIES LABELS "install" TIMEOUT 120)

# Replay (tests/replay): the golden suite, committed input logs replayed through the node and
# compared with committed outputs (label "replay"; regenerate with scripts/golden.sh), and a
# perturbation that the comparison must catch. make_bad_log writes the bad-input golden.
add_executable(make_bad_log replay/make_bad_log.cpp)
target_link_libraries(make_bad_log PRIVATE apvt_replay)
set_target_properties(make_bad_log PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
foreach(case usno usno_noclock usno3_baro usno3_clock esbc_bds bad_messages gnss_sdr)
  set(expect 0)
  if(case STREQUAL "bad_messages")
    set(expect 3)
  endif()
  add_test(NAME replay_golden_${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/run_golden.sh ${CMAKE_BINARY_DIR}/bin ${case}
            ${expect})
  set_tests_properties(replay_golden_${case} PROPERTIES LABELS replay TIMEOUT 120)
endforeach()
add_test(NAME replay_golden_catches_a_change
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/catches_a_change.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(replay_golden_catches_a_change PROPERTIES LABELS replay TIMEOUT 120)
apvt_add_cmocka_test(${CMAKE_CURRENT_SOURCE_DIR}/node/test_node_timing.cpp
  LIBS apvt_replay LABELS unit bus)

# The simulator (tests/sim): its models against what they claim.
apvt_layer_tests(sim LIBS apvt_sim)
# RTKLIB solves the simulator's RINEX files on the simulated error budget (static and drive).
add_test(NAME sim_rtklib_budget COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim/rtklib_budget.sh
  ${CMAKE_BINARY_DIR}/bin ${APVT_BUS_PYTHON} ${CMAKE_BINARY_DIR}/sim_budget)
set_tests_properties(sim_rtklib_budget PROPERTIES LABELS "sim;rtklib" TIMEOUT 300)

# Fuzz targets (tests/fuzz): their committed inputs replayed in every build, libFuzzer
# programs with -DAPVT_FUZZ=ON (scripts/fuzz.sh).
add_subdirectory(fuzz)
