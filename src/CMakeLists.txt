tristereo_library(tristereo_core
  SOURCES core/variant.cpp
  DEPS fmt::fmt)

tristereo_library(tristereo_model
  SOURCES
    model/mac_counter.cpp
    model/layers.cpp
    model/feature_extraction.cpp
    model/cost_volume.cpp
    model/spline_alignment.cpp
    model/fusion.cpp
    model/hourglass.cpp
    model/disparity_head.cpp
    model/tristereo_net.cpp
    model/profile.cpp
    model/torch_file.cpp
    model/state_dict.cpp
  DEPS tristereo_core torch)
tristereo_use_torch_pch(tristereo_model)

add_executable(tristereo
  app/main.cpp
  app/profile_command.cpp
  app/export_command.cpp)
target_link_libraries(tristereo PRIVATE tristereo_model CLI11::CLI11 nlohmann_json::nlohmann_json
  spdlog::spdlog)
target_compile_options(tristereo PRIVATE ${TRISTEREO_WARNINGS})
tristereo_use_torch_pch(tristereo)
set_target_properties(tristereo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
