# cmake -DCMD="prog;arg;..." -DEXPECT=<exit code> [-DMATCH=<regex>] -P expect_exit.cmake
# Runs CMD, prints its output, and fails unless it exits with EXPECT and (if given) its output
# matches MATCH. Used by the `consistency` tests to assert that `navmc check` rejects a campaign
# with a non-zero exit *and* names the failed test.
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc STREQUAL "${EXPECT}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT}")
endif()
if(DEFINED MATCH AND NOT "${out}${err}" MATCHES "${MATCH}")
  message(FATAL_ERROR "output does not match `${MATCH}`")
endif()
