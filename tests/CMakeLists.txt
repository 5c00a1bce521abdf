add_executable(tristereo_tests
  test_main.cpp
  core/variant_test.cpp
  core/file_util_test.cpp
  core/output_target_test.cpp
  core/json_text_test.cpp
  core/image_limits_test.cpp
  core/rig_test.cpp
  core/process_test.cpp
  core/bounded_queue_test.cpp
  core/pipeline_test.cpp
  core/stamp_matcher_test.cpp
  core/allocator_test.cpp
  core/interruption_test.cpp
  model/spline_alignment_test.cpp
  model/cost_volume_test.cpp
  model/guided_volume_test.cpp
  model/planar_conv_test.cpp
  model/kernel_path_test.cpp
  model/tristereo_net_test.cpp
  model/profile_test.cpp
  model/pytorch_parity_test.cpp
  model/disparity_head_test.cpp
  model/precision_test.cpp
  model/batch_norm_statistics_test.cpp
  io/torch_file_test.cpp
  io/state_dict_test.cpp
  app/cli_test.cpp
  calib/calibration_file_test.cpp
  calib/calibration_test.cpp
  classical/hole_fill_test.cpp
  classical/sgbm_test.cpp
  classical/tri_sgm_test.cpp
  classical/multi_view_test.cpp
  classical/cost_network_test.cpp
  classical/tri_sgm_cost_test.cpp
  classical/tri_sgm_aggregate_test.cpp
  classical/tri_sgm_select_test.cpp
  classical/weighted_median_test.cpp
  classical/window_range_test.cpp
  data/pfm_test.cpp
  data/image_codec_test.cpp
  data/image_io_test.cpp
  data/datasets_test.cpp
  data/shard_test.cpp
  data/frame_requests_test.cpp
  data/video_frames_test.cpp
  data/middlebury_views_test.cpp
  data/proxy_labels_test.cpp
  data/hint_sampling_test.cpp
  data/augment_test.cpp
  data/synthetic_test.cpp
  infer/color_map_test.cpp
  infer/outputs_test.cpp
  infer/memory_estimate_test.cpp
  infer/matcher_agreement_test.cpp
  infer/veto_model_test.cpp
  infer/cost_network_file_test.cpp
  infer/predictor_test.cpp
  infer/network_loading_test.cpp
  infer/method_registry_test.cpp
  infer/method_options_test.cpp
  infer/predictor_options_test.cpp
  infer/disparity_method_test.cpp
  run/frame_prediction_test.cpp
  run/stream_run_test.cpp
  run/request_server_test.cpp
  eval/html_report_test.cpp
  eval/evaluation_test.cpp
  eval/score_file_test.cpp
  loss/losses_test.cpp
  metrics/disparity_metrics_test.cpp
  metrics/sparsification_test.cpp
  metrics/temporal_flicker_test.cpp
  train/trainer_test.cpp
  train/bundled_weights_test.cpp
  train/training_checkpoint_test.cpp
  train/micro_batch_test.cpp
  train/run_log_test.cpp
  train/train_config_test.cpp
  train/weight_average_test.cpp
)
target_link_libraries(tristereo_tests PRIVATE tristereo_run tristereo_infer tristereo_train tristereo_io tristereo_calib
  tristereo_eval
  GTest::gtest nlohmann_json::nlohmann_json)
if(TRISTEREO_ROS_FOUND)  # the node's messages, where ROS is installed (no running graph needed)
  target_sources(tristereo_tests PRIVATE ros/ros_messages_test.cpp)
  target_link_libraries(tristereo_tests PRIVATE tristereo_ros)
