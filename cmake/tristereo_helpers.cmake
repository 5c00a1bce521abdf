# tristereo_library(NAME SOURCES ... DEPS ...): one layer as a static library.
function(tristereo_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${TRISTEREO_WARNINGS})
endfunction()

# LibTorch headers take ~15 s per translation unit to parse; a precompiled header per target
# pays that once.
function(tristereo_use_torch_pch target)
  target_precompile_headers(${target} PRIVATE <torch/torch.h>)
endfunction()
