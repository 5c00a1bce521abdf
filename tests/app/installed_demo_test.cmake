# The installed tool runs from anywhere: install to a temporary prefix, move the prefix, and run
# the demo from it in another folder; it must find its weights and data in the moved prefix, and
# so must the installed Python module.
# cmake -DBUILD_DIR=... -DWORK=... -P installed_demo_test.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/first
                RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${status})")
endif()
file(RENAME ${WORK}/first ${WORK}/moved)
execute_process(COMMAND ${WORK}/moved/bin/tristereo --threads 2 demo --out ${WORK}/out
                WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "the installed demo failed (${status}):\n${out}\n${err}")
endif()
string(FIND "${out}${err}" "${WORK}/moved/share/tristereo/data/weights/cost_network.json" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the installed demo did not use the moved prefix's learned cost:\n${out}\n${err}")
endif()
# The network, run from the moved prefix, finds its weights and pair weights there.
execute_process(COMMAND ${WORK}/moved/bin/tristereo --threads 2 -v infer --method net
                        --left ${WORK}/moved/share/tristereo/data/demo/synthetic/left.png
                        --right ${WORK}/moved/share/tristereo/data/demo/synthetic/right.png
                        --out ${WORK}/net
                WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "the installed network failed (${status}):\n${out}\n${err}")
endif()
string(FIND "${out}${err}" "${WORK}/moved/share/tristereo/data/weights/tristereo_real_pair.pt" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the installed network did not load the moved prefix's pair weights:\n${out}\n${err}")
endif()
# The installed Python module finds the same weights.
file(GLOB module_dir LIST_DIRECTORIES true ${WORK}/moved/lib/python3*/dist-packages)
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${module_dir} /usr/bin/python3 -c
                        "import tristereo; p = tristereo.Predictor(); print(p.weights, p.pair_weights)"
                WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0 OR NOT out MATCHES "${WORK}/moved/share/tristereo/data/weights/tristereo_real.pt ${WORK}/moved/share/tristereo/data/weights/tristereo_real_pair.pt")
  message(FATAL_ERROR "the installed module (${module_dir}) did not find the moved weights "
                      "(${status}):\n${out}\n${err}")
endif()
foreach(f synthetic/disparity.pfm middlebury_art/disparity.pfm middlebury_art/disparity_color.png)
  if(NOT EXISTS ${WORK}/out/${f})
    message(FATAL_ERROR "the installed demo wrote no ${f}")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
