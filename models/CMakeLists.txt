# Plain C++ physics kernels: no SystemC, tested and benchmarked directly.
add_library(sehdr_kernels STATIC
  kernels/interval_update.cpp
  kernels/closed_form.cpp
  kernels/adc.cpp
)
target_include_directories(sehdr_kernels PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_kernels PUBLIC opencv_core TBB::tbb)

# Configuration: parameter registry, YAML loading, validation.
add_library(sehdr_config STATIC
  config/param_registry.cpp
  config/sim_config.cpp
)
target_include_directories(sehdr_config PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_config PUBLIC yaml-cpp fmt::fmt)

foreach(area rc tuner noise quality energy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# Pixel architectures (paper 1x1, shared Va k x k), their factory and area estimate.
add_library(sehdr_pixel STATIC
  pixel/shared_va_pixel.cpp
  pixel/architecture_factory.cpp
  pixel/pixel_area.cpp
)
target_include_directories(sehdr_pixel PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_pixel PUBLIC opencv_core)

# Switch models (ideal, rc, rc with mismatch) and their factory.
add_library(sehdr_switches STATIC
  switches/switch_factory.cpp
)
target_include_directories(sehdr_switches PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_switches PUBLIC sehdr_rc sehdr_kernels opencv_core)

include(${CMAKE_CURRENT_SOURCE_DIR}/sc/fpga_registers.cmake)

# SystemC modules: thin, they own timing, events, ports and tracing.
add_library(sehdr_sc STATIC
  sc/photodiode_array.cpp
  sc/switch_network.cpp
  sc/column_adc.cpp
  sc/sensor_chip.cpp
  sc/fpga_sequencer.cpp
  sc/host_tuner.cpp
)
target_include_directories(sehdr_sc PUBLIC ${CMAKE_SOURCE_DIR}/models ${CMAKE_SOURCE_DIR})
target_link_libraries(sehdr_sc PUBLIC sehdr_pixel sehdr_kernels sehdr_config sehdr_fpga_regs sehdr_tuner sehdr_stimuli sehdr_energy
  PkgConfig::SYSTEMC PkgConfig::TLM fmt::fmt)

# The application: configuration of a whole run, the system top, outputs.
add_library(sehdr_app STATIC
  app/full_config.cpp
  app/sehdr_system.cpp
  app/output_dir.cpp
  app/run_outputs.cpp
  app/run_command.cpp
  app/subprocess.cpp
  app/sweep_spec.cpp
  app/sweep_point.cpp
  app/sweep_gather.cpp
  app/sweep_engines.cpp
  app/sweep_command.cpp
  app/compare_command.cpp
  app/spice_netlist.cpp
  app/spice_raw.cpp
  app/spice_runner.cpp
  app/spice_command.cpp
  app/interrupts.cpp
  app/fork_server.cpp  # sweep points forked from a pre-started sehdr
  app/startup_cache.cpp
)
target_link_libraries(sehdr_app PUBLIC sehdr_sc sehdr_rc sehdr_switches sehdr_noise opencv_imgcodecs nlohmann_json::nlohmann_json TBB::tbb)
target_link_libraries(sehdr_app PUBLIC sehdr_quality opencv_photo)  # sehdr compare
target_compile_definitions(sehdr_app PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SEHDR_VERSION="${PROJECT_VERSION}")
# sehdr characterize: analysis (plain C++) and runner; the prototype preset is embedded.
file(READ ${CMAKE_SOURCE_DIR}/stimuli/presets/prototype.yaml SEHDR_PROTOTYPE_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/stimuli/presets/prototype.yaml)
configure_file(app/presets_embed.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/presets_embed.cpp @ONLY)
target_sources(sehdr_app PRIVATE app/characterize_analysis.cpp app/characterize_command.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/presets_embed.cpp)
target_sources(sehdr_app PRIVATE app/redistribution_command.cpp)  # sehdr redistribution

add_executable(sehdr app/main.cpp app/lazy_imgcodecs.cpp app/lazy_imgproc.cpp app/large_array_new.cpp)
target_link_libraries(sehdr PRIVATE sehdr_app CLI11::CLI11 ${CMAKE_DL_LIBS})
# Start-up: image codecs, image processing and photo load on first use (app/lazy_imgcodecs.cpp,
# app/lazy_imgproc.cpp); --as-needed drops the eager dependencies.
target_link_options(sehdr PRIVATE -Wl,--as-needed)
target_compile_definitions(sehdr PRIVATE SEHDR_IMGCODECS_LIB="$<TARGET_SONAME_FILE_NAME:opencv_imgcodecs>")
target_compile_definitions(sehdr PRIVATE SEHDR_IMGPROC_LIB="$<TARGET_SONAME_FILE_NAME:opencv_imgproc>"
  SEHDR_PHOTO_LIB="$<TARGET_SONAME_FILE_NAME:opencv_photo>")
set_target_properties(sehdr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Start-up: OpenCV's core linked statically into the sehdr program (not the
# libraries, tests or benches), which drops libopencv_core.so and the 13
# libraries it brings (GLX, X11, xcb, LAPACK's Fortran runtime, ...) from every
# process's loader; LAPACK, BLAS and zlib stay shared.  The modules loaded on
# first use (app/lazy_*.cpp) bring the shared core with them: images read or
# written through it, the same bytes (tested by the acceptance scenarios).
# CMake links the shared core last for every target, so a link launcher swaps
# it for the archive on the sehdr link line only (scripts/link_static_opencv_core.sh).
option(SEHDR_STATIC_OPENCV_CORE "link OpenCV's core statically into the sehdr program (start-up)" ON)
if(SEHDR_STATIC_OPENCV_CORE AND NOT SEHDR_SANITIZE)
  get_target_property(sehdr_core_so opencv_core IMPORTED_LOCATION_RELEASE)
  if(NOT sehdr_core_so)
    get_target_property(sehdr_core_so opencv_core IMPORTED_LOCATION_NONE)
  endif()
  if(NOT sehdr_core_so)
    get_target_property(sehdr_core_so opencv_core IMPORTED_LOCATION)
  endif()
  get_filename_component(sehdr_core_dir "${sehdr_core_so}" DIRECTORY)
  find_file(SEHDR_OPENCV_CORE_ARCHIVE libopencv_core.a HINTS "${sehdr_core_dir}" NO_DEFAULT_PATH)
  find_library(SEHDR_LAPACK NAMES liblapack.so.3 lapack)
  find_library(SEHDR_BLAS NAMES libblas.so.3 blas)
  find_library(SEHDR_ZLIB NAMES z)
  if(sehdr_core_so AND SEHDR_OPENCV_CORE_ARCHIVE AND SEHDR_LAPACK AND SEHDR_BLAS AND SEHDR_ZLIB)
    target_sources(sehdr PRIVATE app/opengl_stubs.cpp)
    set_property(TARGET sehdr PROPERTY RULE_LAUNCH_LINK
      "sh ${CMAKE_SOURCE_DIR}/scripts/link_static_opencv_core.sh ${sehdr_core_so} ${SEHDR_OPENCV_CORE_ARCHIVE} ${SEHDR_ZLIB} ${SEHDR_LAPACK} ${SEHDR_BLAS} --")
  else()
    message(STATUS "sehdr: OpenCV's static core or LAPACK/BLAS/zlib not found: the sehdr program links the shared core")
  endif()
endif()
