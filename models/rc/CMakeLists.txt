# Finite-resistance switch network: exact RC redistribution (DCT / mirrored
# DFT), mismatch (DCT-preconditioned CG), charge injection, and the
# redistribution-timing testbench.  Plain C++: no SystemC.
add_library(sehdr_rc STATIC
  modal_basis.cpp
  rc_redistributor.cpp
  mismatch_redistributor.cpp
  charge_injection.cpp
  step_response.cpp
  redistribution_testbench.cpp
  rc_config.cpp
  off_leakage.cpp
)
target_include_directories(sehdr_rc PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_rc PUBLIC opencv_core sehdr_config PRIVATE fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
# The off-leakage solver's branch-free row loops select between cases that
# divide: without FP-trap semantics (no value changes: no reassociation, no
# contraction) the compiler may evaluate both and vectorise them.
set_source_files_properties(off_leakage.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
