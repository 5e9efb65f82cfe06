# The gate-level frame harness (scripts/asic.sh step 4), built outside the project's own build:
# the project's accelerator libraries (nlocsm_core, nlocsm_accel) and its readers of the case
# (nlocsm_io) from its CMakeLists, RtlBus from src/rtlsim, and the Verilated netlist (NETLIST, written by asic.sh) instead of the RTL.
#   cmake -S asic/harness -B OUT -DNETLIST=sim.v -DCONFIG_NAME=paper -DCONFIG_PARAMS="A=1,B=2"
cmake_minimum_required(VERSION 3.25)
project(nlocsm_asic_frame LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
get_filename_component(NLOCSM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

# Only the libraries: everything else of the project off.
foreach(opt TESTS BENCHMARKS RTL PYTHON ROS ROS_NODE FUZZERS)
  set(NLOCSM_BUILD_${opt} OFF CACHE BOOL "" FORCE)
endforeach()
add_subdirectory(${NLOCSM_ROOT} nlocsm EXCLUDE_FROM_ALL)

find_package(verilator 5.006 REQUIRED HINTS $ENV{VERILATOR_ROOT})
find_package(nlohmann_json 3.10 REQUIRED)

# RtlBus's configuration table with one entry: the netlist (src/rtlsim reads the same macros).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/rtl_models.inc
  "#define NLOCSM_RTL_MODELS(X) X(netlist, \"${CONFIG_NAME}\", \"${CONFIG_PARAMS}\")\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/rtl_model_headers.inc
  "#include \"counted_netlist.hpp\"\n")
# No gate-level models of the project's own (the netlist here takes the RTL's place).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/rtl_gate_models.inc "#define NLOCSM_GATE_MODELS(X)\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/rtl_gate_model_headers.inc "")

add_executable(asic_frame frame_harness.cpp toggle_counter.cpp
  ${NLOCSM_ROOT}/src/rtlsim/rtl_bus.cpp ${NLOCSM_ROOT}/src/rtlsim/axi_memory.cpp
  ${NLOCSM_ROOT}/src/rtlsim/rtl_configurations.cpp)
target_include_directories(asic_frame PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/generated ${NLOCSM_ROOT}/src/rtlsim)
# Our warnings on our sources only (Verilator's generated code has its own).
set_source_files_properties(frame_harness.cpp toggle_counter.cpp PROPERTIES COMPILE_OPTIONS
  "-Wall;-Wextra;-Wpedantic;-Wshadow;-Wconversion;-Wno-sign-conversion")
# Verilator's headers as system headers, so that our warnings stay ours.
target_include_directories(asic_frame SYSTEM PRIVATE ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
target_link_libraries(asic_frame PRIVATE nlocsm_accel nlocsm_io nlohmann_json::nlohmann_json)
# --x-initial unique as the project's models. Compile time is what limits this (the wide
# configuration's netlist is 578,000 cells in 845 generated files): every generated file parses
# the model's root header (25 MB for wide, 10 of a file's 11 s at -O0), so that header is
# precompiled once and the generated code built at -O1 with it (a file: 4.6 s). The symbol table
# (Vnetlist__Syms*.cpp: one huge initialiser, 250 s a file at -O1, 14 s at -O0) is built at -O0
# without the precompiled header (a PCH is only valid for the optimisation it was made with).
# A control file makes public only the top's nets (the counter's signals: the netlist's nets,
# the cells being submodules that Verilator inlines) and the memory models' access counters,
# and switches tracing off for every signal (tracing stays compiled in: VerilatedTop's trace_to
# needs it).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/netlist.vlt "`verilator_config
tracing_off
public_flat_rw -module \"nlocsm_accel\" -var \"*\"
public_flat_rw -module \"sram_*\" -var \"n_*\"
")
verilate(asic_frame SOURCES ${CMAKE_CURRENT_BINARY_DIR}/generated/netlist.vlt ${NETLIST}
  TOP_MODULE nlocsm_accel PREFIX Vnetlist TRACE_FST
  OPT_FAST -O1 OPT_SLOW -O1 OPT_GLOBAL -O1
  VERILATOR_ARGS -O1 --x-assign fast --x-initial unique -Wno-fatal -Wno-lint -Wno-style)

# The generated file lists (verilate() keeps them in its own scope): the precompiled header for
# the generated model code only, not for our sources, Verilator's runtime or the symbol table.
set(model_dir ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/asic_frame.dir/Vnetlist.dir)
include(${model_dir}/Vnetlist_copy.cmake)
target_precompile_headers(asic_frame PRIVATE ${model_dir}/Vnetlist___024root.h)
get_target_property(frame_sources asic_frame SOURCES)
set(model_sources ${Vnetlist_CLASSES_FAST} ${Vnetlist_CLASSES_SLOW} ${Vnetlist_SUPPORT_FAST}
  ${Vnetlist_SUPPORT_SLOW})
foreach(source IN LISTS frame_sources)
  get_filename_component(source_path ${source} ABSOLUTE)
  if(NOT source_path IN_LIST model_sources OR source_path MATCHES "__Syms")
    set_property(SOURCE ${source} PROPERTY SKIP_PRECOMPILE_HEADERS ON)
  endif()
  if(source_path MATCHES "__Syms")
    set_property(SOURCE ${source} APPEND_STRING PROPERTY COMPILE_FLAGS " -O0")
  endif()
endforeach()