endif()
target_include_directories(tristereo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(tristereo_tests PRIVATE ${TRISTEREO_WARNINGS})
target_compile_definitions(tristereo_tests PRIVATE
  TRISTEREO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TRISTEREO_BINARY="$<TARGET_FILE:tristereo>")
tristereo_use_torch_pch(tristereo_tests)
# One CTest test per GoogleTest suite (tests/gtest_suites.cmake: a process per case paid
# LibTorch's start-up 230 times). Passive OpenMP waiting: tests run two at a time on two cores,
# where spinning threads of one process starve the other (calibration took 20 s instead of 0.2 s
# under such load).
set(TRISTEREO_SUITES ${CMAKE_CURRENT_BINARY_DIR}/tristereo_tests_suites.cmake)
add_custom_command(TARGET tristereo_tests POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:tristereo_tests> -DOUT=${TRISTEREO_SUITES}
          -DENV=OMP_WAIT_POLICY=PASSIVE -DSHARDS=Cli=3
          -P ${CMAKE_CURRENT_SOURCE_DIR}/gtest_suites.cmake
  VERBATIM)
# Until the test binary is built, one test says so (as gtest_discover_tests does).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tristereo_tests_include.cmake
     "if(EXISTS [=[${TRISTEREO_SUITES}]=])\n  include([=[${TRISTEREO_SUITES}]=])\nelse()\n"
     "  add_test(tristereo_tests_NOT_BUILT tristereo_tests_NOT_BUILT)\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_BINARY_DIR}/tristereo_tests_include.cmake)
add_dependencies(tristereo_tests tristereo)

# The installed, relocated tool (cmake --install, prefix moved, demo run from it).
add_test(NAME installed_demo
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/installed_demo
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/app/installed_demo_test.cmake)

# The classical front end (`tristereo`) against the full tool (`tristereo-full`).
add_test(NAME front_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/app/front_end_check.sh $<TARGET_FILE:tristereo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/front_end)
set_tests_properties(front_end PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# ONNX (run by ONNX Runtime) and TorchScript exports against `tristereo infer` on a real triple.
add_test(NAME export_onnx_torchscript
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/export_check.py
                 $<TARGET_FILE:tristereo> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/export_check)
set_tests_properties(export_onnx_torchscript PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE"
                     TIMEOUT 900)

# `import tristereo` against the command line and known answers.
add_test(NAME python_module
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/module_check.py
                 $<TARGET_FILE:tristereo> $<TARGET_FILE_DIR:tristereo_python> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/python_module)
set_tests_properties(python_module PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" TIMEOUT 600)

# python/tristereo_cluster.py on a LocalCluster of two worker processes, one of them killed.
add_test(NAME python_cluster
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/cluster_check.py
                 $<TARGET_FILE:tristereo> $<TARGET_FILE_DIR:tristereo_python> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/python_cluster)
set_tests_properties(python_cluster PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" TIMEOUT 300)

# docs/architecture.md names only files and functions that exist, each where it says.
add_test(NAME architecture_doc
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/architecture_doc_check.py
                 ${PROJECT_SOURCE_DIR})

# scripts/validation_curve.py (a run's validation table) on a log with a known answer.
add_test(NAME validation_curve_script
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/validation_curve_check.py
                 ${PROJECT_SOURCE_DIR})

# scripts/train_matching_cost.py on rendered scenes: the loss falls, the held-out matching beats
# census's, and the tool runs the file it writes.
add_test(NAME matching_cost_training
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/matching_cost_training_check.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tristereo>)
set_tests_properties(matching_cost_training PROPERTIES TIMEOUT 300)

# eval --report rendered by headless Chromium: every embedded image decodes (skipped without it).
add_test(NAME report_in_browser
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/report_in_browser.sh $<TARGET_FILE:tristereo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report_in_browser)
set_tests_properties(report_in_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# The hostile-input battery (scripts/hostile_inputs.sh): every case an error naming its problem
# or a sound result; no crash, kill or shell.
add_test(NAME hostile_inputs
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/hostile_inputs.sh $<TARGET_FILE:tristereo>
                 ${CMAKE_CURRENT_BINARY_DIR}/hostile_inputs)
set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# tristereo_node in a ROS graph of its own (roscore on 127.0.0.1): rendered triples published with
# their camera_info, the DisparityImage against `tristereo infer`, the point cloud against the
# truth, stamps beyond the tolerance not fused. Skipped, with the reason, where ROS is absent.
if(TRISTEREO_ROS_FOUND)
  add_test(NAME ros_node
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_check.py
                   $<TARGET_FILE:tristereo_node> $<TARGET_FILE:tristereo>
                   ${CMAKE_CURRENT_BINARY_DIR}/ros_node)
else()
  add_test(NAME ros_node COMMAND sh -c
           "echo 'skipped: ROS 1 (roscpp, cv_bridge, stereo_msgs) is not installed: scripts/setup.sh'; exit 77")
endif()
set_tests_properties(ros_node PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# Soak and load in brief (scripts/soak.py; docs/reliability.md has the long run's figures): the
# node fed twice as fast as it keeps up, bad sets among the good, for 10 s, then each bad kind to
# the idle node; 120 requests of which a tenth are bad; a 60-frame stream. Every reply present,
# the processes alive, memory flat.
add_test(NAME soak
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/soak.py ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/soak --node-seconds 10 --requests 120 --frames 60
                 --node-size 320x240 --check)
set_tests_properties(soak PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# The longest tests start first (CTest runs the costliest first where it has no timings of its
# own yet, as on a clean clone), so that no long test is left running alone at the end of -j2.
set_tests_properties(installed_demo PROPERTIES COST 80 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
set_tests_properties(export_onnx_torchscript PROPERTIES COST 60)
set_tests_properties(python_module PROPERTIES COST 45)
set_tests_properties(hostile_inputs PROPERTIES COST 30)
set_tests_properties(ros_node PROPERTIES COST 35)
set_tests_properties(soak PROPERTIES COST 40)
