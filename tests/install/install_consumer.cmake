# ctest script (label `install`): install the build tree into a fresh prefix, then configure,
# build and run tests/install/consumer against that prefix only.
# Inputs: -DBUILD_DIR (navmc build tree) -DCONSUMER_DIR (consumer sources) -DWORK_DIR (scratch)
#         -DCXX_COMPILER -DBUILD_TYPE -DINCLUDEDIR (relative, as installed) [-DLAUNCHER (compiler launcher, e.g. ccache)]
# Fails when: the install lacks a public header or ships a private one; the consumer cannot find
# or link the package; its compile lines carry navmc's flags (-march=native, -Werror, -W...) or
# navmc's source tree; or the consumer's own checks (consumer.cpp) fail.
cmake_minimum_required(VERSION 3.25)
foreach(v BUILD_DIR CONSUMER_DIR WORK_DIR CXX_COMPILER BUILD_TYPE INCLUDEDIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_consumer.cmake: -D${v}=... is required")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(cbuild "${WORK_DIR}/consumer-build")
file(REMOVE_RECURSE "${WORK_DIR}")

run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}" --config "${BUILD_TYPE}")
foreach(f "bin/navmc" "${INCLUDEDIR}/navmc/version.hpp" "${INCLUDEDIR}/navmc/filter/error_state_core.hpp"
          "${INCLUDEDIR}/navmc/montecarlo/campaign.hpp" "${INCLUDEDIR}/navmc/analysis/statistics.hpp"
          "share/navmc/plots/navmc_plots.py" "share/navmc/plots/characterize_plots.py")
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
file(GLOB_RECURSE private_headers "${prefix}/*packet8*")
if(private_headers)
  message(FATAL_ERROR "private headers installed: ${private_headers}")
endif()

# The consumer sees the prefix and nothing else of navmc (no package registry, no build tree).
run("${CMAKE_COMMAND}" -S "${CONSUMER_DIR}" -B "${cbuild}" "-DCMAKE_PREFIX_PATH=${prefix}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
    "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}"
    -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
string(REGEX MATCH "navmc_DIR=[^\n]*" found "${run_output}")
if(NOT found MATCHES "^navmc_DIR=${prefix}/")
  message(FATAL_ERROR "consumer found navmc outside the install prefix: ${found}")
endif()
run("${CMAKE_COMMAND}" --build "${cbuild}")

file(READ "${cbuild}/compile_commands.json" commands)
get_filename_component(source_dir "${CONSUMER_DIR}/../../.." ABSOLUTE)
foreach(flag "-march=" "-Werror" "-Wall" "-Wextra" "-Wpedantic" "-fsanitize" "${source_dir}/include"
             "${source_dir}/montecarlo/include" "${source_dir}/analysis/include"
             "${BUILD_DIR}/generated")
  string(FIND "${commands}" "${flag}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "navmc's '${flag}' reached the consumer's compile line:\n${commands}")
  endif()
endforeach()

run("${cbuild}/navmc_consumer")
message("${run_output}")
if(NOT run_output MATCHES "consumer ok")
  message(FATAL_ERROR "consumer did not report success")
endif()
