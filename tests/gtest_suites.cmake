# Writes one CTest test per GoogleTest suite of BINARY into OUT (run after each build of the
# test binary): every process pays LibTorch's start-up, about half a second, which one test per
# case paid for each of some 230 cases. A suite's cases run in one process, one after another;
# the output names the case that failed.
# SHARDS lists the longest suites as "Suite=N": each runs as N processes (GoogleTest's own
# sharding deals its cases out among them), started first, so that -j2 keeps both cores busy to
# the end instead of waiting for one long suite.
#   cmake -DBINARY=tests/tristereo_tests -DOUT=suites.cmake -DENV=OMP_WAIT_POLICY=PASSIVE
#         -DSHARDS=Cli=3 -P gtest_suites.cmake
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
    set(shards 1)
    foreach(entry IN LISTS SHARDS)
      if(entry MATCHES "^${suite}=([0-9]+)$")
        set(shards ${CMAKE_MATCH_1})
      endif()
    endforeach()
    if(shards EQUAL 1)
      string(APPEND script
             "add_test([=[${suite}]=] [=[${BINARY}]=] [=[--gtest_filter=${suite}.*]=])\n"
             "set_tests_properties([=[${suite}]=] PROPERTIES ENVIRONMENT [=[${ENV}]=])\n")
    else()
      math(EXPR last "${shards} - 1")
      foreach(k RANGE ${last})
        math(EXPR n "${k} + 1")
        set(name "${suite}_${n}of${shards}")
        string(APPEND script
               "add_test([=[${name}]=] [=[${BINARY}]=] [=[--gtest_filter=${suite}.*]=])\n"
               "set_tests_properties([=[${name}]=] PROPERTIES COST 100 ENVIRONMENT "
               "[=[${ENV};GTEST_TOTAL_SHARDS=${shards};GTEST_SHARD_INDEX=${k}]=])\n")
      endforeach()
    endif()
  endif()
endforeach()
file(WRITE ${OUT} "${script}")
