tristereo_library(tristereo_core
  SOURCES
    core/variant.cpp
    core/allocator.cpp
    core/file_util.cpp
    core/output_target.cpp
    core/json_text.cpp
    core/image_limits.cpp
    core/progress.cpp
    core/process.cpp
    core/threads.cpp
    core/rig.cpp
    core/interruption.cpp
    core/number_text.cpp
  DEPS fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)

tristereo_library(tristereo_model
  SOURCES
    model/mac_counter.cpp
    model/stage_timer.cpp
    model/kernel_path.cpp
    model/volume_planes.cpp
    model/planar_conv.cpp
    model/layers.cpp
    model/feature_extraction.cpp
    model/cost_volume.cpp
    model/guided_volume.cpp
    model/spline_alignment.cpp
    model/fusion.cpp
    model/hourglass.cpp
    model/disparity_head.cpp
    model/tristereo_net.cpp
    model/profile.cpp
    model/precision.cpp
    model/batch_norm_statistics.cpp
  DEPS tristereo_core torch)
tristereo_use_torch_pch(tristereo_model)

# Weights and checkpoint files: PyTorch's torch.save format (zip + pickle) read and written by
# hand, state dicts and the network's checkpoints on top of it. Above the model, which it saves.
tristereo_library(tristereo_io
  SOURCES
    io/torch_file.cpp
    io/state_dict.cpp
  DEPS tristereo_model)
tristereo_use_torch_pch(tristereo_io)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d ximgproc videoio)
# The image codecs (data/image_codec): libpng and libjpeg, not OpenCV's imgcodecs (GDAL and 140
# libraries at start-up); the tests read with imgcodecs as the independent truth.
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
# Classical matchers (OpenCV's SGBM, tri-sgm) and the edge-aware refinement of disparity maps:
# beside the model, below data, which labels training samples with them; no LibTorch.
tristereo_library(tristereo_classical
  SOURCES
    classical/hole_fill.cpp
    classical/sgbm.cpp
    classical/tri_sgm.cpp
    classical/multi_view.cpp
    classical/cost_network.cpp
    classical/tri_sgm_cost.cpp
    classical/tri_sgm_aggregate.cpp
    classical/tri_sgm_select.cpp
    classical/weighted_median.cpp
    classical/weighted_median_filter.cpp
    classical/window_range.cpp
  DEPS tristereo_core ${OpenCV_LIBS})
