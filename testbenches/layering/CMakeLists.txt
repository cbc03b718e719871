# Layering: applications depend on models, never the reverse.  The physics
# libraries (plain C++) must not link the SystemC modules, the applications,
# or SystemC itself: checked here at configure time over the whole link
# closure, and their sources' includes by scripts/check_layering.sh (ctest).
set(sehdr_physics_targets sehdr_kernels sehdr_config sehdr_pixel sehdr_switches sehdr_rc sehdr_tuner sehdr_noise sehdr_quality
    sehdr_energy sehdr_stimuli)
set(sehdr_forbidden_links sehdr_sc sehdr_app sehdr_fpga_regs PkgConfig::SYSTEMC PkgConfig::TLM)

function(sehdr_link_closure target out)
  set(seen ${${out}})
  get_target_property(libs ${target} LINK_LIBRARIES)
  if(NOT libs)
    set(${out} ${seen} PARENT_SCOPE)
    return()
  endif()
  foreach(lib IN LISTS libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
    if(lib IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${lib})
    if(TARGET ${lib} AND lib MATCHES "^sehdr_")
      sehdr_link_closure(${lib} seen)
    endif()
  endforeach()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

foreach(t IN LISTS sehdr_physics_targets)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "layering: physics library ${t} is not defined (renamed? update testbenches/layering)")
  endif()
  set(closure "")
  sehdr_link_closure(${t} closure)
  foreach(bad IN LISTS sehdr_forbidden_links)
    if(bad IN_LIST closure)
      message(FATAL_ERROR "layering: physics library ${t} links ${bad} (directly or through a dependency): "
                          "physics folders must not depend on sc/, app/ or SystemC")
    endif()
  endforeach()
endforeach()

add_test(NAME layering:physics_folders_include_no_sc_app_or_systemc_headers
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_layering.sh ${CMAKE_SOURCE_DIR})
add_test(NAME layering:the_include_check_catches_every_kind_of_violation
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_layering.sh --self-test)
