# Tests of the RTL (Verilator): only when src/rtlsim was configured.
function(nlocsm_rtl_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE nlocsm_rtlsim nlocsm_rtl_models nlocsm_accel nlocsm_core
                        nlocsm_sim nlocsm_io nlocsm_test_support nlocsm_warnings GTest::gtest_main
                        ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/rtlsim)
  target_compile_definitions(${name} PRIVATE
    NLOCSM_SHARED_DIR="${NLOCSM_SHARED_DIR}"
    NLOCSM_CLI="$<TARGET_FILE:nlocsm>"
    $<$<BOOL:${NLOCSM_MATCH_UNIT_SWEEPS}>:NLOCSM_MATCH_UNIT_SWEEPS=1>)
  # The tests of a gate-level netlist (instantiated as GateLevel/...) carry the label gate.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-GateLevel/*"
                       PROPERTIES TIMEOUT 1800 LABELS rtl)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "GateLevel/*"
                       PROPERTIES TIMEOUT 1800 LABELS gate)
endfunction()

nlocsm_rtl_test(rtl_accelerator_test)
nlocsm_rtl_test(rtl_units_test)
if(NLOCSM_MATCH_UNIT_MODELS)
  nlocsm_rtl_test(rtl_match_solver_test)
  nlocsm_rtl_test(rtl_match_search_test)
  nlocsm_rtl_test(rtl_match_unit_test)
  nlocsm_rtl_test(rtl_fine_lanes_test)
endif()
nlocsm_rtl_test(rtl_bus_protocol_test)
nlocsm_rtl_test(rtl_engine_test)
nlocsm_rtl_test(rtl_fetch_test)
add_dependencies(rtl_engine_test nlocsm)
