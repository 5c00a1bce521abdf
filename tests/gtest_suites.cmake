# Writes one CTest test per GoogleTest suite of BINARY into OUT (run after each build of the
# test binary): every process pays LibTorch's start-up, about half a second, which one test per
# case paid for each of some 230 cases. A suite's cases run in one process, one after another;
# the output names the case that failed.
#   cmake -DBINARY=tests/tristereo_tests -DOUT=suites.cmake -DENV=OMP_WAIT_POLICY=PASSIVE -P gtest_suites.cmake
execute_process(COMMAND ${BINARY} --gtest_list_tests OUTPUT_VARIABLE listing
                RESULT_VARIABLE status TIMEOUT 60)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${BINARY} --gtest_list_tests failed (${status})")
endif()
string(REPLACE "\n" ";" lines "${listing}")
set(script "# Written by tests/gtest_suites.cmake from ${BINARY} --gtest_list_tests\n")
foreach(line IN LISTS lines)
  # A suite line starts at column 0 and ends with its '.' (a comment may follow: TypeParam ...).
  if(line MATCHES "^([^ #][^ ]*)\\.( .*)?$")
    set(suite "${CMAKE_MATCH_1}")
    string(APPEND script
           "add_test([=[${suite}]=] [=[${BINARY}]=] [=[--gtest_filter=${suite}.*]=])\n"
           "set_tests_properties([=[${suite}]=] PROPERTIES ENVIRONMENT [=[${ENV}]=])\n")
  endif()
endforeach()
file(WRITE ${OUT} "${script}")