target_include_directories(tristereo_classical SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Calibration and rectification of a trinocular rig (OpenCV); no LibTorch.
tristereo_library(tristereo_calib
  SOURCES
    calib/chessboard_scene.cpp
    calib/calibration_file.cpp
    calib/calibration.cpp
  DEPS tristereo_core ${OpenCV_LIBS})
target_include_directories(tristereo_calib SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

tristereo_library(tristereo_data
  SOURCES
    data/pfm.cpp
    data/image_codec.cpp
    data/image_io.cpp
    data/disparity_io.cpp
    data/list_file.cpp
    data/sample.cpp
    data/datasets.cpp
    data/shard.cpp
    data/frame_requests.cpp
    data/video_frames.cpp
    data/middlebury_views.cpp
    data/proxy_labels.cpp
    data/hint_sampling.cpp
    data/augment.cpp
    data/synthetic/scene.cpp
    data/synthetic/texture.cpp
    data/synthetic/ray_tracer.cpp
    data/synthetic/generator.cpp
  DEPS tristereo_core tristereo_classical ${OpenCV_LIBS} PNG::PNG JPEG::JPEG ZLIB::ZLIB)
target_include_directories(tristereo_data SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Samples as tensors (the network's and the metrics' input): the one data file with LibTorch.
tristereo_library(tristereo_batch
  SOURCES
    data/batch.cpp
  DEPS tristereo_data torch)
tristereo_use_torch_pch(tristereo_batch)

tristereo_library(tristereo_loss
  SOURCES
    loss/losses.cpp
    loss/training_loss.cpp
  DEPS tristereo_core torch)
tristereo_use_torch_pch(tristereo_loss)

tristereo_library(tristereo_metrics
  SOURCES
    metrics/disparity_metrics.cpp
    metrics/sparsification.cpp
    metrics/temporal_flicker.cpp
  DEPS tristereo_core torch)
tristereo_use_torch_pch(tristereo_metrics)

# Inference without the network: the disparity methods' seam and the classical ones, the outputs,
# the bundled data's place; no LibTorch (the classical front end links this, not tristereo_infer).
tristereo_library(tristereo_methods
  SOURCES
    infer/color_map.cpp
    infer/outputs.cpp
    infer/matcher_agreement.cpp
    infer/json_matrix.cpp
    infer/veto_model.cpp
    infer/cost_network_file.cpp
    infer/guide_hints.cpp
    infer/bundled_data.cpp
    infer/memory_estimate.cpp
    infer/method_registry.cpp
    infer/method_options.cpp
    infer/predictor_settings.cpp
    infer/predictor_options.cpp
    infer/disparity_method.cpp
    infer/sample_matcher.cpp
  DEPS tristereo_data tristereo_classical tristereo_core)
# Where the bundled weights and samples are when the tool or module runs from its build tree; an
# installed one finds them in <prefix>/share/tristereo (infer/bundled_data.h: data_root).
target_compile_definitions(tristereo_methods PRIVATE TRISTEREO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A method's runs over samples, as infer makes them: one sample, a stream (the reading, computing
# and writing overlapped), the --stdin server; no LibTorch (the classical front end runs them).
tristereo_library(tristereo_run
  SOURCES
    run/frame_prediction.cpp
    run/sample_run.cpp
    run/stream_run.cpp
    run/request_server.cpp
  DEPS tristereo_methods tristereo_calib spdlog::spdlog)

# The network as a method: the Predictor and the weights' loading.
tristereo_library(tristereo_infer
  SOURCES
    infer/predictor.cpp
    infer/network_method.cpp
    infer/network_loading.cpp
  DEPS tristereo_methods tristereo_batch tristereo_model tristereo_io tristereo_metrics)
tristereo_use_torch_pch(tristereo_infer)

# Evaluation: every method on a dataset's samples, scored on the same pixels, and the HTML page
# `eval --report` writes; above infer (its methods), below train (its validation) and app.
tristereo_library(tristereo_eval
  SOURCES
    eval/html_report.cpp
    eval/evaluation.cpp
    eval/score_file.cpp
  DEPS tristereo_infer tristereo_data tristereo_metrics tristereo_core ${OpenCV_LIBS})
target_include_directories(tristereo_eval SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
tristereo_use_torch_pch(tristereo_eval)

tristereo_library(tristereo_train
  SOURCES
    train/training_hints.cpp
    train/train_config.cpp
    train/distributed.cpp
    train/trainer.cpp
    train/training_checkpoint.cpp
    train/micro_batch.cpp
    train/run_log.cpp
    train/weight_average.cpp
  DEPS tristereo_eval tristereo_infer tristereo_batch tristereo_data tristereo_model tristereo_io
       tristereo_loss
       tristereo_metrics spdlog::spdlog)
tristereo_use_torch_pch(tristereo_train)

# The commit --version names, written at every build (only when it changed).
add_custom_target(tristereo_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${PROJECT_BINARY_DIR}/generated/git_commit.h -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/git_commit.h)


# The full tool: every command. Users run it through the front end below, which hands it every
# command line that needs LibTorch (app/hand_over.h).
add_executable(tristereo_full
  app/main.cpp
  app/command_line.cpp
  app/options.cpp
  app/version.cpp
  app/option_checks.cpp
  app/profile_command.cpp
  app/export_command.cpp
  app/synth_command.cpp
  app/train_command.cpp
  app/eval_command.cpp
  app/infer_command.cpp
  app/infer_setup.cpp
  app/demo_command.cpp
  app/bench_command.cpp
  app/process_bench.cpp
  app/calibrate_command.cpp)
target_link_libraries(tristereo_full PRIVATE tristereo_run tristereo_infer tristereo_train tristereo_io
  tristereo_calib tristereo_eval
  CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)
target_compile_options(tristereo_full PRIVATE ${TRISTEREO_WARNINGS})
target_compile_definitions(tristereo_full PRIVATE TRISTEREO_VERSION="${PROJECT_VERSION}")
target_include_directories(tristereo_full PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(tristereo_full tristereo_git_commit)
set_target_properties(tristereo_full PROPERTIES OUTPUT_NAME tristereo-full
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS tristereo_full RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `tristereo`, the classical front end: infer's classical methods without loading LibTorch (its
# start-up costs half a second); what needs the network, the metrics or ROS is handed to
# tristereo-full beside it. It links no library that links LibTorch, so that a reference to it is
# a link error here.
add_executable(tristereo
  app/front_main.cpp
  app/command_line.cpp
  app/options.cpp
  app/option_checks.cpp
  app/infer_command.cpp
  app/infer_setup.cpp)
target_link_libraries(tristereo PRIVATE tristereo_run tristereo_methods tristereo_calib
  CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)
# Nor OpenCV's video decoding (ffmpeg, GStreamer: --video is handed over): dropped unreferenced.
target_link_options(tristereo PRIVATE -Wl,--as-needed)
target_compile_options(tristereo PRIVATE ${TRISTEREO_WARNINGS})
target_compile_definitions(tristereo PRIVATE TRISTEREO_CLASSICAL_FRONT=1)
add_dependencies(tristereo tristereo_full)
install(TARGETS tristereo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/data/weights/tristereo_real.pt
              ${PROJECT_SOURCE_DIR}/data/weights/tristereo_real_pair.pt
              ${PROJECT_SOURCE_DIR}/data/weights/veto_triple.json
              ${PROJECT_SOURCE_DIR}/data/weights/veto_pair.json
              ${PROJECT_SOURCE_DIR}/data/weights/cost_network.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tristereo/data/weights)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/demo ${PROJECT_SOURCE_DIR}/data/samples
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tristereo/data)
install(FILES ${PROJECT_SOURCE_DIR}/python/tristereo_reference.py
              ${PROJECT_SOURCE_DIR}/python/tristereo_export.py
              ${PROJECT_SOURCE_DIR}/python/onnx_runtime_run.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tristereo/python)
install(FILES ${PROJECT_SOURCE_DIR}/bench/python_reference_bench.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tristereo/bench)
tristereo_use_torch_pch(tristereo_full)

# `import tristereo` (pybind11, for Debian's /usr/bin/python3): build/python/tristereo*.so, installed
# into <prefix>/lib/python3.X/dist-packages (on Debian's path for the default /usr/local).
pybind11_add_module(tristereo_python MODULE NO_EXTRAS python/tristereo_module.cpp)
set_target_properties(tristereo_python PROPERTIES OUTPUT_NAME tristereo
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(tristereo_python PRIVATE tristereo_run tristereo_infer tristereo_io tristereo_calib)
target_include_directories(tristereo_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(tristereo_python PRIVATE ${TRISTEREO_WARNINGS})
tristereo_use_torch_pch(tristereo_python)
install(TARGETS tristereo_python LIBRARY DESTINATION
        lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
# `python3 -m tristereo_cluster`: the module over a Dask cluster, beside it.
configure_file(${PROJECT_SOURCE_DIR}/python/tristereo_cluster.py
               ${PROJECT_BINARY_DIR}/python/tristereo_cluster.py COPYONLY)
install(FILES ${PROJECT_SOURCE_DIR}/python/tristereo_cluster.py DESTINATION
        lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
set_target_properties(tristereo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The ROS 1 node (ros/): built where Debian's ROS packages are installed (scripts/setup.sh
# installs them); the rest of the tool needs none of it. cv_bridge is linked alone: its
# pkg-config file names every OpenCV module, which the node would then load at start-up.
option(TRISTEREO_WITH_ROS "Build tristereo_node and infer --bag where ROS 1 is installed" ON)
set(TRISTEREO_ROS_FOUND OFF)
if(TRISTEREO_WITH_ROS)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(ROSCPP QUIET IMPORTED_TARGET roscpp)
  endif()
  find_library(CV_BRIDGE_LIBRARY cv_bridge)
  # rosbag_storage and what its inline code calls.
  set(ROSBAG_LIBRARIES)
  foreach(lib rosbag_storage console_bridge class_loader rcpputils rcutils ament_index_cpp)
    find_library(ROSBAG_LIBRARY_${lib} ${lib})
    list(APPEND ROSBAG_LIBRARIES ${ROSBAG_LIBRARY_${lib}})
  endforeach()
  set(ROSBAG_STORAGE_LIBRARY ${ROSBAG_LIBRARY_rosbag_storage})
  find_path(STEREO_MSGS_INCLUDE stereo_msgs/DisparityImage.h)
  # rosbag/bag.h includes pluginlib, whose headers include class_loader, ament_index_cpp,
  # rcpputils and rcutils: Debian keeps each one folder deeper (/usr/include/NAME/NAME/), where
  # rosbag's pkg-config file (which names a pluginlib.pc Debian lacks) cannot point.
  set(ROSBAG_INCLUDES)
  set(ROSBAG_HEADERS_FOUND ON)
  foreach(header pluginlib/class_loader.hpp class_loader/class_loader.hpp
          ament_index_cpp/get_resource.hpp rcpputils/filesystem_helper.hpp
          rcutils/logging_macros.h)
    string(REGEX REPLACE "/.*" "" dir ${header})
    find_path(ROSBAG_INCLUDE_${dir} ${header} PATH_SUFFIXES ${dir})
    if(ROSBAG_INCLUDE_${dir})
      list(APPEND ROSBAG_INCLUDES ${ROSBAG_INCLUDE_${dir}})
    else()
      set(ROSBAG_HEADERS_FOUND OFF)
    endif()
  endforeach()
  if(ROSCPP_FOUND AND CV_BRIDGE_LIBRARY AND ROSBAG_STORAGE_LIBRARY AND STEREO_MSGS_INCLUDE
     AND ROSBAG_HEADERS_FOUND)
    set(TRISTEREO_ROS_FOUND ON)
  endif()
endif()
set(TRISTEREO_ROS_FOUND ${TRISTEREO_ROS_FOUND} PARENT_SCOPE)
if(TRISTEREO_ROS_FOUND)
  message(STATUS "ROS 1 found: building tristereo_node")
  tristereo_library(tristereo_ros
    SOURCES
      ros/ros_messages.cpp
      ros/trinocular_node.cpp
      ros/bag_frames.cpp
      ros/bag_run.cpp
    DEPS tristereo_run tristereo_infer tristereo_calib PkgConfig::ROSCPP ${CV_BRIDGE_LIBRARY}
         ${ROSBAG_LIBRARIES})
  tristereo_use_torch_pch(tristereo_ros)
  target_include_directories(tristereo_ros SYSTEM PUBLIC ${ROSBAG_INCLUDES})
  add_executable(tristereo_node ros/tristereo_node.cpp)
  target_link_libraries(tristereo_node PRIVATE tristereo_ros)
  target_compile_options(tristereo_node PRIVATE ${TRISTEREO_WARNINGS})
  # `infer --bag`: recorded drives in and out (the full tool's).
  target_link_libraries(tristereo_full PRIVATE tristereo_ros)
  target_compile_definitions(tristereo_full PRIVATE TRISTEREO_WITH_ROS=1)
  install(TARGETS tristereo_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # <prefix>/share/tristereo/ros is a ROS package (on ROS_PACKAGE_PATH: `roslaunch tristereo
  # tristereo.launch`); roslaunch looks for the node inside it, so a relative link leads there.
  install(FILES ${PROJECT_SOURCE_DIR}/ros/package.xml ${PROJECT_SOURCE_DIR}/ros/tristereo.launch
          DESTINATION ${CMAKE_INSTALL_DATADIR}/tristereo/ros)
  install(CODE "execute_process(COMMAND \${CMAKE_COMMAND} -E create_symlink
                  ../../../${CMAKE_INSTALL_BINDIR}/tristereo_node
                  \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/tristereo/ros/tristereo_node)")
else()
  message(STATUS "ROS 1 (roscpp, cv_bridge, rosbag, stereo_msgs) not found: tristereo_node and "
                 "infer --bag not built")
endif()
