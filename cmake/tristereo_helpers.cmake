# tristereo_library(NAME SOURCES ... DEPS ...): one layer as a static library.
function(tristereo_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${TRISTEREO_WARNINGS})
endfunction()

# LibTorch headers take ~15 s per translation unit to parse: one precompiled header pays that once.
# tristereo_model (the first layer that includes LibTorch) makes it and every other target reuses
# it: a header each would be 12 copies of ~550 MB, more than some build machines' free disk.
# GCC refuses a header made with -fPIC in a unit compiled with CMake's -fPIE, so an executable's
# units are compiled position-independent like the libraries' (the later -fPIC wins).
function(tristereo_use_torch_pch target)
  if(target STREQUAL "tristereo_model")
    target_precompile_headers(${target} PRIVATE <torch/torch.h>)
    return()
  endif()
  target_precompile_headers(${target} REUSE_FROM tristereo_model)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_compile_options(${target} PRIVATE -fPIC)
  endif()
endfunction()
